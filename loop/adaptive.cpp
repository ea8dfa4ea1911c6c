// adaptive.cpp: the loop of adaptive.h.
#include "loop/adaptive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "kernels/backend.h"
#include "loop/part_surface.h"
#include "loop/size_to_radii.h"
#include "loop/vtk_out.h"
#include "simplify/mesh_io.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"

namespace feaprep {

namespace {

namespace fs = std::filesystem;

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void write_text(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw Error("write", path, "", -1, "write failed");
  });
}

std::string iter_name(int k, const char* what) {
  char b[64];
  std::snprintf(b, sizeof b, "iter_%03d_%s", k, what);
  return b;
}

void write_outputs(const std::string& dir, const Study& st, const LoopOptions& o, const LoopSummary& sum) {
  std::string csv =
      "iteration,faces,tets,dofs,eta,max_von_mises,compliance,volume_change,max_zone_use,max_radius_change,"
      "radius_min,radius_max,tetgen_retries,t_simplify,t_mesh,t_solve,t_estimate,t_fit,t_total\n";
  nlohmann::json iters = nlohmann::json::array();
  std::string pvd_s, pvd_v;
  for (const IterationRecord& r : sum.iterations) {
    char line[512];
    std::snprintf(line, sizeof line, "%d,%ld,%ld,%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                  r.iteration, r.faces, r.tets, r.dofs, r.eta, r.max_von_mises, r.compliance, r.volume_change,
                  r.max_zone_use, r.max_radius_change, r.radius_min, r.radius_max, r.tetgen_retries, r.t_simplify,
                  r.t_mesh, r.t_solve, r.t_estimate, r.t_fit, r.t_total);
    csv += line;
    iters.push_back({{"iteration", r.iteration}, {"faces", r.faces}, {"tets", r.tets}, {"dofs", r.dofs},
                     {"eta", r.eta}, {"max_von_mises", r.max_von_mises}, {"compliance", r.compliance},
                     {"volume_change", r.volume_change}, {"max_zone_use", r.max_zone_use},
                     {"max_radius_change", r.max_radius_change}, {"radius_min", r.radius_min},
                     {"radius_max", r.radius_max}, {"tetgen_retries", r.tetgen_retries},
                     {"fit", {{"iterations", r.fit.iterations}, {"initial_cost", r.fit.initial_cost},
                              {"final_cost", r.fit.final_cost}, {"seconds", r.fit.seconds}}},
                     {"time", {{"simplify", r.t_simplify}, {"mesh", r.t_mesh}, {"solve", r.t_solve},
                               {"estimate", r.t_estimate}, {"fit", r.t_fit}, {"total", r.t_total}}},
                     {"surface", iter_name(r.iteration, "surface.vtp")},
                     {"volume", iter_name(r.iteration, "volume.vtu")}});
    pvd_s += "    <DataSet timestep=\"" + std::to_string(r.iteration) + "\" file=\"" + iter_name(r.iteration, "surface.vtp") + "\"/>\n";
    pvd_v += "    <DataSet timestep=\"" + std::to_string(r.iteration) + "\" file=\"" + iter_name(r.iteration, "volume.vtu") + "\"/>\n";
  }
  auto pvd = [](const std::string& sets) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n" + sets +
           "  </Collection>\n</VTKFile>\n";
  };
  write_text(dir + "/convergence.csv", csv);
  write_text(dir + "/surface.pvd", pvd(pvd_s));
  write_text(dir + "/volume.pvd", pvd(pvd_v));
  const nlohmann::json report = {{"study", st.path},
                                 {"surface", st.surface},
                                 {"target_error", o.target_error},
                                 {"kappa", o.kappa},
                                 {"max_iterations", o.max_iterations},
                                 {"radius_tol", o.radius_tol},
                                 {"volume_tol", o.volume_tol},
                                 {"converged", sum.converged},
                                 {"reason", sum.reason},
                                 {"seconds", sum.seconds},
                                 {"iterations", iters}};
  write_text(dir + "/report.json", report.dump(2) + "\n");
}

}  // namespace

LoopSummary run_loop(const Study& st, const LoopOptions& o, const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(o.target_error > 0 && o.target_error < 1)) throw Error("loop", st.path, "", -1, "target_error must be in (0, 1)");
  if (o.max_iterations < 1) throw Error("loop", st.path, "", -1, "max_iterations must be >= 1");
  if (!(o.kappa > 0)) throw Error("loop", st.path, "", -1, "kappa must be > 0");
  TriangleSoup soup = read_soup(st.surface);
  const ValidationReport rep = validate_soup(soup, st.surface);
  if (!rep.closed())
    throw Error("loop", st.surface, "", -1, "the surface is open: the loop needs a closed solid");
  const double diag = rep.bbox_diagonal;
  const double r_min = o.r_min > 0 ? o.r_min : 5e-4 * diag, r_max = o.r_max > 0 ? o.r_max : 0.05 * diag;
  std::vector<double> radii(soup.points.size(), std::clamp(o.zone_relative ? o.zone * diag : o.zone, r_min, r_max));
  std::set<std::pair<int, int>> edge_set;
  for (const auto& f : soup.faces)
    for (int k = 0; k < 3; ++k) edge_set.insert(std::minmax(f[k], f[(k + 1) % 3]));
  const std::vector<std::pair<int, int>> edges(edge_set.begin(), edge_set.end());
  fs::create_directories(o.out_dir);
  const std::string units = "length " + st.length_unit + ", force " + st.force_unit + ", stress " + st.force_unit + "/" +
                            st.length_unit + "^2";
  auto backend = kernels::make_cpu_backend(st.solver.threads);
  RadiusFitOptions fit = o.fit;
  fit.r_min = r_min;
  fit.r_max = r_max;

  LoopSummary sum;
  fea::TetMesh prev_mesh;
  std::vector<double> prev_size;
  for (int k = 1; k <= o.max_iterations; ++k) {
    const auto ti = std::chrono::steady_clock::now();
    IterationRecord rec;
    rec.iteration = k;
    auto [rmin_it, rmax_it] = std::minmax_element(radii.begin(), radii.end());
    rec.radius_min = *rmin_it;
    rec.radius_max = *rmax_it;

    // simplify the original surface, then mesh it; if TetGen refuses, shrink the radii
    std::unique_ptr<Surface> sp;
    fea::TetMesh mesh;
    std::vector<double> used = radii;
    for (int attempt = 0;; ++attempt) {
      auto t = std::chrono::steady_clock::now();
      sp = std::make_unique<Surface>();
      Surface& s = *sp;
      build_surface(soup, &s);
      if (!st.regions.empty()) tag_regions(&s, st.regions, diag);
      SimplifyOptions so;
      so.volume_tol = o.volume_tol;
      so.threads = st.solver.threads;
      const SimplifySummary ss = simplify(&s, used, so, backend.get());
      rec.t_simplify += since(t);
      rec.faces = ss.faces_out;
      rec.volume_change = ss.volume_in != 0 ? ss.volume_change / ss.volume_in : 0;
      rec.max_zone_use = ss.max_zone_use;
      progress("iteration " + std::to_string(k) + ": simplified " + std::to_string(ss.faces_in) + " -> " +
               std::to_string(ss.faces_out) + " faces");
      t = std::chrono::steady_clock::now();
      fea::TriSurface tri = to_tri_surface(s, st.surface);
      fea::MeshOptions mo = st.mesh;
      if (k > 1) {
        // sizes at the new surface's points, from the previous mesh's size map (nearest
        // boundary node); TetGen interpolates them inside. (The previous mesh itself as a
        // background mesh does not cover the new surface where it moved outward, and TetGen
        // leaves such places without a size.)
        mo.max_volume = 0;
        mo.point_size = sizes_at(tri.points, prev_mesh, prev_size);
      }
      try {
        mesh = fea::mesh_surface(tri, mo, nullptr);
        rec.t_mesh += since(t);
        break;
      } catch (const Error& e) {
        rec.t_mesh += since(t);
        if (attempt >= o.tetgen_retries) throw;
        ++rec.tetgen_retries;
        progress("iteration " + std::to_string(k) + ": TetGen refused the simplified surface (" + e.reason() +
                 "); retrying with radii x 0.7");
        for (double& r : used) r = std::max(r_min, 0.7 * r);
      }
    }
    rec.tets = mesh.num_tets();
    progress("iteration " + std::to_string(k) + ": meshed " + std::to_string(mesh.num_tets()) + " tets");

    auto t = std::chrono::steady_clock::now();
    fea::SolveSummary ssum;
    const fea::Solution sol = fea::solve(mesh, st.model, st.solver, &ssum);
    rec.t_solve = since(t);
    rec.dofs = ssum.dofs;
    rec.max_von_mises = ssum.max_von_mises;
    rec.compliance = 2 * ssum.strain_energy;
    t = std::chrono::steady_clock::now();
    fea::EstimateOptions eo = st.estimator;
    eo.target_error = o.target_error;
    fea::EstimateSummary es;
    const fea::Estimate est = fea::estimate_error(mesh, st.model.material, sol, eo, &es);
    rec.t_estimate = since(t);
    rec.eta = est.eta;
    // bounded refinement: an ambitious target would ask for a mesh too large to solve
    double size_scale = 1;
    if (es.predicted_elements > o.max_growth * mesh.num_tets())
      size_scale = std::cbrt(es.predicted_elements / (o.max_growth * mesh.num_tets()));
    char line[256];
    std::snprintf(line, sizeof line, "iteration %d: solved %ld dofs, eta %.4f; size map %.3g..%.3g (median %.3g), ~%.0f elements",
                  k, ssum.dofs, est.eta, es.size_min, es.size_max, es.size_median, es.predicted_elements);
    progress(line);

    write_surface_vtp(*sp, used, o.out_dir + "/" + iter_name(k, "surface.vtp"));
    write_volume_vtu(mesh, &sol, &est, units, o.out_dir + "/" + iter_name(k, "volume.vtu"));

    // the next radii
    t = std::chrono::steady_clock::now();
    std::vector<double> scaled = est.target_size;
    for (double& h : scaled) h *= size_scale;
    const std::vector<double> target = target_radii(soup.points, mesh, scaled, o.kappa, r_min, r_max);
    const std::vector<double> next = fit_radii(target, used, edges, fit, &rec.fit);
    rec.t_fit = since(t);
    for (size_t i = 0; i < next.size(); ++i)
      rec.max_radius_change = std::max(rec.max_radius_change, std::abs(next[i] - used[i]) / used[i]);
    rec.t_total = since(ti);
    sum.iterations.push_back(rec);
    const bool done = rec.eta <= o.target_error && rec.max_radius_change <= o.radius_tol;
    if (done) {
      sum.converged = true;
      sum.reason = "eta " + std::to_string(rec.eta) + " <= target and largest radius change " +
                   std::to_string(rec.max_radius_change) + " <= " + std::to_string(o.radius_tol);
    } else if (k == o.max_iterations) {
      sum.reason = "iteration limit (" + std::to_string(k) + ") reached with eta " + std::to_string(rec.eta) +
                   " (target " + std::to_string(o.target_error) + ") and largest radius change " +
                   std::to_string(rec.max_radius_change);
    }
    sum.seconds = since(t0);
    write_outputs(o.out_dir, st, o, sum);
    if (done) break;
    radii = next;
    prev_mesh = std::move(mesh);
    prev_size = est.target_size;
    for (double& h : prev_size) h *= size_scale;
  }
  return sum;
}

}  // namespace feaprep
