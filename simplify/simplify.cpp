// simplify.cpp: the pass driver (simplify.h), radii, options and the summary.
#include "simplify/simplify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/parallel_for.h"
#include "simplify/parts.h"
#include "simplify/pass.h"
#include "simplify/regions.h"

namespace feaprep {

const char* to_string(Termination t) {
  switch (t) {
    case Termination::NothingRemovable: return "no vertex removable";
    case Termination::TargetReached: return "target face count reached";
    case Termination::PassLimit: return "pass limit reached";
  }
  return "?";
}

bool SimplifyOptions::is_valid(std::string* why) const {
  auto no = [&](const std::string& s) {
    *why = s;
    return false;
  };
  if (radii.empty() && !(zone > 0 && std::isfinite(zone)))
    return no("zone = " + std::to_string(zone) + ": the error-zone radius must be positive");
  if (zone_relative && radii.empty() && zone > 1)
    return no("zone = " + std::to_string(zone * 100) + "%: more than the whole bounding-box diagonal");
  if (!(volume_tol >= 0 && std::isfinite(volume_tol)))
    return no("volume_tol = " + std::to_string(volume_tol) + ": must be a fraction >= 0");
  if (!(max_flip_angle_deg > 0 && max_flip_angle_deg < 180))
    return no("max_flip_angle_deg = " + std::to_string(max_flip_angle_deg) + ": must be in (0, 180)");
  if (!(min_area_ratio >= 0 && min_area_ratio < 0.5))
    return no("min_area_ratio = " + std::to_string(min_area_ratio) + ": must be in [0, 0.5)");
  if (!(general_removal_start >= 0 && general_removal_start <= 1))
    return no("general_removal_start = " + std::to_string(general_removal_start) + ": must be in [0, 1]");
  if (target_faces < 0) return no("target_faces = " + std::to_string(target_faces) + ": must be >= 0");
  if (!(compact_below >= 0 && compact_below <= 1))
    return no("compact_below = " + std::to_string(compact_below) + ": must be in [0, 1]");
  if (parts < 1 || parts > 64) return no("parts = " + std::to_string(parts) + ": must be in 1 .. 64");
  if (parts_min_faces < 0 || parts_max_faces < parts_min_faces)
    return no("parts_min_faces = " + std::to_string(parts_min_faces) + ", parts_max_faces = " +
              std::to_string(parts_max_faces) + ": must be 0 <= min <= max");
  if (max_passes < 0) return no("max_passes = " + std::to_string(max_passes) + ": must be >= 0");
  if (threads < 0) return no("threads = " + std::to_string(threads) + ": must be >= 0");
  return true;
}

std::vector<double> resolve_radii(const SimplifyOptions& options, long n_original_vertices,
                                  double bbox_diagonal) {
  if (!options.radii.empty()) {
    if (static_cast<long>(options.radii.size()) != n_original_vertices)
      throw Error("simplify", "", "", -1,
                  "the radii list has " + std::to_string(options.radii.size()) + " entries, the part has " +
                      std::to_string(n_original_vertices) + " vertices");
    for (size_t i = 0; i < options.radii.size(); ++i)
      if (!(options.radii[i] > 0 && std::isfinite(options.radii[i])))
        throw Error("simplify", "", "vertex", static_cast<long long>(i), "radius must be positive and finite");
    return options.radii;
  }
  const double r = options.zone_relative ? options.zone * bbox_diagonal : options.zone;
  return std::vector<double>(n_original_vertices, r);
}

std::vector<double> read_radii_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("radii", path, "", -1, "cannot open");
  std::vector<double> radii;
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ss(line);
    double r;
    if (!(ss >> r)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw Error("radii", path, "line", lineno, "not a number: '" + line + "'");
    }
    std::string rest;
    if (ss >> rest) throw Error("radii", path, "line", lineno, "one radius per line expected");
    if (!(r > 0 && std::isfinite(r))) throw Error("radii", path, "line", lineno, "radius must be positive and finite");
    radii.push_back(r);
  }
  if (radii.empty()) throw Error("radii", path, "", -1, "no radii in the file");
  return radii;
}

namespace {

// Enclosed volume by the divergence theorem, sum over faces of a . (b x c) / 6. Summed in a
// fixed number of parts (whatever the thread count), so the rounding, and with it the volume
// budget, is the same on any machine.
double enclosed_volume(const Mesh& m, int threads) {
  constexpr int kParts = 8;
  const long n = static_cast<long>(m.n_faces());
  double part_v6[kParts] = {};
  parallel_for(kParts, n < 4096 ? 1 : threads, 1, [&](long part) {
    double v6 = 0;
    for (long i = n * part / kParts; i < n * (part + 1) / kParts; ++i) {
      const Mesh::FaceHandle f(static_cast<int>(i));
      if (m.status(f).deleted()) continue;
      // the corners in the order of the face's circulator, by half-edges (cheaper)
      const Mesh::HalfedgeHandle h0 = m.halfedge_handle(f), h1 = m.next_halfedge_handle(h0);
      const auto& a = m.point(m.to_vertex_handle(h0));
      const auto& b = m.point(m.to_vertex_handle(h1));
      const auto& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h1)));
      v6 += a | (b % c);
    }
    part_v6[part] = v6;
  });
  double v6 = 0;
  for (double p : part_v6) v6 += p;
  return v6 / 6;
}

}  // namespace

void book_pass(const PassResult& r, long faces_after, int part, SimplifySummary* sum) {
  sum->half_edge_removals += r.half_edge;
  sum->general_removals += r.general;
  sum->rejected_kernel += r.rejected_kernel;
  sum->rejected_volume += r.rejected_volume;
  sum->rejected_topology += r.rejected_topology;
  sum->rejected_intersection += r.rejected_intersection;
  sum->t_select += r.t_select;
  sum->t_gather += r.t_gather;
  sum->t_kernels += r.t_kernels;
  sum->t_apply += r.t_apply;
  sum->t_general += r.t_general;
  sum->compactions += r.compacted ? 1 : 0;
  sum->passes_streamed += r.streamed ? 1 : 0;
  sum->passes_on_host += r.on_host ? 1 : 0;
  sum->t_compact += r.t_compact;
  sum->pass_log.push_back({r.candidates, r.removed(), faces_after, r.compacted, r.t_select, r.t_gather, r.t_kernels,
                           r.t_apply + r.t_general, r.streamed, part, r.on_host});
}

SimplifySummary simplify(Surface* s, const std::vector<double>& radii, const SimplifyOptions& options,
                         kernels::Backend* backend) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw Error("simplify", "", "", -1, "invalid option: " + why);
  Mesh& m = s->mesh;
  FEAPREP_ASSERT(m.n_faces() > 0);

  SimplifySummary sum;
  sum.backend = backend->name();
  sum.threads_requested = options.threads;
  sum.threads_used = backend->threads_used();
  sum.faces_in = static_cast<long>(m.n_faces());
  sum.vertices_in = static_cast<long>(m.n_vertices());

  PassState st;
  st.s = s;
  st.threads = resolve_threads(options.threads);
  ErrorZones zones;
  zones.init(*s, radii, st.threads);
  st.zones = &zones;
  st.table.sphere = zones.sphere.data();
  st.table.count = static_cast<long>(zones.sphere.size() / 4);
  backend->start_run(st.table);
  st.live_faces = sum.faces_in;
  // one walk over the vertices for the live list, the surface's boundary and its box (a walk
  // each took 0.1 ms of fandisk's 20 before the parts start, on one thread)
  st.live.reserve(m.n_vertices());
  st.closed = true;
  OpenMesh::Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (int i = 0; i < static_cast<int>(m.n_vertices()); ++i) {
    const Mesh::VertexHandle v(i);
    if (m.status(v).deleted()) continue;
    st.live.push_back(i);
    st.closed = st.closed && !m.is_boundary(v);
    lo.minimize(m.point(v));
    hi.maximize(m.point(v));
  }
  st.live_vertices = sum.vertices_in;
  st.eval.cos_max_flip = std::cos(options.max_flip_angle_deg * M_PI / 180.0);
  st.eval.min_area_ratio = options.min_area_ratio;
  const OpenMesh::Vec3d ext = hi - lo;
  st.eps = 1e-9 * ext.norm();
  sum.volume_in = enclosed_volume(m, st.threads);
  sum.volume_ref = options.volume_ref_bbox ? ext[0] * ext[1] * ext[2] : std::fabs(sum.volume_in);
  st.volume.budget = options.volume_tol * sum.volume_ref;
  sum.volume_budget = st.volume.budget;
  st.region_faces = count_region_faces(*s);
  sum.radius_min = *std::min_element(radii.begin(), radii.end());
  sum.radius_max = *std::max_element(radii.begin(), radii.end());

  simplify_in_parts(&st, options, backend, &sum);
  for (;;) {
    if (options.max_passes > 0 && sum.passes >= options.max_passes) {
      sum.termination = Termination::PassLimit;
      break;
    }
    const long vertices_before = st.live_vertices;
    const PassResult r = run_pass(&st, options, backend);
    ++sum.passes;
    book_pass(r, st.live_faces, -1, &sum);
    if (r.target_reached || (options.target_faces > 0 && st.live_faces <= options.target_faces)) {
      sum.termination = Termination::TargetReached;
      break;
    }
    if (r.removed() == 0) {
      if (options.general_removal && !st.general_on) {
        st.general_on = true;  // half-edge collapse is stuck: try general removal once more
        std::fill(st.stuck.begin(), st.stuck.end(), 0);
        continue;
      }
      sum.termination = Termination::NothingRemovable;
      break;
    }
    // Half-edge collapse is stalling: from now on, try general removal as well (paper 4.2).
    if (options.general_removal && !st.general_on && r.half_edge < options.general_removal_start * vertices_before) {
      st.general_on = true;
      std::fill(st.stuck.begin(), st.stuck.end(), 0);
    }
  }

  sum.backend = backend->name();
  sum.device = backend->device();
  if (!backend->notice().empty()) sum.backend_notice = backend->notice();  // (or a part's: parts.cpp)
  sum.max_zone_use = max_zone_use(m, zones, st.threads);
  // Every removal moved the zones of its ring through the faces' lists, and gathered the next
  // candidates' zones from them: a zone missing from its face's list would have gone untested
  // since (a check in O(zones + faces), 0.1 ms on fandisk).
  FEAPREP_ASSERT(zones.lists_match_faces());
  compact_surface(s);
  sum.faces_out = static_cast<long>(m.n_faces());
  sum.vertices_out = static_cast<long>(m.n_vertices());
  sum.volume_out = enclosed_volume(m, st.threads);
  sum.volume_change = sum.volume_out - sum.volume_in;
  sum.t_total = std::chrono::duration<double>(Clock::now() - t_start).count();
  return sum;
}

std::string SimplifySummary::brief() const {
  std::ostringstream o;
  o << "simplify: " << faces_in << " -> " << faces_out << " faces in " << passes << " passes, "
    << t_total << " s, volume change " << volume_change << " (budget " << volume_budget << "), zone use "
    << max_zone_use;
  return o.str();
}

std::string SimplifySummary::full() const {
  std::ostringstream o;
  o << "simplify (backend " << backend << (device.empty() ? "" : " on " + device) << ", " << threads_used
    << " threads)\n"
    << "  faces     " << faces_in << " -> " << faces_out << "\n"
    << "  vertices  " << vertices_in << " -> " << vertices_out << "\n"
    << "  passes    " << passes
    << (parts > 0 ? " after " + std::to_string(passes_in_parts) + " in " + std::to_string(parts) + " parts side by side" : std::string())
    << " (" << to_string(termination) << "; mesh compacted " << compactions
    << (compactions == 1 ? " time, " : " times, ") << t_compact << " s"
    << (passes_streamed > 0 ? "; kernels streamed in " + std::to_string(passes_streamed) : std::string())
    << (passes_on_host > 0 ? "; " + std::to_string(passes_on_host) + " small ones on the CPU" : std::string()) << ")\n"
    << "  removed   " << half_edge_removals << " by half-edge collapse, " << general_removals
    << " by general removal\n"
    << "  refused   " << rejected_kernel << " kernel (flip/zone), " << rejected_volume << " volume, "
    << rejected_topology << " topology, " << rejected_intersection << " self-intersection\n"
    << "  volume    " << volume_in << " -> " << volume_out << " (change " << volume_change << ", "
    << (volume_ref > 0 ? 100.0 * std::fabs(volume_change) / volume_ref : 0.0) << "% of reference, budget "
    << volume_budget << ")\n"
    << "  zones     radius " << radius_min << (radius_max > radius_min ? " .. " + std::to_string(radius_max) : "")
    << ", largest use " << max_zone_use << " of the radius\n"
    << "  time (s)  select " << t_select << ", gather " << t_gather << ", kernels " << t_kernels << ", apply "
    << t_apply << ", general " << t_general << ", total " << t_total << "\n";
  return o.str();
}

}  // namespace feaprep
