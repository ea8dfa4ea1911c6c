// size_to_radii.h: the FE size map turned into target error-zone radii. For original vertex i
//   t_i = min(kappa h_i, h_i^2 c_i / 8), clamped to [r_min, r_max],
// with h_i the target size interpolated at the point of the tet mesh's boundary nearest to
// x_i (the nearest boundary face, linear in its corner values) and c_i the curvature of the
// original surface there. A detail smaller than the elements the analysis needs there has no
// effect on the answer, and may go; kappa says how much smaller than an element a detail
// must be to go. The second term is the sagitta of a chord of length h on a curve of radius
// 1/c: a zone of radius r lets a curved face be cut by chords of length sqrt(8 r / c), which
// is longer than the elements wherever r > h^2 c / 8 (a radius-10 hole at h = 7 and
// kappa = 0.15 became a heptagon); the cap keeps curved faces at least as fine as the mesh
// that will represent them (docs/loop.md).
#pragma once

#include <array>
#include <vector>

#include "fea/tet_mesh.h"

namespace feaprep {

// The curvature of a triangle surface across its smooth edges, per vertex: the largest, over
// the vertex's edges whose faces meet at less than feature_angle_deg, of 2 theta / (w_1 + w_2),
// theta the angle between the face normals and w the faces' heights over the edge (the
// curvature of the circle of which the two faces are chords). Sharp (feature)
// edges do not count: a straight sharp edge is not curved, whatever the radius.
std::vector<double> smooth_curvature(const std::vector<std::array<double, 3>>& points,
                                     const std::vector<std::array<int, 3>>& faces, double feature_angle_deg = 30);

// t_i of the formula above; curvature may be empty (no cap).
std::vector<double> target_radii(const std::vector<double>& size, const std::vector<double>& curvature, double kappa,
                                 double r_min, double r_max);

// node_size (one value per mesh node) interpolated at the boundary point nearest to each of
// `points` (the same search), e.g. to give the next simplified surface's points their sizes.
std::vector<double> sizes_at(const std::vector<std::array<double, 3>>& points, const fea::TetMesh& mesh,
                             const std::vector<double>& node_size);

}  // namespace feaprep
