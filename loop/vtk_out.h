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

#include "fea/solve.h"
#include "fea/tet_mesh.h"
#include "simplify/mesh.h"

namespace feaprep {

// radii: per original vertex (indexed by original_vertex).
void write_surface_vtp(const Surface& s, const std::vector<double>& radii, const std::string& path);

// solution may be null (a mesh only). units: e.g. "length mm, force N, stress N/mm^2".
void write_volume_vtu(const fea::TetMesh& mesh, const fea::Solution* solution, const std::string& units,
                      const std::string& path);

}  // namespace feaprep
