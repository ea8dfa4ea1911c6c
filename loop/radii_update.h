// radii_update.h: how the fitted radii become the next iteration's radii, so that the loop
// settles instead of chasing the noise of each size map.
//
// For vertex i with current radius r_i and fitted radius f_i, q_i = f_i / r_i:
//   |q_i - 1| <= tol                  no change: the radius already agrees with the size map
//                                     within the loop's radius tolerance (dead band);
//   q_i > 1 + tol (grow)              r_i <- r_i min(q_i, max_growth), unless the vertex has
//                                     shrunk before: then it oscillates, and is held;
//   q_i < 1 - tol (shrink)            r_i <- f_i; a vertex that grew before and now shrinks
//                                     oscillates too, and is held from then on.
// A held vertex may still shrink but never grows again: of two radii the loop went back and
// forth between, the smaller (the one that keeps more of the shape) wins. Every vertex thus
// changes direction at most once, so the radii settle in a bounded number of iterations.
#pragma once

#include <vector>

namespace feaprep {

struct RadiusUpdateOptions {
  double tol = 0.25;        // dead band, relative; the loop's radius_tol
  double max_growth = 2.0;  // largest growth factor per iteration
};

// Per-vertex memory of the loop: the direction of the last change and whether it is held.
struct RadiusUpdateState {
  std::vector<signed char> last_direction;  // -1 shrank, +1 grew, 0 not changed yet
  std::vector<unsigned char> held;
};

struct RadiusUpdateSummary {
  double max_change = 0;     // largest relative change applied, |r_new - r| / r
  double max_proposed = 0;   // largest relative change the fit asked for
  long grown = 0, shrunk = 0;
  long reversed = 0;         // vertices that changed direction this time (oscillation)
  long held = 0;             // vertices held, in all
};

std::vector<double> update_radii(const std::vector<double>& current, const std::vector<double>& fitted,
                                 const RadiusUpdateOptions& options, RadiusUpdateState* state,
                                 RadiusUpdateSummary* summary);

}  // namespace feaprep
