// quantities.cpp: see quantities.h.
#include "loop/quantities.h"

#include <algorithm>
#include <vector>

namespace feaprep {

double max_von_mises_off_supports(const fea::TetMesh& m, const fea::Model& model, const fea::Solution& sol) {
  std::vector<char> fixed_region(m.region_names.size(), 0);
  for (const fea::Constraint& c : model.constraints) {
    const int r = m.region_index(c.region);
    if (r >= 0) fixed_region[r] = 1;
  }
  std::vector<char> supported(m.nodes.size(), 0);
  for (long f = 0; f < m.num_faces(); ++f)
    if (fixed_region[m.face_region[f]])
      for (int a = 0; a < m.nodes_per_face(); ++a) supported[m.face(f)[a]] = 1;
  std::vector<char> near(m.nodes.size(), 0);
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* t = m.tet(e);
    bool touches = false;
    for (int a = 0; a < m.nodes_per_tet() && !touches; ++a) touches = supported[t[a]];
    if (touches)
      for (int a = 0; a < m.nodes_per_tet(); ++a) near[t[a]] = 1;
  }
  double peak = 0;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (!near[i]) peak = std::max(peak, sol.node_von_mises[i]);
  return peak;
}

}  // namespace feaprep
