// rigid_modes.h: which rigid-body motions the constraints leave free. A linear-elastic body
// needs every one of its six (three translations, three rotations) stopped, in each connected
// piece of the mesh; otherwise K is singular and any "answer" would be garbage.
//
// For a piece with centroid c and size L, the rigid modes are t_k (translation along axis k)
// and r_k(x) = e_k x (x - c) / L. Stack, for every constrained DOF of the piece, the values of
// the six modes there: C (n_c x 6). A mode combination m is unconstrained iff C m = 0, i.e.
// m is in the null space of G = C^T C; its eigenvectors with (relatively) zero eigenvalue are
// the free motions.
#pragma once

#include <string>
#include <vector>

#include "fea/boundary.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

// The free motions: how many, and what they are, e.g. "translation along x", "piece 2 (node
// 840): rotation about z", or, for a piece of a multi-body mesh with no support at all, one
// entry "piece 2 (x 20..30, y 0..1, z 0..1) is not held at all" for its six. count == 0 when
// the body is held.
struct FreeMotions {
  int count = 0;
  std::vector<std::string> what;
};
FreeMotions free_rigid_modes(const TetMesh& mesh, const Dirichlet& dirichlet);

}  // namespace feaprep::fea
