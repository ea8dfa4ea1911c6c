// mesher.h: closed triangle surface -> tetrahedral mesh, through TetGen's library.
// Face regions go in as TetGen facet markers (region + 1) and come back as the regions of the
// boundary faces, so boundary conditions set on the surface find their faces in the volume
// mesh. Every TetGen failure becomes a feaprep::Error (stage "mesh").
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fea/surface.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

// A size field: the wanted edge length at the points of a background tetrahedral mesh,
// interpolated linearly inside it (TetGen's background mesh, `bgmin`, with point metrics).
// The adaptive loop passes the previous mesh with the size map at its nodes.
struct SizeField {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 4>> tets;
  std::vector<double> size;  // one per point, > 0
};

struct MeshOptions {
  // -p: the input is a piecewise linear complex (the surface is kept as a constraint).
  // false tetrahedralizes the convex hull of the surface's points; useful only for tests.
  bool plc = true;
  // -q: refine for quality. radius_edge_ratio > 1 (TetGen's default 2.0); min_dihedral_deg in
  // [0, 70), 0 leaves TetGen's default.
  bool quality = true;
  double radius_edge_ratio = 2.0;
  double min_dihedral_deg = 0.0;
  // -a: largest tetrahedron volume (model units cubed); 0 = no limit.
  double max_volume = 0.0;
  // 1: 4-node tets; 2: 10-node tets (-o2; mid-side nodes on the straight edges).
  int order = 1;
  // Sizing through a background mesh (-m); empty = none.
  SizeField size;
  // Or sizes at the surface's own points (-m with the input's point metrics; TetGen
  // interpolates them inside). One per surface point; empty = none. Not with `size`.
  std::vector<double> point_size;
  // Let TetGen print its progress (to stderr, so stdout stays clean for --json).
  bool verbose = false;

  bool is_valid(std::string* why) const;
  std::string switches() const;  // the TetGen switch string these options make
};

struct MeshSummary {
  long surface_points = 0, surface_faces = 0;
  long nodes = 0, tets = 0, boundary_faces = 0;
  double volume = 0;             // sum of the tetrahedra
  double min_dihedral_deg = 0;   // worst element
  double max_dihedral_deg = 0;
  double seconds = 0;
  std::string switches;
};

// Throws Error("mesh", surface.source, ...) for an open or non-manifold surface, bad options,
// and every TetGen failure (a self-intersecting surface names two faces that cross).
TetMesh mesh_surface(const TriSurface& surface, const MeshOptions& options, MeshSummary* summary);

// The faces of `surface` that cross other faces, as TetGen's detection mode (-d) finds them;
// empty when it finds none. Used to name them in errors, and by the loop to shrink the error
// zones there.
std::vector<int> crossing_faces(const TriSurface& surface);

// Per-region face counts of a mesh's boundary (index = region).
std::vector<long> boundary_faces_per_region(const TetMesh& mesh);

}  // namespace feaprep::fea
