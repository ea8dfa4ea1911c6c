// quantities.h: results the loop reports besides eta and the compliance.
#pragma once

#include <array>
#include <vector>

#include "fea/model.h"
#include "fea/solve.h"
#include "fea/tet_mesh.h"

namespace feaprep {

// The largest nodal von Mises stress away from the supports: over the nodes of elements that
// touch no constrained boundary face. At the edge of a fixed region the stress is singular
// (it grows without bound as the mesh is refined), so the plain maximum says more about the
// mesh there than about the part; this one finds the peaks the analyst is after (a fillet, a
// hole).
double max_von_mises_off_supports(const fea::TetMesh& mesh, const fea::Model& model, const fea::Solution& solution);

// |u| at the mesh node nearest to x (a quantity of interest for the loop).
double displacement_at(const fea::TetMesh& mesh, const fea::Solution& solution, const std::array<double, 3>& x);

// Where the simplification changed the volume: per face of the simplified surface, the volume
// it added there (negative: removed), in model units^3. Each original face, with centroid c,
// area A and unit normal n, goes to the simplified face nearest to c (closest point q, unit
// normal m) and brings  -((c - q) . m) A max(0, n . m): the prism between the two surfaces
// over the original face's projection (a filled pocket adds, a cut chamfer removes; walls
// across the normal count nothing). Exact where the original is a piecewise linear height field
// over the simplified face, as a pocket's floor is over the face that covers it.
std::vector<double> local_volume_change(const std::vector<std::array<double, 3>>& original_points,
                                        const std::vector<std::array<int, 3>>& original_faces,
                                        const std::vector<std::array<double, 3>>& simplified_points,
                                        const std::vector<std::array<int, 3>>& simplified_faces);

}  // namespace feaprep
