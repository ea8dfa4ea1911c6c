// validate.h: checks a triangle soup before any work starts and builds the Surface from it.
// Errors name the file and the first offending vertex or face (0-based, file order).
#pragma once

#include <string>

#include "simplify/mesh.h"
#include "simplify/mesh_io.h"

namespace feaprep {

struct ValidationReport {
  long vertices = 0, faces = 0;
  long unreferenced_vertices = 0;  // listed in the file but used by no face: dropped
  long boundary_edges = 0;         // 0 = closed
  bool closed() const { return boundary_edges == 0; }
  int components = 0;
  double enclosed_volume = 0;      // divergence theorem; meaningful for closed surfaces
  double bbox_diagonal = 0;
};

// Throws Error("validate", file, "face"/"vertex", index, reason) for: no faces, non-finite
// coordinates, indices out of range, repeated vertices in a face, zero-area faces,
// non-manifold edges (more than two faces), inconsistent orientation (an edge used twice in
// the same direction), non-manifold vertices (more than one fan), a closed surface oriented
// inward (negative enclosed volume).
ValidationReport validate_soup(const TriangleSoup& soup, const std::string& file);

// Builds the OpenMesh surface of a validated soup; unreferenced vertices are dropped, the
// original vertex index of the others is kept.
void build_surface(const TriangleSoup& soup, Surface* out);

}  // namespace feaprep
