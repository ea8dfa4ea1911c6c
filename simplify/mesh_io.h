// mesh_io.h: reading OBJ, OFF, STL (ASCII and binary) and PLY through OpenMesh's readers into
// a plain triangle soup (so that validation sees every face, even those OpenMesh would drop),
// and writing surfaces in the same formats, to a temporary name renamed when complete.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "simplify/mesh.h"

namespace feaprep {

struct TriangleSoup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> faces;
  int polygons_split = 0;  // polygons (quads, ...) fan-split into triangles on reading
};

// The extensions read and written: .obj .off .stl .ply (case-insensitive).
bool is_mesh_format(const std::string& path);

// Reads path. STL's duplicated corners are welded by exact coordinate (by OpenMesh's
// reader). Vertices keep the file's order (for STL: order of first appearance), which is
// the order a radii file follows. Throws Error naming the file for unreadable input.
TriangleSoup read_soup(const std::string& path);

// Writes the live part of s.mesh (format from the extension; STL and PLY binary) to path via
// a temporary file in the same folder, renamed at the end; nothing is left on failure.
void write_mesh(const Surface& s, const std::string& path);

}  // namespace feaprep
