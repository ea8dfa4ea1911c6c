// mesh_io.cpp: OBJ / OFF / STL / PLY in and out through OpenMesh.
//
// Reading goes through OpenMesh's readers into SoupImporter, a BaseImporter that records
// every vertex and face as given instead of building a half-edge mesh: OpenMesh's own
// importer silently drops faces that would make the mesh non-manifold, and validation must
// see them to name them. Note that OpenMesh's readers deliver single-precision coordinates
// (as binary STL stores them); the error-zone guarantee is stated for those coordinates.
//
// OpenMesh's readers accept some broken files without complaint (a binary STL whose
// triangle count lies is read as ASCII, a short OFF file gives fewer faces, "nan" shifts the
// vertex list), so text_prescan.cpp checks those first.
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

}  // namespace

bool is_mesh_format(const std::string& path) {
  const std::string ext = extension(path);
  return ext == ".obj" || ext == ".off" || ext == ".stl" || ext == ".ply";
}

TriangleSoup read_soup(const std::string& path) {
  auto fail = [&](const std::string& reason) { throw Error("read", path, "", -1, reason); };
  if (!is_mesh_format(path)) fail("unsupported format '" + extension(path) + "' (use .obj, .off, .stl or .ply)");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail("cannot open: no such file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) fail("cannot open: " + ec.message());
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) fail("cannot open: permission denied or unreadable");
  }
  if (size == 0) fail("no faces: the file is empty");
  const std::string ext = extension(path);
  check_structure(path, size);
  prescan_text_mesh(path);

  TriangleSoup soup;
  SoupImporter importer(&soup);
  OpenMesh::IO::Options opt;
  // OpenMesh reports through its own log stream; keep it off our output.
  omerr().disable();
  omout().disable();
  omlog().disable();
  bool ok = false;
  std::string why;
  try {
    ok = OpenMesh::IO::IOManager().read(path, importer, opt);
  } catch (const std::bad_alloc&) {
    why = ": out of memory while reading";  // the prescan bounds the counts; this is a last guard
  } catch (const std::exception& e) {
    why = std::string(": ") + e.what();
  }
  omerr().enable();
  omout().enable();
  omlog().enable();
  if (!ok) fail("cannot parse the file as " + ext.substr(1) + " (OpenMesh's reader failed" + why + ")");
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
