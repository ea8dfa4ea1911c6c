// model.h: what is solved on a tet mesh: the material, constraints and loads by boundary
// region, and gravity. Regions are the boundary-face regions of the TetMesh (by name).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fea/material.h"

namespace feaprep::fea {

// Every node of the region's faces gets u_k = value[k] for each component k with fix[k].
// value = 0 is a fixed support; anything else a prescribed displacement.
struct Constraint {
  std::string region;
  std::array<bool, 3> fix{true, true, true};
  std::array<double, 3> value{0, 0, 0};
};

struct Load {
  enum class Kind {
    Force,     // vector = total force on the region, spread as a uniform traction F / area
    Traction,  // vector = force per unit area
    Pressure,  // value = pressure, acting against the outward normal (positive pushes in)
  };
  std::string region;
  Kind kind = Kind::Force;
  std::array<double, 3> vector{0, 0, 0};
  double value = 0;
};

struct Model {
  std::string source;  // the study file, for messages
  Material material;
  std::vector<Constraint> constraints;
  std::vector<Load> loads;
  std::array<double, 3> gravity{0, 0, 0};  // acceleration; body force = density * gravity
};

}  // namespace feaprep::fea
