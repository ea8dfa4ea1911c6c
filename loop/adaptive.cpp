// adaptive.cpp: the loop of adaptive.h.
#include "loop/adaptive.h"
#include "loop/run_guard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <unordered_map>

#include "common/atomic_file.h"
#include "common/counting_sort.h"
#include "common/error.h"
#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "kernels/backend.h"
#include "loop/loop_report.h"
#include "loop/loop_state.h"
#include "loop/part_surface.h"
#include "loop/quantities.h"
#include "loop/reference.h"
#include "loop/radii_update.h"
#include "loop/size_to_radii.h"
#include "loop/vtk_out.h"
#include "simplify/mesh_io.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"

namespace feaprep {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using V3 = std::array<double, 3>;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// What every iteration needs of the part.
struct Part {
  TriangleSoup soup;
  double diag = 0, r_min = 0, r_max = 0;
  std::vector<std::pair<int, int>> edges;  // of the original mesh
  std::vector<double> curvature;           // across smooth edges (empty: no curvature cap)
  std::unique_ptr<Surface> tagged;         // the original, region-tagged, for reading only
  std::string units;
};

// The original surface, tagged by the study's regions (the simplifier keeps their borders).
std::unique_ptr<Surface> tagged_original(const Study& st, const Part& p) {
  auto s = std::make_unique<Surface>();
  build_surface(p.soup, s.get());
  if (!st.regions.empty()) tag_regions(s.get(), st.regions, p.diag);
  return s;
}

// A copy of the tagged original for a simplification to work on. OpenMesh copies its arrays
// (connectivity and every property) as they are: the same mesh as building it again, in a
// fraction of the time (building is an OpenMesh add_face per face, 0.8 s on the
// 1.76-million-face part).
std::unique_ptr<Surface> copy_of(const Surface& tagged) {
  auto s = std::make_unique<Surface>();
  s->mesh = tagged.mesh;
  // Surface's constructor adds its properties in one order, so the handles name the same ones
  FEAPREP_ASSERT(s->original_vertex == tagged.original_vertex && s->original_face == tagged.original_face &&
                 s->region == tagged.region);
  s->region_names = tagged.region_names;
  return s;
}

// Shrinks the radii of the original vertices near the faces TetGen names (crossing faces of
// the simplified surface `tri`, made from `simplified`): within twice the largest radius of
// the faces' corners, x 0.5. Returns how many radii shrank. The balls go into a hash grid of
// cells as large as the largest reach, so each original vertex looks at 27 cells.
long shrink_near(const std::vector<int>& faces, const fea::TriSurface& tri, const Surface& simplified, const Part& p,
                 double r_min, std::vector<double>* radii) {
  FEAPREP_ASSERT(simplified.mesh.n_vertices() == tri.points.size());
  std::vector<std::pair<V3, double>> balls;  // centre, reach
  double cell = 0;
  for (int f : faces)
    for (int a = 0; a < 3; ++a) {
      const int q = tri.faces[f][a];  // to_tri_surface numbers the (garbage-collected) vertices in order
      const int orig = simplified.mesh.property(simplified.original_vertex, Mesh::VertexHandle(q));
      const double reach = 2 * std::max((*radii)[orig], r_min);
      balls.push_back({tri.points[q], reach});
      cell = std::max(cell, reach);
    }
  auto key = [](long i, long j, long k) { return (i * 73856093L) ^ (j * 19349663L) ^ (k * 83492791L); };
  auto index = [&](double x) { return static_cast<long>(std::floor(x / cell)); };
  std::unordered_map<long, std::vector<int>> grid;
  for (size_t b = 0; b < balls.size(); ++b)
    grid[key(index(balls[b].first[0]), index(balls[b].first[1]), index(balls[b].first[2]))].push_back(static_cast<int>(b));
  long n = 0;
  for (size_t i = 0; i < p.soup.points.size(); ++i) {
    const V3& x = p.soup.points[i];
    const long ci = index(x[0]), cj = index(x[1]), ck = index(x[2]);
    bool near = false;
    for (long di = -1; di <= 1 && !near; ++di)
      for (long dj = -1; dj <= 1 && !near; ++dj)
        for (long dk = -1; dk <= 1 && !near; ++dk) {
          auto it = grid.find(key(ci + di, cj + dj, ck + dk));
          if (it == grid.end()) continue;
          for (int b : it->second) {
            const V3& c = balls[b].first;
            const double d2 = (x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) + (x[2] - c[2]) * (x[2] - c[2]);
            if (d2 <= balls[b].second * balls[b].second) {
              near = true;
              break;
            }
          }
        }
    if (near) {
      (*radii)[i] = std::max(r_min, 0.5 * (*radii)[i]);
      ++n;
    }
  }
  return n;
}

// The simplified surface as sorted faces of original vertex ids (each face rotated to start
// at its smallest id, keeping its orientation): equal signatures, equal surfaces.
std::vector<std::array<int, 3>> signature(const Surface& s) {
  std::vector<std::array<int, 3>> out;
  for (auto f : s.mesh.faces()) {
    std::array<int, 3> t;
    int k = 0;
    for (auto v : s.mesh.fv_range(f)) t[k++] = s.mesh.property(s.original_vertex, v);
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The radii an iteration used, one per original vertex, in the format of
// `feaprep simplify --radii` (so that a user can reproduce the iteration's surface).
void write_radii(const std::vector<double>& radii, const std::string& path) {
  write_atomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw Error("write", path, "", -1, "cannot create the file");
    std::fprintf(f, "# error-zone radius per original vertex (feaprep run)\n");
    for (double r : radii) std::fprintf(f, "%.17g\n", r);
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    std::fclose(f);
    if (!ok) throw Error("write", path, "", -1, "write failed (disk full?)");
  });
}

// A simplified shape and its mesh.
struct Shape {
  std::unique_ptr<Surface> surface;
  fea::TetMesh mesh;
  std::vector<double> radii;  // those the surface was simplified with
  fea::TriSurface tri;        // the surface as TetGen took it
};

// Test hooks (docs/loop.md, "Faults"): each makes one stage fail the way it can fail for real,
// so that the tests can show the message, the outputs kept and --resume.
//   FEAPREP_FAULT_TETGEN=N[@K]   N meshing attempts fail, from iteration K (default 1) on, as
//                                if TetGen had refused the surface; with
//                                FEAPREP_FAULT_TETGEN_NAMES as well, as if it had named faces
//                                0 and 1 as crossing
//   FEAPREP_FAULT_SOLVE=K        iteration K's stiffness matrix is indefinite
//   FEAPREP_FAULT_ESTIMATE_NAN=K iteration K's error estimate comes out NaN
//   FEAPREP_FAULT_WRITE=N        the N-th file write fails as on a full disk (atomic_file.h)
struct LoopFaults {
  long left = 0, from = 1;
  int solve_at = 0, estimate_nan_at = 0;
  LoopFaults() {
    if (const char* f = std::getenv("FEAPREP_FAULT_TETGEN")) {
      left = std::atol(f);
      if (const char* at = std::strchr(f, '@')) from = std::atol(at + 1);
    }
    if (const char* f = std::getenv("FEAPREP_FAULT_SOLVE")) solve_at = std::atoi(f);
    if (const char* f = std::getenv("FEAPREP_FAULT_ESTIMATE_NAN")) estimate_nan_at = std::atoi(f);
  }
};

// Removes the temporaries (".NAME.tmpPID.EXT", common/atomic_file.h) that a killed run left in
// its output folder: they were never complete.
void remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp") != std::string::npos) fs::remove(e.path(), ec);
  }
}

// Simplifies the original surface with `radii` and meshes the result under the size map
// (`sizes`; empty: the study's [mesh] size). When TetGen refuses the surface, shrinks the radii
// around the faces it names (everywhere when it names none) and tries again, at most
// o.tetgen_retries times; then throws Error naming the iteration. Fills rec's simplify and
// mesh fields.
Shape simplify_and_mesh(const Study& st, const LoopOptions& o, const Part& part, kernels::Backend* backend,
                        const std::vector<SizeSource>& sizes, std::vector<double> radii, double r_min, int k,
                        LoopFaults* faults, IterationRecord* rec, const Progress& progress) {
  const std::string it = "iteration " + std::to_string(k) + ": ";
  Shape out;
  for (int attempt = 0;; ++attempt) {
    auto t = Clock::now();
    RunGuard::stage(it + "simplify");
    progress(it + "simplifying " + std::to_string(part.soup.faces.size()) + " faces", true);
    out.surface = copy_of(*part.tagged);
    SimplifyOptions so;
    so.volume_tol = o.volume_tol;
    so.threads = st.solver.threads;
    const SimplifySummary ss = simplify(out.surface.get(), radii, so, backend);
    rec->t_simplify += since(t);
    rec->faces = ss.faces_out;
    rec->volume_change = ss.volume_in != 0 ? ss.volume_change / ss.volume_in : 0;
    rec->max_zone_use = ss.max_zone_use;
    progress(it + "simplified " + std::to_string(ss.faces_in) + " -> " + std::to_string(ss.faces_out) +
                 " faces, volume change " + fmt("%+.3f%%", 100 * rec->volume_change) + " (" + fmt("%.1f s", since(t)) +
                 ")",
             false);
    t = Clock::now();
    RunGuard::stage(it + "mesh (TetGen)");
    progress(it + "meshing with TetGen", true);
    fea::TriSurface tri = to_tri_surface(*out.surface, st.surface);
    fea::MeshOptions mo = st.mesh;
    if (!sizes.empty()) {
      // the size map, given at the new surface's points; TetGen interpolates it inside
      mo.max_volume = 0;
      mo.point_size = sizes_from(sizes, tri.points);
    }
    try {
      if (faults->left > 0 && k >= faults->from) {
        --faults->left;
        throw Error("mesh", st.surface, "", -1, "TetGen failed (injected by FEAPREP_FAULT_TETGEN)");
      }
      out.mesh = fea::mesh_surface(tri, mo, nullptr);
      // TetGen interpolates the point sizes over its own first, coarse tets, so a small size
      // can spread far beyond where the map put it: the mesh is held to max_elements by
      // meshing again with larger sizes
      for (int again = 0; again < 3 && !mo.point_size.empty() && out.mesh.num_tets() > o.max_elements; ++again) {
        const double scale = 1.05 * std::cbrt(out.mesh.num_tets() / o.max_elements);
        for (double& h : mo.point_size) h *= scale;
        out.mesh = fea::mesh_surface(tri, mo, nullptr);
        rec->size_map_capped = true;
      }
      rec->t_mesh += since(t);
      out.radii = std::move(radii);
      out.tri = std::move(tri);
      return out;
    } catch (const Error& e) {
      rec->t_mesh += since(t);
      if (attempt >= o.tetgen_retries)
        throw Error("loop", st.surface, "", -1,
                    "TetGen refused the simplified surface " + std::to_string(attempt + 1) + " times, last: " +
                        e.reason() + " (the radii were shrunk each time; try a smaller [loop] zone)");
      ++rec->tetgen_retries;
      // (the tests' fault injection can make TetGen "name" faces 0 and 1)
      const std::vector<int> named =
          std::getenv("FEAPREP_FAULT_TETGEN_NAMES") ? std::vector<int>{0, 1} : fea::crossing_faces(tri);
      if (!named.empty() && named.size() <= 1000) {
        rec->tetgen_local_shrinks += shrink_near(named, tri, *out.surface, part, r_min, &radii);
        progress(it + "TetGen refused the simplified surface (" + e.reason() + "); shrinking the radii around " +
                     std::to_string(named.size()) + " faces it names",
                 false);
      } else {
        for (double& r : radii) r = std::max(r_min, 0.7 * r);
        progress(it + "TetGen refused the simplified surface (" + e.reason() + "); retrying with radii x 0.7", false);
      }
    }
  }
}

// The convergence test of adaptive.h, on one iteration's record.
bool is_converged(const IterationRecord& r, const LoopOptions& o) {
  return r.eta <= o.target_error && (r.max_radius_change <= o.radius_tol || r.shape_settled) &&
         (o.qoi == "none" || r.qoi_change <= o.qoi_tol);
}

// The first iteration's radii: [loop] zone everywhere, region_zones on their regions' vertices
// (the smallest wins).
std::vector<double> initial_radii(const Part& part, const LoopOptions& o, double r_min, double r_max) {
  std::vector<double> radii(part.soup.points.size(),
                            std::clamp(o.zone_relative ? o.zone * part.diag : o.zone, r_min, r_max));
  if (o.region_zones.empty()) return radii;
  const Surface* s = part.tagged.get();
  std::vector<double> region_radius(s->region_names.size(), 0);
  for (const auto& z : o.region_zones)
    for (size_t r = 0; r < s->region_names.size(); ++r)
      if (s->region_names[r] == z.region)
        region_radius[r] = std::clamp(z.relative ? z.radius * part.diag : z.radius, r_min, r_max);
  for (auto f : s->mesh.faces()) {
    const double rr = region_radius[s->mesh.property(s->region, f)];
    if (rr > 0)
      for (auto v : s->mesh.fv_range(f)) {
        double& r = radii[s->mesh.property(s->original_vertex, v)];
        r = std::min(r, rr);
      }
  }
  return radii;
}

}  // namespace

LoopSummary run_loop(const Study& st, const LoopOptions& o, const Progress& progress) {
  const auto t0 = Clock::now();
  if (!(o.target_error > 0 && o.target_error < 1)) throw Error("loop", st.path, "", -1, "target_error must be in (0, 1)");
  if (o.max_iterations < 1) throw Error("loop", st.path, "", -1, "max_iterations must be >= 1");
  if (!(o.kappa > 0)) throw Error("loop", st.path, "", -1, "kappa must be > 0");
  if (!(o.safety > 0 && o.safety <= 1)) throw Error("loop", st.path, "", -1, "safety must be in (0, 1]");
  if (!(o.radius_growth >= 1)) throw Error("loop", st.path, "", -1, "radius_growth must be >= 1");
  Part part;
  part.soup = read_soup(st.surface);
  const ValidationReport rep = validate_soup(part.soup, st.surface);
  if (!rep.closed()) throw Error("loop", st.surface, "", -1, "the surface is open: the loop needs a closed solid");
  part.diag = rep.bbox_diagonal;
  const double r_min = o.r_min > 0 ? o.r_min : 5e-4 * part.diag;
  const double r_max = o.r_max > 0 ? o.r_max : 0.05 * part.diag;
  if (!(r_min <= r_max)) throw Error("loop", st.path, "", -1, "r_min must not exceed r_max");
  // the edges, each once, in order (sorted and made unique: a std::set of them took 2.7-3.5 s on
  // the 1.76-million-face part, this 0.19 s)
  for (const auto& f : part.soup.faces)
    for (int k = 0; k < 3; ++k) part.edges.push_back(std::minmax(f[k], f[(k + 1) % 3]));
  sort_by_key_then(&part.edges, static_cast<long>(part.soup.points.size()),
                   [](const std::pair<int, int>& e) { return static_cast<long>(e.first); },
                   [](const std::pair<int, int>& a, const std::pair<int, int>& b) { return a.second < b.second; });
  part.edges.erase(std::unique(part.edges.begin(), part.edges.end()), part.edges.end());
  if (o.curvature_cap) part.curvature = smooth_curvature(part.soup.points, part.soup.faces);
  part.tagged = tagged_original(st, part);
  part.units = "length " + st.length_unit + ", force " + st.force_unit + ", stress " + st.force_unit + "/" +
               st.length_unit + "^2";
  kernels::BackendRequest request = o.backend;
  request.threads = st.solver.threads;
  std::string notice;
  auto backend = kernels::make_backend(request, &notice);
  if (!notice.empty()) std::cerr << "feaprep: " << notice << "\n";
  RadiusFitOptions fit = o.fit;
  fit.r_min = r_min;
  fit.r_max = r_max;
  const RadiusUpdateOptions uo{o.radius_tol, o.radius_growth};

  // the state: fresh, or the last complete iteration of an earlier run
  LoopSummary sum;
  LoopState state;
  state.fingerprint = fingerprint_files({st.path, st.surface});
  fs::create_directories(o.out_dir);
  if (o.resume) {
    sum.iterations = read_loop_records(o.out_dir + "/report.json");
    if (sum.iterations.empty()) throw Error("resume", o.out_dir + "/report.json", "", -1, "lists no complete iteration");
    const int done = sum.iterations.back().iteration;
    const std::string sp = o.out_dir + "/" + iteration_file(done, "state.bin");
    const LoopState saved = load_state(sp);
    if (saved.fingerprint != state.fingerprint)
      throw Error("resume", st.path, "", -1,
                  "the study or its surface changed since the run in " + o.out_dir + "; run without --resume");
    if (saved.iterations_done != done || saved.radii.size() != part.soup.points.size())
      throw Error("resume", sp, "", -1, "does not match report.json or the surface");
    state = saved;
    sum.resumed_from = done;
    progress("resuming after iteration " + std::to_string(done) + " of the run in " + o.out_dir, false);
  } else {
    state.radii = initial_radii(part, o, r_min, r_max);
  }

  remove_stale_temporaries(o.out_dir);
  LoopFaults faults;
  const bool finished = o.resume && is_converged(sum.iterations.back(), o);  // nothing left to do
  // a stage that fails names its iteration and what stays on disk
  int current = 0;
  auto kept = [&]() {
    const int done = current - 1;
    return "; iteration " + std::to_string(current) + " did not complete" +
           (done >= 1 ? (done == 1 ? ", iteration 1 is" : ", iterations 1-" + std::to_string(done) + " are") +
                            std::string(" complete in ") + o.out_dir + " (feaprep run --resume continues from there)"
                      : std::string());
  };
  try {
  for (int k = state.iterations_done + 1; !finished && k <= o.max_iterations; ++k) {
    current = k;
    const auto ti = Clock::now();
    const std::string it = "iteration " + std::to_string(k) + ": ";
    IterationRecord rec;
    rec.iteration = k;
    auto [lo_it, hi_it] = std::minmax_element(state.radii.begin(), state.radii.end());
    rec.radius_min = *lo_it;
    rec.radius_max = *hi_it;

    Shape shape = simplify_and_mesh(st, o, part, backend.get(), state.sizes, state.radii, r_min, k, &faults, &rec,
                                    progress);
    const Surface& simplified = *shape.surface;
    const fea::TetMesh& mesh = shape.mesh;
    const std::vector<double>& used = shape.radii;
    rec.tets = mesh.num_tets();
    progress(it + "meshed " + std::to_string(mesh.num_tets()) + " tets (" + fmt("%.1f s", rec.t_mesh) + ")", false);

    auto t = Clock::now();
    RunGuard::stage(it + "solve");
    progress(it + "solving", true);
    fea::SolveSummary ssum;
    fea::SolveOptions so = st.solver;
    so.fault_indefinite = faults.solve_at == k;
    const fea::Solution sol = fea::solve(mesh, st.model, so, &ssum);
    rec.t_solve = since(t);
    rec.dofs = ssum.dofs;
    rec.max_von_mises = ssum.max_von_mises;
    rec.compliance = 2 * ssum.strain_energy;
    rec.max_von_mises_off_supports = max_von_mises_off_supports(mesh, st.model, sol);
    if (o.qoi != "none") {
      rec.qoi = o.qoi == "compliance"      ? rec.compliance
                : o.qoi == "max_von_mises" ? rec.max_von_mises
                : o.qoi == "displacement"  ? displacement_at(mesh, sol, o.qoi_point)
                                           : rec.max_von_mises_off_supports;
      rec.qoi_change = sum.iterations.empty() ? 1.0
                                              : std::abs(rec.qoi - sum.iterations.back().qoi) / std::max(std::abs(rec.qoi), 1e-300);
    }
    progress(it + "solved " + std::to_string(ssum.dofs) + " DOFs (" + fmt("%.1f s", rec.t_solve) + ")", false);
    t = Clock::now();
    RunGuard::stage(it + "estimate");
    progress(it + "estimating the error", true);
    fea::EstimateOptions eo = st.estimator;
    eo.target_error = o.safety * o.target_error;
    fea::EstimateSummary es;
    fea::Estimate est = fea::estimate_error(mesh, st.model.material, sol, eo, &es);
    if (faults.estimate_nan_at == k) est.eta = std::nan("");
    // a NaN here would become NaN radii and a loop that never ends: stop with the stage named
    bool finite = std::isfinite(est.eta) && std::isfinite(es.predicted_elements);
    for (double h : est.target_size) finite = finite && std::isfinite(h);
    if (!finite)
      throw Error("estimate", st.path, "", -1,
                  "the error estimate is not finite (eta = " + fmt("%g", est.eta) +
                      "): the solution holds NaN or Inf values, or the size map does");
    rec.t_estimate = since(t);
    rec.eta = est.eta;
    // bounded refinement: an ambitious target would ask for a mesh too large to solve at once
    double size_scale = 1;
    // and a bounded mesh: at most max_elements (an impossible target would otherwise grow
    // the mesh by max_growth each iteration until the machine runs out of memory)
    const double allowed = std::min(o.max_growth * static_cast<double>(mesh.num_tets()), o.max_elements);
    if (es.predicted_elements > allowed) {
      size_scale = std::cbrt(es.predicted_elements / allowed);
      rec.size_map_capped = true;
    }
    char line[256];
    std::snprintf(line, sizeof line, "%seta %.4f (target %.4g); size map %.3g..%.3g, ~%.0f elements (%.1f s)",
                  it.c_str(), est.eta, o.target_error, es.size_min * size_scale, es.size_max * size_scale,
                  es.predicted_elements / std::pow(size_scale, 3), rec.t_estimate);
    progress(line, false);

    {
      const fea::TriSurface& tri = shape.tri;
      const std::vector<double> dv = local_volume_change(part.soup.points, part.soup.faces, tri.points, tri.faces);
      RunGuard::stage(it + "write");
      write_surface_vtp(simplified, used, o.out_dir + "/" + iteration_file(k, "surface.vtp"), {}, {{"volume_change", &dv}});
    }
    write_radii(used, o.out_dir + "/" + iteration_file(k, "radii.txt"));
    write_volume_vtu(mesh, &sol, &est, part.units, o.out_dir + "/" + iteration_file(k, "volume.vtu"));

    // the next size map. Above the target: this mesh's map; if eta went back up after going
    // down, the finer of this map and the last (damping the back and forth of the mesh
    // size). At or below the target (but not below half of it, a mesh finer than needed): the
    // map this mesh was made with is kept, so that the mesh density and the radii targets
    // stop moving and the radii settle.
    const size_t n_done = sum.iterations.size();
    if (n_done >= 2) {
      const double e2 = sum.iterations[n_done - 2].eta, e1 = sum.iterations[n_done - 1].eta;
      rec.eta_oscillation = e1 < e2 && rec.eta > 1.05 * e1 && rec.eta > o.target_error;
    }
    std::vector<SizeSource> next_sizes;
    if (rec.eta <= o.target_error && rec.eta >= 0.5 * o.target_error && !state.sizes.empty()) {
      next_sizes = state.sizes;
      rec.size_map_kept = true;
    } else {
      next_sizes.push_back(boundary_sizes(mesh, est.target_size, size_scale));
      if (rec.eta_oscillation && !state.sizes.empty()) next_sizes.push_back(state.sizes.front());
    }

    // the next radii: fitted to kappa h, then applied with the dead band and holds
    t = Clock::now();
    progress(it + "fitting the radii", true);
    const std::vector<double> target =
        target_radii(sizes_from(next_sizes, part.soup.points), part.curvature, o.kappa, r_min, r_max);
    // with the size map kept the targets no longer move, and nothing is left to damp: the fit
    // goes straight to them
    RadiusFitOptions fo = fit;
    if (rec.size_map_kept) fo.damping = 0;
    const std::vector<double> fitted = fit_radii(target, used, part.edges, fo, &rec.fit);
    write_surface_vtp(*part.tagged, used, o.out_dir + "/" + iteration_file(k, "zones.vtp"),
                      {{"target_radius", &target}, {"fitted_radius", &fitted}});
    RadiusUpdateSummary us;
    std::vector<double> next = update_radii(used, fitted, uo, &state.update, &us);
    rec.max_radius_change = us.max_change;
    rec.max_radius_proposed = us.max_proposed;
    rec.radii_grown = us.grown;
    rec.radii_shrunk = us.shrunk;
    rec.radii_reversed = us.reversed;
    rec.radii_held = us.held;
    rec.t_fit = since(t);
    if (rec.eta <= o.target_error && rec.size_map_kept && us.max_change > o.radius_tol) {
      // the radii still move: do they still move the shape? If the next radii give the same
      // simplified surface, the next iteration (same surface, same size map) would repeat
      // this one exactly.
      const auto tc = Clock::now();
      auto ns = copy_of(*part.tagged);
      SimplifyOptions so;
      so.volume_tol = o.volume_tol;
      so.threads = st.solver.threads;
      simplify(ns.get(), next, so, backend.get());
      rec.shape_settled = signature(*ns) == signature(simplified);
      rec.t_simplify += since(tc);
    }
    progress(it + "radii: " + std::to_string(us.shrunk) + " shrink, " + std::to_string(us.grown) + " grow, " +
                 std::to_string(us.held) + " held; largest change " + fmt("%.3f", us.max_change) + " (" +
                 fmt("%.1f s", rec.t_fit) + ")",
             false);
    rec.t_total = since(ti);
    sum.iterations.push_back(rec);
    const bool done = is_converged(rec, o);
    if (done) {
      sum.converged = true;
      sum.reason = "converged at iteration " + std::to_string(k) + ": eta " + fmt("%.4f", rec.eta) + " <= target " +
                   fmt("%.4g", o.target_error) + " and " +
                   (rec.max_radius_change <= o.radius_tol
                        ? "largest radius change " + fmt("%.3f", rec.max_radius_change) + " <= " + fmt("%.3g", o.radius_tol)
                        : "the radii still move (largest change " + fmt("%.3f", rec.max_radius_change) +
                              ") but no longer change the simplified surface") +
                   (o.qoi != "none" ? ", and " + o.qoi + " changed by " + fmt("%.4f", rec.qoi_change) + " <= " +
                                          fmt("%.3g", o.qoi_tol)
                                    : std::string());
    } else if (k == o.max_iterations) {
      sum.reason = "iteration limit (" + std::to_string(k) + ") reached with eta " + fmt("%.4f", rec.eta) +
                   " (target " + fmt("%.4g", o.target_error) + ") and largest radius change " +
                   fmt("%.3f", rec.max_radius_change) + " (tolerance " + fmt("%.3g", o.radius_tol) + ")" +
                   (o.qoi != "none" ? "; " + o.qoi + " changed by " + fmt("%.4f", rec.qoi_change) : std::string());
    }
    // the state first, then the report that names this iteration as complete
    state.iterations_done = k;
    state.radii = std::move(next);
    state.sizes = std::move(next_sizes);
    save_state(o.out_dir + "/" + iteration_file(k, "state.bin"), state);
    sum.seconds = since(t0);
    write_loop_outputs(o.out_dir, st, o, sum);
    if (done) break;
  }
  } catch (const Error& e) {
    throw Error(e.stage(), e.file(), e.element(), e.index(), "iteration " + std::to_string(current) + ": " + e.reason() + kept());
  } catch (const std::bad_alloc&) {
    throw Error("loop", st.path, "", -1, "iteration " + std::to_string(current) + ": out of memory" + kept());
  }
  if (!sum.converged && sum.reason.empty()) {
    // resumed from a run that had already stopped
    const IterationRecord& r = sum.iterations.back();
    sum.converged = is_converged(r, o);
    sum.reason = (sum.converged ? "already converged at iteration " : "no iterations left after iteration ") +
                 std::to_string(r.iteration) + " (eta " + fmt("%.4f", r.eta) + ")";
  }

  if (o.reference) {
    sum.reference = analyse_reference(st, *part.tagged, state.sizes, sum.iterations.back(),
                                      o.target_error, part.units, o.out_dir + "/reference_volume.vtu", progress);
    sum.seconds = since(t0);
    write_loop_outputs(o.out_dir, st, o, sum);
  }
  return sum;
}

}  // namespace feaprep
