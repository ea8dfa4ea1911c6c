// tet_mesh.h: a tetrahedral mesh of P1 (4-node) or P2 (10-node) elements with its boundary
// faces and their regions. Node orders follow VTK (and CalculiX): corners 0-3, then the
// mid-side nodes of the edges (01, 12, 20, 03, 13, 23); boundary triangles list corners 0-2,
// then the mid-side nodes of (01, 12, 20). Boundary faces are oriented outward.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace feaprep::fea {

struct TetMesh {
  int order = 1;                                 // 1: 4-node tets, 2: 10-node tets
  std::vector<std::array<double, 3>> nodes;
  std::vector<int> tets;                         // nodes_per_tet() ints per element
  std::vector<int> faces;                        // nodes_per_face() ints per boundary face
  std::vector<int> face_region;                  // per boundary face; 0 = untagged
  std::vector<std::string> region_names{""};

  int nodes_per_tet() const { return order == 2 ? 10 : 4; }
  int nodes_per_face() const { return order == 2 ? 6 : 3; }
  long num_tets() const { return static_cast<long>(tets.size()) / nodes_per_tet(); }
  long num_faces() const { return static_cast<long>(faces.size()) / nodes_per_face(); }
  long num_nodes() const { return static_cast<long>(nodes.size()); }
  const int* tet(long e) const { return tets.data() + e * nodes_per_tet(); }
  const int* face(long f) const { return faces.data() + f * nodes_per_face(); }
  // Index of a region by name, or -1.
  int region_index(const std::string& name) const {
    for (size_t i = 0; i < region_names.size(); ++i)
      if (region_names[i] == name) return static_cast<int>(i);
    return -1;
  }
};

}  // namespace feaprep::fea
