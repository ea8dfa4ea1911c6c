// estimate.h: the Zienkiewicz–Zhu a posteriori error estimate and the size map it implies.
//
// 1. Recovered stress s* at the nodes: superconvergent patch recovery (SPR). For each corner
//    node, the elements around it form a patch; a polynomial of the element's order p
//    (P1: linear, 4 terms; P2: quadratic, 10 terms) is fitted by least squares to the FE
//    stress at the elements' sampling points (P1: centroids; P2: the 4 Gauss points), in
//    coordinates centred on the node and scaled by the patch size. Each fit is evaluated at
//    every node of its patch, and a node's s* is the mean of the values of the interior
//    patches (those of corner nodes off the boundary) that reach it, so boundary nodes get
//    their values from the interior patches around them; boundary patches (thin, one-sided)
//    only fill nodes no interior patch reaches. A patch with too few points for its polynomial
//    is skipped; a node no patch reaches keeps the volume-averaged stress.
//    recovery = Average uses the volume-averaged nodal stress throughout (cheaper, less sharp).
// 2. Element error in the energy norm: ||e||_K^2 = integral over K of (s* - s_h)^T C^-1
//    (s* - s_h), with s* interpolated by the element's shape functions. s* - s_h is a
//    polynomial of degree p that the shape functions represent exactly, so the integral is
//    Delta^T (M_K kron C^-1) Delta with the exact element mass matrix M_K (tet_integrals.h).
// 3. eta = ||e|| / sqrt(||u||^2 + ||e||^2), ||u||^2 = u^T K u = 2 x strain energy.
// 4. Size map by mesh optimality (docs/theory/estimator.md): with ||e||_K^2 = C_K h_K^(2p+d)
//    (d = 3, h_K the edge of the regular tet of K's volume), the mesh with the fewest
//    elements whose error is the target E has h'_K = (E^2 / S)^(1/(2p)) C_K^(-1/(2p+d)),
//    S = sum_K h_K^d C_K^(d/(2p+d)), E^2 = eta_t^2 / (1 - eta_t^2) ||u||^2. Node sizes are the
//    mean of their elements' h', limited to [h_min, h_max] and graded so that the sizes at
//    the two ends of an edge differ by at most the grading ratio.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fea/material.h"
#include "fea/solve.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

struct EstimateOptions {
  enum class Recovery { SPR, Average };
  Recovery recovery = Recovery::SPR;
  double target_error = 0.05;  // eta_t, the relative energy-norm error wanted, in (0, 1)
  double h_min = 0;            // smallest size; 0: 1e-3 of the bounding-box diagonal
  double h_max = 0;            // largest size; 0: 1/4 of the bounding-box diagonal
  double grading = 1.5;        // largest ratio of sizes at the two ends of an edge, > 1

  bool is_valid(std::string* why) const;
};

struct Estimate {
  std::vector<Tensor6> recovered_stress;  // per node (all nodes)
  std::vector<double> element_error;      // ||e||_K
  std::vector<double> error_density;      // ||e||_K^2 / V_K
  std::vector<double> element_size;       // h_K now
  std::vector<double> element_target;     // h'_K, before limits and grading
  std::vector<double> target_size;        // per node (mid-side nodes: mean of their edge's ends)
  double error_norm = 0, energy_norm = 0, eta = 0;
};

struct EstimateSummary {
  double eta = 0, error_norm = 0, energy_norm = 0;
  long patches = 0, patches_skipped = 0, nodes_averaged = 0;  // SPR bookkeeping
  double size_min = 0, size_max = 0, size_median = 0;         // of target_size at corners
  double predicted_elements = 0;  // sum over K of (h_K / h'_K)^3, after limits
  double seconds = 0;
};

// Throws Error("estimate", ...) for bad options or a solution that does not fit the mesh.
Estimate estimate_error(const TetMesh& mesh, const Material& material, const Solution& solution,
                        const EstimateOptions& options, EstimateSummary* summary);

// Energy-norm error of the FE stress against a known stress field (for tests and for the
// effectivity index): sqrt(sum_K integral (s - s_h)^T C^-1 (s - s_h)), with s interpolated
// at the element's nodes (exact when s is a polynomial of degree <= p).
double energy_error_against(const TetMesh& mesh, const Material& material, const Solution& solution,
                            const std::vector<Tensor6>& exact_stress_at_nodes);

}  // namespace feaprep::fea
