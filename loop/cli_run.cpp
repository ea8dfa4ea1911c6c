// cli_run.cpp: `feaprep run STUDY.toml`: the adaptive loop (adaptive.h).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "common/error.h"
#include "loop/adaptive.h"
#include "loop/cli.h"
#include "loop/run_guard.h"
#include "loop/study.h"

namespace feaprep {

namespace {

struct RunArgs {
  std::string study, out;
  int max_iterations = 0;
  bool quiet = false, resume = false, reference = false;
  std::string max_time, max_memory;  // "" = no limit
  std::string backend = "cpu", precision = "auto";
  int device = -1;
};

int run(const RunArgs& a) {
  const Study st = read_study(a.study);
  require_surface(st);
  LoopOptions o;
  o.target_error = st.loop.target_error;
  o.max_iterations = a.max_iterations > 0 ? a.max_iterations : st.loop.max_iterations;
  o.zone = st.loop.zone;
  o.zone_relative = st.loop.zone_relative;
  o.kappa = st.loop.kappa;
  o.r_min = st.loop.r_min;
  o.r_max = st.loop.r_max;
  o.volume_tol = st.loop.volume_tol;
  o.radius_tol = st.loop.radius_tol;
  o.safety = st.loop.safety;
  o.max_elements = static_cast<double>(st.loop.max_elements);
  o.curvature_cap = st.loop.curvature_cap;
  o.region_zones = st.loop.region_zones;
  o.qoi = st.loop.qoi;
  o.qoi_tol = st.loop.qoi_tol;
  o.qoi_point = st.loop.qoi_point;
  o.radius_growth = st.loop.radius_growth;
  o.resume = a.resume;
  o.reference = a.reference;
  o.backend.kind = a.backend;
  o.backend.device = a.device;
  o.backend.precision = a.precision;
  o.fit.smoothness = st.loop.smoothness;
  o.fit.damping = st.loop.damping;
  o.fit.huber = st.loop.huber;
  namespace fs = std::filesystem;
  o.out_dir = !a.out.empty() ? a.out
              : !st.loop.out_dir.empty()
                  ? st.loop.out_dir
                  : (fs::path(a.study).parent_path() / (fs::path(a.study).stem().string() + "_run")).string();
  const bool tty = ::isatty(1);
  // on a terminal, a running stage shows one live line that its result then replaces;
  // otherwise only the results, one plain line each
  auto progress = [&](const std::string& line, bool live) {
    if (a.quiet || (live && !tty)) return;
    if (tty) std::printf("\r\033[K%s%s", line.c_str(), live ? " ..." : "\n");
    else std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  RunLimits limits;
  if (!a.max_time.empty()) limits.max_seconds = parse_duration("--max-time", a.max_time);
  if (!a.max_memory.empty()) limits.max_bytes = parse_bytes("--max-memory", a.max_memory);
  limits.after_stop = "complete iterations stay in " + o.out_dir + " (feaprep run --resume continues)";
  const RunGuard guard("run", limits);
  const LoopSummary sum = run_loop(st, o, progress);
  if (!a.quiet) {
    std::printf("iter   faces    tets     dofs     eta  max_vm       vm_off_supp  compliance  radius_change  time (s)\n");
    for (const auto& r : sum.iterations)
      std::printf("%4d  %6ld  %6ld  %7ld  %.4f  %-11.5g  %-11.5g  %-10.6g  %13.3f  %.1f\n", r.iteration, r.faces,
                  r.tets, r.dofs, r.eta, r.max_von_mises, r.max_von_mises_off_supports, r.compliance,
                  r.max_radius_change, r.t_total);
    if (sum.reference.done)
      std::printf("reference (original surface, %ld DOFs): compliance %.6g (simplified differs by %+.2f%%), "
                  "max von Mises %.5g (%+.2f%%), away from the supports %.5g (%+.2f%%)\n",
                  sum.reference.dofs, sum.reference.compliance, 100 * sum.reference.compliance_difference,
                  sum.reference.max_von_mises, 100 * sum.reference.max_von_mises_difference,
                  sum.reference.max_von_mises_off_supports, 100 * sum.reference.max_von_mises_off_supports_difference);
    std::printf("%s: %s\noutput    %s (report.json, convergence.csv, convergence.svg, surface.pvd, volume.pvd)\n",
                sum.converged ? "converged" : "not converged", sum.reason.c_str(), o.out_dir.c_str());
  }
  return sum.converged ? 0 : 3;
}

}  // namespace

CLI::Validator limit_check(const std::string& option, double (*parse)(const std::string&, const std::string&)) {
  return CLI::Validator(
      [option, parse](std::string& text) {
        try {
          parse(option, text);
          return std::string();
        } catch (const Error& e) {
          return e.reason();
        }
      },
      "LIMIT");
}

std::function<int()> add_run_command(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* c = app.add_subcommand(
      "run",
      "The adaptive loop: simplify the study's part under error zones, mesh, solve, estimate the\n"
      "error, and turn the size map into the next radii, until eta meets the [loop] target.\n"
      "Exit 0 converged, 3 stopped at the iteration limit (outputs complete), 1 an error,\n"
      "4 stopped by --max-time or --max-memory, 130/143 interrupted (SIGINT/SIGTERM); after a stop\n"
      "or an error the complete iterations stay on disk and --resume continues.\n"
      "Example: feaprep run examples/bracket/bracket.toml --reference\n"
      "Every step, output and [loop] key: docs/loop.md");
  c->add_option("STUDY", a->study, "study file (.toml) with a [loop] table")->required();
  c->add_option("-o,--output-dir", a->out, "folder for the iterations' outputs (default: [loop] output_dir, or STUDY_run)");
  c->add_option("--max-iterations", a->max_iterations, "override [loop] max_iterations");
  c->add_flag("--resume", a->resume,
              "continue the run in the output folder from its last complete iteration (the study and\n"
              "its surface must be unchanged; --max-iterations may raise the limit)");
  c->add_flag("--reference", a->reference,
              "afterwards, also mesh and solve the original (un-simplified) surface with the final\n"
              "size map and report how much compliance and max von Mises differ");
  c->add_flag("--quiet", a->quiet, "print nothing on success");
  c->add_option("--backend", a->backend,
                "where the simplifier's kernels run: cpu, opencl, or auto (docs/opencl.md); without a\n"
                "usable OpenCL device, opencl and auto fall back to cpu with a one-line notice")
      ->check(CLI::IsMember({"cpu", "opencl", "auto"}))
      ->capture_default_str();
  c->add_option("--device", a->device, "OpenCL device number from `feaprep devices` (-1: the first GPU with fp64)")
      ->capture_default_str();
  c->add_option("--opencl-precision", a->precision, "OpenCL kernels in double, float or auto (double with fp64)")
      ->check(CLI::IsMember({"auto", "double", "float"}))
      ->capture_default_str();
  c->add_option("--max-time", a->max_time, "stop (exit 4) after this wall time: seconds, or with s, m or h (90, 15m, 2h)")
      ->check(limit_check("--max-time", parse_duration));
  c->add_option("--max-memory", a->max_memory, "stop (exit 4) when the resident memory exceeds this: bytes, or with K, M, G (4G)")
      ->check(limit_check("--max-memory", parse_bytes));
  return [a] { return run(*a); };
}

}  // namespace feaprep
