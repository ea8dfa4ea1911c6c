// material.h: small-strain isotropic linear elasticity.
//   sigma = D eps, Voigt order (xx, yy, zz, xy, yz, xz) with engineering shear strains
//   (gamma_xy = 2 eps_xy), the order ParaView uses for symmetric tensors.
//   D = lambda 1 1^T + mu diag(2, 2, 2, 1, 1, 1),
//   lambda = E nu / ((1 + nu)(1 - 2 nu)),  mu = E / (2 (1 + nu)).
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

namespace feaprep::fea {

struct Material {
  std::string name = "material";
  double youngs_modulus = 0;   // E > 0, in the model's stress units
  double poisson_ratio = 0.3;  // -1 < nu < 0.5
  double density = 0;          // >= 0; used by gravity only

  bool is_valid(std::string* why) const {
    if (!(youngs_modulus > 0 && std::isfinite(youngs_modulus))) {
      *why = "Young's modulus E must be positive (got " + std::to_string(youngs_modulus) + ")";
      return false;
    }
    if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
      *why = "Poisson's ratio nu must lie in (-1, 0.5) (got " + std::to_string(poisson_ratio) + ")";
      return false;
    }
    if (!(density >= 0 && std::isfinite(density))) {
      *why = "density must be >= 0";
      return false;
    }
    return true;
  }

  Eigen::Matrix<double, 6, 6> elasticity() const {
    const double E = youngs_modulus, nu = poisson_ratio;
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    const double mu = E / (2 * (1 + nu));
    Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
    D.topLeftCorner<3, 3>().setConstant(lambda);
    for (int i = 0; i < 3; ++i) D(i, i) += 2 * mu;
    for (int i = 3; i < 6; ++i) D(i, i) = mu;
    return D;
  }
};

}  // namespace feaprep::fea
