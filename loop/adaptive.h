// adaptive.h: the adaptive loop (`feaprep run`, docs/loop.md). Each iteration simplifies the
// ORIGINAL surface with the current error-zone radii, meshes it with TetGen under the current
// size map, solves, estimates the error, and turns the size map into the next radii:
//   target radius t_i = kappa h(x_i) (size_to_radii.h), fitted with Ceres (radii_fit.h),
//   applied with a dead band and oscillation damping (radii_update.h).
// It stops when eta <= target and either no radius changes by more than radius_tol or the
// radii's changes no longer change the simplified surface (converged), or at max_iterations. Every iteration's outputs are complete files (temporary name, then
// rename): iter_NNN_surface.vtp, iter_NNN_volume.vtu, iter_NNN_state.bin (for --resume), the
// series surface.pvd and volume.pvd, convergence.csv, convergence.svg and report.json.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "kernels/backend.h"
#include "loop/radii_fit.h"
#include "loop/study.h"

namespace feaprep {

struct LoopOptions {
  double target_error = 0.05;  // eta wanted
  int max_iterations = 8;
  double zone = 0.013;         // first iteration's radius: a length, or (zone_relative) a
  bool zone_relative = true;   //   fraction of the bounding-box diagonal
  double kappa = 0.15;         // target radius = kappa * element size there
  bool curvature_cap = true;   // and at most h^2 c / 8 on curved faces (size_to_radii.h)
  double r_min = 0, r_max = 0; // radius bounds; 0: 0.05% and 5% of the bounding-box diagonal
  double volume_tol = 0.001;   // net volume change allowed per simplification (of the enclosed volume)
  double radius_tol = 0.25;    // convergence: largest relative radius change (also the dead band)
  double safety = 0.8;         // the size map aims at safety * target_error, so that the next
                               //   mesh lands below the target despite the map's scatter
  double radius_growth = 2.0;  // largest growth of a radius per iteration
  RadiusFitOptions fit;
  int tetgen_retries = 3;      // if TetGen rejects a simplified surface: shrink radii, retry
  double max_growth = 8;       // the size map may ask for at most this many times the elements
  double max_elements = 500000;  // and for at most this many elements (about 2.1M DOFs with P2)
  std::string out_dir = "out";
  bool resume = false;         // continue from the last complete iteration in out_dir
  bool reference = false;      // also analyse the original surface with the final size map
  std::vector<Study::Loop::RegionZone> region_zones;  // a priori first radii per region
  std::string qoi = "none";    // a quantity of interest that must settle too (study.h)
  double qoi_tol = 0.02;       //   its largest relative change between the last two iterations
  std::array<double, 3> qoi_point{0, 0, 0};
  kernels::BackendRequest backend;  // the simplifier's backend (threads: the study's solver threads)
};

struct IterationRecord {
  int iteration = 0;
  long faces = 0, tets = 0, dofs = 0;
  double eta = 0, max_von_mises = 0, compliance = 0, volume_change = 0, max_zone_use = 0;
  double max_von_mises_off_supports = 0;  // quantities.h: the peak away from the singular supports
  double qoi = 0, qoi_change = 0;  // the quantity of interest and its change from the last iteration
  double max_radius_change = 0;    // of the radii this iteration produced, relative (applied)
  double max_radius_proposed = 0;  // what the fit asked for, before the dead band and holds
  double radius_min = 0, radius_max = 0;  // of the radii this iteration used
  long radii_grown = 0, radii_shrunk = 0, radii_reversed = 0, radii_held = 0;
  bool eta_oscillation = false;    // eta went back up above the target after going down: the
                                   //   next size map is the finer of two
  bool size_map_kept = false;      // eta <= target: the next mesh uses this mesh's size map
  bool size_map_capped = false;    // the map asked for more than max_growth / max_elements allow
  bool shape_settled = false;      // the next radii give the same simplified surface
  int tetgen_retries = 0;
  long tetgen_local_shrinks = 0;   // radii shrunk around faces TetGen named
  double t_simplify = 0, t_mesh = 0, t_solve = 0, t_estimate = 0, t_fit = 0, t_total = 0;
  RadiusFitSummary fit;
};

// --reference: the original surface meshed with the final size map and solved.
struct ReferenceRecord {
  bool done = false;
  long faces = 0, tets = 0, dofs = 0;
  double compliance = 0, max_von_mises = 0, max_von_mises_off_supports = 0, eta = 0;
  double compliance_difference = 0;     // (simplified - original) / original, of the last iteration
  double max_von_mises_difference = 0;  // likewise
  double max_von_mises_off_supports_difference = 0;
  double seconds = 0;
};

struct LoopSummary {
  std::vector<IterationRecord> iterations;
  bool converged = false;
  std::string reason;
  double seconds = 0;
  int resumed_from = 0;  // iterations taken over from an earlier run (--resume)
  ReferenceRecord reference;
};

// progress(line, live): live lines describe a stage that is running (a terminal shows them
// and overwrites them), the others a finished stage. Throws Error for bad input; a study that
// does not converge returns normally with converged = false and the reason.
using Progress = std::function<void(const std::string& line, bool live)>;
LoopSummary run_loop(const Study& study, const LoopOptions& options, const Progress& progress);

}  // namespace feaprep
