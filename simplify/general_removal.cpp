// general_removal.cpp: the paper's remedy for early termination (section 4.2): when no
// half-edge collapse of a vertex passes, remove it with a general re-triangulation of its
// hole. Of all triangulations of the ring polygon u_0..u_{n-1} we take the one minimising
//     sum over its triangles t of |vol(v, t)|          (docs/theory/simplification.md, eq. (4))
// i.e. the one closest to the removed vertex, by the classic O(n^3) dynamic programme over
// sub-polygons; triangles that are slivers, turn more than the flip angle away from the ring's
// mean normal, or use an edge that already exists elsewhere are forbidden. The winner then
// faces the same tests as a collapse: zones, volume budget, self-intersection.
#include <cmath>
#include <limits>

#include "common/error.h"
#include "simplify/criteria/link_condition.h"
#include "simplify/pass.h"

namespace feaprep {
namespace {

struct Triangulation {
  int tri[FEAPREP_MAX_VALENCE][3];
  int count = 0;
};

}  // namespace

GeneralOutcome try_general_removal(PassState* st, ApplyScope* scope, const SimplifyOptions& options,
                                   const Candidate& c, const Mesh::HalfedgeHandle* h, const int* zone_ids,
                                   int n_zones) {
  Mesh& m = st->s->mesh;
  const int n = c.n;
  if (n < 4 || c.open) return GeneralOutcome::NoTriangulation;  // valence 3: the only triangulation is a collapse
  real3 u[FEAPREP_MAX_VALENCE];
  Mesh::VertexHandle uh[FEAPREP_MAX_VALENCE];
  Mesh::FaceHandle old_face[FEAPREP_MAX_VALENCE];
  const auto& pv = m.point(c.v);
  const real3 v = v_make(pv[0], pv[1], pv[2]);
  real3 mean = v_make(0, 0, 0);
  for (int k = 0; k < n; ++k) {
    uh[k] = m.to_vertex_handle(h[k]);
    old_face[k] = m.face_handle(h[k]);
    const auto& p = m.point(uh[k]);
    u[k] = v_make(p[0], p[1], p[2]);
  }
  for (int k = 0; k < n; ++k) mean = v_add(mean, fp_face_normal(v, u[k], u[(k + 1) % n]));
  const int region = m.property(st->s->region, old_face[0]);

  // allowed triangle (i, k, j), i < k < j: cost |vol(v, t)| or infinity
  const double inf = std::numeric_limits<double>::infinity();
  const double cos_max = st->eval.cos_max_flip;
  auto diagonal_ok = [&](int a, int b) {
    if (b - a == 1 || (a == 0 && b == n - 1)) return true;  // a side of the polygon
    return !edge_exists(m, uh[a], uh[b]);
  };
  auto tri_cost = [&](int i, int k, int j) {
    const real3 nt = fp_face_normal(u[i], u[k], u[j]);
    const double l = v_len2(nt);
    const double emax = fp_max(v_len2(v_sub(u[k], u[i])), fp_max(v_len2(v_sub(u[j], u[k])), v_len2(v_sub(u[i], u[j]))));
    if (!(l > 4 * options.min_area_ratio * options.min_area_ratio * emax * emax)) return inf;
    const double d = v_dot(nt, mean);
    if (!(d > 0 && d * d >= cos_max * cos_max * l * v_len2(mean))) return inf;
    return std::fabs(v_dot(v_sub(u[i], v), v_cross(v_sub(u[k], v), v_sub(u[j], v)))) / 6;
  };
  static thread_local double cost[FEAPREP_MAX_VALENCE][FEAPREP_MAX_VALENCE];
  static thread_local int split[FEAPREP_MAX_VALENCE][FEAPREP_MAX_VALENCE];
  for (int i = 0; i + 1 < n; ++i) cost[i][i + 1] = 0;
  for (int len = 2; len < n; ++len)
    for (int i = 0; i + len < n; ++i) {
      const int j = i + len;
      cost[i][j] = inf;
      split[i][j] = -1;
      if (!diagonal_ok(i, j)) continue;
      for (int k = i + 1; k < j; ++k) {
        const double w = cost[i][k] + cost[k][j];
        if (!(w < inf)) continue;
        const double total = w + tri_cost(i, k, j);
        if (total < cost[i][j]) {
          cost[i][j] = total;
          split[i][j] = k;
        }
      }
    }
  if (!(cost[0][n - 1] < inf)) return GeneralOutcome::NoTriangulation;

  // the triangles, outermost first (each shares an edge with one added before)
  Triangulation tr;
  int stack[FEAPREP_MAX_VALENCE][2], top = 0;
  stack[top][0] = 0;
  stack[top++][1] = n - 1;
  while (top > 0) {
    --top;
    const int i = stack[top][0], j = stack[top][1];
    if (j - i < 2) continue;
    const int k = split[i][j];
    tr.tri[tr.count][0] = i;
    tr.tri[tr.count][1] = k;
    tr.tri[tr.count][2] = j;
    ++tr.count;
    stack[top][0] = i;
    stack[top++][1] = k;
    stack[top][0] = k;
    stack[top++][1] = j;
  }

  // zones: each must touch a new triangle (nearest wins)
  int zone_tri[4096];
  std::vector<int> zone_tri_big;
  int* zt = zone_tri;
  if (n_zones > 4096) {
    zone_tri_big.resize(n_zones);
    zt = zone_tri_big.data();
  }
  fp_tri tri[FEAPREP_MAX_VALENCE];
  for (int t = 0; t < tr.count; ++t) tri[t] = fp_tri_make(u[tr.tri[t][0]], u[tr.tri[t][1]], u[tr.tri[t][2]]);
  for (int z = 0; z < n_zones; ++z) {
    const double* s = &st->zones->sphere[4 * static_cast<size_t>(zone_ids[z])];
    const real3 ctr = v_make(s[0], s[1], s[2]);
    int best = -1;
    double best_d2 = 0;
    for (int t = 0; t < tr.count; ++t) {
      if (!fp_sphere_tri_box_overlap(ctr, s[3], &tri[t])) continue;
      const double d2 = fp_point_tri_dist2(ctr, &tri[t]);
      if (d2 <= s[3] * s[3] && (best < 0 || d2 < best_d2)) {
        best = t;
        best_d2 = d2;
      }
    }
    if (best < 0) return GeneralOutcome::NoTriangulation;
    zt[z] = best;
  }

  // volume: reference point v, old faces contribute zero
  double dv = 0;
  for (int t = 0; t < tr.count; ++t)
    dv += v_dot(v_sub(u[tr.tri[t][0]], v), v_cross(v_sub(u[tr.tri[t][1]], v), v_sub(u[tr.tri[t][2]], v))) / 6;
  if (!scope->admits(dv)) return GeneralOutcome::Refused;

  // self-intersection
  std::vector<TriRef> fresh(tr.count);
  for (int t = 0; t < tr.count; ++t)
    for (int c3 = 0; c3 < 3; ++c3) {
      fresh[t].v[c3] = uh[tr.tri[t][c3]].idx();
      fresh[t].p[c3] = m.point(uh[tr.tri[t][c3]]);
    }
  if (new_faces_intersect(m, st->query_grid(), fresh, c.v, st->eps))
    return GeneralOutcome::Refused;

  // apply: delete v with its faces, fill the hole
  std::vector<int> origin_of(n);
  for (int k = 0; k < n; ++k) origin_of[k] = m.property(st->s->original_face, old_face[k]);
  for (int k = 0; k < n; ++k) {  // their rings change
    st->stuck[uh[k].idx()] = 0;
    st->dirty[uh[k].idx()] = 1;
  }
  if (st->grid_ready)
    for (int k = 0; k < n; ++k) st->grid.retire(old_face[k]);
  m.delete_vertex(c.v, false);
  Mesh::FaceHandle made[FEAPREP_MAX_VALENCE];
  for (int t = 0; t < tr.count; ++t) {
    made[t] = m.add_face(uh[tr.tri[t][0]], uh[tr.tri[t][1]], uh[tr.tri[t][2]]);
    FEAPREP_ASSERT(made[t].is_valid());
    m.property(st->s->region, made[t]) = region;
    m.property(st->s->original_face, made[t]) = origin_of[tr.tri[t][0]];
    if (st->grid_ready) st->grid.add(m, made[t], scope->pool);
  }
  {
    int cleared[FEAPREP_MAX_VALENCE];
    for (int k = 0; k < n; ++k) cleared[k] = old_face[k].idx();
    std::vector<int>& to = scope->zone_to;
    to.resize(n_zones);
    for (int z = 0; z < n_zones; ++z) to[z] = made[zt[z]].idx();
    st->zones->move_ring(cleared, n, zone_ids, to.data(), n_zones);
  }
  scope->delta += dv;
  scope->quota[region] -= 2;
  scope->deleted[region] += 2;
  scope->faces_removed += 2;
  ++scope->vertices_removed;
  return GeneralOutcome::Removed;
}

}  // namespace feaprep
