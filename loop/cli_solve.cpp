// cli_solve.cpp: `feaprep solve STUDY.toml`: read the study, mesh its part with TetGen, solve
// the linear-elastic problem, write the results (.vtu).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "fea/ccx_deck.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "loop/cli.h"
#include "loop/run_guard.h"
#include "loop/part_surface.h"
#include "loop/study.h"
#include "loop/vtk_out.h"

namespace feaprep {

namespace {

struct SolveArgs {
  std::string study, out, inp, method, surface;
  std::string target_error;
  int threads = -1;
  bool estimate = false, json = false, quiet = false, verbose = false;
  std::string max_time, max_memory;  // "" = no limit
};

// Effectivity index when the exact strain energy U is known: for load-driven problems Galerkin
// orthogonality gives ||u - u_h||^2 = 2 U - 2 U_h.
double effectivity(const Study& st, const fea::SolveSummary& s, const fea::EstimateSummary& es) {
  const double true2 = 2 * st.exact_strain_energy - 2 * s.strain_energy;
  return st.exact_strain_energy > 0 && true2 > 0 ? es.error_norm / std::sqrt(true2) : 0;
}

nlohmann::json to_json(const Study& st, const std::string& out, const fea::MeshSummary& ms,
                       const fea::SolveSummary& s, const fea::Solution& sol, const fea::EstimateSummary* es) {
  nlohmann::json reactions = nlohmann::json::array();
  for (const auto& r : sol.reactions) reactions.push_back({{"region", r.region}, {"force", r.force}});
  nlohmann::json estimate = nullptr;
  if (es) {
    estimate = {{"eta", es->eta}, {"error_norm", es->error_norm}, {"energy_norm", es->energy_norm},
                {"target_error", st.estimator.target_error},
                {"size", {{"min", es->size_min}, {"median", es->size_median}, {"max", es->size_max}}},
                {"predicted_elements", es->predicted_elements}, {"seconds", es->seconds}};
    if (const double theta = effectivity(st, s, *es); theta > 0) estimate["effectivity"] = theta;
  }
  return {{"study", st.path},
          {"estimate", estimate},
          {"surface", st.surface},
          {"output", out},
          {"units", {{"length", st.length_unit}, {"force", st.force_unit}}},
          {"mesh", {{"order", s.order}, {"nodes", ms.nodes}, {"tets", ms.tets}, {"switches", ms.switches},
                    {"seconds", ms.seconds}}},
          {"dofs", s.dofs},
          {"constrained_dofs", s.constrained_dofs},
          {"solver", s.linear.method},
          {"iterations", s.linear.iterations},
          {"residual", s.linear.residual},
          {"max_displacement", s.max_displacement},
          {"max_von_mises", s.max_von_mises},
          {"strain_energy", s.strain_energy},
          {"applied_force", s.applied_total},
          {"reactions", reactions},
          {"balance", s.balance},
          {"time", {{"mesh", ms.seconds}, {"assemble", s.t_assemble}, {"solve", s.t_solve},
                    {"recover", s.t_recover}, {"total", ms.seconds + s.t_total}}}};
}

int run(const SolveArgs& a) {
  Study st = read_study(a.study);
  if (!a.surface.empty()) st.surface = a.surface;  // then the reader names a missing file
  else require_surface(st);
  std::string out = a.out.empty() ? st.output : a.out;
  if (out.empty()) out = (std::filesystem::path(a.study).replace_extension(".vtu")).string();
  if (std::filesystem::path(out).extension() != ".vtu")
    throw Error("solve", out, "", -1, "the output must be a .vtu file");
  check_output_folder("solve", out);
  if (a.threads >= 0) st.solver.threads = a.threads;
  if (!a.method.empty() && !fea::parse_method(a.method, &st.solver.linear.method))
    throw Error("solve", "", "", -1, "invalid option: --method must be auto, direct or iterative");
  st.mesh.verbose = a.verbose;
  if (a.estimate) st.estimate = true;
  if (!a.target_error.empty()) {
    bool rel = false;
    st.estimator.target_error = parse_amount("--target-error", a.target_error, &rel);
    st.estimate = true;
    std::string why;
    if (!st.estimator.is_valid(&why)) throw Error("solve", "", "", -1, "invalid option: --target-error: " + why);
  }

  RunLimits limits;
  if (!a.max_time.empty()) limits.max_seconds = parse_duration("--max-time", a.max_time);
  if (!a.max_memory.empty()) limits.max_bytes = parse_bytes("--max-memory", a.max_memory);
  limits.after_stop = "nothing was written";
  const RunGuard guard("solve", limits);
  RunGuard::stage("reading " + st.surface);
  const fea::TriSurface surface = read_part_surface(st.surface, st.regions);
  fea::MeshSummary ms;
  RunGuard::stage("mesh (TetGen)");
  const fea::TetMesh mesh = fea::mesh_surface(surface, st.mesh, &ms);
  if (!a.inp.empty()) fea::write_ccx_deck(mesh, st.model, a.inp);
  fea::SolveSummary s;
  RunGuard::stage("solve");
  const fea::Solution sol = fea::solve(mesh, st.model, st.solver, &s);
  const std::string units = "length " + st.length_unit + ", force " + st.force_unit + ", stress " + st.force_unit +
                            "/" + st.length_unit + "^2";
  fea::Estimate est;
  fea::EstimateSummary es;
  RunGuard::stage("estimate");
  if (st.estimate) est = fea::estimate_error(mesh, st.model.material, sol, st.estimator, &es);
  RunGuard::stage("write " + out);
  write_volume_vtu(mesh, &sol, st.estimate ? &est : nullptr, units, out);

  if (a.json) {
    std::cout << to_json(st, out, ms, s, sol, st.estimate ? &es : nullptr).dump() << "\n";
  } else if (!a.quiet) {
    const char* L = st.length_unit.c_str();
    const char* F = st.force_unit.c_str();
    std::printf("study     %s\nsurface   %s\n", st.path.c_str(), st.surface.c_str());
    std::printf("mesh      %ld nodes, %ld %s tets (tetgen -%s, %.2f s)\n", ms.nodes, ms.tets,
                s.order == 2 ? "10-node" : "4-node", ms.switches.c_str(), ms.seconds);
    std::printf("system    %ld dofs, %ld constrained, %s", s.dofs, s.constrained_dofs, s.linear.method.c_str());
    if (s.linear.method == "pcg") std::printf(" (%d iterations)", s.linear.iterations);
    std::printf(", residual %.1e\n", s.linear.residual);
    if (s.linear.method == "cholmod")
      std::printf("cholmod   analyze %.2f s, factor %.2f s, %.3g entries in L\n", s.linear.seconds_analyze,
                  s.linear.seconds_factor, s.linear.factor_nonzeros);
    std::printf("result    max |u| %.6g %s, max von Mises %.6g %s/%s^2, strain energy %.6g %s %s\n", s.max_displacement,
                L, s.max_von_mises, F, L, s.strain_energy, F, L);
    std::printf("loads     total (%.6g, %.6g, %.6g) %s\n", s.applied_total[0], s.applied_total[1], s.applied_total[2], F);
    for (const auto& r : sol.reactions)
      std::printf("reaction  %s: (%.6g, %.6g, %.6g) %s\n", r.region.c_str(), r.force[0], r.force[1], r.force[2], F);
    std::printf("balance   %.1e (|loads + reactions| / |loads|)\n", s.balance);
    if (st.estimate) {
      std::printf("error     eta %.4g (target %.4g), ||e|| %.6g, ||u|| %.6g", es.eta, st.estimator.target_error,
                  es.error_norm, es.energy_norm);
      if (const double theta = effectivity(st, s, es); theta > 0) std::printf(", effectivity %.3f", theta);
      std::printf("\nsizes     target size %.4g to %.4g %s (median %.4g), about %.0f elements predicted\n", es.size_min,
                  es.size_max, L, es.size_median, es.predicted_elements);
    }
    std::printf("time      mesh %.2f s, assemble %.2f s, solve %.2f s, recover %.2f s\n", ms.seconds, s.t_assemble,
                s.t_solve, s.t_recover);
    std::printf("output    %s\n", out.c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> add_solve_command(CLI::App& app) {
  auto a = std::make_shared<SolveArgs>();
  CLI::App* c = app.add_subcommand(
      "solve",
      "Mesh the study's part with TetGen and solve the linear-elastic problem it describes\n"
      "(docs/study-file.md). Writes displacement, stress, von Mises, principal stresses and\n"
      "strain energy density as .vtu for ParaView.\n"
      "Example: feaprep solve examples/bracket/bracket.toml");
  c->add_option("STUDY", a->study, "study file (.toml)")->required();
  c->add_option("-o,--output", a->out, "result file (.vtu); default: [output] file, or STUDY.vtu");
  c->add_option("--surface", a->surface, "use this surface instead of the study's [model] surface");
  c->add_option("--write-inp", a->inp, "also write the model as a CalculiX input deck (.inp)");
  c->add_option("--method", a->method, "linear solver: auto, direct (CHOLMOD) or iterative (PCG)");
  c->add_option("--threads", a->threads, "threads for assembly and recovery (0: all; default: the study's)");
  c->add_flag("--estimate", a->estimate,
              "estimate the error (Zienkiewicz-Zhu) and write the size map (target_size) for the next mesh");
  c->add_option("--target-error", a->target_error,
                "relative energy-norm error the size map aims at, e.g. 5% or 0.05 (implies --estimate)");
  c->add_flag("--json", a->json, "print the summary as one JSON object on stdout");
  c->add_flag("--quiet", a->quiet, "print nothing on success");
  c->add_flag("--verbose", a->verbose, "let TetGen report its progress (on stderr)");
  c->add_option("--max-time", a->max_time, "stop (exit 4) after this wall time: seconds, or with s, m or h (90, 15m, 2h)")
      ->check(limit_check("--max-time", parse_duration));
  c->add_option("--max-memory", a->max_memory, "stop (exit 4) when the resident memory exceeds this: bytes, or with K, M, G (4G)")
      ->check(limit_check("--max-memory", parse_bytes));
  return [a] { return run(*a); };
}

}  // namespace feaprep
