// quantities.h: results the loop reports besides eta and the compliance.
#pragma once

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

}  // namespace feaprep
