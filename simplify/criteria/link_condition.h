// link_condition.h: topology tests of a removal that need more than the 1-ring (paper 4.4:
// "topological criteria must be performed to ensure that the topology is maintained").
#pragma once

#include "simplify/mesh.h"

namespace feaprep {

// Half-edge collapse h (v -> d): the rules of OpenMesh's is_collapse_ok (the link condition:
// the 1-rings of v and d share exactly the two vertices opposite the edge; no boundary short
// cuts), read-only, plus: no new face may duplicate an existing one with the opposite
// orientation (a "pillow": two faces mapped on top of each other).
bool collapse_topology_ok(const Mesh& m, Mesh::HalfedgeHandle h);

// General removal: a new edge (a, b) of the re-triangulation must not exist already.
bool edge_exists(const Mesh& m, Mesh::VertexHandle a, Mesh::VertexHandle b);

}  // namespace feaprep
