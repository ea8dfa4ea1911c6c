// parts.cpp: a small surface simplified first in parts side by side (parts.h).
//
// A pass on a small surface (fandisk's first has 1,622 candidates, its tenth 102) is a dozen
// steps too short to share between threads: on two threads fandisk took 0.7 x its one-thread
// time, not 0.5 x. So the surface is first cut into stretches across its longest axis, and each
// part runs whole passes on its own (survey, independent set, gather, kernels, apply), one
// thread each. A part removes only vertices whose ring lies strictly inside its stretch, a
// margin away from the cuts; such a removal reads and writes only that ring, so parts never
// touch the same vertex or face. Each keeps its own grid of the faces that reach into its
// stretch (the faces across a cut are never changed by either part) and a 1/k share of the
// volume budget; the zones' lists by face are shared (a part moves only the zones of its own
// rings' faces). The vertices near a cut are left to the passes over the whole surface that
// follow.
// The cuts depend on the surface only, and each part's passes run in its own order, so the
// result is the same on any number of threads and on any backend.
#include "simplify/parts.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "common/parallel_for.h"
#include "simplify/regions.h"

namespace feaprep {
namespace {

// One part's state and books.
struct Part {
  PassState st;
  std::vector<std::uint8_t> faces;  // per face: it reaches into the part's stretch
  std::vector<PassResult> passes;
  std::vector<long> faces_after;  // the part's faces after each pass (those across a cut included)
  long faces_at_start = 0, vertices_at_start = 0;
};

// The cuts: k - 1 positions at the quantiles of x (the live vertices' coordinates along the axis),
// each midway between two distinct coordinates (a CAD part's plane across the axis holds
// thousands of vertices at one coordinate: a cut through it would leave all of them near it).
// Only the quantiles and the next coordinate above each are needed, so x is partitioned around
// them (linear) rather than sorted: the same cuts, and the sort was serial time before the
// parts start (fandisk: 6,475 coordinates).
std::vector<double> place_cuts(std::vector<double> x, int k) {
  std::vector<double> cuts;
  size_t from = 0;  // x[from ..) holds the coordinates not below the last quantile
  for (int p = 1; p < k; ++p) {
    const size_t q = x.size() * p / k;
    if (q < from || q >= x.size()) continue;
    std::nth_element(x.begin() + from, x.begin() + q, x.end());
    // the smallest coordinate above x[q] lies after it (nth_element: none after is below)
    double above = INFINITY;
    for (size_t i = q + 1; i < x.size(); ++i)
      if (x[i] > x[q]) above = std::min(above, x[i]);
    from = q;
    if (!std::isfinite(above)) continue;
    const double c = 0.5 * (x[q] + above);
    if (cuts.empty() || c > cuts.back()) cuts.push_back(c);
  }
  return cuts;
}

}  // namespace

void simplify_in_parts(PassState* whole, const SimplifyOptions& options, kernels::Backend* backend,
                       SimplifySummary* sum) {
  if (options.parts < 2 || options.target_faces > 0 || options.max_passes > 0) return;
  if (whole->live_faces < options.parts_min_faces || whole->live_faces > options.parts_max_faces) return;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Surface& s = *whole->s;
  const Mesh& m = s.mesh;
  const long nv = static_cast<long>(m.n_vertices());

  // the longest axis of the live vertices' box
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (int v : whole->live) {
    lo.minimize(m.point(Mesh::VertexHandle(v)));
    hi.maximize(m.point(Mesh::VertexHandle(v)));
  }
  const Vec3 ext = hi - lo;
  const int axis = longest_axis(ext[0], ext[1], ext[2]);
  // per live vertex its coordinate along the axis (the cuts', and the parts' set-up's)
  std::vector<double> coord(whole->live.size());
  for (size_t i = 0; i < whole->live.size(); ++i) coord[i] = m.point(Mesh::VertexHandle(whole->live[i]))[axis];
  const std::vector<double> cuts = place_cuts(coord, options.parts);
  if (cuts.empty()) return;
  const int k = static_cast<int>(cuts.size()) + 1;
  // Rings stay this far from a cut: far more than the intersection test's tolerance, so a
  // face one part changes never comes within it of another part's new faces.
  const double margin = 1e4 * whole->eps;

  // Side by side, one thread and a backend of its own each (on OpenCL: a queue of its own);
  // in order, with all threads, on a backend that cannot make one.
  std::vector<std::unique_ptr<kernels::Backend>> own(k);
  bool side_by_side = whole->threads > 1;
  for (int p = 0; p < k && side_by_side; ++p) side_by_side = (own[p] = backend->single_threaded()) != nullptr;
  SimplifyOptions part_options = options;
  part_options.compact_below = 0;  // compacting renames every vertex and face: not inside a part

  // What the parts' set-up reads of the mesh, read before they start: once they run, one
  // part's collapses change faces that another's set-up would read. Besides `coord`, per face
  // its stretch along the axis and its region (-1: dead).
  struct FaceSpan {
    double lo = INFINITY, hi = -INFINITY;
    int region = -1;
  };
  // (on all threads: one thread took 0.12 ms for fandisk's faces, the longest step here)
  std::vector<FaceSpan> span(m.n_faces());
  const std::vector<int>& tag = m.property(s.region).data_vector();
  parallel_for(static_cast<long>(span.size()), whole->threads, 4096, [&](long i) {
    const Mesh::FaceHandle f(static_cast<int>(i));
    if (m.status(f).deleted()) return;
    FaceSpan& fs = span[i];
    Mesh::HalfedgeHandle h = m.halfedge_handle(f);
    for (int c = 0; c < 3; ++c, h = m.next_halfedge_handle(h)) {
      const double x = m.point(m.to_vertex_handle(h))[axis];
      fs.lo = std::min(fs.lo, x);
      fs.hi = std::max(fs.hi, x);
    }
    fs.region = tag[i];
  });

  std::vector<Part> parts(k);
  // A part's own state, made on the thread that runs it (side by side, the parts' set-ups
  // then take half the time).
  auto set_up = [&](int p) {
    Part& P = parts[p];
    PassState& ps = P.st;
    const double a = p == 0 ? -INFINITY : cuts[p - 1], b = p == k - 1 ? INFINITY : cuts[p];
    ps.s = whole->s;
    ps.zones = whole->zones;
    ps.table = whole->table;
    ps.inside = {axis, a + margin, b - margin};
    ps.volume.budget = whole->volume.budget / k;
    ps.eval = whole->eval;
    ps.eps = whole->eps;
    ps.closed = whole->closed;
    ps.threads = side_by_side ? 1 : whole->threads;
    ps.stuck.assign(nv, 0);
    ps.dirty.assign(nv, 1);
    ps.blocked.assign(nv, 0);
    for (size_t i = 0; i < whole->live.size(); ++i)
      if (ps.inside.holds(coord[i])) ps.live.push_back(whole->live[i]);
    ps.live_vertices = static_cast<long>(ps.live.size());
    // the faces that reach into the stretch: the part's live faces (a region's last face may
    // be one across a cut, counted in both parts: it stays, as no part changes it)
    // (a face that a part changes lies inside its stretch before and after: the flags hold)
    ps.region_faces.assign(whole->region_faces.size(), 0);
    P.faces.assign(span.size(), 0);
    for (size_t f = 0; f < span.size(); ++f) {
      const FaceSpan& fs = span[f];
      if (fs.region < 0 || fs.hi < a || fs.lo > b) continue;
      P.faces[f] = 1;
      ++ps.region_faces[fs.region];
      ++ps.live_faces;
    }
    ps.grid_faces = P.faces.data();
    P.faces_at_start = ps.live_faces;
    P.vertices_at_start = ps.live_vertices;
  };

  parallel_for(k, side_by_side ? whole->threads : 1, 1, [&](long p) {
    set_up(static_cast<int>(p));
    Part& P = parts[p];
    kernels::Backend* b = side_by_side ? own[p].get() : backend;
    if (side_by_side) b->start_run(whole->table);
    for (;;) {
      const long before = P.st.live_vertices;
      const PassResult r = run_pass(&P.st, part_options, b);
      P.passes.push_back(r);
      P.faces_after.push_back(P.st.live_faces);
      // stop where the whole surface's passes would start on general removal (simplify.cpp)
      if (r.removed() == 0 ||
          (options.general_removal && r.half_edge < options.general_removal_start * before))
        break;
    }
  });

  // the books: the parts' removals, volume and passes, and a part's OpenCL fallback
  for (int p = 0; p < k && side_by_side; ++p)
    if (sum->backend_notice.empty()) sum->backend_notice = own[p]->notice();
  for (Part& P : parts) {
    whole->volume.add(P.st.volume.change);
    whole->live_faces -= P.faces_at_start - P.st.live_faces;
    whole->live_vertices -= P.vertices_at_start - P.st.live_vertices;
    for (size_t i = 0; i < P.passes.size(); ++i)
      book_pass(P.passes[i], P.faces_after[i], static_cast<int>(&P - parts.data()), sum);
    sum->passes_in_parts += static_cast<int>(P.passes.size());
  }
  // (the whole's live list is swept of the removed vertices by its next pass)
  whole->region_faces = count_region_faces(s);
  std::fill(whole->stuck.begin(), whole->stuck.end(), 0);
  whole->dirty.assign(nv, 1);
  whole->grid_ready = false;
  sum->parts = k;
  sum->t_parts = std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace feaprep
