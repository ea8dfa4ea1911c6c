// peers.cpp: the peer simplifiers and the zone referee of peers.h.
#include "peers.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <meshoptimizer.h>

#include "common/parallel_for.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <vtkCellArray.h>
#include <vtkDecimatePro.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

namespace feaprep::bench {

namespace {

std::vector<char> used_mask(const TriangleSoup& soup) {
  std::vector<char> used(soup.points.size(), 0);
  for (const auto& f : soup.faces)
    for (int i : f) used.at(static_cast<std::size_t>(i)) = 1;
  return used;
}

// The soup of `faces` over `points`, keeping only the vertices they use (in index order).
TriangleSoup compact(const std::vector<std::array<double, 3>>& points,
                     const std::vector<std::array<int, 3>>& faces) {
  TriangleSoup out;
  std::vector<int> remap(points.size(), -1);
  out.faces.reserve(faces.size());
  for (const auto& f : faces) {
    std::array<int, 3> g{};
    for (int k = 0; k < 3; ++k) {
      int& r = remap.at(static_cast<std::size_t>(f[k]));
      if (r < 0) {
        r = static_cast<int>(out.points.size());
        out.points.push_back(points[static_cast<std::size_t>(f[k])]);
      }
      g[k] = r;
    }
    out.faces.push_back(g);
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// meshoptimizer

class MeshoptPeer : public Peer {
 public:
  std::string name() const override { return "meshopt"; }

  void prepare(const TriangleSoup& in) override {
    in_ = &in;
    positions_.resize(in.points.size() * 3);
    for (std::size_t i = 0; i < in.points.size(); ++i)
      for (int k = 0; k < 3; ++k) positions_[3 * i + k] = static_cast<float>(in.points[i][k]);
    indices_.resize(in.faces.size() * 3);
    for (std::size_t f = 0; f < in.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) indices_[3 * f + k] = static_cast<unsigned>(in.faces[f][k]);
    out_.assign(indices_.size(), 0);
    count_ = 0;
  }

  void run(double zone) override {
    // target_error is relative to meshopt_simplifyScale() (meshoptimizer.h: "Absolute error
    // must be *divided* by the scaling factor"); in 0.18 that scale is the largest side of
    // the bounding box, so an error of 1.3% of the diagonal is about 2.2% of the scale on
    // a cube-like part. Includes every vertex of the buffer, used or not (the soups here
    // have none unused).
    const std::size_t nv = in_->points.size();
    scale_ = meshopt_simplifyScale(positions_.data(), nv, 3 * sizeof(float));
    const float target_error = static_cast<float>(zone / scale_);
    float result_error = 0;
    count_ = meshopt_simplify(out_.data(), indices_.data(), indices_.size(), positions_.data(),
                              nv, 3 * sizeof(float), /*target_index_count=*/0, target_error,
                              /*options=*/0, &result_error);
    result_error_ = static_cast<double>(result_error) * scale_;
  }

  TriangleSoup result() const override {
    std::vector<std::array<int, 3>> faces(count_ / 3);
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (int k = 0; k < 3; ++k) faces[f][k] = static_cast<int>(out_[3 * f + k]);
    return compact(in_->points, faces);
  }
  long faces_out() const override { return static_cast<long>(count_ / 3); }
  double reported_error() const override { return result_error_; }

 private:
  const TriangleSoup* in_ = nullptr;
  std::vector<float> positions_;
  std::vector<unsigned> indices_, out_;
  std::size_t count_ = 0;
  double scale_ = 0, result_error_ = -1;
};

// ---------------------------------------------------------------------------------------
// OpenMesh Decimater, on OpenMesh's own triangle mesh in double precision.

struct OmTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

class OpenMeshPeer : public Peer {
 public:
  std::string name() const override { return "openmesh"; }

  void prepare(const TriangleSoup& in) override {
    mesh_ = std::make_unique<OmMesh>();
    mesh_->reserve(in.points.size(), in.faces.size() * 3 / 2, in.faces.size());
    std::vector<OmMesh::VertexHandle> vh;
    vh.reserve(in.points.size());
    for (const auto& p : in.points) vh.push_back(mesh_->add_vertex(OmMesh::Point(p[0], p[1], p[2])));
    for (std::size_t f = 0; f < in.faces.size(); ++f) {
      const auto& t = in.faces[f];
      if (!mesh_->add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid())
        throw std::runtime_error("openmesh peer: face " + std::to_string(f) +
                                 " refused by OpenMesh (complex edge or vertex)");
    }
    mesh_->update_face_normals();
  }

  void run(double zone) override {
    using Decimater = OpenMesh::Decimater::DecimaterT<OmMesh>;
    Decimater dec(*mesh_);
    OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;        // priority (no max error)
    OpenMesh::Decimater::ModHausdorffT<OmMesh>::Handle hausdorff;    // binary: distance <= zone
    OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;  // binary: default 90 deg
    dec.add(quadric);
    dec.add(hausdorff);
    dec.add(flipping);
    dec.module(hausdorff).set_tolerance(zone);
    if (!dec.initialize()) throw std::runtime_error("openmesh peer: Decimater::initialize failed");
    dec.decimate_to_faces(0, 0);  // as far as the modules allow
    mesh_->garbage_collection();
  }

  TriangleSoup result() const override {
    TriangleSoup out;
    out.points.reserve(mesh_->n_vertices());
    for (auto v : mesh_->vertices()) {
      const auto& p = mesh_->point(v);
      out.points.push_back({p[0], p[1], p[2]});
    }
    for (auto f : mesh_->faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (auto v : mesh_->fv_range(f)) t[k++ % 3] = v.idx();
      out.faces.push_back(t);
    }
    // Isolated vertices (unreferenced input points) stay in an OpenMesh mesh: drop them.
    return compact(out.points, out.faces);
  }
  long faces_out() const override { return static_cast<long>(mesh_->n_faces()); }

 private:
  std::unique_ptr<OmMesh> mesh_;
};

// ---------------------------------------------------------------------------------------
// vtkDecimatePro

class VtkPeer : public Peer {
 public:
  std::string name() const override { return "vtk"; }

  void prepare(const TriangleSoup& in) override {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(static_cast<vtkIdType>(in.points.size()));
    for (std::size_t i = 0; i < in.points.size(); ++i)
      points->SetPoint(static_cast<vtkIdType>(i), in.points[i].data());
    vtkNew<vtkCellArray> polys;
    polys->AllocateExact(static_cast<vtkIdType>(in.faces.size()),
                         static_cast<vtkIdType>(in.faces.size() * 3));
    for (const auto& f : in.faces) {
      const vtkIdType ids[3] = {f[0], f[1], f[2]};
      polys->InsertNextCell(3, ids);
    }
    input_ = vtkSmartPointer<vtkPolyData>::New();
    input_->SetPoints(points);
    input_->SetPolys(polys);
    output_ = nullptr;
  }

  void run(double zone) override {
    vtkNew<vtkDecimatePro> dec;
    dec->SetInputData(input_);
    // As far as the error allows: a TargetReduction of 0.999 would stop the 1.76M-face
    // part at its target (about 1,760 faces) instead of at the error bound.
    dec->SetTargetReduction(1.0);
    dec->PreserveTopologyOn();
    dec->BoundaryVertexDeletionOff();
    dec->SetErrorIsAbsolute(1);  // no Boolean macro for this one in VTK 9.1
    dec->SetAbsoluteError(zone);
    dec->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
    dec->Update();
    output_ = dec->GetOutput();
  }

  TriangleSoup result() const override {
    TriangleSoup out;
    const vtkIdType np = output_->GetNumberOfPoints();
    out.points.resize(static_cast<std::size_t>(np));
    for (vtkIdType i = 0; i < np; ++i) output_->GetPoint(i, out.points[static_cast<std::size_t>(i)].data());
    vtkCellArray* polys = output_->GetPolys();
    vtkNew<vtkIdList> ids;
    for (polys->InitTraversal(); polys->GetNextCell(ids);) {
      if (ids->GetNumberOfIds() != 3) throw std::runtime_error("vtk peer: non-triangle output cell");
      out.faces.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                           static_cast<int>(ids->GetId(2))});
    }
    return compact(out.points, out.faces);
  }
  long faces_out() const override {
    return output_ ? static_cast<long>(output_->GetNumberOfPolys()) : -1;
  }

 private:
  vtkSmartPointer<vtkPolyData> input_;
  vtkSmartPointer<vtkPolyData> output_;
};

}  // namespace

double bbox_diagonal(const TriangleSoup& soup) {
  const auto used = used_mask(soup);
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  bool any = false;
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    if (!used[i]) continue;
    any = true;
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], soup.points[i][k]);
      hi[k] = std::max(hi[k], soup.points[i][k]);
    }
  }
  if (!any) return 0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

long referenced_vertices(const TriangleSoup& soup) {
  const auto used = used_mask(soup);
  return static_cast<long>(std::count(used.begin(), used.end(), 1));
}

std::unique_ptr<Peer> make_meshopt_peer() { return std::make_unique<MeshoptPeer>(); }
std::unique_ptr<Peer> make_openmesh_peer() { return std::make_unique<OpenMeshPeer>(); }
std::unique_ptr<Peer> make_vtk_peer() { return std::make_unique<VtkPeer>(); }

ZoneCount count_outside_zone(const TriangleSoup& original, const TriangleSoup& result,
                             double zone) {
  using K = CGAL::Simple_cartesian<double>;
  using Triangle = K::Triangle_3;
  using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

  ZoneCount z;
  std::vector<Triangle> tris;
  tris.reserve(result.faces.size());
  for (const auto& f : result.faces) {
    const auto& a = result.points.at(static_cast<std::size_t>(f[0]));
    const auto& b = result.points.at(static_cast<std::size_t>(f[1]));
    const auto& c = result.points.at(static_cast<std::size_t>(f[2]));
    Triangle t(K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]),
               K::Point_3(c[0], c[1], c[2]));
    // A zero-area triangle is skipped: its edges belong to neighbouring faces on a closed
    // result, and CGAL's point-triangle distance expects a proper triangle.
    if (t.is_degenerate()) {
      ++z.degenerate_faces;
      continue;
    }
    tris.push_back(t);
  }

  const auto used = used_mask(original);
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i]) ids.push_back(i);
  z.checked = static_cast<long>(ids.size());
  if (tris.empty()) {
    z.outside = z.checked;
    z.max_distance = z.max_ratio = std::numeric_limits<double>::infinity();
    return z;
  }

  Tree tree(tris.begin(), tris.end());
  tree.build();
  tree.accelerate_distance_queries();
  // The first query builds the distance search structure; afterwards queries only read the
  // tree and may run in parallel.
  {
    const auto& p = original.points[ids[0]];
    (void)tree.squared_distance(K::Point_3(p[0], p[1], p[2]));
  }

  // In parts on our own threads (common/parallel_for.h), not OpenMP: libgomp's idle workers
  // spin after a parallel loop, and on a 2-core machine they took the second core from the
  // next timed run (fandisk's gather with 2 threads was 2.5x slower than with 1).
  const double zone2 = zone * zone;
  const long n = static_cast<long>(ids.size());
  const int threads = resolve_threads(0);
  const long parts = std::min<long>(n, 8L * threads);
  std::vector<long> part_outside(parts, 0);
  std::vector<double> part_max(parts, 0.0);
  parallel_for(parts, threads, 1, [&](long k) {
    for (long j = n * k / parts; j < n * (k + 1) / parts; ++j) {
      const auto& p = original.points[ids[static_cast<std::size_t>(j)]];
      const double d2 = tree.squared_distance(K::Point_3(p[0], p[1], p[2]));
      if (d2 > zone2) ++part_outside[k];
      part_max[k] = std::max(part_max[k], d2);
    }
  });
  long outside = 0;
  double max_d2 = 0;
  for (long k = 0; k < parts; ++k) {
    outside += part_outside[k];
    max_d2 = std::max(max_d2, part_max[k]);
  }
  z.outside = outside;
  z.max_distance = std::sqrt(max_d2);
  z.max_ratio = zone > 0 ? z.max_distance / zone : std::numeric_limits<double>::infinity();
  return z;
}

}  // namespace feaprep::bench
