// vtk_out.h: VTK output for ParaView. Surfaces go out as .vtp (XML PolyData) with
//   point data  radius (error-zone radius of the original vertex), original_vertex
//   cell data   region (index; names in the field array region_names), original_face
// written to a temporary name and renamed when complete.
#pragma once

#include <string>
#include <vector>

#include "simplify/mesh.h"

namespace feaprep {

// radii: per original vertex (indexed by original_vertex).
void write_surface_vtp(const Surface& s, const std::vector<double>& radii, const std::string& path);

}  // namespace feaprep
