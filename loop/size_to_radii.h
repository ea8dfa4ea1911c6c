// size_to_radii.h: the FE size map turned into target error-zone radii. For original vertex i
//   t_i = kappa * h(x_i), clamped to [r_min, r_max],
// with h the target size interpolated at the point of the tet mesh's boundary nearest to x_i
// (the nearest boundary face, linear in its corner values). A detail smaller than the
// elements the analysis needs there has no effect on the answer, and may go; kappa says how
// much smaller than an element a detail must be to go (docs/loop.md).
#pragma once

#include <array>
#include <vector>

#include "fea/tet_mesh.h"

namespace feaprep {

std::vector<double> target_radii(const std::vector<std::array<double, 3>>& original_points, const fea::TetMesh& mesh,
                                 const std::vector<double>& node_size, double kappa, double r_min, double r_max);

// node_size (one value per mesh node) interpolated at the boundary point nearest to each of
// `points` (the same search), e.g. to give the next simplified surface's points their sizes.
std::vector<double> sizes_at(const std::vector<std::array<double, 3>>& points, const fea::TetMesh& mesh,
                             const std::vector<double>& node_size);

}  // namespace feaprep
