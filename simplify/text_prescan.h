// text_prescan.h: a light scan of text mesh files for what OpenMesh's readers silently
// drop or mangle, so that validation can name it: coordinates that are not finite numbers
// ("nan", "inf", garbage; OpenMesh skips the vertex and shifts every later index) and faces
// that repeat a vertex (OpenMesh drops them). The real reading stays OpenMesh's.
#pragma once

#include <string>

namespace feaprep {

// Throws Error("validate", path, "vertex"/"face", index, reason) for the first problem in an
// ASCII .obj, .off, .stl or .ply file; does nothing for binary files. Face indices count
// triangles in file order (a polygon counts as its fan triangles), as validate_soup does.
void prescan_text_mesh(const std::string& path);

}  // namespace feaprep
