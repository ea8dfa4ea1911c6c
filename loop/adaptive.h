// adaptive.h: the adaptive loop (`feaprep run`). Each iteration simplifies the ORIGINAL
// surface with the current error-zone radii, meshes it with TetGen under the current size
// map, solves, estimates the error, and fits the next radii to the size map:
//   target radius t_i = kappa h(x_i) (size_to_radii.h), fitted with Ceres (radii_fit.h).
// It stops when eta <= target and the largest relative radius change <= radius_tol
// (converged), or at max_iterations. Every iteration's outputs are complete files (temporary
// name, then rename): iter_NNN_surface.vtp, iter_NNN_volume.vtu, the series surface.pvd and
// volume.pvd, convergence.csv and report.json, rewritten after each iteration.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "loop/radii_fit.h"
#include "loop/study.h"

namespace feaprep {

struct LoopOptions {
  double target_error = 0.05;  // eta wanted
  int max_iterations = 8;
  double zone = 0.013;         // first iteration's radius: a length, or (zone_relative) a
  bool zone_relative = true;   //   fraction of the bounding-box diagonal
  double kappa = 0.5;          // target radius = kappa * element size there
  double r_min = 0, r_max = 0; // radius bounds; 0: 0.05% and 5% of the bounding-box diagonal
  double volume_tol = 0.001;   // net volume change allowed per simplification (of the enclosed volume)
  double radius_tol = 0.1;     // convergence: largest relative radius change
  RadiusFitOptions fit;
  int tetgen_retries = 3;      // if TetGen rejects a simplified surface: shrink radii, retry
  double max_growth = 8;       // the size map may ask for at most this many times the elements
  std::string out_dir = "out";
};

struct IterationRecord {
  int iteration = 0;
  long faces = 0, tets = 0, dofs = 0;
  double eta = 0, max_von_mises = 0, compliance = 0, volume_change = 0, max_zone_use = 0;
  double max_radius_change = 0;  // of the radii this iteration produced, relative
  double radius_min = 0, radius_max = 0;
  int tetgen_retries = 0;
  double t_simplify = 0, t_mesh = 0, t_solve = 0, t_estimate = 0, t_fit = 0, t_total = 0;
  RadiusFitSummary fit;
};

struct LoopSummary {
  std::vector<IterationRecord> iterations;
  bool converged = false;
  std::string reason;
  double seconds = 0;
};

// progress(line) is called once per stage. Throws Error for bad input; a study that does not
// converge returns normally with converged = false and the reason.
LoopSummary run_loop(const Study& study, const LoopOptions& options,
                     const std::function<void(const std::string&)>& progress);

}  // namespace feaprep
