// text_prescan.cpp: see text_prescan.h.
#include "simplify/text_prescan.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <array>
#include <regex>
#include <sstream>
#include <vector>

#include "common/error.h"
#include "simplify/line_tokens.h"

namespace feaprep {

std::string excerpt(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size() && i < 40; ++i) out += (s[i] >= 32 && s[i] < 127) ? s[i] : '?';
  if (s.size() > 40) out += "...";
  return out;
}

namespace {

[[noreturn]] void fail(const std::string& path, const char* element, long index, const std::string& why) {
  throw Error("validate", path, element, index, why);
}

// A coordinate token: a finite number, or an error naming what it is.
void check_coordinate(const std::string& path, long vertex, std::string_view tok) {
  double x = 0;
  if (!parse_real(tok, &x)) fail(path, "vertex", vertex, "coordinate '" + excerpt(tok) + "' is not a number");
  if (!std::isfinite(x)) fail(path, "vertex", vertex, "coordinate is not finite (" + excerpt(tok) + ")");
}


std::string join(const std::vector<long>& v) {
  std::string s;
  for (long i : v) s += (s.empty() ? "" : " ") + std::to_string(i);
  return s;
}

// One OBJ index (1-based, or negative: counted back from the last one defined) into a list
// that has n entries so far; -1 when it is 0 or not a number.
long obj_index(std::string_view tok, long n) {
  long i = 0;
  if (!parse_integer(tok, &i) || i == 0) return -1;
  return i < 0 ? n + i : i - 1;
}

// OBJ, strictly enough that OpenMesh's reader only ever sees well-formed records (it asserts
// on some malformed faces, e.g. "f /1 2 3", and silently misreads others, e.g. "f %1 2 3").
void scan_obj(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  long nv = 0, nt = 0, nn = 0, tri = 0, line_no = 0;
  auto bad_line = [&](const std::string& why) { fail(path, "line", line_no, why); };
  std::vector<long> idx;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    LineTokens words(line);
    std::string_view key, t;
    if (!words.next(&key)) continue;
    if (key == "v") {
      int c = 0;
      for (; words.next(&t); ++c) check_coordinate(path, nv, t);  // x y z [w] or x y z r g b
      if (c < 3) fail(path, "vertex", nv, "fewer than three coordinates");
      ++nv;
    } else if (key == "vt" || key == "vn") {
      while (words.next(&t)) {
        double x = 0;
        if (!parse_real(t, &x) || !std::isfinite(x))
          bad_line("'" + excerpt(key) + "' value '" + excerpt(t) + "' is not a finite number");
      }
      ++(key == "vt" ? nt : nn);
    } else if (key == "f") {
      idx.clear();
      while (words.next(&t)) {
        // "v", "v/t", "v/t/n" or "v//n"
        std::string_view part[3];
        int parts = 0;
        for (size_t start = 0;; ++parts) {
          const size_t slash = t.find('/', start);
          if (parts == 3) bad_line("face corner '" + excerpt(t) + "' has more than three parts");
          part[parts] = t.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
          if (slash == std::string_view::npos) {
            ++parts;
            break;
          }
          start = slash + 1;
        }
        long first = 0;
        if (!parse_integer(part[0], &first) || first == 0)
          bad_line("face corner '" + excerpt(t) + "' does not start with a vertex index");
        const long v = first < 0 ? nv + first : first - 1;
        if (parts >= 2 && !part[1].empty()) {
          const long ti = obj_index(part[1], nt);
          if (ti < 0 || ti >= nt) bad_line("face corner '" + excerpt(t) + "': texture coordinate index out of range (" + std::to_string(nt) + " defined)");
        }
        if (parts == 3) {
          const long ni = obj_index(part[2], nn);
          if (ni < 0 || ni >= nn) bad_line("face corner '" + excerpt(t) + "': normal index out of range (" + std::to_string(nn) + " defined)");
        }
        idx.push_back(v);
      }
      for (long v : idx)  // OpenMesh would dereference a vertex that is not there (yet)
        if (v < 0 || v >= nv)
          fail(path, "face", tri, "vertex index out of range (" + std::to_string(v) + ", " + std::to_string(nv) +
                                      " vertices defined before this face)");
      if (idx.size() < 3) fail(path, "face", tri, "fewer than three vertices");
      if (has_repeated_index(idx)) fail(path, "face", tri, "repeated vertex (" + join(idx) + ")");
      tri += static_cast<long>(idx.size()) - 2;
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
void check_off(const std::string& path, std::uintmax_t size) {
  {
    // OpenMesh's OFF reader takes a '#' line after the first for data (a comment before the
    // counts made it allocate without bound): refuse comments rather than misread them
    std::ifstream c(path);
    std::string line;
    // the first line as OpenMesh sees it (it looks for "BINARY" anywhere in it, comment or not)
    if (std::getline(c, line) && line.find("BINARY") != std::string::npos)
      fail(path, "binary OFF is not supported (use ASCII OFF, PLY or STL)");
    for (long n = 2; std::getline(c, line); ++n)
      if (line.find('#') != std::string::npos)
        fail(path, "line " + std::to_string(n) + ": a comment ('#') after the first line; OpenMesh's OFF reader does "
                   "not skip comments, remove them");
  }
  std::ifstream in(path);
  std::string line;
  if (!data_line(in, &line)) fail(path, "no faces: the file is empty");
  std::istringstream h(line);
  std::string magic;
  h >> magic;
  // the keyword of the OFF format: [ST][C][N][4][n]OFF (OpenMesh reads these letters as options)
  static const std::regex keyword("(ST)?C?N?4?n?OFF");
  if (!std::regex_match(magic, keyword)) fail(path, "not an OFF file: first line is '" + excerpt(line) + "'");
  // OpenMesh's binary OFF reader trusts its counts; binary OFF is rare enough to refuse
  if (line.find("BINARY") != std::string::npos) fail(path, "binary OFF is not supported (use ASCII OFF, PLY or STL)");
  long nv = -1, nf = -1;
  std::string rest;
  if (h >> rest)  // OpenMesh reads the counts from the second line only
    fail(path, "line 1: '" + excerpt(line) + "': put the counts on a line of their own after '" + magic + "' (OpenMesh's reader expects them there)");
  {
    if (!data_line(in, &line)) fail(path, "truncated: no vertex and face counts");
    // vertices, faces and (unused) edges, nothing else: OpenMesh reads on from the next token
    std::istringstream c(line);
    long ne = 0;
    std::string more;
    if (!(c >> nv >> nf) || (!(c >> ne) && !c.eof()) || (c >> more))
      fail(path, "bad counts line '" + excerpt(line) + "' (expected: vertices faces [edges])");
  }
  if (nv < 0 || nf < 0) fail(path, "negative vertex or face count");
  // every vertex and face takes a line of at least two bytes
  if (static_cast<std::uintmax_t>(nv) > size || static_cast<std::uintmax_t>(nf) > size)
    fail(path, "truncated: the header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces, more than a file of " + std::to_string(size) + " bytes can hold");
  long lines = 0;
  while (lines < nv + nf && data_line(in, &line)) ++lines;
  if (lines < nv + nf)
    fail(path, "truncated: the header declares " + std::to_string(nv) + " vertices and " +
                   std::to_string(nf) + " faces, the file has only " + std::to_string(lines) + " data lines");
  if (data_line(in, &line))
    fail(path, "the file goes on after the " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces its header declares (wrong counts?)");
}

// One "k i1 .. ik" face record of an OFF file with nv vertices: an error unless k >= 3, the k
// indices are integers in [0, nv) and distinct, and nothing follows them; advances the
// triangle count *tri by the triangles it will become.
// (OpenMesh's readers take k and the indices on trust: a negative k allocated gigabytes.)
void scan_face_record(const std::string& path, LineTokens& ss, long nv, long* tri, std::vector<long>& idx) {
  std::string_view t;
  long k = 0;
  if (!ss.next(&t) || !parse_integer(t, &k)) fail(path, "face", *tri, "face record does not start with its vertex count");
  if (k < 3) fail(path, "face", *tri, "fewer than three vertices (" + std::to_string(k) + ")");
  idx.clear();
  for (long j = 0; j < k; ++j) {
    long v = 0;
    if (!ss.next(&t)) fail(path, "face", *tri, "face record declares " + std::to_string(k) + " vertices, the line holds " + std::to_string(j));
    if (!parse_integer(t, &v)) fail(path, "face", *tri, "vertex index '" + excerpt(t) + "' is not an integer");
    if (v < 0 || v >= nv)
      fail(path, "face", *tri, "vertex index out of range (" + std::to_string(v) + ", the file has " + std::to_string(nv) + " vertices)");
    idx.push_back(v);
  }
  // Nothing may follow the indices: OpenMesh's reader (asked for no face colours) leaves any
  // further value in the stream and takes it for the next face's vertex count, so a colour
  // there misreads every later face, and a -1 (fuzzing found it) became a count of four
  // billion.
  if (ss.next(&t))
    fail(path, "face", *tri, "unexpected '" + excerpt(t) + "' after the vertex indices (face colours are not supported)");
  if (has_repeated_index(idx)) fail(path, "face", *tri, "repeated vertex (" + join(idx) + ")");
  *tri += k - 2;
}

void scan_off(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!data_line(in, &line)) return;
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
    LineTokens ss(line);
    std::string_view t;
    int c = 0;
    for (; ss.next(&t); ++c) check_coordinate(path, i, t);  // x y z, then (COFF, NOFF, ...) normal or colour
    if (c < 3) fail(path, "vertex", i, "fewer than three coordinates");
    if (c > 3 && magic == "OFF") fail(path, "vertex", i, "more than three coordinates in a plain OFF file");
  }
  long tri = 0;
  std::vector<long> idx;
  for (long f = 0; f < nf && data_line(in, &line); ++f) {
    LineTokens ss(line);
    scan_face_record(path, ss, nv, &tri, idx);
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
          fail(path, "face", facet, "corner coordinate '" + excerpt(t) + "' is not a finite number");
      }
      corners.push_back(p);
    }
  }
  finish_facet();
}

}  // namespace

void check_structure(const std::string& path, std::uintmax_t size) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".stl") check_stl(path, size);
  if (ext == ".off") check_off(path, size);
  if (ext == ".ply") check_ply_file(path, size);  // ply_prescan.cpp: structure and records
}

void prescan_text_mesh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") scan_obj(path);
  else if (ext == ".off") scan_off(path);
  else if (ext == ".stl") scan_stl(path);
}

}  // namespace feaprep
