// axis_range.h: a stretch of space between two planes across one axis. A part of the surface
// simplified on its own (simplify/parts.cpp) removes only vertices whose ring lies inside its
// stretch, and its grid keeps only the faces that reach into it.
#pragma once

#include <cmath>

namespace feaprep {

struct AxisRange {
  int axis = -1;  // -1: all of space
  double lo = -INFINITY, hi = INFINITY;
  bool bounded() const { return axis >= 0; }
  // strictly between the planes
  bool holds(double x) const { return x > lo && x < hi; }
};

// The axis of the longest of three extents (the first of equal ones).
inline int longest_axis(double x, double y, double z) { return x >= y && x >= z ? 0 : (y >= z ? 1 : 2); }

}  // namespace feaprep
