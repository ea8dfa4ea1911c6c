// regions.cpp: geometric selectors that tag the original faces (regions.h).
#include "simplify/regions.h"

#include <cmath>
#include <sstream>

#include "common/error.h"

namespace feaprep {
namespace {

using V3 = std::array<double, 3>;
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 normalized(V3 a) {
  const double l = std::sqrt(dot(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}

[[noreturn]] void bad(const std::string& spec, const std::string& why) {
  throw Error("regions", "", "", -1, "region '" + spec + "': " + why);
}

// Does point x satisfy the selector? (Not used for NormalCone.)
bool contains(const RegionSelector& s, const V3& x, double tol) {
  switch (s.kind) {
    case RegionSelector::Kind::Plane:
      return std::fabs(dot(sub(x, s.p), s.n)) <= tol;
    case RegionSelector::Kind::Box:
      for (int c = 0; c < 3; ++c)
        if (x[c] < s.p[c] - tol || x[c] > s.q[c] + tol) return false;
      return true;
    case RegionSelector::Kind::Cylinder: {
      const V3 d = sub(x, s.p);
      const double along = dot(d, s.n);
      const double r2 = dot(d, d) - along * along;
      return r2 <= (s.r + tol) * (s.r + tol);
    }
    case RegionSelector::Kind::Sphere: {
      const V3 d = sub(x, s.p);
      return dot(d, d) <= (s.r + tol) * (s.r + tol);
    }
    case RegionSelector::Kind::NormalCone:
      return false;
  }
  return false;
}

}  // namespace

RegionSelector parse_region(const std::string& spec) {
  RegionSelector s;
  const auto eq = spec.find('=');
  const auto colon = spec.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || eq == 0 || colon == std::string::npos)
    bad(spec, "expected NAME=KIND:numbers, e.g. fixed=plane:0,0,0,1,0,0");
  s.name = spec.substr(0, eq);
  const std::string kind = spec.substr(eq + 1, colon - eq - 1);
  std::vector<double> v;
  std::stringstream ss(spec.substr(colon + 1));
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      bad(spec, "'" + item + "' is not a number");
    }
  }
  auto need = [&](size_t lo, size_t hi) {
    if (v.size() < lo || v.size() > hi)
      bad(spec, kind + " takes " + std::to_string(lo) + (hi > lo ? " or " + std::to_string(hi) : "") +
                    " numbers, got " + std::to_string(v.size()));
  };
  auto dir = [&](size_t i) {
    V3 d{v[i], v[i + 1], v[i + 2]};
    if (!(dot(d, d) > 0)) bad(spec, "the direction is zero");
    return normalized(d);
  };
  if (kind == "plane") {
    need(6, 7);
    s.kind = RegionSelector::Kind::Plane;
    s.p = {v[0], v[1], v[2]};
    s.n = dir(3);
    if (v.size() == 7) s.tol = v[6];
  } else if (kind == "box") {
    need(6, 6);
    s.kind = RegionSelector::Kind::Box;
    s.p = {v[0], v[1], v[2]};
    s.q = {v[3], v[4], v[5]};
    for (int c = 0; c < 3; ++c)
      if (s.q[c] < s.p[c]) bad(spec, "the box's max corner is below its min corner");
  } else if (kind == "cylinder") {
    need(7, 8);
    s.kind = RegionSelector::Kind::Cylinder;
    s.p = {v[0], v[1], v[2]};
    s.n = dir(3);
    s.r = v[6];
    if (v.size() == 8) s.tol = v[7];
  } else if (kind == "sphere") {
    need(4, 5);
    s.kind = RegionSelector::Kind::Sphere;
    s.p = {v[0], v[1], v[2]};
    s.r = v[3];
    if (v.size() == 5) s.tol = v[4];
  } else if (kind == "cone") {
    need(4, 4);
    s.kind = RegionSelector::Kind::NormalCone;
    s.n = dir(0);
    s.r = v[3];
    if (!(s.r >= 0 && s.r <= 180)) bad(spec, "the cone half-angle must be within [0, 180] degrees");
  } else {
    bad(spec, "unknown selector '" + kind + "' (plane, box, cylinder, sphere, cone)");
  }
  if ((s.kind == RegionSelector::Kind::Cylinder || s.kind == RegionSelector::Kind::Sphere) && !(s.r > 0))
    bad(spec, "the radius must be positive");
  if (s.tol < 0) bad(spec, "the tolerance must not be negative");
  return s;
}

std::vector<long> tag_regions(Surface* s, const std::vector<RegionSelector>& selectors,
                              double bbox_diagonal) {
  Mesh& m = s->mesh;
  s->region_names.assign(1, "");
  for (const auto& sel : selectors) s->region_names.push_back(sel.name);
  std::vector<long> counts(selectors.size() + 1, 0);
  for (auto f : m.faces()) {
    int tag = 0;
    for (size_t r = 0; r < selectors.size() && tag == 0; ++r) {
      const RegionSelector& sel = selectors[r];
      const double tol = sel.tol > 0 ? sel.tol : 1e-6 * bbox_diagonal;
      bool in = true;
      if (sel.kind == RegionSelector::Kind::NormalCone) {
        const auto n = m.calc_face_normal(f);
        const V3 nn{n[0], n[1], n[2]};
        in = dot(nn, sel.n) >= std::cos(sel.r * M_PI / 180.0) * std::sqrt(dot(nn, nn));
      } else {
        for (auto v : m.fv_range(f)) {
          const auto p = m.point(v);
          if (!contains(sel, {p[0], p[1], p[2]}, tol)) {
            in = false;
            break;
          }
        }
      }
      if (in) tag = static_cast<int>(r) + 1;
    }
    m.property(s->region, f) = tag;
    ++counts[tag];
  }
  for (size_t r = 0; r < selectors.size(); ++r)
    if (counts[r + 1] == 0)
      throw Error(selectors[r].source.empty() ? "regions" : "study", selectors[r].source,
                  selectors[r].line >= 0 ? "line" : "", selectors[r].line,
                  "region '" + selectors[r].name + "' selects no face of the part");
  return counts;
}

std::vector<long> count_region_faces(const Surface& s) {
  const Mesh& m = s.mesh;
  std::vector<long> count(s.region_names.size(), 0);
  const long n = static_cast<long>(m.n_faces());
  // (by index, the tags read from the property's array: through handles and the property's
  // lookup a face took 6 ns, 0.08 ms on fandisk)
  const std::vector<int>& tag = m.property(s.region).data_vector();
  for (long f = 0; f < n; ++f)
    if (!m.status(Mesh::FaceHandle(static_cast<int>(f))).deleted()) ++count[tag[f]];
  return count;
}

}  // namespace feaprep
