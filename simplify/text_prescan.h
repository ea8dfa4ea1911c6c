// text_prescan.h: what OpenMesh's readers do not check. The structure a file's header
// promises, and a light scan of text mesh files for what OpenMesh's readers silently
// drop or mangle, so that validation can name it: coordinates that are not finite numbers
// ("nan", "inf", garbage; OpenMesh skips the vertex and shifts every later index) and faces
// that repeat a vertex (OpenMesh drops them). The real reading stays OpenMesh's.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace feaprep {

// Up to 40 characters of file content for a message: other than printable ASCII shown as
// '?', "..." when cut (a fuzzed or binary file must not put megabytes or control bytes into
// the one-line error).
std::string excerpt(std::string_view s);

// True when a face's index list holds an index twice: pair by pair for the few of a triangle
// or quad (no copy to sort), sorted beyond that.
template <class T>
bool has_repeated_index(const std::vector<T>& v) {
  if (v.size() <= 8) {
    for (size_t a = 0; a < v.size(); ++a)
      for (size_t b = a + 1; b < v.size(); ++b)
        if (v[a] == v[b]) return true;
    return false;
  }
  std::vector<T> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  return std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
}

// Structure the header promises (OFF and ASCII PLY counts, binary STL size against its
// triangle count): throws Error("read", path, "", -1, "truncated: ..." / "... triangle count").
void check_structure(const std::string& path, std::uintmax_t size);

// A PLY file, ASCII or binary, walked against its header (ply_prescan.cpp): a malformed
// header, counts the data do not meet, faces with fewer than three distinct vertices or
// indices out of range are errors. Called by check_structure.
void check_ply_file(const std::string& path, std::uintmax_t size);

// Throws Error("validate", path, "vertex"/"face", index, reason) for the first problem in an
// ASCII .obj, .off or .stl file; does nothing for binary files. Face indices count
// triangles in file order (a polygon counts as its fan triangles), as validate_soup does.
void prescan_text_mesh(const std::string& path);

}  // namespace feaprep
