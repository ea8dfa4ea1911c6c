// boundary.h: constraints and loads turned into DOF lists and the load vector.
// DOF numbering: node i has DOFs 3i, 3i+1, 3i+2 (x, y, z).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fea/model.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

// Constrained DOFs, ascending, with their values and the constraint that set them (where two
// constraints meet, the one listed first wins).
struct Dirichlet {
  std::vector<int> dofs;
  std::vector<double> values;
  std::vector<int> owner;
};

// Throws Error("solve", model.source, "region", ...) for a region the mesh does not have.
Dirichlet build_dirichlet(const TetMesh& mesh, const Model& model);

struct AppliedLoad {
  double area = 0;                 // of the region (0 for gravity)
  std::array<double, 3> total{};   // resultant force
};

// The consistent load vector f (size 3 * nodes): f_a = integral of N_a t over the loaded faces
// plus the integral of N_a rho g over the volume. applied (optional) gets one entry per load
// and a last one for gravity.
Eigen::VectorXd load_vector(const TetMesh& mesh, const Model& model, std::vector<AppliedLoad>* applied);

// The faces of a region (indices into mesh.faces), or an error naming the known regions.
std::vector<long> region_faces(const TetMesh& mesh, const std::string& region, const std::string& source);

}  // namespace feaprep::fea
