// volume_budget.h: the global volume criterion (paper 4.4): the net (signed) volume change of
// all removals so far, V_out - V_in, must stay within +-budget. The local variations come from
// the kernels (collapse_math.h, fp_edge_volume), so this is only bookkeeping on the CPU; each
// stretch of a pass gets its share of the room left (ApplyScope in pass.h).
#pragma once

#include <cmath>

namespace feaprep {

struct VolumeBudget {
  double budget = 0;  // allowed |V_out - V_in|
  double change = 0;  // V_out - V_in so far
  void add(double dv) { change += dv; }
};

}  // namespace feaprep
