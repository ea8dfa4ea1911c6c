// study.h: the study file (TOML): what to analyse and how. Every key is documented in
// docs/study-file.md; unknown keys, wrong types and values out of range are errors that name
// the file and the line.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/model.h"
#include "fea/solve.h"
#include "simplify/regions.h"

namespace feaprep {

struct Study {
  std::string path;                 // the study file
  std::string surface;              // [model] surface, resolved against the study's folder
  long surface_line = -1;           // its line in the study (for messages)
  std::string output;               // [output] file (.vtu), resolved likewise; may be empty
  std::string length_unit = "mm", force_unit = "N";  // [units]; stress = force / length^2
  std::vector<RegionSelector> regions;  // [[region]]
  fea::Model model;                 // [material], [[fixed]], [[load]], [gravity]
  fea::MeshOptions mesh;            // [mesh]
  double mesh_size = 0;             // [mesh] size: target edge length (0: none)
  fea::SolveOptions solver;         // [solver]
  bool estimate = false;            // [estimate] present: run the error estimator
  fea::EstimateOptions estimator;   // [estimate]
  double exact_strain_energy = 0;   // [estimate] exact_strain_energy (0: unknown)
  // [loop] (feaprep run); kept as plain values so that study.h does not depend on the loop
  struct Loop {
    double target_error = 0.05, zone = 0.013, kappa = 0.15, r_min = 0, r_max = 0, volume_tol = 0.001, radius_tol = 0.25;
    double safety = 0.8, radius_growth = 2.0;
    long max_elements = 500000;
    bool curvature_cap = true;
    bool zone_relative = true;
    int max_iterations = 8;
    double smoothness = 1.0, damping = 0.25, huber = 0.7;
    std::string out_dir;  // default: STUDY's folder / STUDY-name_run
    // a priori first radii per region: region name, radius (relative: of the diagonal)
    struct RegionZone {
      std::string region;
      double radius = 0;
      bool relative = false;
    };
    std::vector<RegionZone> region_zones;
    // optional quantity of interest that must also settle: "none", "compliance",
    // "max_von_mises", "max_von_mises_off_supports" or "displacement" (|u| at qoi_point)
    std::string qoi = "none";
    double qoi_tol = 0.02;
    std::array<double, 3> qoi_point{0, 0, 0};
  } loop;
};

// Throws Error("study", path, "line", N, reason).
Study read_study(const std::string& path);

// Throws Error("study", ...) naming the line of [model] surface when that file does not
// exist (separate from read_study so that the parser can be fuzzed without a part).
void require_surface(const Study& st);

// Largest tet volume for a target edge length h: the volume of a regular tet of edge h,
// h^3 / (6 sqrt 2).
double max_volume_for_size(double h);

}  // namespace feaprep
