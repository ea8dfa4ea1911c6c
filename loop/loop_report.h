// loop_report.h: the loop's tables and plot, rewritten (atomically) after every iteration:
//   convergence.csv   one row per iteration (faces, tets, DOFs, eta, max von Mises,
//                     compliance, volume change, radius changes, time per stage)
//   report.json       the same and the options, the Ceres summaries, the reason it stopped,
//                     the --reference comparison
//   convergence.svg   eta per iteration against the target, and the DOFs and faces
//   surface.pvd, volume.pvd   the ParaView series of iter_NNN_surface.vtp / _volume.vtu
#pragma once

#include <string>

#include "loop/adaptive.h"

namespace feaprep {

std::string iteration_file(int iteration, const char* what);  // "iter_007_" + what

void write_loop_outputs(const std::string& dir, const Study& study, const LoopOptions& options,
                        const LoopSummary& summary);

// The iteration records of an earlier run's report.json (for --resume). Throws Error naming
// the file when it is missing or not a loop report.
std::vector<IterationRecord> read_loop_records(const std::string& report_path);

}  // namespace feaprep
