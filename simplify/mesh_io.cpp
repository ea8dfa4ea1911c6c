// mesh_io.cpp: OBJ / OFF / STL / PLY in and out through OpenMesh.
//
// Reading goes through OpenMesh's readers into SoupImporter, a BaseImporter that records
// every vertex and face as given instead of building a half-edge mesh: OpenMesh's own
// importer silently drops faces that would make the mesh non-manifold, and validation must
// see them to name them. Note that OpenMesh's readers deliver single-precision coordinates
// (as binary STL stores them); the error-zone guarantee is stated for those coordinates.
//
// OpenMesh's readers accept some broken files without complaint (a binary STL whose
// triangle count lies is read as ASCII, a short OFF file gives fewer faces), so the few
// structural facts that can be checked cheaply are checked here first.
#include "simplify/mesh_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include "common/atomic_file.h"
#include "common/error.h"
#include "simplify/text_prescan.h"

namespace feaprep {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Records vertices and polygons verbatim; everything else the readers offer is ignored.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  explicit SoupImporter(TriangleSoup* soup) : soup_(soup) {}

  VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    soup_->points.push_back({p[0], p[1], p[2]});
    return VertexHandle(static_cast<int>(soup_->points.size()) - 1);
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    soup_->points.push_back({p[0], p[1], p[2]});
    return VertexHandle(static_cast<int>(soup_->points.size()) - 1);
  }
  VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  FaceHandle add_face(const VHandles& idx) override {
    if (idx.size() < 3) {
      // A face with fewer than three corners: keep it as a degenerate triangle so that
      // validation reports it with its index.
      int a = idx.empty() ? 0 : idx[0].idx();
      int b = idx.size() > 1 ? idx[1].idx() : a;
      soup_->faces.push_back({a, b, a});
    } else {
      if (idx.size() > 3) ++soup_->polygons_split;
      for (size_t k = 1; k + 1 < idx.size(); ++k)  // fan split of polygons
        soup_->faces.push_back({idx[0].idx(), idx[k].idx(), idx[k + 1].idx()});
    }
    return FaceHandle(static_cast<int>(soup_->faces.size()) - 1);
  }
  void set_point(VertexHandle vh, const OpenMesh::Vec3f& p) override {
    if (vh.idx() >= 0 && vh.idx() < static_cast<int>(soup_->points.size()))
      soup_->points[vh.idx()] = {p[0], p[1], p[2]};
  }
  size_t n_vertices() const override { return soup_->points.size(); }
  size_t n_faces() const override { return soup_->faces.size(); }
  size_t n_edges() const override { return 0; }

  // Not used by the readers for our formats; accepted and ignored.
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  TriangleSoup* soup_;
};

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

// Next non-empty, non-comment line of an OFF file.
bool next_data_line(std::istream& in, std::string* line) {
  while (std::getline(in, *line)) {
    auto p = line->find('#');
    if (p != std::string::npos) line->erase(p);
    if (line->find_first_not_of(" \t\r") != std::string::npos) return true;
  }
  return false;
}

// ASCII OFF: the header's counts must be met by the data lines that follow.
void check_off(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!next_data_line(in, &line)) fail(path, "no faces: the file is empty");
  std::istringstream h(line);
  std::string magic;
  h >> magic;
  if (magic.find("OFF") == std::string::npos) fail(path, "not an OFF file: first line is '" + line + "'");
  if (magic.find("BINARY") != std::string::npos) return;  // OpenMesh checks its own sizes
  long nv = -1, nf = -1;
  if (!(h >> nv >> nf)) {
    if (!next_data_line(in, &line)) fail(path, "truncated: no vertex and face counts");
    std::istringstream c(line);
    if (!(c >> nv >> nf)) fail(path, "bad counts line '" + line + "'");
  }
  if (nv < 0 || nf < 0) fail(path, "negative vertex or face count");
  long lines = 0;
  while (lines < nv + nf && next_data_line(in, &line)) ++lines;
  if (lines < nv + nf)
    fail(path, "truncated: the header declares " + std::to_string(nv) + " vertices and " +
                   std::to_string(nf) + " faces, the file has only " + std::to_string(lines) + " data lines");
}

// ASCII PLY: the vertex and face element counts must be met by the lines that follow.
void check_ply(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) fail(path, "not a PLY file (no 'ply' magic)");
  long total = 0;
  bool ascii = false;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "format") {
      std::string f;
      w >> f;
      ascii = f == "ascii";
    } else if (key == "element") {
      std::string name;
      long n = 0;
      w >> name >> n;
      total += n;
    } else if (key == "end_header") {
      break;
    }
  }
  if (!ascii) return;  // binary PLY: OpenMesh's reader checks the stream
  long lines = 0;
  while (lines < total && std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
  if (lines < total)
    fail(path, "truncated: the header declares " + std::to_string(total) + " element lines, the file has " +
                   std::to_string(lines));
}

}  // namespace

bool is_mesh_format(const std::string& path) {
  const std::string ext = extension(path);
  return ext == ".obj" || ext == ".off" || ext == ".stl" || ext == ".ply";
}

TriangleSoup read_soup(const std::string& path) {
  if (!is_mesh_format(path))
    fail(path, "unsupported format '" + extension(path) + "' (use .obj, .off, .stl or .ply)");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "cannot open: no such file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot open: " + ec.message());
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) fail(path, "cannot open: permission denied or unreadable");
  }
  if (size == 0) fail(path, "no faces: the file is empty");
  const std::string ext = extension(path);
  if (ext == ".stl") check_stl(path, size);
  if (ext == ".off") check_off(path);
  if (ext == ".ply") check_ply(path);
  prescan_text_mesh(path);

  TriangleSoup soup;
  SoupImporter importer(&soup);
  OpenMesh::IO::Options opt;
  // OpenMesh reports through its own log stream; keep it off our output.
  omerr().disable();
  omout().disable();
  omlog().disable();
  const bool ok = OpenMesh::IO::IOManager().read(path, importer, opt);
  omerr().enable();
  omout().enable();
  omlog().enable();
  if (!ok) fail(path, "cannot parse the file as " + ext.substr(1) + " (OpenMesh's reader failed)");
  return soup;
}

void write_mesh(const Surface& s, const std::string& path) {
  if (!is_mesh_format(path))
    throw Error("write", path, "", -1, "unsupported format '" + extension(path) + "' (use .obj, .off, .stl, .ply or .vtp)");
  write_atomically(path, [&](const std::string& tmp) {
    OpenMesh::IO::Options opt;
    const std::string ext = extension(path);
    if (ext == ".stl" || ext == ".ply") opt += OpenMesh::IO::Options::Binary;
    omerr().disable();
    omlog().disable();
    const bool ok = OpenMesh::IO::write_mesh(s.mesh, tmp, opt, 17);
    omerr().enable();
    omlog().enable();
    if (!ok) throw Error("write", path, "", -1, "OpenMesh could not write the file");
  });
}

}  // namespace feaprep
