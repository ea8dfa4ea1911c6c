// ply_prescan.cpp: a PLY file checked against its header, strictly, before OpenMesh reads it.
// OpenMesh's PLY reader trusts the header (a mangled header line crashed it in can_u_read)
// and the counts of the data; this walks the whole file once, ASCII or binary, so that the
// reader only ever sees a file that is exactly what its header says.
//
//   ply
//   format ascii|binary_little_endian|binary_big_endian 1.0
//   { comment ... | obj_info ... | element NAME COUNT | property TYPE NAME
//     | property list COUNT_TYPE INDEX_TYPE NAME }
//   end_header
//
// Required: an element "vertex" with properties x, y, z and an element "face" with a list
// property vertex_indices (or vertex_index), vertex before face. Face lists must have at
// least three distinct indices in [0, vertex count). Errors name the header line, or the
// face (counted in triangles, as validation does) or vertex.
#include "simplify/text_prescan.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "simplify/line_tokens.h"

namespace feaprep {
namespace {

[[noreturn]] void fail_read(const std::string& path, const std::string& why) { throw Error("read", path, "", -1, why); }
[[noreturn]] void fail_at(const std::string& path, const char* element, long index, const std::string& why) {
  throw Error("validate", path, element, index, why);
}

// Byte size of a PLY scalar type; 0 for an unknown name.
int type_size(const std::string& t) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},  {"short", 2},   {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4},    {"uint", 4},   {"int32", 4},   {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  auto it = sizes.find(t);
  return it == sizes.end() ? 0 : it->second;
}
bool is_float_type(const std::string& t) { return t == "float" || t == "float32" || t == "double" || t == "float64"; }
bool is_signed_type(const std::string& t) { return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32"; }

struct Property {
  std::string name, type;       // type: the value type (of a list: its entries)
  std::string count_type;       // lists only
  bool list() const { return !count_type.empty(); }
};
struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};
struct Header {
  enum class Format { Ascii, LittleEndian, BigEndian } format = Format::Ascii;
  std::vector<Element> elements;
  std::streamoff data_start = 0;
};

Header read_header(std::istream& in, const std::string& path, std::uintmax_t size) {
  Header h;
  std::string line;
  long line_no = 0;
  bool format_seen = false;
  auto bad = [&](const std::string& why) {
    fail_read(path, "PLY header line " + std::to_string(line_no) + ": " + why);
  };
  auto next_line = [&]() {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() > 1000) {
      if (line_no == 1) fail_read(path, "not a PLY file (the first line is not 'ply')");
      bad("longer than 1000 characters: not a PLY header line");
    }
    return true;
  };
  if (!next_line() || line != "ply") fail_read(path, "not a PLY file (the first line is not 'ply')");
  for (;;) {
    if (!next_line()) fail_read(path, "truncated: the PLY header has no end_header line");
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") continue;
    std::vector<std::string> words;
    for (std::string t; w >> t;) words.push_back(t);
    if (key == "format") {
      if (format_seen || !h.elements.empty()) bad("'format' must come once, before the elements");
      if (words.size() != 2 || words[1] != "1.0") bad("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (words[0] == "ascii") h.format = Header::Format::Ascii;
      else if (words[0] == "binary_little_endian") h.format = Header::Format::LittleEndian;
      else if (words[0] == "binary_big_endian") h.format = Header::Format::BigEndian;
      else bad("unknown format '" + excerpt(words[0]) + "'");
      format_seen = true;
    } else if (key == "element") {
      if (!format_seen) bad("'element' before 'format'");
      char* end = nullptr;
      if (words.size() != 2) bad("expected 'element NAME COUNT'");
      errno = 0;
      const long long n = std::strtoll(words[1].c_str(), &end, 10);
      if (end == words[1].c_str() || *end || errno || n < 0) bad("element count '" + excerpt(words[1]) + "' is not a count");
      // every element takes at least one byte of data (two in ASCII): a larger count is a lie
      if (static_cast<std::uintmax_t>(n) > size) bad("element '" + excerpt(words[0]) + "' count " + words[1] + " exceeds the file size");
      for (const auto& e : h.elements)
        if (e.name == words[0]) bad("element '" + excerpt(words[0]) + "' declared twice");
      h.elements.push_back({words[0], n, {}});
    } else if (key == "property") {
      if (h.elements.empty()) bad("'property' before any 'element'");
      Property p;
      if (words.size() == 4 && words[0] == "list") {
        p.count_type = words[1];
        p.type = words[2];
        p.name = words[3];
        if (!type_size(p.count_type) || is_float_type(p.count_type)) bad("list count type '" + excerpt(p.count_type) + "' is not an integer type");
      } else if (words.size() == 2) {
        p.type = words[0];
        p.name = words[1];
      } else {
        bad("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      if (!type_size(p.type)) bad("unknown property type '" + excerpt(p.type) + "'");
      for (const auto& q : h.elements.back().props)
        if (q.name == p.name) bad("property '" + excerpt(p.name) + "' declared twice");
      h.elements.back().props.push_back(p);
    } else {
      bad("unexpected '" + excerpt(line) + "'");
    }
  }
  if (!format_seen) fail_read(path, "the PLY header has no 'format' line");
  for (const auto& e : h.elements)
    if (e.props.empty()) fail_read(path, "PLY element '" + excerpt(e.name) + "' has no properties");
  h.data_start = in.tellg();
  return h;
}

// Positions of what the readers need: vertex x/y/z, face vertex_indices.
struct Layout {
  int vertex = -1, face = -1, face_list = -1;
};
Layout check_layout(const Header& h, const std::string& path) {
  Layout l;
  for (size_t i = 0; i < h.elements.size(); ++i) {
    if (h.elements[i].name == "vertex") l.vertex = static_cast<int>(i);
    if (h.elements[i].name == "face") l.face = static_cast<int>(i);
  }
  if (l.vertex < 0) fail_read(path, "the PLY header declares no 'vertex' element");
  if (l.face < 0) fail_read(path, "no faces: the PLY header declares no 'face' element");
  if (l.face < l.vertex) fail_read(path, "the PLY 'face' element comes before 'vertex'");
  for (const char* c : {"x", "y", "z"}) {
    const auto& props = h.elements[l.vertex].props;
    auto it = std::find_if(props.begin(), props.end(), [&](const Property& p) { return p.name == c && !p.list(); });
    if (it == props.end()) fail_read(path, std::string("the PLY vertex element has no property '") + c + "'");
  }
  const auto& fp = h.elements[l.face].props;
  for (size_t j = 0; j < fp.size(); ++j)
    if (fp[j].list() && (fp[j].name == "vertex_indices" || fp[j].name == "vertex_index")) l.face_list = static_cast<int>(j);
  if (l.face_list < 0) fail_read(path, "the PLY face element has no list property vertex_indices");
  if (is_float_type(h.elements[l.face].props[l.face_list].type)) fail_read(path, "PLY vertex_indices must be integers");
  return l;
}

// Checks one face's indices; counts its triangles.
void check_face(const std::string& path, std::vector<long long>& idx, long long nv, long* tri) {
  if (idx.size() < 3) fail_at(path, "face", *tri, "fewer than three vertices (" + std::to_string(idx.size()) + ")");
  for (long long v : idx)
    if (v < 0 || v >= nv)
      fail_at(path, "face", *tri, "vertex index out of range (" + std::to_string(v) + ", the file has " + std::to_string(nv) + " vertices)");
  if (has_repeated_index(idx)) {
    std::string list;
    for (long long v : idx) list += (list.empty() ? "" : " ") + std::to_string(v);
    fail_at(path, "face", *tri, "repeated vertex (" + list + ")");
  }
  *tri += static_cast<long>(idx.size()) - 2;
}

void walk_ascii(std::istream& in, const Header& h, const Layout& l, const std::string& path) {
  const long long nv = h.elements[l.vertex].count;
  long tri = 0;
  std::string line;
  std::string_view t;
  std::vector<long long> idx;
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const Element& e = h.elements[ei];
    for (long long i = 0; i < e.count; ++i) {
      do {
        if (!std::getline(in, line))
          fail_read(path, "truncated: the header declares " + std::to_string(e.count) + " " + e.name + " elements, the file ends at " + std::to_string(i));
      } while (line.find_first_not_of(" \t\r") == std::string::npos);
      LineTokens ss(line);
      auto number = [&](const Property& p, bool integer) {
        const long at = static_cast<long>(i);
        if (!ss.next(&t)) {
          if (static_cast<int>(ei) == l.face) fail_at(path, "face", tri, "the line ends before property '" + excerpt(p.name) + "'");
          fail_at(path, "vertex", at, e.name + " line ends before property '" + excerpt(p.name) + "'");
        }
        double x = 0;
        long n = 0;
        const bool ok = integer ? parse_integer(t, &n) : parse_real(t, &x);
        if (integer) x = static_cast<double>(n);
        if (!ok) {
          if (static_cast<int>(ei) == l.face) fail_at(path, "face", tri, "'" + excerpt(t) + "' is not a valid " + p.name);
          fail_at(path, "vertex", at, "'" + excerpt(t) + "' is not a valid " + p.name);
        }
        if (static_cast<int>(ei) == l.vertex && (p.name == "x" || p.name == "y" || p.name == "z") && !std::isfinite(x))
          fail_at(path, "vertex", at, "coordinate is not finite (" + excerpt(t) + ")");
        return x;
      };
      for (size_t pj = 0; pj < e.props.size(); ++pj) {
        const Property& p = e.props[pj];
        if (!p.list()) {
          number(p, !is_float_type(p.type));
          continue;
        }
        const double k = number(p, true);
        if (k < 0) fail_read(path, e.name + " " + std::to_string(i) + ": negative list length");
        idx.clear();
        for (long long j = 0; j < static_cast<long long>(k); ++j) idx.push_back(static_cast<long long>(number(p, !is_float_type(p.type))));
        if (static_cast<int>(ei) == l.face && static_cast<int>(pj) == l.face_list) check_face(path, idx, nv, &tri);
      }
      if (ss.next(&t)) {
        if (static_cast<int>(ei) == l.face) fail_at(path, "face", tri, "unexpected '" + excerpt(t) + "' after the face's properties");
        fail_at(path, "vertex", static_cast<long>(i), "unexpected '" + excerpt(t) + "' after the " + excerpt(e.name) + "'s properties");
      }
    }
  }
}

// The data section in blocks of 1 MiB. Walking it record by record through the stream took a
// system call per skipped property (a seek, three per vertex): with a message string made for
// every record, 88% of the 3.0-4.6 s that reading the 1.76-million-face part as binary PLY took.
class BlockReader {
 public:
  BlockReader(std::istream& in, std::uintmax_t pos, std::uintmax_t size) : in_(in), pos_(pos), size_(size) {
    in_.seekg(static_cast<std::streamoff>(pos));
  }
  std::uintmax_t pos() const { return pos_; }
  // The next n bytes (n <= 8), or nullptr when the file ends first.
  const unsigned char* take(int n) {
    if (end_ - at_ < static_cast<size_t>(n)) refill();
    if (end_ - at_ < static_cast<size_t>(n)) return nullptr;
    const unsigned char* p = buf_.data() + at_;
    at_ += n;
    pos_ += n;
    return p;
  }
  // Skips n bytes; false (and nothing skipped) when the file ends first.
  bool skip(std::uintmax_t n) {
    if (n > size_ - pos_) return false;
    if (n <= end_ - at_) {
      at_ += n;
    } else {
      in_.seekg(static_cast<std::streamoff>(pos_ + n));
      at_ = end_ = 0;
    }
    pos_ += n;
    return true;
  }

 private:
  static constexpr size_t kBlock = size_t{1} << 20;
  // Keeps the unread bytes and reads up to a block more (none at the end of the file).
  void refill() {
    if (buf_.empty()) buf_.resize(kBlock + 8);
    const size_t left = end_ - at_;
    std::memmove(buf_.data(), buf_.data() + at_, left);
    at_ = 0;
    end_ = left;
    const std::uintmax_t want = std::min<std::uintmax_t>(kBlock, size_ - (pos_ + left));
    if (want == 0) return;
    in_.read(reinterpret_cast<char*>(buf_.data() + end_), static_cast<std::streamsize>(want));
    end_ += static_cast<size_t>(in_.gcount());
  }
  std::istream& in_;
  std::vector<unsigned char> buf_;
  size_t at_ = 0, end_ = 0;  // unread bytes: buf_[at_, end_), the first at file offset pos_
  std::uintmax_t pos_, size_;
};

// A property's sizes and types, looked up once.
struct BinaryProperty {
  int size = 0;        // the value (a list's entries)
  int count_size = 0;  // a list's count; 0 for a scalar
  bool value_signed = false, count_signed = false;
};

void walk_binary(std::istream& in, const Header& h, const Layout& l, const std::string& path, std::uintmax_t size) {
  const bool big = h.format == Header::Format::BigEndian;
  const long long nv = h.elements[l.vertex].count;
  BlockReader r(in, static_cast<std::uintmax_t>(h.data_start), size);
  long tri = 0;
  // element e's record i, as messages name it (made only for a message)
  auto what = [&](const Element& e, long long i) { return e.name + " " + std::to_string(i) + " of " + std::to_string(e.count); };
  auto truncated = [&](const Element& e, long long i) {
    fail_read(path, "truncated: the binary PLY ends inside " + what(e, i));
  };
  // an integer of n bytes at the position
  auto read_int = [&](int n, bool is_signed, const Element& e, long long i) -> long long {
    const unsigned char* p = r.take(n);
    if (!p) truncated(e, i);
    std::uint64_t u = 0;
    if (big)
      for (int k = 0; k < n; ++k) u = (u << 8) | p[k];
    else
      for (int k = n - 1; k >= 0; --k) u = (u << 8) | p[k];
    if (is_signed && n < 8 && (u >> (8 * n - 1)) & 1) u |= ~std::uint64_t{0} << (8 * n);  // sign-extend
    return static_cast<long long>(u);
  };
  std::vector<long long> idx;
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const Element& e = h.elements[ei];
    std::vector<BinaryProperty> props;
    std::uintmax_t record = 0;  // bytes per record when no property is a list
    bool fixed = true;
    for (const Property& p : e.props) {
      BinaryProperty b;
      b.size = type_size(p.type);
      b.value_signed = is_signed_type(p.type);
      if (p.list()) {
        b.count_size = type_size(p.count_type);
        b.count_signed = is_signed_type(p.count_type);
        fixed = false;
      }
      record += b.size;
      props.push_back(b);
    }
    if (fixed) {
      // every record the same size: the whole element at once, or the record where it ends
      const std::uintmax_t left = size - r.pos();
      if (static_cast<std::uintmax_t>(e.count) > left / record) truncated(e, static_cast<long long>(left / record));
      r.skip(static_cast<std::uintmax_t>(e.count) * record);
      continue;
    }
    const bool is_face = static_cast<int>(ei) == l.face;
    for (long long i = 0; i < e.count; ++i) {
      for (size_t pj = 0; pj < props.size(); ++pj) {
        const BinaryProperty& p = props[pj];
        if (!p.count_size) {
          if (!r.skip(p.size)) truncated(e, i);
          continue;
        }
        const long long k = read_int(p.count_size, p.count_signed, e, i);
        if (k < 0) fail_read(path, what(e, i) + ": negative list length");
        if (is_face && static_cast<int>(pj) == l.face_list) {
          if (static_cast<std::uintmax_t>(k) > size) truncated(e, i);
          idx.clear();
          for (long long j = 0; j < k; ++j) idx.push_back(read_int(p.size, p.value_signed, e, i));
          check_face(path, idx, nv, &tri);
        } else if (static_cast<std::uintmax_t>(k) > size || !r.skip(static_cast<std::uintmax_t>(k) * p.size)) {
          truncated(e, i);
        }
      }
    }
  }
  if (r.pos() != size)
    fail_read(path, "binary PLY: " + std::to_string(size - r.pos()) + " bytes after the last element (the header's counts do not match the data)");
}

}  // namespace

void check_ply_file(const std::string& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  const Header h = read_header(in, path, size);
  const Layout l = check_layout(h, path);
  if (h.format == Header::Format::Ascii) walk_ascii(in, h, l, path);
  else walk_binary(in, h, l, path, size);
}

}  // namespace feaprep
