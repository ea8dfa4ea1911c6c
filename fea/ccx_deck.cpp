// ccx_deck.cpp: see ccx_deck.h.
#include "fea/ccx_deck.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/atomic_file.h"
#include "common/error.h"
#include "fea/boundary.h"

namespace feaprep::fea {

namespace {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.12e", x);
  return b;
}

// CalculiX's tet faces (1-based numbering of the corners): F1 = 1-2-3, F2 = 1-4-2,
// F3 = 2-4-3, F4 = 3-4-1.
constexpr int kCcxFace[4][3] = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};

}  // namespace

void write_ccx_deck(const TetMesh& m, const Model& model, const std::string& path) {
  const Dirichlet d = build_dirichlet(m, model);
  // nodal forces of the force and traction loads only (pressure and gravity go as ccx loads)
  Model surface_loads;
  surface_loads.source = model.source;
  surface_loads.material = model.material;
  for (const Load& l : model.loads)
    if (l.kind != Load::Kind::Pressure) surface_loads.loads.push_back(l);
  const Eigen::VectorXd f = load_vector(m, surface_loads, nullptr);

  // boundary face -> (element, ccx face number), for pressure loads
  std::map<std::array<int, 3>, std::pair<long, int>> face_of;
  bool any_pressure = false;
  for (const Load& l : model.loads) any_pressure |= l.kind == Load::Kind::Pressure;
  if (any_pressure)
    for (long e = 0; e < m.num_tets(); ++e)
      for (int k = 0; k < 4; ++k) {
        std::array<int, 3> key{m.tet(e)[kCcxFace[k][0]], m.tet(e)[kCcxFace[k][1]], m.tet(e)[kCcxFace[k][2]]};
        std::sort(key.begin(), key.end());
        face_of.emplace(key, std::make_pair(e, k + 1));
      }

  write_atomically(path, [&](const std::string& tmp) {
    FILE* out = std::fopen(tmp.c_str(), "w");
    if (!out) throw Error("write", path, "", -1, "cannot open for writing");
    std::fprintf(out, "*HEADING\nfeaprep: %s\n*NODE, NSET=NALL\n", model.source.c_str());
    for (long i = 0; i < m.num_nodes(); ++i)
      std::fprintf(out, "%ld, %s, %s, %s\n", i + 1, num(m.nodes[i][0]).c_str(), num(m.nodes[i][1]).c_str(),
                   num(m.nodes[i][2]).c_str());
    std::fprintf(out, "*ELEMENT, TYPE=%s, ELSET=EALL\n", m.order == 2 ? "C3D10" : "C3D4");
    for (long e = 0; e < m.num_tets(); ++e) {
      std::fprintf(out, "%ld", e + 1);
      for (int a = 0; a < m.nodes_per_tet(); ++a) std::fprintf(out, ", %d", m.tet(e)[a] + 1);
      std::fprintf(out, "\n");
    }
    std::fprintf(out, "*MATERIAL, NAME=MAT\n*ELASTIC\n%s, %s\n", num(model.material.youngs_modulus).c_str(),
                 num(model.material.poisson_ratio).c_str());
    if (model.material.density > 0) std::fprintf(out, "*DENSITY\n%s\n", num(model.material.density).c_str());
    std::fprintf(out, "*SOLID SECTION, ELSET=EALL, MATERIAL=MAT\n*BOUNDARY\n");
    for (size_t j = 0; j < d.dofs.size(); ++j)
      std::fprintf(out, "%d, %d, %d, %s\n", d.dofs[j] / 3 + 1, d.dofs[j] % 3 + 1, d.dofs[j] % 3 + 1,
                   num(d.values[j]).c_str());
    std::fprintf(out, "*STEP\n*STATIC\n");
    bool cload = false;
    for (long i = 0; i < f.size(); ++i)
      if (f[i] != 0) {
        if (!cload) std::fprintf(out, "*CLOAD\n");
        cload = true;
        std::fprintf(out, "%ld, %ld, %s\n", i / 3 + 1, i % 3 + 1, num(f[i]).c_str());
      }
    for (const Load& l : model.loads) {
      if (l.kind != Load::Kind::Pressure) continue;
      std::fprintf(out, "*DLOAD\n");
      for (long fc : region_faces(m, l.region, model.source)) {
        std::array<int, 3> key{m.face(fc)[0], m.face(fc)[1], m.face(fc)[2]};
        std::sort(key.begin(), key.end());
        const auto& [e, k] = face_of.at(key);
        std::fprintf(out, "%ld, P%d, %s\n", e + 1, k, num(l.value).c_str());
      }
    }
    const auto& g = model.gravity;
    const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (model.material.density > 0 && gn > 0)
      std::fprintf(out, "*DLOAD\nEALL, GRAV, %s, %s, %s, %s\n", num(gn).c_str(), num(g[0] / gn).c_str(),
                   num(g[1] / gn).c_str(), num(g[2] / gn).c_str());
    std::fprintf(out, "*NODE PRINT, NSET=NALL\nU\n*END STEP\n");
    const bool ok = std::ferror(out) == 0;
    if (std::fclose(out) != 0 || !ok) throw Error("write", path, "", -1, "write failed");
  });
}

}  // namespace feaprep::fea
