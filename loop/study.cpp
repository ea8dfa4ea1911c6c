// study.cpp: reads the study file with toml++ and checks every key against its schema.
#include "loop/study.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>

#include <toml++/toml.h>

#include "common/error.h"

namespace feaprep {

double max_volume_for_size(double h) { return h * h * h / (6.0 * std::sqrt(2.0)); }

namespace {

// One table of the study with the keys it allows; every read names the line on error.
class Section {
 public:
  Section(const toml::table& t, std::string name, const std::string& file, std::set<std::string> allowed)
      : t_(t), name_(std::move(name)), file_(file) {
    for (const auto& [k, v] : t_)
      if (!allowed.count(std::string(k.str()))) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(v, "unknown key '" + std::string(k.str()) + "' in " + name_ + " (allowed: " + list + ")");
      }
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& why) const {
    throw Error("study", file_, "line", static_cast<long long>(n.source().begin.line), why);
  }
  [[noreturn]] void fail_here(const std::string& why) const {
    throw Error("study", file_, "line", static_cast<long long>(t_.source().begin.line), why);
  }
  bool has(const std::string& key) const { return t_.contains(key); }
  const toml::node& node(const std::string& key) const { return *t_.get(key); }

  double number(const std::string& key, double fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    double x = 0;
    if (auto v = n->value_exact<double>()) x = *v;
    else if (auto w = n->value_exact<int64_t>()) x = static_cast<double>(*w);
    else fail(*n, name_ + "." + key + " must be a number");
    if (!std::isfinite(x)) fail(*n, name_ + "." + key + " must be a finite number (TOML's inf and nan are not)");
    return x;
  }
  double required_number(const std::string& key) const {
    if (!has(key)) fail_here(name_ + " needs '" + key + "'");
    return number(key, 0);
  }
  long integer(const std::string& key, long fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    // every integer of the study is a count or a size that fits 32 bits: larger values are
    // typos, and would wrap when stored
    if (auto v = n->value_exact<int64_t>()) {
      if (*v < INT32_MIN || *v > INT32_MAX) fail(*n, name_ + "." + key + " is out of range (" + std::to_string(*v) + ")");
      return static_cast<long>(*v);
    }
    fail(*n, name_ + "." + key + " must be an integer");
  }
  bool boolean(const std::string& key, bool fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (auto v = n->value_exact<bool>()) return *v;
    fail(*n, name_ + "." + key + " must be true or false");
  }
  std::string string(const std::string& key, const std::string& fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (auto v = n->value_exact<std::string>()) return *v;
    fail(*n, name_ + "." + key + " must be a string");
  }
  std::array<double, 3> vec3(const std::string& key, std::array<double, 3> fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(*n, name_ + "." + key + " must be an array of 3 numbers");
    std::array<double, 3> r{};
    for (size_t i = 0; i < 3; ++i) {
      const toml::node& e = *a->get(i);
      if (auto v = e.value_exact<double>()) r[i] = *v;
      else if (auto w = e.value_exact<int64_t>()) r[i] = static_cast<double>(*w);
      else fail(e, name_ + "." + key + " must be an array of 3 numbers");
      if (!std::isfinite(r[i])) fail(e, name_ + "." + key + " must be finite");
    }
    return r;
  }
  const toml::table& table() const { return t_; }

 private:
  const toml::table& t_;
  std::string name_;
  const std::string& file_;
};

const toml::table* sub_table(const toml::table& root, const std::string& key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_table())
    throw Error("study", file, "line", static_cast<long long>(n->source().begin.line), "[" + key + "] must be a table");
  return n->as_table();
}

std::vector<const toml::table*> table_array(const toml::table& root, const std::string& key, const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    throw Error("study", file, "line", static_cast<long long>(n->source().begin.line),
                "'" + key + "' must be written as [[" + key + "]] tables");
  for (const auto& e : *a) out.push_back(e.as_table());
  return out;
}

std::string resolve(const std::string& study, const std::string& p) {
  namespace fs = std::filesystem;
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(study).parent_path() / p).lexically_normal().string();
}

RegionSelector read_region(const toml::table& t, const std::string& file) {
  Section s(t, "[[region]]", file, {"name", "plane", "box", "cylinder", "sphere", "cone"});
  RegionSelector r;
  r.source = file;
  r.line = static_cast<long>(t.source().begin.line);
  r.name = s.string("name", "");
  if (r.name.empty()) s.fail_here("[[region]] needs a 'name'");
  int kinds = 0;
  for (const char* k : {"plane", "box", "cylinder", "sphere", "cone"}) kinds += s.has(k);
  if (kinds != 1) s.fail_here("region '" + r.name + "' needs exactly one of plane, box, cylinder, sphere, cone");
  auto sel = [&](const char* key, std::set<std::string> allowed) {
    const toml::node& n = s.node(key);
    if (!n.is_table()) s.fail(n, std::string("region '") + r.name + "': " + key + " must be an inline table");
    return Section(*n.as_table(), std::string("region.") + key, file, std::move(allowed));
  };
  if (s.has("plane")) {
    Section p = sel("plane", {"point", "normal", "tol"});
    r.kind = RegionSelector::Kind::Plane;
    r.p = p.vec3("point", {0, 0, 0});
    r.n = p.vec3("normal", {0, 0, 0});
    r.tol = p.number("tol", 0);
  } else if (s.has("box")) {
    Section p = sel("box", {"min", "max"});
    r.kind = RegionSelector::Kind::Box;
    r.p = p.vec3("min", {0, 0, 0});
    r.q = p.vec3("max", {0, 0, 0});
  } else if (s.has("cylinder")) {
    Section p = sel("cylinder", {"point", "axis", "radius", "tol"});
    r.kind = RegionSelector::Kind::Cylinder;
    r.p = p.vec3("point", {0, 0, 0});
    r.n = p.vec3("axis", {0, 0, 1});
    r.r = p.required_number("radius");
    r.tol = p.number("tol", 0);
  } else if (s.has("sphere")) {
    Section p = sel("sphere", {"center", "radius", "tol"});
    r.kind = RegionSelector::Kind::Sphere;
    r.p = p.vec3("center", {0, 0, 0});
    r.r = p.required_number("radius");
    r.tol = p.number("tol", 0);
  } else {
    Section p = sel("cone", {"normal", "angle"});
    r.kind = RegionSelector::Kind::NormalCone;
    r.n = p.vec3("normal", {0, 0, 1});
    r.r = p.required_number("angle");
  }
  return r;
}

}  // namespace

void require_surface(const Study& st) {
  if (!std::filesystem::is_regular_file(st.surface))
    throw Error("study", st.path, "line", st.surface_line,
                "[model] surface does not exist (looked for " + st.surface + ")");
}

Study read_study(const std::string& path) {
  Study st;
  st.path = path;
  st.mesh.order = 2;  // studies default to 10-node tets
  st.model.source = path;
  if (!std::filesystem::exists(path)) throw Error("study", path, "", -1, "no such file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw Error("study", path, "line", static_cast<long long>(e.source().begin.line), std::string(e.description()));
  }
  Section top(root, "the study", path, {"model", "units", "material", "region", "fixed", "load", "gravity", "mesh", "solver", "estimate", "loop", "output"});

  const toml::table* model = sub_table(root, "model", path);
  if (!model) throw Error("study", path, "", -1, "missing [model] (with surface = \"part.stl\")");
  {
    Section s(*model, "[model]", path, {"surface", "name"});
    st.surface = resolve(path, s.string("surface", ""));
    if (st.surface.empty()) s.fail_here("[model] needs 'surface'");
    st.surface_line = static_cast<long>(s.node("surface").source().begin.line);
  }
  {
    // required: a modulus means nothing without its units, and guessing MPa for Pa is a
    // factor of 10^6 in every stress
    const toml::table* u = sub_table(root, "units", path);
    if (!u) throw Error("study", path, "", -1, "missing [units] (with length = \"mm\" and force = \"N\", say): E, loads and results are in these units");
    Section s(*u, "[units]", path, {"length", "force"});
    if (!s.has("length")) s.fail_here("[units] needs 'length' (one of mm, cm, m, in, ft)");
    if (!s.has("force")) s.fail_here("[units] needs 'force' (one of N, kN, MN, lbf, kip)");
    st.length_unit = s.string("length", "");
    st.force_unit = s.string("force", "");
    static const std::set<std::string> lengths = {"mm", "cm", "m", "in", "ft"}, forces = {"N", "kN", "MN", "lbf", "kip"};
    if (!lengths.count(st.length_unit))
      s.fail(s.node("length"), "unknown length unit '" + st.length_unit + "' (use mm, cm, m, in or ft)");
    if (!forces.count(st.force_unit))
      s.fail(s.node("force"), "unknown force unit '" + st.force_unit + "' (use N, kN, MN, lbf or kip)");
  }
  const toml::table* mat = sub_table(root, "material", path);
  if (!mat) throw Error("study", path, "", -1, "missing [material] (with E and nu)");
  {
    Section s(*mat, "[material]", path, {"name", "E", "nu", "density"});
    st.model.material.name = s.string("name", "material");
    st.model.material.youngs_modulus = s.required_number("E");
    st.model.material.poisson_ratio = s.required_number("nu");
    st.model.material.density = s.number("density", 0);
    std::string why;
    if (!st.model.material.is_valid(&why)) s.fail_here("[material]: " + why);
  }
  std::set<std::string> names;
  for (const toml::table* t : table_array(root, "region", path)) {
    st.regions.push_back(read_region(*t, path));
    if (!names.insert(st.regions.back().name).second)
      throw Error("study", path, "line", static_cast<long long>(t->source().begin.line),
                  "region '" + st.regions.back().name + "' is defined twice");
  }
  auto known_region = [&](const Section& s, const std::string& what) {
    const std::string r = s.string("region", "");
    if (r.empty()) s.fail_here(what + " needs a 'region'");
    if (!names.count(r)) s.fail(s.node("region"), what + ": region '" + r + "' is not defined by a [[region]]");
    return r;
  };
  for (const toml::table* t : table_array(root, "fixed", path)) {
    Section s(*t, "[[fixed]]", path, {"region", "components", "displacement"});
    fea::Constraint c;
    c.region = known_region(s, "[[fixed]]");
    if (s.has("components")) {
      const toml::array* a = s.node("components").as_array();
      if (!a || a->empty()) s.fail(s.node("components"), "components must be a list like [\"x\", \"z\"]");
      c.fix = {false, false, false};
      for (const auto& e : *a) {
        const auto v = e.value_exact<std::string>();
        if (!v || (*v != "x" && *v != "y" && *v != "z")) s.fail(e, "components: each entry is \"x\", \"y\" or \"z\"");
        c.fix[(*v)[0] - 'x'] = true;
      }
    }
    c.value = s.vec3("displacement", {0, 0, 0});
    st.model.constraints.push_back(c);
  }
  for (const toml::table* t : table_array(root, "load", path)) {
    Section s(*t, "[[load]]", path, {"region", "force", "traction", "pressure"});
    fea::Load l;
    l.region = known_region(s, "[[load]]");
    const int kinds = s.has("force") + s.has("traction") + s.has("pressure");
    if (kinds != 1) s.fail_here("[[load]] on '" + l.region + "' needs exactly one of force, traction, pressure");
    if (s.has("force")) l.kind = fea::Load::Kind::Force, l.vector = s.vec3("force", {});
    if (s.has("traction")) l.kind = fea::Load::Kind::Traction, l.vector = s.vec3("traction", {});
    if (s.has("pressure")) l.kind = fea::Load::Kind::Pressure, l.value = s.number("pressure", 0);
    for (const fea::Constraint& c : st.model.constraints)
      if (c.region == l.region && c.fix[0] && c.fix[1] && c.fix[2])
        s.fail(s.node("region"), "[[load]] on '" + l.region + "': the region is fixed in all components by a [[fixed]], "
                                 "so the load would go straight into the support");
    st.model.loads.push_back(l);
  }
  if (const toml::table* g = sub_table(root, "gravity", path)) {
    Section s(*g, "[gravity]", path, {"acceleration"});
    st.model.gravity = s.vec3("acceleration", {0, 0, 0});
    if (st.model.material.density <= 0 && (st.model.gravity[0] || st.model.gravity[1] || st.model.gravity[2]))
      s.fail_here("[gravity] needs [material] density > 0");
  }
  if (const toml::table* m = sub_table(root, "mesh", path)) {
    Section s(*m, "[mesh]", path, {"order", "size", "max_volume", "radius_edge_ratio", "min_dihedral", "quality"});
    st.mesh.order = static_cast<int>(s.integer("order", st.mesh.order));
    st.mesh_size = s.number("size", 0);
    st.mesh.max_volume = s.number("max_volume", 0);
    st.mesh.radius_edge_ratio = s.number("radius_edge_ratio", st.mesh.radius_edge_ratio);
    st.mesh.min_dihedral_deg = s.number("min_dihedral", st.mesh.min_dihedral_deg);
    if (s.has("quality")) {
      const auto q = s.node("quality").value_exact<bool>();
      if (!q) s.fail(s.node("quality"), "[mesh] quality must be true or false");
      st.mesh.quality = *q;
    }
    if (!(st.mesh_size >= 0 && std::isfinite(st.mesh_size))) s.fail_here("[mesh] size must be >= 0");
    if (st.mesh_size > 0 && st.mesh.max_volume == 0) st.mesh.max_volume = max_volume_for_size(st.mesh_size);
    std::string why;
    if (!st.mesh.is_valid(&why)) s.fail_here("[mesh]: " + why);
  }
  if (const toml::table* m = sub_table(root, "solver", path)) {
    Section s(*m, "[solver]", path, {"method", "threads", "cg_tolerance", "cg_max_iterations", "direct_max_dofs"});
    const std::string method = s.string("method", "auto");
    if (!fea::parse_method(method, &st.solver.linear.method))
      s.fail(s.node("method"), "[solver] method must be \"auto\", \"direct\" or \"iterative\"");
    st.solver.threads = static_cast<int>(s.integer("threads", 0));
    st.solver.linear.cg_tolerance = s.number("cg_tolerance", st.solver.linear.cg_tolerance);
    st.solver.linear.cg_max_iterations = static_cast<int>(s.integer("cg_max_iterations", 0));
    st.solver.linear.direct_max_dofs = s.integer("direct_max_dofs", st.solver.linear.direct_max_dofs);
    if (st.solver.threads < 0) s.fail_here("[solver] threads must be >= 0");
    if (!(st.solver.linear.cg_tolerance > 0 && st.solver.linear.cg_tolerance < 1))
      s.fail_here("[solver] cg_tolerance must be in (0, 1)");
  }
  if (const toml::table* t = sub_table(root, "estimate", path)) {
    Section s(*t, "[estimate]", path, {"target_error", "recovery", "h_min", "h_max", "grading", "exact_strain_energy"});
    st.estimate = true;
    st.estimator.target_error = s.number("target_error", st.estimator.target_error);
    const std::string rec = s.string("recovery", "spr");
    if (rec == "spr") st.estimator.recovery = fea::EstimateOptions::Recovery::SPR;
    else if (rec == "average") st.estimator.recovery = fea::EstimateOptions::Recovery::Average;
    else s.fail(s.node("recovery"), "[estimate] recovery must be \"spr\" or \"average\"");
    st.estimator.h_min = s.number("h_min", 0);
    st.estimator.h_max = s.number("h_max", 0);
    st.estimator.grading = s.number("grading", st.estimator.grading);
    st.exact_strain_energy = s.number("exact_strain_energy", 0);
    std::string why;
    if (!st.estimator.is_valid(&why)) s.fail_here("[estimate]: " + why);
    if (!(st.exact_strain_energy >= 0)) s.fail_here("[estimate] exact_strain_energy must be >= 0");
  }
  if (const toml::table* t = sub_table(root, "loop", path)) {
    Section s(*t, "[loop]", path, {"target_error", "max_iterations", "zone", "kappa", "r_min", "r_max", "volume_tol",
                                   "radius_tol", "safety", "radius_growth", "curvature_cap", "smoothness", "damping", "huber",
                                   "output_dir", "region_zones", "qoi", "qoi_tol", "qoi_point", "max_elements"});
    Study::Loop& l = st.loop;
    l.target_error = s.number("target_error", l.target_error);
    l.max_iterations = static_cast<int>(s.integer("max_iterations", l.max_iterations));
    // a length, or a percentage of the bounding-box diagonal like "1.3%"
    auto length_or_percent = [&](const toml::node& z, const std::string& what, double* value, bool* relative) {
      if (auto str = z.value_exact<std::string>()) {
        std::string v = *str;
        *relative = !v.empty() && v.back() == '%';
        if (*relative) v.pop_back();
        size_t used = 0;
        try {
          *value = std::stod(v, &used) / (*relative ? 100.0 : 1.0);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != v.size() || !*relative) s.fail(z, what + " must be a length or a percentage like \"1.3%\"");
      } else if (auto d = z.value<double>()) {
        *value = *d;
        *relative = false;
      } else {
        s.fail(z, what + " must be a length or a percentage like \"1.3%\"");
      }
      if (!(*value > 0)) s.fail(z, what + " must be > 0");
    };
    if (s.has("zone")) length_or_percent(s.node("zone"), "[loop] zone", &l.zone, &l.zone_relative);
    if (s.has("region_zones")) {
      const toml::table* rz = s.node("region_zones").as_table();
      if (!rz) s.fail(s.node("region_zones"), "[loop] region_zones must be a table of region = radius");
      for (const auto& [name, value] : *rz) {
        Study::Loop::RegionZone z;
        z.region = std::string(name.str());
        if (std::none_of(st.regions.begin(), st.regions.end(), [&](const RegionSelector& r) { return r.name == z.region; }))
          s.fail(value, "[loop] region_zones names '" + z.region + "', which is not a [[region]]");
        length_or_percent(value, "[loop] region_zones." + z.region, &z.radius, &z.relative);
        l.region_zones.push_back(z);
      }
    }
    l.qoi = s.string("qoi", l.qoi);
    if (l.qoi != "none" && l.qoi != "compliance" && l.qoi != "max_von_mises" && l.qoi != "max_von_mises_off_supports" &&
        l.qoi != "displacement")
      s.fail(s.node("qoi"), "[loop] qoi must be one of none, compliance, max_von_mises, max_von_mises_off_supports, displacement");
    l.qoi_tol = s.number("qoi_tol", l.qoi_tol);
    if (!(l.qoi_tol > 0)) s.fail_here("[loop] qoi_tol must be > 0");
    if (l.qoi == "displacement" && !s.has("qoi_point")) s.fail(s.node("qoi"), "[loop] qoi = \"displacement\" needs qoi_point");
    l.qoi_point = s.vec3("qoi_point", l.qoi_point);
    l.kappa = s.number("kappa", l.kappa);
    l.r_min = s.number("r_min", 0);
    l.r_max = s.number("r_max", 0);
    l.volume_tol = s.number("volume_tol", l.volume_tol);
    l.radius_tol = s.number("radius_tol", l.radius_tol);
    l.curvature_cap = s.boolean("curvature_cap", l.curvature_cap);
    l.max_elements = s.integer("max_elements", l.max_elements);
    if (l.max_elements < 1000) s.fail_here("[loop] max_elements must be >= 1000");
    l.safety = s.number("safety", l.safety);
    if (!(l.safety > 0 && l.safety <= 1)) s.fail_here("[loop] safety must be in (0, 1]");
    l.radius_growth = s.number("radius_growth", l.radius_growth);
    if (!(l.radius_growth >= 1)) s.fail_here("[loop] radius_growth must be >= 1");
    l.smoothness = s.number("smoothness", l.smoothness);
    l.damping = s.number("damping", l.damping);
    l.huber = s.number("huber", l.huber);
    if (!(l.huber > 0)) s.fail_here("[loop] huber must be > 0");
    l.out_dir = resolve(path, s.string("output_dir", ""));
    if (!(l.target_error > 0 && l.target_error < 1)) s.fail_here("[loop] target_error must be in (0, 1)");
    if (l.max_iterations < 1) s.fail_here("[loop] max_iterations must be >= 1");
    if (!(l.zone > 0) || !(l.kappa > 0) || l.r_min < 0 || l.r_max < 0 || (l.r_max > 0 && l.r_min > l.r_max))
      s.fail_here("[loop] zone and kappa must be > 0, and 0 <= r_min <= r_max");
    if (!(l.volume_tol > 0) || !(l.radius_tol > 0) || l.smoothness < 0 || l.damping < 0)
      s.fail_here("[loop] volume_tol and radius_tol must be > 0, smoothness and damping >= 0");
  }
  if (const toml::table* o = sub_table(root, "output", path)) {
    Section s(*o, "[output]", path, {"file"});
    st.output = resolve(path, s.string("file", ""));
  }
  if (st.model.constraints.empty()) throw Error("study", path, "", -1, "no [[fixed]] constraint: the part would be free to move");
  return st;
}

}  // namespace feaprep
