// error_zones.h: one sphere per original vertex i, centred at its original position with
// radius r_i (paper 4.4). A zone is inactive while its vertex is in the surface (distance
// 0); when the vertex is removed the zone becomes active and is assigned to a face it
// intersects. Every removal must leave each zone of the affected faces touching one of
// the new faces, which is reassigned; so at every moment every original vertex is within r_i
// of its assigned face, and thus of the surface.
#pragma once

#include <vector>

#include "simplify/mesh.h"

namespace feaprep {

// Zones are numbered by the vertex's index in the mesh as built (which follows the Morton
// order of build_surface: zones near in space are near in memory, and the zone table is read
// zone after zone by the kernels); the original vertex index is a property of the vertex.
struct ErrorZones {
  // per zone: center (the vertex's original position) and radius, 4 doubles (the kernels'
  // ZoneTable)
  std::vector<double> sphere;
  std::vector<int> face;        // per zone: assigned face idx, -1 = inactive
  // per vertex idx: its zone (the vertex's index as built, until the mesh is compacted between
  // passes: compact_state.cpp)
  std::vector<int> of_vertex;
  OpenMesh::Vec3d center(int z) const { return {sphere[4 * z], sphere[4 * z + 1], sphere[4 * z + 2]}; }
  double radius(int z) const { return sphere[4 * z + 3]; }

  void init(const Surface& s, const std::vector<double>& radii, int threads);
};

// Faces -> active zones, rebuilt once per pass (CSR). Early passes, whose candidates touch
// most faces, index every face: the zones of face f, in increasing order, are
// items[start[f] .. start[f+1]). Late passes (a few candidates on a part that still numbers
// 1.7 million faces) index only the faces they need, through compact slots: s = slot[f],
// -1 for a face outside the set. A part of the surface simplified on its own (simplify/parts.cpp)
// indexes only its own zones (`subset`: zone ids, ascending); the others none.
struct ZoneIndex {
  std::vector<int> slot, start, items, indexed;
  std::vector<std::vector<int>> next_scratch;  // the indexes' counting sort
  bool compact = false;

  void by_face(const ErrorZones& zones, long n_faces, int threads, const std::vector<int>* subset = nullptr);
  void faces(const ErrorZones& zones, const std::vector<int>& faces, long n_faces, int threads,
             const std::vector<int>* subset = nullptr);
  int zones_on(int f, const int** first) const {
    const int s = !compact ? (f + 1 < static_cast<int>(start.size()) ? f : -1)
                           : (f < static_cast<int>(slot.size()) ? slot[f] : -1);
    if (s < 0) { *first = nullptr; return 0; }
    *first = items.data() + start[s];
    return start[s + 1] - start[s];
  }
  // forget the face slots (the mesh was compacted: faces renamed)
  void clear_slots() {
    slot.clear();
    indexed.clear();
  }
};

// Largest (distance from a zone's center to its assigned face) / radius, over active zones.
double max_zone_use(const Mesh& m, const ErrorZones& zones, int threads);

}  // namespace feaprep
