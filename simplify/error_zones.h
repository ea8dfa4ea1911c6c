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
//
// Faces -> zones: each face's active zones are a list threaded through the zones (first,
// next), kept up to date by every removal (move_ring). A pass reads the zones of its
// candidates' ring faces from it as they are; the index it replaces was made again by every
// pass from the whole zone table (a counting sort: 4% of fandisk's instructions, 3 ms per late
// pass on the 1.76-million-face part, for a few candidates).
struct ErrorZones {
  // per zone: center (the vertex's original position) and radius, 4 doubles (the kernels'
  // ZoneTable)
  std::vector<double> sphere;
  std::vector<int> face;        // per zone: assigned face idx, -1 = inactive
  // per vertex idx: its zone (the vertex's index as built, until the mesh is compacted between
  // passes: compact_state.cpp)
  std::vector<int> of_vertex;
  // per face idx: its first zone (-1: none) and how many it has; per zone: the next zone on its
  // face (-1: the last)
  std::vector<int> first, count, next;

  OpenMesh::Vec3d center(int z) const { return {sphere[4 * z], sphere[4 * z + 1], sphere[4 * z + 2]}; }
  double radius(int z) const { return sphere[4 * z + 3]; }

  // Every zone inactive, every face without zones.
  void init(const Surface& s, const std::vector<double>& radii, int threads);
  // The lists made again from `face` (each in increasing zone order), for a mesh of n_faces
  // face slots.
  void index_faces(long n_faces);
  int zones_on(int f) const { return f < static_cast<int>(count.size()) ? count[f] : 0; }
  template <class Fn>
  void for_each_on(int f, Fn&& fn) const {
    if (f >= static_cast<int>(first.size())) return;
    for (int z = first[f]; z >= 0; z = next[z]) fn(z);
  }
  // A removal re-tiled a ring: the faces `cleared` (the ring's, before) lose their zones, and
  // zone ids[i] goes to face to[i]. ids must hold every zone of the cleared faces (a pass's
  // candidate carries them all: batch.cpp). Two callers may run side by side on rings that
  // share no face; only a face beyond the arrays' end (general removal's new faces, never in
  // side-by-side scopes) grows them.
  void move_ring(const int* cleared, int n_cleared, const int* ids, const int* to, int n);
  // Does every list hold exactly the zones whose face it is? (A check, O(zones + faces).)
  bool lists_match_faces() const;
};

// Largest (distance from a zone's center to its assigned face) / radius, over active zones.
double max_zone_use(const Mesh& m, const ErrorZones& zones, int threads);

}  // namespace feaprep
