// peers.h: the simplifiers feaprep is measured against, and an independent check of the
// error-zone guarantee, for the benchmarks in tests/bench only.
//
// Every peer simplifies the same triangle soup (read once by feaprep::read_soup) to as few
// faces as its own error bound allows, the bound set to the same absolute zone as ours
// (1.3% of the bounding-box diagonal in bench_simplify.cpp):
//   - meshoptimizer meshopt_simplify: quadric error, no distance guarantee. Its target_error
//     is relative to meshopt_simplifyScale() (the largest bounding-box side, not the
//     diagonal), so the absolute zone is divided by that scale.
//   - OpenMesh Decimater: ModQuadric ranks, ModHausdorff (tolerance = zone, the original
//     points redistributed over the faces after each collapse) and ModNormalFlipping refuse.
//     The closest peer to the zone guarantee; slow (tens of seconds on fandisk).
//   - vtkDecimatePro: PreserveTopology on, absolute error = zone (distance of the vertex to
//     the average plane of its ring, not accumulated: no global guarantee).
// All three keep the positions of the surviving vertices, as our half-edge collapse does.
//
// A peer runs in three steps so that a benchmark times only the simplification: prepare()
// converts the soup into the peer's own structures (not timed), run() simplifies (timed:
// everything from setting up the library's simplifier to a compact result), result()
// returns the simplified mesh as a soup (not timed).
//
// count_outside_zone() is the referee: a CGAL AABB tree over the result's triangles and the
// exact point-triangle distance of every original vertex, independent of feaprep's own
// zone bookkeeping (SimplifySummary::max_zone_use).
#pragma once

#include <memory>
#include <string>

#include "simplify/mesh_io.h"  // feaprep::TriangleSoup

namespace feaprep::bench {

// Bounding-box diagonal of the vertices used by some face (unreferenced ones ignored, as
// validate_soup drops them).
double bbox_diagonal(const TriangleSoup& soup);

// Number of vertices used by some face.
long referenced_vertices(const TriangleSoup& soup);

class Peer {
 public:
  virtual ~Peer() = default;
  virtual std::string name() const = 0;
  // Converts `in` into the peer's own mesh structure; not part of the timing. `in` must
  // outlive run().
  virtual void prepare(const TriangleSoup& in) = 0;
  // Simplifies with an absolute error bound `zone` (model units). Call prepare() first,
  // once per run().
  virtual void run(double zone) = 0;
  // The result of the last run(): the surviving vertices (positions unchanged) and faces.
  virtual TriangleSoup result() const = 0;
  virtual long faces_out() const = 0;
  // What the peer itself reports about its error, in model units; -1 when it reports none.
  virtual double reported_error() const { return -1; }
};

std::unique_ptr<Peer> make_meshopt_peer();    // meshopt_simplify, target_index_count 0
std::unique_ptr<Peer> make_openmesh_peer();   // Decimater: Quadric + Hausdorff + NormalFlipping
std::unique_ptr<Peer> make_vtk_peer();        // vtkDecimatePro

// Distances of the original vertices to the simplified surface.
struct ZoneCount {
  long checked = 0;       // original vertices measured (those used by some face)
  long outside = 0;       // farther than the zone from every result triangle
  double max_distance = 0;
  double max_ratio = 0;   // max_distance / zone; infinite when the result has no triangles
  long degenerate_faces = 0;  // result triangles skipped by the tree (zero area)
};

// For every vertex of `original` used by some face: its distance to the nearest triangle of
// `result` (CGAL AABB tree, Simple_cartesian<double>); counts those with distance > zone.
// Runs on all OpenMP threads.
ZoneCount count_outside_zone(const TriangleSoup& original, const TriangleSoup& result,
                             double zone);

}  // namespace feaprep::bench
