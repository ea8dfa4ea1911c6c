// radii_update.cpp: the rules of radii_update.h.
#include "loop/radii_update.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace feaprep {

std::vector<double> update_radii(const std::vector<double>& current, const std::vector<double>& fitted,
                                 const RadiusUpdateOptions& o, RadiusUpdateState* st, RadiusUpdateSummary* sum) {
  const size_t n = current.size();
  FEAPREP_ASSERT(fitted.size() == n && o.tol >= 0 && o.max_growth >= 1);
  st->last_direction.resize(n, 0);
  st->held.resize(n, 0);
  RadiusUpdateSummary s;
  std::vector<double> next = current;
  for (size_t i = 0; i < n; ++i) {
    const double q = fitted[i] / current[i];
    s.max_proposed = std::max(s.max_proposed, std::abs(q - 1));
    if (std::abs(q - 1) <= o.tol) continue;
    const int dir = q > 1 ? 1 : -1;
    if (st->last_direction[i] != 0 && st->last_direction[i] != dir) {
      if (!st->held[i]) ++s.reversed;
      st->held[i] = 1;
    }
    if (dir > 0 && st->held[i]) continue;
    next[i] = dir > 0 ? current[i] * std::min(q, o.max_growth) : fitted[i];
    st->last_direction[i] = static_cast<signed char>(dir);
    (dir > 0 ? s.grown : s.shrunk) += 1;
    s.max_change = std::max(s.max_change, std::abs(next[i] - current[i]) / current[i]);
  }
  s.held = std::count(st->held.begin(), st->held.end(), 1);
  if (sum) *sum = s;
  return next;
}

}  // namespace feaprep
