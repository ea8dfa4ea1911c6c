// solve.h: the linear-elastic analysis of a tet mesh, end to end:
//   constraints -> DOFs, loads -> f, check that no rigid motion is left free, assemble K,
//   impose u_c (K_ff u_f = f_f - K_fc u_c), solve, then strains, stresses and reactions.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fea/assemble.h"
#include "fea/boundary.h"
#include "fea/linear_solve.h"
#include "fea/model.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

using Tensor6 = std::array<double, 6>;  // Voigt xx, yy, zz, xy, yz, xz (shear strain: engineering)

struct SolveOptions {
  LinearSolverOptions linear;
  int threads = 0;  // assembly and recovery threads (0: all)
  // Test hook (the loop's FEAPREP_FAULT_SOLVE): make one diagonal entry of the assembled
  // stiffness negative, so that the solver meets an indefinite system and must say so.
  bool fault_indefinite = false;
};

struct Reaction {
  std::string region;
  std::array<double, 3> force{};  // force the support exerts on the body
};

struct Solution {
  Eigen::VectorXd u;                   // 3 per node
  // per element, at its centroid
  std::vector<Tensor6> element_strain, element_stress;
  std::vector<double> element_von_mises, element_energy_density;  // energy: mean over the element
  std::vector<std::array<double, 3>> element_principal;           // 1st >= 2nd >= 3rd
  // per node: each element's stress at the node, averaged with volume weights
  std::vector<Tensor6> node_stress;
  std::vector<double> node_von_mises;
  std::vector<std::array<double, 3>> node_principal;
  double strain_energy = 0;            // 1/2 integral of sigma : eps
  std::vector<Reaction> reactions;     // one per constraint, in the model's order
  std::vector<AppliedLoad> applied;    // one per load, then gravity
};

struct SolveSummary {
  long nodes = 0, elements = 0, dofs = 0, constrained_dofs = 0;
  int order = 1;
  AssemblySummary assembly;
  LinearSolveSummary linear;
  double strain_energy = 0, max_displacement = 0, max_von_mises = 0;
  std::array<double, 3> applied_total{}, reaction_total{};
  double balance = 0;  // |applied + reactions| / max(|applied|, |reactions|)
  double t_setup = 0, t_assemble = 0, t_solve = 0, t_recover = 0, t_total = 0;
};

// Throws Error("solve", model.source, ...) for an invalid material, an unknown region, free
// rigid motions (named), or a failed solve.
Solution solve(const TetMesh& mesh, const Model& model, const SolveOptions& options, SolveSummary* summary);

// The layer below solve(): the same analysis for a DOF set and a load vector of the caller's
// own (tests use it for patch tests with a linear displacement on every boundary node).
// reactions come back per owner index of d (owners 0..n_owners-1).
Solution solve_system(const TetMesh& mesh, const Material& material, const Dirichlet& d, const Eigen::VectorXd& f,
                      int n_owners, const SolveOptions& options, SolveSummary* summary);

// The stress of element e at barycentric point L (the FE stress: constant for P1, linear for P2).
Tensor6 stress_at(const TetMesh& mesh, const Material& material, const Eigen::VectorXd& u, long e,
                  const std::array<double, 4>& L);

// von Mises stress and principal stresses (descending) of a Voigt stress.
double von_mises(const Tensor6& s);
std::array<double, 3> principal(const Tensor6& s);

}  // namespace feaprep::fea
