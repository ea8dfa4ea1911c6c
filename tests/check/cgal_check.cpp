// feaprep_check: an independent, CGAL-only verifier of a simplified surface.
//
// Usage:
//   feaprep_check --original IN --simplified OUT (--zone 1.3% | --zone 0.05 | --radii FILE)
//                 [--volume-tol 0.1%] [--volume-ref enclosed|bbox]
//
// What it checks, each reported as one key of a single JSON object on stdout:
//   polygon_mesh        the simplified soup is already a valid polygon mesh
//                       (PMP::is_polygon_soup_a_polygon_mesh: no edge used twice in the same
//                       direction, no edge in more than two faces, no pinched vertex) -- i.e.
//                       it would NOT need orient_polygon_soup;
//   closed              no border edge (CGAL::is_closed);
//   manifold            no non-manifold vertex (PMP::non_manifold_vertices is empty);
//   outward             outward oriented (PMP::is_outward_oriented, which looks at one component
//                       only, and, when the surface is free of self-intersections, also
//                       PMP::does_bound_a_volume, which checks every component and nesting);
//   self_intersecting   PMP::does_self_intersect (exact predicates);
//   degenerate_faces    PMP::degenerate_faces (collinear corners; TetGen refuses those);
//   zone_violations     the error-zone guarantee of DESIGN.md: every ORIGINAL vertex i lies within
//                       r_i of the simplified surface. Distances come from a CGAL AABB tree over
//                       the simplified triangles; a vertex violates when d_i > r_i * (1 + 1e-9).
//                       max_zone_ratio is max_i d_i / r_i;
//   volume_rel_change   |V_out - V_in| / V_ref with PMP::volume, V_ref the original's enclosed
//                       volume (default) or its bounding-box volume; fails above --volume-tol.
// "ok" is true when every check passes; "failed" lists the ones that did not.
// Exit status: 0 all checks pass, 1 some check fails, 2 usage or read error (message on stderr).
//
// Why it is independent: it links nothing from feaprep and nothing from OpenMesh. Files are read
// with CGAL's own readers (OBJ, OFF, STL ascii/binary, PLY), the mesh is CGAL's Surface_mesh and
// every predicate is a CGAL one, so a bug in feaprep's reader, half-edge structure, zone test or
// volume bookkeeping cannot hide itself by being shared with the checker.
//
// Vertex order: --radii FILE holds one radius per ORIGINAL vertex ('#' starts a comment, blank
// lines are skipped), in file order for OBJ/OFF/PLY and, for STL (which stores triangle corners,
// not vertices), in order of first appearance after welding corners with exactly equal
// coordinates. That welding is done here explicitly (weld_exact) so the order is fixed by this
// file and not by a reader's internals; it is the same rule OpenMesh's STL reader follows.
// "1.3%" (zone or volume tolerance) is a fraction; a zone "1.3%" is 1.3 % of the ORIGINAL's
// bounding-box diagonal, a plain number is an absolute length (zone) or a fraction (volume).

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace PMP = CGAL::Polygon_mesh_processing;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polygon = std::vector<std::size_t>;

namespace {

// A usage or input problem: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Soup {
  std::vector<Point> points;
  std::vector<Polygon> polygons;
};

std::string lower_extension(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Merge points with exactly equal coordinates, numbering them in order of first appearance.
void weld_exact(Soup& soup) {
  std::map<Point, std::size_t> index_of;
  std::vector<std::size_t> remap(soup.points.size());
  std::vector<Point> welded;
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const auto [it, inserted] = index_of.try_emplace(soup.points[i], welded.size());
    if (inserted) welded.push_back(soup.points[i]);
    remap[i] = it->second;
  }
  for (Polygon& polygon : soup.polygons)
    for (std::size_t& v : polygon) v = remap[v];
  soup.points = std::move(welded);
}

Soup read_soup(const std::string& path) {
  Soup soup;
  if (!std::ifstream(path)) throw UsageError("cannot open '" + path + "'");
  if (!CGAL::IO::read_polygon_soup(path, soup.points, soup.polygons))
    throw UsageError("cannot read '" + path + "' as a polygon soup (OBJ, OFF, STL or PLY)");
  if (soup.polygons.empty()) throw UsageError("'" + path + "' has no faces");
  for (const Polygon& polygon : soup.polygons)
    for (std::size_t v : polygon)
      if (v >= soup.points.size()) throw UsageError("'" + path + "' has a face with a bad vertex index");
  if (lower_extension(path) == "stl") weld_exact(soup);
  return soup;
}

// Strictly parse a finite double, with an optional trailing '%' (then divided by 100).
struct Amount {
  double value = 0.0;
  bool percent = false;
};

Amount parse_amount(const std::string& text, const std::string& option) {
  std::string number = text;
  Amount amount;
  if (!number.empty() && number.back() == '%') {
    amount.percent = true;
    number.pop_back();
  }
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(value) || value < 0.0)
    throw UsageError(option + ": '" + text + "' is not a non-negative number or percentage");
  amount.value = amount.percent ? value / 100.0 : value;
  return amount;
}

std::vector<double> read_radii(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot open radii file '" + path + "'");
  std::vector<double> radii;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    const std::string field = line.substr(first, last - first + 1);
    char* end = nullptr;
    const double r = std::strtod(field.c_str(), &end);
    if (end != field.c_str() + field.size() || !std::isfinite(r) || r < 0.0)
      throw UsageError(path + ":" + std::to_string(line_no) + ": '" + field + "' is not a non-negative radius");
    radii.push_back(r);
  }
  return radii;
}

CGAL::Bbox_3 bounding_box(const std::vector<Point>& points) {
  CGAL::Bbox_3 box;
  for (const Point& p : points) box += p.bbox();
  return box;
}

double diagonal(const CGAL::Bbox_3& b) {
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

// Fan-triangulate the soup (a no-op for triangle soups) for the distance queries.
std::vector<Triangle> soup_triangles(const Soup& soup) {
  std::vector<Triangle> triangles;
  triangles.reserve(soup.polygons.size());
  for (const Polygon& polygon : soup.polygons)
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      triangles.emplace_back(soup.points[polygon[0]], soup.points[polygon[k]], soup.points[polygon[k + 1]]);
  return triangles;
}

// The soup as a Surface_mesh, or nothing when it is not a valid polygon mesh as it stands.
std::optional<Mesh> soup_to_mesh(const Soup& soup) {
  if (!PMP::is_polygon_soup_a_polygon_mesh(soup.polygons)) return std::nullopt;
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polygons, mesh);
  if (!CGAL::is_triangle_mesh(mesh)) PMP::triangulate_faces(mesh);
  return mesh;
}

// Enclosed volume of a closed mesh, nothing otherwise.
std::optional<double> enclosed_volume(const std::optional<Mesh>& mesh) {
  if (!mesh || !CGAL::is_closed(*mesh)) return std::nullopt;
  return CGAL::to_double(PMP::volume(*mesh));
}

struct Options {
  std::string original, simplified, radii_file;
  std::optional<Amount> zone;
  std::optional<Amount> volume_tol;
  bool volume_ref_bbox = false;
  bool single_precision = false;  // round the original's coordinates to float first
};

const char* const kUsage =
    "usage: feaprep_check --original IN --simplified OUT (--zone 1.3% | --zone 0.05 | --radii FILE)\n"
    "                     [--volume-tol 0.1%] [--volume-ref enclosed|bbox]\n"
    "  --zone X%      every original vertex within X % of the original's bounding-box diagonal\n"
    "  --zone X       ... within the absolute distance X\n"
    "  --radii FILE   ... within its own radius: one per original vertex and line, '#' comments\n"
    "  --volume-tol   fail if |V_out - V_in| / V_ref exceeds it (fraction, or percent with '%')\n"
    "  --volume-ref   V_ref: the original's enclosed volume (default) or its bounding-box volume\n"
    "  --single-precision  round the original's coordinates to float before measuring (feaprep\n"
    "                 reads through OpenMesh, whose readers deliver single precision)\n"
    "Prints one JSON object; exit 0 all checks pass, 1 a check fails, 2 usage or read error.\n";

Options parse_options(int argc, char** argv) {
  Options o;
  std::map<std::string, std::string> seen;
  for (int i = 1; i < argc; ++i) {
    std::string key = argv[i], value;
    if (key == "--single-precision") {
      o.single_precision = true;
      continue;
    }
    if (key == "-h" || key == "--help") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (const auto eq = key.find('='); key.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = key.substr(eq + 1);
      key.erase(eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw UsageError(key + " needs a value");
    }
    if (!seen.emplace(key, value).second) throw UsageError(key + " given twice");
    if (key == "--original") o.original = value;
    else if (key == "--simplified") o.simplified = value;
    else if (key == "--zone") o.zone = parse_amount(value, key);
    else if (key == "--radii") o.radii_file = value;
    else if (key == "--volume-tol") o.volume_tol = parse_amount(value, key);
    else if (key == "--volume-ref") {
      if (value != "enclosed" && value != "bbox") throw UsageError("--volume-ref must be 'enclosed' or 'bbox'");
      o.volume_ref_bbox = value == "bbox";
    } else {
      throw UsageError("unknown option '" + key + "'");
    }
  }
  if (o.original.empty() || o.simplified.empty()) throw UsageError("--original and --simplified are required");
  if (o.zone.has_value() == !o.radii_file.empty()) throw UsageError("give exactly one of --zone and --radii");
  return o;
}

// Wall-clock seconds since the last call (first call: since start-up).
double lap() {
  using Clock = std::chrono::steady_clock;
  static Clock::time_point last = Clock::now();
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - last).count();
  last = now;
  return s;
}

// JSON has no infinity: report it (a zero radius with a non-zero distance) as null.
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

int run(const Options& opt) {
  nlohmann::json out, timings;
  std::vector<std::string> failed;
  auto check = [&](const char* name, bool pass) {
    if (!pass) failed.emplace_back(name);
  };
  lap();

  // ---- read both surfaces and the zone radii ------------------------------------------------
  Soup original = read_soup(opt.original);
  if (opt.single_precision)
    for (auto& p : original.points)
      p = Point(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  const Soup simplified = read_soup(opt.simplified);
  const CGAL::Bbox_3 box = bounding_box(original.points);
  const double diag = diagonal(box);

  std::vector<double> radii;
  if (!opt.radii_file.empty()) {
    radii = read_radii(opt.radii_file);
    if (radii.size() != original.points.size())
      throw UsageError("radii file '" + opt.radii_file + "' has " + std::to_string(radii.size()) +
                       " radii, the original has " + std::to_string(original.points.size()) + " vertices");
  } else {
    radii.assign(original.points.size(), opt.zone->percent ? opt.zone->value * diag : opt.zone->value);
  }
  timings["read"] = lap();

  out["original"] = opt.original;
  out["simplified"] = opt.simplified;
  out["original_vertices"] = original.points.size();
  out["original_faces"] = original.polygons.size();
  out["original_diagonal"] = diag;

  // ---- the simplified surface as a mesh: topology and orientation ----------------------------
  std::optional<Mesh> mesh = soup_to_mesh(simplified);
  out["polygon_mesh"] = mesh.has_value();
  check("polygon_mesh", mesh.has_value());

  bool self_intersecting = true;
  if (mesh) {
    const bool closed = CGAL::is_closed(*mesh);
    std::vector<Mesh::Halfedge_index> pinched;
    PMP::non_manifold_vertices(*mesh, std::back_inserter(pinched));
    std::vector<Mesh::Face_index> degenerate;
    PMP::degenerate_faces(*mesh, std::back_inserter(degenerate));
    auto component = mesh->add_property_map<Mesh::Face_index, std::size_t>("f:component", 0).first;
    const std::size_t components = PMP::connected_components(*mesh, component);
    timings["topology"] = lap();

    self_intersecting = PMP::does_self_intersect(*mesh);
    timings["self_intersection"] = lap();

    // is_outward_oriented looks at the component holding the topmost vertex only;
    // does_bound_a_volume checks all of them, but needs a closed surface free of self-intersections.
    std::optional<bool> bounds_volume;
    bool outward = false;
    if (closed) {
      outward = PMP::is_outward_oriented(*mesh);
      if (!self_intersecting) bounds_volume = PMP::does_bound_a_volume(*mesh);
      outward = outward && bounds_volume.value_or(true);
    }
    timings["orientation"] = lap();

    out["vertices"] = mesh->number_of_vertices();
    out["faces"] = mesh->number_of_faces();
    out["components"] = components;
    out["closed"] = closed;
    out["manifold"] = pinched.empty();
    out["non_manifold_vertices"] = pinched.size();
    out["outward"] = outward;
    out["bounds_volume"] = bounds_volume ? nlohmann::json(*bounds_volume) : nlohmann::json(nullptr);
    out["self_intersecting"] = self_intersecting;
    out["degenerate_faces"] = degenerate.size();
    check("closed", closed);
    check("manifold", pinched.empty());
    check("outward", outward);
    check("self_intersecting", !self_intersecting);
    check("degenerate_faces", degenerate.empty());
  } else {
    // Not a polygon mesh as it stands: none of these properties can hold.
    out["vertices"] = simplified.points.size();
    out["faces"] = simplified.polygons.size();
    for (const char* key : {"components", "bounds_volume", "non_manifold_vertices", "degenerate_faces"})
      out[key] = nullptr;
    out["closed"] = out["manifold"] = out["outward"] = false;
    out["self_intersecting"] = nullptr;
  }

  // ---- error zones: distance from every original vertex to the simplified surface -----------
  using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  const std::vector<Triangle> triangles = soup_triangles(simplified);
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();

  std::size_t violations = 0, worst = 0;
  double max_ratio = 0.0, max_distance = 0.0;
  for (std::size_t i = 0; i < original.points.size(); ++i) {
    const double d = std::sqrt(CGAL::to_double(tree.squared_distance(original.points[i])));
    const double r = radii[i];
    const double ratio = d == 0.0 ? 0.0 : (r > 0.0 ? d / r : std::numeric_limits<double>::infinity());
    if (d > r * (1.0 + 1e-9)) ++violations;
    if (ratio > max_ratio || i == 0) {
      max_ratio = ratio;
      worst = i;
    }
    max_distance = std::max(max_distance, d);
  }
  const auto [r_min, r_max] = std::minmax_element(radii.begin(), radii.end());
  out["zone_radius_min"] = *r_min;
  out["zone_radius_max"] = *r_max;
  out["zone_violations"] = violations;
  out["max_zone_ratio"] = finite_or_null(max_ratio);
  out["max_zone_distance"] = max_distance;
  out["worst_vertex"] = worst;
  check("zone", violations == 0);
  timings["zone"] = lap();

  // ---- volume --------------------------------------------------------------------------------
  const std::optional<double> v_in = enclosed_volume(soup_to_mesh(original));
  const std::optional<double> v_out = enclosed_volume(mesh);
  std::optional<double> v_ref;
  if (opt.volume_ref_bbox)
    v_ref = (box.xmax() - box.xmin()) * (box.ymax() - box.ymin()) * (box.zmax() - box.zmin());
  else if (v_in)
    v_ref = std::abs(*v_in);
  std::optional<double> rel;
  if (v_in && v_out && v_ref && *v_ref > 0.0) rel = std::abs(*v_out - *v_in) / *v_ref;
  auto opt_json = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  out["volume_in"] = opt_json(v_in);
  out["volume_out"] = opt_json(v_out);
  out["volume_ref"] = opt_json(v_ref);
  out["volume_ref_kind"] = opt.volume_ref_bbox ? "bbox" : "enclosed";
  out["volume_rel_change"] = opt_json(rel);
  out["volume_tol"] = opt.volume_tol ? nlohmann::json(opt.volume_tol->value) : nlohmann::json(nullptr);
  if (opt.volume_tol) {
    if (!v_in) throw UsageError("--volume-tol: the original '" + opt.original + "' is not a closed polygon mesh");
    check("volume", rel.has_value() && *rel <= opt.volume_tol->value);
  }
  timings["volume"] = lap();

  out["failed"] = failed;
  out["ok"] = failed.empty();
  out["timings_s"] = timings;
  std::cout << out.dump(2) << std::endl;
  return failed.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_options(argc, argv));
  } catch (const UsageError& e) {
    std::cerr << "feaprep_check: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "feaprep_check: " << e.what() << "\n";
    return 2;
  }
}
