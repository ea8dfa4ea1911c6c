// vtk_out.h: VTK output for ParaView. Surfaces go out as .vtp (XML PolyData) with
//   point data  radius (error-zone radius of the original vertex), original_vertex
//   cell data   region (index; names in the field array region_names), original_face
// Volume meshes and results go out as .vtu (XML UnstructuredGrid, VTK_TETRA or
// VTK_QUADRATIC_TETRA cells; ParaView conventions from FIELD-NOTES):
//   point data  region (lowest region index of the boundary faces at the node; 0 inside),
//               and with a solution: displacement (3), stress (6: XX YY ZZ XY YZ XZ,
//               recovered at nodes), von_mises, principal_stress (1st 2nd 3rd)
//   cell data   with a solution: stress, strain, von_mises, principal_stress,
//               strain_energy_density (element values)
//   field data  region_names, units
// Everything is written to a temporary name and renamed when complete.
#pragma once

#include <string>
#include <vector>

#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "fea/tet_mesh.h"
#include "simplify/mesh.h"

namespace feaprep {

// A point array given per original vertex, e.g. the loop's target radii.
struct VertexArray {
  std::string name;
  const std::vector<double>* values;
};

// radii and extra: per original vertex (indexed by original_vertex); cells: per face of s, in
// the order of s.mesh.faces() (the order to_tri_surface keeps).
void write_surface_vtp(const Surface& s, const std::vector<double>& radii, const std::string& path,
                       const std::vector<VertexArray>& extra = {}, const std::vector<VertexArray>& cells = {});

// solution and estimate may be null (a mesh only; no error estimate). units: e.g.
// "length mm, force N, stress N/mm^2". With an estimate: point data recovered_stress (6),
// target_size; cell data element_error (||e||_K), error_density (||e||_K^2 / V_K).
void write_volume_vtu(const fea::TetMesh& mesh, const fea::Solution* solution, const fea::Estimate* estimate,
                      const std::string& units, const std::string& path);

// A size field from an earlier result (.vtu with the point array target_size): its corner
// nodes and tets become TetGen's background mesh. Throws Error naming the file.
fea::SizeField read_size_field(const std::string& path);

}  // namespace feaprep
