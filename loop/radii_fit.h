// radii_fit.h: the error-zone radii of the next iteration, fitted with Ceres so that the loop
// stays stable. Unknowns x_i = log r_i, one per original vertex; the cost is
//   sum_i  huber( (x_i - log t_i)^2 )                 data: follow the target radii t_i
// + w_s sum_(i,j) in edges (x_i - x_j)^2              smoothness over the original mesh's edges
// + w_d sum_i (x_i - log p_i)^2                       damping toward the last radii p_i
// with log r_min <= x_i <= log r_max. Working in log r makes the terms scale-free (a factor of
// 2 costs the same at any size), and the robust loss keeps a few wild targets (a singular
// element, a size map artefact) from dragging their neighbourhood.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace feaprep {

struct RadiusFitOptions {
  double smoothness = 1.0;   // w_s
  double damping = 0.25;     // w_d
  double huber = 0.7;        // Huber threshold in log units (0.7: a factor of 2)
  double r_min = 0, r_max = 0;  // bounds, > 0 (the loop sets them from the study)
  int max_iterations = 50;
  // Vertices from which the steps are solved by conjugate gradients (Ceres' CGNR, Jacobi
  // preconditioner) instead of a sparse Cholesky factorization. The normal equations are a
  // graph Laplacian plus a diagonal, well conditioned: on the 880,000-vertex large part the
  // loop's first fit took 182 s with the factorization (12.5 s a step), 69 s with conjugate
  // gradients, to the same cost. Below it the factorization is exact and quick.
  long iterative_from = 100000;
};

struct RadiusFitSummary {
  bool iterative = false;  // the steps were solved by conjugate gradients
  int iterations = 0;
  double initial_cost = 0, final_cost = 0, seconds = 0;
  std::string report;  // Ceres' one-line brief report
};

// target, previous: per original vertex, > 0. edges: the original mesh's vertex pairs.
// Throws Error("loop", ...) when Ceres fails.
std::vector<double> fit_radii(const std::vector<double>& target, const std::vector<double>& previous,
                              const std::vector<std::pair<int, int>>& edges, const RadiusFitOptions& options,
                              RadiusFitSummary* summary);

}  // namespace feaprep
