// radii_fit.cpp: the Ceres problem of radii_fit.h (automatic derivatives, one 1-parameter block
// per vertex, coupled along edges; each step by sparse normal Cholesky through SuiteSparse, or
// on large parts by conjugate gradients, RadiusFitOptions::iterative_from).
#include "loop/radii_fit.h"

#include <chrono>
#include <cmath>

#include <ceres/ceres.h>

#include "common/error.h"

namespace feaprep {

namespace {

struct Pull {  // sqrt(w) (x - c)
  double c, w;
  template <class T>
  bool operator()(const T* x, T* r) const {
    r[0] = T(w) * (x[0] - T(c));
    return true;
  }
};

struct Smooth {  // sqrt(w) (x_i - x_j)
  double w;
  template <class T>
  bool operator()(const T* a, const T* b, T* r) const {
    r[0] = T(w) * (a[0] - b[0]);
    return true;
  }
};

}  // namespace

std::vector<double> fit_radii(const std::vector<double>& target, const std::vector<double>& previous,
                              const std::vector<std::pair<int, int>>& edges, const RadiusFitOptions& o,
                              RadiusFitSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = target.size();
  FEAPREP_ASSERT(previous.size() == n);
  if (!(o.r_min > 0 && o.r_max >= o.r_min)) throw Error("loop", "", "", -1, "radius bounds must satisfy 0 < r_min <= r_max");
  const double lo = std::log(o.r_min), hi = std::log(o.r_max);
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = std::clamp(std::log(previous[i]), lo, hi);

  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss huber(o.huber);
  const double ws = std::sqrt(o.smoothness), wd = std::sqrt(o.damping);
  for (size_t i = 0; i < n; ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Pull, 1, 1>(new Pull{std::log(target[i]), 1.0}), &huber,
                             &x[i]);
    if (o.damping > 0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Pull, 1, 1>(new Pull{std::log(previous[i]), wd}),
                               nullptr, &x[i]);
  }
  if (o.smoothness > 0)
    for (const auto& [a, b] : edges)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Smooth, 1, 1, 1>(new Smooth{ws}), nullptr, &x[a], &x[b]);
  for (size_t i = 0; i < n; ++i) {
    problem.SetParameterLowerBound(&x[i], 0, lo);
    problem.SetParameterUpperBound(&x[i], 0, hi);
  }
  ceres::Solver::Options so;
  const bool iterative = static_cast<long>(n) >= o.iterative_from;
  if (iterative) {
    so.linear_solver_type = ceres::CGNR;
    so.preconditioner_type = ceres::JACOBI;
    // each step to 1e-3 of its residual (Ceres' default 0.1 took one more step on the large
    // part and left the radii up to 0.3% from the factorization's, this 0.17%)
    so.eta = 1e-3;
  } else {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  so.max_num_iterations = o.max_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 2;
  ceres::Solver::Summary s;
  ceres::Solve(so, &problem, &s);
  if (!s.IsSolutionUsable()) throw Error("loop", "", "", -1, "the radius fit failed: " + s.BriefReport());
  std::vector<double> r(n);
  for (size_t i = 0; i < n; ++i) r[i] = std::exp(x[i]);
  if (summary) {
    summary->iterative = iterative;
    summary->iterations = static_cast<int>(s.iterations.size());
    summary->initial_cost = s.initial_cost;
    summary->final_cost = s.final_cost;
    summary->report = s.BriefReport();
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return r;
}

}  // namespace feaprep
