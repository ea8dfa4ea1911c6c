// ccx_deck.h: the same analysis as a CalculiX (ccx) input deck, so an independent solver can
// check ours on the same mesh, constraints and loads (and a user can take the model there).
//   nodes and C3D4/C3D10 elements (VTK's node order is CalculiX's), the material,
//   every constrained DOF as its own *BOUNDARY line (exactly our Dirichlet set),
//   pressure as ccx's own face loads (*DLOAD Pn), gravity as *DLOAD GRAV (ccx integrates
//   both itself), force and traction loads as our consistent nodal forces (*CLOAD),
//   and *NODE PRINT of U, so the .dat file lists every node's displacement.
// Numbers carry 13 significant digits (ccx rejects fields longer than 20 characters).
#pragma once

#include <string>

#include "fea/model.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

// Writes the deck to path (through a temporary name). Throws Error for unknown regions.
void write_ccx_deck(const TetMesh& mesh, const Model& model, const std::string& path);

}  // namespace feaprep::fea
