// text_prescan.cpp: see text_prescan.h.
#include "simplify/text_prescan.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <array>
#include <sstream>
#include <vector>

#include "common/error.h"

namespace feaprep {
namespace {

[[noreturn]] void fail(const std::string& path, const char* element, long index, const std::string& why) {
  throw Error("validate", path, element, index, why);
}

// A coordinate token: a finite number, or an error naming what it is.
void check_coordinate(const std::string& path, long vertex, const std::string& tok) {
  char* end = nullptr;
  const double x = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0') fail(path, "vertex", vertex, "coordinate '" + tok + "' is not a number");
  if (!std::isfinite(x)) fail(path, "vertex", vertex, "coordinate is not finite (" + tok + ")");
}

bool has_repeat(std::vector<long> v) {
  std::sort(v.begin(), v.end());
  return std::adjacent_find(v.begin(), v.end()) != v.end();
}

std::string join(const std::vector<long>& v) {
  std::string s;
  for (long i : v) s += (s.empty() ? "" : " ") + std::to_string(i);
  return s;
}

void scan_obj(const std::string& path) {
  std::ifstream in(path);
  std::string line, key;
  long nv = 0, tri = 0;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    if (!(ss >> key)) continue;
    if (key == "v") {
      std::string t;
      for (int c = 0; c < 3; ++c) {
        if (!(ss >> t)) fail(path, "vertex", nv, "fewer than three coordinates");
        check_coordinate(path, nv, t);
      }
      ++nv;
    } else if (key == "f") {
      std::vector<long> idx;
      std::string t;
      while (ss >> t) {
        const long i = std::strtol(t.c_str(), nullptr, 10);  // "i/t/n": the vertex comes first
        idx.push_back(i < 0 ? nv + i : i - 1);               // negative: relative to the end
      }
      if (idx.size() >= 3 && has_repeat(idx)) fail(path, "face", tri, "repeated vertex (" + join(idx) + ")");
      tri += std::max<long>(1, static_cast<long>(idx.size()) - 2);
    }
  }
}

bool data_line(std::istream& in, std::string* line) {
  while (std::getline(in, *line)) {
    const auto p = line->find('#');
    if (p != std::string::npos) line->erase(p);
    if (line->find_first_not_of(" \t\r") != std::string::npos) return true;
  }
  return false;
}

[[noreturn]] void fail(const std::string& file, const std::string& reason) {
  throw Error("read", file, "", -1, reason);
}

// Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. A file that does not
// start with "solid", or one whose size fits its count exactly, is binary.
void check_stl(const std::string& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, 84);
  const std::streamsize got = in.gcount();
  const bool ascii_start = got >= 5 && std::string(head, 5) == "solid";
  if (got < 84) {
    if (!ascii_start) fail(path, "truncated: a binary STL needs at least 84 bytes, the file has " + std::to_string(size));
    return;
  }
  std::uint32_t count = 0;
  std::memcpy(&count, head + 80, 4);
  const std::uintmax_t expected = 84 + 50ull * count;
  if (expected == size) return;                 // binary, consistent
  if (ascii_start) {
    // ASCII STL: must contain a facet; otherwise it is a binary file starting with "solid".
    std::ifstream t(path);
    std::string word;
    while (t >> word)
      if (word == "facet" || word == "endsolid") return;
  }
  if (size < expected)
    fail(path, "truncated: the binary STL header's triangle count " + std::to_string(count) +
                   " needs " + std::to_string(expected) + " bytes, the file has " + std::to_string(size));
  fail(path, "binary STL triangle count " + std::to_string(count) + " does not match the file size (" +
                 std::to_string(size) + " bytes, expected " + std::to_string(expected) + ")");
}

// ASCII OFF: the header's counts must be met by the data lines that follow.
void check_off(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!data_line(in, &line)) fail(path, "no faces: the file is empty");
  std::istringstream h(line);
  std::string magic;
  h >> magic;
  if (magic.find("OFF") == std::string::npos) fail(path, "not an OFF file: first line is '" + line + "'");
  if (magic.find("BINARY") != std::string::npos) return;  // OpenMesh checks its own sizes
  long nv = -1, nf = -1;
  if (!(h >> nv >> nf)) {
    if (!data_line(in, &line)) fail(path, "truncated: no vertex and face counts");
    std::istringstream c(line);
    if (!(c >> nv >> nf)) fail(path, "bad counts line '" + line + "'");
  }
  if (nv < 0 || nf < 0) fail(path, "negative vertex or face count");
  long lines = 0;
  while (lines < nv + nf && data_line(in, &line)) ++lines;
  if (lines < nv + nf)
    fail(path, "truncated: the header declares " + std::to_string(nv) + " vertices and " +
                   std::to_string(nf) + " faces, the file has only " + std::to_string(lines) + " data lines");
}

// A PLY header: its format and its elements with their property names, in order.
struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<std::string> props;
};
struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
};
// Reads the header from `in` (positioned at the start); `in` is left at the first data line.
PlyHeader read_ply_header(std::istream& in, const std::string& path) {
  PlyHeader h;
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) fail(path, "not a PLY file (no 'ply' magic)");
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "format") {
      std::string f;
      w >> f;
      h.ascii = f == "ascii";
    } else if (key == "element") {
      PlyElement e;
      w >> e.name >> e.count;
      h.elements.push_back(e);
    } else if (key == "property" && !h.elements.empty()) {
      std::string type, name;
      w >> type;
      if (type == "list") w >> type >> type;
      w >> name;
      h.elements.back().props.push_back(name);
    } else if (key == "end_header") {
      break;
    }
  }
  return h;
}

// ASCII PLY: the element counts must be met by the lines that follow.
void check_ply(const std::string& path) {
  std::ifstream in(path);
  const PlyHeader h = read_ply_header(in, path);
  if (!h.ascii) return;  // binary PLY: OpenMesh's reader checks the stream
  long total = 0;
  for (const auto& e : h.elements) total += e.count;
  std::string line;
  long lines = 0;
  while (lines < total && std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
  if (lines < total)
    fail(path, "truncated: the header declares " + std::to_string(total) + " element lines, the file has " +
                   std::to_string(lines));
}

// One "k i1 .. ik" face record (OFF and PLY): an error if it repeats a vertex; advances the
// triangle count *tri by the triangles it will become.
void scan_face_record(const std::string& path, std::istream& ss, long* tri) {
  long k = 0;
  ss >> k;
  std::vector<long> idx(std::max(0L, k));
  for (auto& v : idx) ss >> v;
  if (k >= 3 && has_repeat(idx)) fail(path, "face", *tri, "repeated vertex (" + join(idx) + ")");
  *tri += std::max(1L, k - 2);
}

void scan_off(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!data_line(in, &line) || line.find("BINARY") != std::string::npos) return;
  std::istringstream h(line);
  std::string magic;
  long nv = -1, nf = -1;
  h >> magic;
  if (!(h >> nv >> nf)) {
    if (!data_line(in, &line)) return;
    std::istringstream c(line);
    c >> nv >> nf;
  }
  for (long i = 0; i < nv && data_line(in, &line); ++i) {
    std::istringstream ss(line);
    std::string t;
    for (int c = 0; c < 3; ++c) {
      if (!(ss >> t)) fail(path, "vertex", i, "fewer than three coordinates");
      check_coordinate(path, i, t);
    }
  }
  long tri = 0;
  for (long f = 0; f < nf && data_line(in, &line); ++f) {
    std::istringstream ss(line);
    scan_face_record(path, ss, &tri);
  }
}

void scan_stl(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word != "solid") return;
  // binary files may start with "solid" too: only scan if it has ASCII facets
  long facet = -1;
  std::vector<std::array<std::string, 3>> corners;
  auto finish_facet = [&]() {
    if (facet < 0) return;
    for (size_t a = 0; a < corners.size(); ++a)
      for (size_t b = a + 1; b < corners.size(); ++b) {
        double pa[3], pb[3];
        for (int c = 0; c < 3; ++c) {
          pa[c] = std::strtod(corners[a][c].c_str(), nullptr);
          pb[c] = std::strtod(corners[b][c].c_str(), nullptr);
        }
        if (pa[0] == pb[0] && pa[1] == pb[1] && pa[2] == pb[2])
          fail(path, "face", facet, "repeated vertex (two corners of the facet coincide)");
      }
    corners.clear();
  };
  while (in >> word) {
    if (word == "facet") {
      finish_facet();
      ++facet;
    } else if (word == "vertex") {
      std::array<std::string, 3> p;
      for (auto& t : p) {
        in >> t;
        char* end = nullptr;
        const double x = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end != '\0' || !std::isfinite(x))
          fail(path, "face", facet, "corner coordinate '" + t + "' is not a finite number");
      }
      corners.push_back(p);
    }
  }
  finish_facet();
}

void scan_ply(const std::string& path) {
  std::ifstream in(path);
  const PlyHeader header = read_ply_header(in, path);
  const std::vector<PlyElement>& elements = header.elements;
  std::string line;
  const bool ascii = header.ascii;
  if (!ascii) return;
  long tri = 0;
  for (const PlyElement& e : elements) {
    for (long i = 0; i < e.count && std::getline(in, line); ++i) {
      std::istringstream ss(line);
      if (e.name == "vertex") {
        std::string t;
        for (const auto& p : e.props) {
          if (!(ss >> t)) break;
          if (p == "x" || p == "y" || p == "z") check_coordinate(path, i, t);
        }
      } else if (e.name == "face") {
        scan_face_record(path, ss, &tri);
      }
    }
  }
}

}  // namespace

void check_structure(const std::string& path, std::uintmax_t size) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".stl") check_stl(path, size);
  if (ext == ".off") check_off(path);
  if (ext == ".ply") check_ply(path);
}

void prescan_text_mesh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") scan_obj(path);
  else if (ext == ".off") scan_off(path);
  else if (ext == ".stl") scan_stl(path);
  else if (ext == ".ply") scan_ply(path);
}

}  // namespace feaprep
