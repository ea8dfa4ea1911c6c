// boundary.cpp: region constraints -> DOFs; region loads and gravity -> consistent nodal forces.
#include "fea/boundary.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/error.h"
#include "fea/elements.h"
#include "fea/tet_geometry.h"

namespace feaprep::fea {

std::vector<long> region_faces(const TetMesh& m, const std::string& region, const std::string& source) {
  const int r = m.region_index(region);
  std::vector<long> faces;
  if (r >= 0)
    for (long f = 0; f < m.num_faces(); ++f)
      if (m.face_region[f] == r) faces.push_back(f);
  if (faces.empty()) {
    std::string known;
    for (size_t i = 1; i < m.region_names.size(); ++i) known += (known.empty() ? "" : ", ") + m.region_names[i];
    throw Error("solve", source, "region", -1,
                "'" + region + "' " + (r < 0 ? "is not a region of the mesh" : "has no boundary faces") +
                    " (regions: " + (known.empty() ? "none" : known) + ")");
  }
  return faces;
}

Dirichlet build_dirichlet(const TetMesh& m, const Model& model) {
  std::map<int, std::pair<double, int>> set;  // dof -> (value, owner)
  for (size_t c = 0; c < model.constraints.size(); ++c) {
    const Constraint& bc = model.constraints[c];
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(bc.value[k]))
        throw Error("solve", model.source, "region", -1, "'" + bc.region + "': a prescribed displacement is not finite");
    for (long f : region_faces(m, bc.region, model.source)) {
      const int* nodes = m.face(f);
      for (int a = 0; a < m.nodes_per_face(); ++a)
        for (int k = 0; k < 3; ++k)
          if (bc.fix[k]) set.emplace(3 * nodes[a] + k, std::make_pair(bc.value[k], static_cast<int>(c)));
    }
  }
  Dirichlet d;
  for (const auto& [dof, vo] : set) {
    d.dofs.push_back(dof);
    d.values.push_back(vo.first);
    d.owner.push_back(vo.second);
  }
  return d;
}

namespace {

double face_area(const TetMesh& m, long f, Point3* unit_normal) {
  const int* c = m.face(f);
  const Point3 n = cross(sub(m.nodes[c[1]], m.nodes[c[0]]), sub(m.nodes[c[2]], m.nodes[c[0]]));
  const double l = std::sqrt(dot(n, n));
  if (unit_normal) *unit_normal = {n[0] / l, n[1] / l, n[2] / l};
  return 0.5 * l;
}

}  // namespace

Eigen::VectorXd load_vector(const TetMesh& m, const Model& model, std::vector<AppliedLoad>* applied) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * m.num_nodes());
  if (applied) applied->clear();
  const auto tw = triangle_load_weights(m.order);
  for (const Load& load : model.loads) {
    const std::vector<long> faces = region_faces(m, load.region, model.source);
    for (double x : load.vector)
      if (!std::isfinite(x)) throw Error("solve", model.source, "region", -1, "'" + load.region + "': a load is not finite");
    if (!std::isfinite(load.value))
      throw Error("solve", model.source, "region", -1, "'" + load.region + "': a load is not finite");
    double area = 0;
    for (long fc : faces) area += face_area(m, fc, nullptr);
    AppliedLoad a;
    a.area = area;
    for (long fc : faces) {
      Point3 n;
      const double A = face_area(m, fc, &n);
      std::array<double, 3> t{};  // traction on this face
      switch (load.kind) {
        case Load::Kind::Force:
          for (int k = 0; k < 3; ++k) t[k] = load.vector[k] / area;
          break;
        case Load::Kind::Traction:
          t = load.vector;
          break;
        case Load::Kind::Pressure:
          for (int k = 0; k < 3; ++k) t[k] = -load.value * n[k];
          break;
      }
      const int* c = m.face(fc);
      for (int i = 0; i < m.nodes_per_face(); ++i)
        for (int k = 0; k < 3; ++k) f[3 * c[i] + k] += tw[i] * A * t[k];
      for (int k = 0; k < 3; ++k) a.total[k] += A * t[k];
    }
    if (applied) applied->push_back(a);
  }
  AppliedLoad grav;
  const double rho = model.material.density;
  if (rho > 0 && (model.gravity[0] != 0 || model.gravity[1] != 0 || model.gravity[2] != 0)) {
    const auto w = tet_load_weights(m.order);
    for (long e = 0; e < m.num_tets(); ++e) {
      const int* c = m.tet(e);
      const double V = tet_signed_volume(m.nodes, c);
      for (int i = 0; i < m.nodes_per_tet(); ++i)
        for (int k = 0; k < 3; ++k) f[3 * c[i] + k] += w[i] * V * rho * model.gravity[k];
      for (int k = 0; k < 3; ++k) grav.total[k] += V * rho * model.gravity[k];
    }
  }
  if (applied) applied->push_back(grav);
  return f;
}

}  // namespace feaprep::fea
