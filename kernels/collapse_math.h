/* collapse_math.h: all per-candidate math of the error-zone simplifier, written once.
 *
 * Paper (shared/seed-paper.txt, docs/theory/simplification.md): sections 4.3 (choose the
 * half-edge collapse), 4.4 (decimation criteria), 5.4 (ordering the edges) and 5.5 (zone
 * tests). This header compiles as OpenCL C (the __kernel wrappers in candidates.cl) and as
 * C++ (the CPU reference backend, cpu_backend.cpp), so the two cannot drift apart.
 *
 * Rules for this file (STYLE.md): C99 style, no STL, references, templates, recursion or
 * allocation; inputs are values and small private arrays bounded by FEAPREP_MAX_VALENCE; no
 * address-space qualifiers (__global lives only in the .cl file); no FMA contraction; no
 * sqrt or division in any decision that the backends must agree on except where said.
 *
 * The candidate. v is the vertex to remove; u_0 .. u_{n-1} its 1-ring in counter-clockwise
 * order seen from outside, so the ring faces f_k = (v, u_k, u_{k+1}) keep the mesh's
 * orientation (indices mod n). For an open ring (v on a surface boundary) the faces are
 * f_0 .. f_{n-2} and (v,u_0), (v,u_{n-1}) are the boundary edges.
 *
 *          u_{k+1}
 *           /  \          half-edge collapse of v into u_j: f_{j-1} and f_j vanish,
 *          / f_k\         every other f_k becomes (u_j, u_k, u_{k+1}) and keeps its slot k
 *        v ------ u_k     (that is how faces keep their identity and regions survive).
 */
#ifndef FEAPREP_COLLAPSE_MATH_H
#define FEAPREP_COLLAPSE_MATH_H

/* Largest valence handled by the kernels; a vertex of higher valence is not a candidate. */
#define FEAPREP_MAX_VALENCE 32
/* Number of sharpest ring edges considered per candidate (paper 4.3: "only the four"). */
#define FEAPREP_EDGES_TRIED 4

#ifdef __OPENCL_VERSION__
#pragma OPENCL FP_CONTRACT OFF
#ifdef FEAPREP_FLOAT
typedef float real;
typedef float3 real3;
#else
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#endif
#define FP_FN static inline
FP_FN real3 v_make(real x, real y, real z) { return (real3)(x, y, z); }
#else /* C++ */
typedef double real;
typedef struct { double x, y, z; } real3;
#define FP_FN static inline
FP_FN real3 v_make(real x, real y, real z) { real3 r = {x, y, z}; return r; }
#endif

/* Same-named helpers in both languages, spelled out component by component so that the
 * rounding is the same everywhere (OpenCL's built-in dot/cross may fuse). */
FP_FN real3 v_sub(real3 a, real3 b) { return v_make(a.x - b.x, a.y - b.y, a.z - b.z); }
FP_FN real3 v_add(real3 a, real3 b) { return v_make(a.x + b.x, a.y + b.y, a.z + b.z); }
FP_FN real3 v_scale(real3 a, real s) { return v_make(a.x * s, a.y * s, a.z * s); }
FP_FN real v_dot(real3 a, real3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
FP_FN real3 v_cross(real3 a, real3 b) {
  return v_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
FP_FN real v_len2(real3 a) { return v_dot(a, a); }
FP_FN real fp_min(real a, real b) { return a < b ? a : b; }
FP_FN real fp_max(real a, real b) { return a > b ? a : b; }
FP_FN real fp_abs(real a) { return a < 0 ? -a : a; }

/* Number of ring faces: n for a closed ring, n-1 for an open one. */
FP_FN int fp_ring_faces(int n, int open) { return open ? n - 1 : n; }

/* Area-weighted normal of triangle (a, b, c): (b - a) x (c - a). */
FP_FN real3 fp_face_normal(real3 a, real3 b, real3 c) { return v_cross(v_sub(b, a), v_sub(c, a)); }

/* 1 when ring face slot k survives the collapse into u_j (it is neither f_{j-1} nor f_j). */
FP_FN int fp_face_survives(int n, int open, int j, int k) {
  int before = j - 1;
  if (before < 0) before = open ? -1 : n - 1;
  return k != j && k != before;
}

/* Normals of the ring faces: nrm[k] = n(f_k) = (u_k - v) x (u_{k+1} - v) for every slot
 * k < fp_ring_faces. The master values, and the volume variation and flip test of each edge
 * tried, all start from these: a candidate computes them once and hands them to the *_nrm
 * functions below (for a valence-6 vertex that is 6 cross products instead of 44). The
 * functions without _nrm compute them first, for callers with one edge to test. */
FP_FN void fp_ring_normals(int n, int open, real3 v, const real3* ring, real3* nrm) {
  int nf = fp_ring_faces(n, open);
  for (int k = 0; k < nf; ++k) nrm[k] = fp_face_normal(v, ring[k], ring[k == n - 1 ? 0 : k + 1]);
}

/* Master value of ring edge (v, u_k) (paper 4.3): the cosine of the angle between the normals
 * of its two faces f_{k-1} and f_k, low for a sharp edge. Only its order matters, so we
 * return the monotone, sqrt-free form sign(d) d^2 / (|n_a|^2 |n_b|^2), d = n_a . n_b.
 * Boundary edges of an open ring have one face; they get 2 (never preferred as sharp). */
FP_FN void fp_master_values_nrm(int n, int open, const real3* nrm, real* master) {
  for (int k = 0; k < n; ++k) {
    if (open && (k == 0 || k == n - 1)) {
      master[k] = 2;
      continue;
    }
    real3 na = nrm[k == 0 ? n - 1 : k - 1];
    real3 nb = nrm[k];
    real d = v_dot(na, nb);
    real den = v_len2(na) * v_len2(nb);
    master[k] = den > 0 ? (d < 0 ? -d * d : d * d) / den : 2;
  }
}
FP_FN void fp_master_values(int n, int open, real3 v, const real3* ring, real* master) {
  real3 nrm[FEAPREP_MAX_VALENCE];
  fp_ring_normals(n, open, v, ring, nrm);
  fp_master_values_nrm(n, open, nrm, master);
}

/* The up-to-FEAPREP_EDGES_TRIED allowed ring edges with the lowest master values, lowest
 * first, ties broken by the lower slot (deterministic). allowed: bit k set when the collapse
 * into u_k is permitted (regions, boundaries). Returns how many slots were written. */
FP_FN int fp_pick_edges(int n, const real* master, unsigned int allowed, int* slots) {
  int count = 0;
  for (int k = 0; k < n; ++k) {
    if (!((allowed >> k) & 1u)) continue;
    /* insertion into the sorted list of at most FEAPREP_EDGES_TRIED */
    int pos = count;
    while (pos > 0 && master[slots[pos - 1]] > master[k]) --pos;
    if (pos >= FEAPREP_EDGES_TRIED) continue;
    int last = count < FEAPREP_EDGES_TRIED ? count : FEAPREP_EDGES_TRIED - 1;
    for (int m = last; m > pos; --m) slots[m] = slots[m - 1];
    slots[pos] = k;
    if (count < FEAPREP_EDGES_TRIED) ++count;
  }
  return count;
}

/* Signed volume change of collapsing v into u_j (paper 4.3, "local volume variation").
 * With V = 1/6 sum_f a . (b x c) over the closed surface and the reference point at v,
 * every old ring face contributes zero, so
 *   dV = 1/6 sum_{k surviving} (u_j - v) . ((u_k - v) x (u_{k+1} - v)) = 1/6 sum (u_j - v) . n(f_k).
 * Positive: the simplified solid is larger. (docs/theory/simplification.md, eq. (2)) */
FP_FN real fp_edge_volume_nrm(int n, int open, real3 v, const real3* ring, const real3* nrm, int j) {
  real sum = 0;
  real3 a = v_sub(ring[j], v);
  int nf = fp_ring_faces(n, open);
  for (int k = 0; k < nf; ++k) {
    if (!fp_face_survives(n, open, j, k)) continue;
    sum += v_dot(a, nrm[k]);
  }
  return sum / 6;
}
FP_FN real fp_edge_volume(int n, int open, real3 v, const real3* ring, int j) {
  real3 nrm[FEAPREP_MAX_VALENCE];
  fp_ring_normals(n, open, v, ring, nrm);
  return fp_edge_volume_nrm(n, open, v, ring, nrm, j);
}

/* Flip test (paper 4.3): for every surviving face, the angle between its old normal
 * n(v, u_k, u_{k+1}) = nrm[k] and its new normal n(u_j, u_k, u_{k+1}) is at most the
 * tolerance, given as cos_max (cos 80 deg by default). Also rejects new faces whose area is
 * below min_area_ratio times the squared length of their longest edge (slivers TetGen
 * rejects). The comparison d >= cos_max |n_old| |n_new| is done squared, so no sqrt is needed. */
FP_FN int fp_edge_flip_ok_nrm(int n, int open, const real3* ring, const real3* nrm, int j, real cos_max,
                              real min_area_ratio) {
  int nf = fp_ring_faces(n, open);
  for (int k = 0; k < nf; ++k) {
    if (!fp_face_survives(n, open, j, k)) continue;
    int kp = k == n - 1 ? 0 : k + 1;
    real3 n_old = nrm[k];
    real3 n_new = fp_face_normal(ring[j], ring[k], ring[kp]);
    real l_new = v_len2(n_new);
    real e0 = v_len2(v_sub(ring[k], ring[j]));
    real e1 = v_len2(v_sub(ring[kp], ring[k]));
    real e2 = v_len2(v_sub(ring[j], ring[kp]));
    real emax = fp_max(e0, fp_max(e1, e2));
    /* |n_new| = 2 area; require 2 area > 2 ratio * emax, compared squared */
    if (!(l_new > 4 * min_area_ratio * min_area_ratio * emax * emax)) return 0;
    real d = v_dot(n_old, n_new);
    real rhs = cos_max * cos_max * v_len2(n_old) * l_new;
    if (cos_max >= 0) {
      if (!(d > 0 && d * d >= rhs)) return 0;
    } else {
      if (d < 0 && d * d > rhs) return 0;
    }
  }
  return 1;
}
FP_FN int fp_edge_flip_ok(int n, int open, real3 v, const real3* ring, int j, real cos_max, real min_area_ratio) {
  real3 nrm[FEAPREP_MAX_VALENCE];
  fp_ring_normals(n, open, v, ring, nrm);
  return fp_edge_flip_ok_nrm(n, open, ring, nrm, j, cos_max, min_area_ratio);
}

/* A triangle (a, b, c) with what every distance and ball test against it reuses: its edge
 * vectors, normal and box. The zone tests make one per new triangle of a candidate edge and
 * test all the zones against it, instead of recomputing these for every zone. */
typedef struct {
  real3 a, b, c;
  real3 ab, ac, bc, ca; /* b - a, c - a, c - b, a - c */
  real3 n;              /* ab x ac */
  real nn;              /* |n|^2 */
  real3 lo, hi;         /* bounding box */
} fp_tri;

FP_FN fp_tri fp_tri_make(real3 a, real3 b, real3 c) {
  fp_tri t;
  t.a = a;
  t.b = b;
  t.c = c;
  t.ab = v_sub(b, a);
  t.ac = v_sub(c, a);
  t.bc = v_sub(c, b);
  t.ca = v_sub(a, c);
  t.n = v_cross(t.ab, t.ac);
  t.nn = v_len2(t.n);
  t.lo = v_make(fp_min(a.x, fp_min(b.x, c.x)), fp_min(a.y, fp_min(b.y, c.y)), fp_min(a.z, fp_min(b.z, c.z)));
  t.hi = v_make(fp_max(a.x, fp_max(b.x, c.x)), fp_max(a.y, fp_max(b.y, c.y)), fp_max(a.z, fp_max(b.z, c.z)));
  return t;
}

/* Squared distance from p to triangle t: the closest-point construction of Ericson,
 * "Real-Time Collision Detection", 5.1.5, by Voronoi regions. */
FP_FN real fp_point_tri_dist2(real3 p, const fp_tri* t) {
  real3 ab = t->ab, ac = t->ac, ap = v_sub(p, t->a);
  real d1 = v_dot(ab, ap), d2 = v_dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return v_len2(ap); /* vertex a */
  real3 bp = v_sub(p, t->b);
  real d3 = v_dot(ab, bp), d4 = v_dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return v_len2(bp); /* vertex b */
  real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) { /* edge ab */
    real s = d1 / (d1 - d3);
    return v_len2(v_sub(ap, v_scale(ab, s)));
  }
  real3 cp = v_sub(p, t->c);
  real d5 = v_dot(ab, cp), d6 = v_dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return v_len2(cp); /* vertex c */
  real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) { /* edge ac */
    real s = d2 / (d2 - d6);
    return v_len2(v_sub(ap, v_scale(ac, s)));
  }
  real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) { /* edge bc */
    real s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return v_len2(v_sub(bp, v_scale(t->bc, s)));
  }
  /* interior: distance to the plane */
  real h = v_dot(ap, t->n);
  return h * h / t->nn;
}

FP_FN real fp_point_triangle_dist2(real3 p, real3 a, real3 b, real3 c) {
  fp_tri t = fp_tri_make(a, b, c);
  return fp_point_tri_dist2(p, &t);
}

/* Squared distance from p to segment ab. */
FP_FN real fp_segment_point_dist2(real3 p, real3 a, real3 b) {
  real3 ab = v_sub(b, a), ap = v_sub(p, a);
  real t = v_dot(ap, ab);
  if (t <= 0) return v_len2(ap);
  real l = v_len2(ab);
  if (t >= l) return v_len2(v_sub(p, b));
  return v_len2(ap) - t * t / l;
}
/* Does the ball (p, r) meet triangle t? The same answer as fp_point_tri_dist2(p, t) <= r^2,
 * reached faster for the two common cases: the ball far from the triangle's plane (no), and
 * the center above the triangle's interior (yes, once the plane is within r). Only the rest
 * needs the edge distances. */
FP_FN int fp_ball_meets_tri(real3 p, real r, const fp_tri* t) {
  real h = v_dot(v_sub(p, t->a), t->n);
  real r2 = r * r;
  if (h * h > r2 * t->nn) return 0; /* farther than r from the plane */
  if (t->nn > 0 && v_dot(v_cross(t->ab, v_sub(p, t->a)), t->n) >= 0 &&
      v_dot(v_cross(t->bc, v_sub(p, t->b)), t->n) >= 0 && v_dot(v_cross(t->ca, v_sub(p, t->c)), t->n) >= 0)
    return 1; /* above the interior, within r of the plane */
  return fp_segment_point_dist2(p, t->a, t->b) <= r2 || fp_segment_point_dist2(p, t->b, t->c) <= r2 ||
         fp_segment_point_dist2(p, t->c, t->a) <= r2;
}

FP_FN int fp_ball_meets_triangle(real3 p, real r, real3 a, real3 b, real3 c) {
  fp_tri t = fp_tri_make(a, b, c);
  return fp_ball_meets_tri(p, r, &t);
}

/* Cheap box test (paper 5.5, intersect2D): does the sphere's bounding box overlap the
 * triangle's bounding box? */
FP_FN int fp_sphere_tri_box_overlap(real3 p, real r, const fp_tri* t) {
  /* the six tests and-ed together, not branched on: which fails is unpredictable (written as
   * "not below" and "not above", so that a NaN passes, as a branch on each would let it) */
  return !(p.x + r < t->lo.x) & !(p.x - r > t->hi.x) & !(p.y + r < t->lo.y) & !(p.y - r > t->hi.y) &
         !(p.z + r < t->lo.z) & !(p.z - r > t->hi.z);
}

/* A zone stays on its (changed) face while that face still passes within this fraction of
 * the zone's radius of the center; beyond it the zone moves to the nearest new face. Keeping
 * a zone on a face it only just touches would let the next collapse of that face lose it,
 * while the nearest face leaves it the most room. Measured (volume criterion off, zone
 * 1.3%): 0.3 to 0.7 give the same faces on fandisk, anc101, rocker-arm and the bracket,
 * flange and plate parts (1,194 in all; 1.0, "keep while it meets", gave 1,198: fandisk 122
 * instead of 116, rocker-arm 214 instead of 220); 0.7 tests the fewest zones in full. */
#define FEAPREP_ZONE_KEEP 0.7

/* The new triangles of the collapse into u_j by ring face slot: tri[k] = (u_j, u_k, u_{k+1})
 * for every surviving slot k (the others are left unset). */
FP_FN void fp_new_tris(int n, int open, const real3* ring, int j, fp_tri* tri) {
  int nf = fp_ring_faces(n, open);
  for (int k = 0; k < nf; ++k) {
    if (!fp_face_survives(n, open, j, k)) continue;
    int kp = k == n - 1 ? 0 : k + 1;
    tri[k] = fp_tri_make(ring[j], ring[k], ring[kp]);
  }
}

/* Zone test for one error zone (center c, radius r) and the collapse into u_j (paper 5.5,
 * intersect2D then intersect3D): a surviving face slot k whose new triangle
 * (u_j, u_k, u_{k+1}) = tri[k] (fp_new_tris) the sphere intersects, or -1 when the zone would
 * be lost. hint is the slot of the zone's current face (-1: none): when that face survives and
 * still passes within FEAPREP_ZONE_KEEP r of the center, the zone stays there (one test
 * instead of n - 2). When it is one of the two faces that vanish, the face next to it around
 * v is tried the same way: it takes the vanished face's place (a third of a late pass's zones
 * are on those two faces; on the 200k bracket this took the kernels from 1.04 to 0.91 billion
 * instructions, with the same meshes on every part tried). Otherwise the nearest intersecting
 * new triangle is taken, ties to the lower slot. */
FP_FN int fp_zone_face_tris(int n, int open, const fp_tri* tri, int j, real3 c, real r, int hint) {
  real r2 = r * r;
  if (hint >= 0 && !fp_face_survives(n, open, j, hint)) {
    /* the zone's face is one of the two at the collapsed edge (slots j and j - 1): first the
     * face beyond its other edge from v, which the collapse stretches over the vanished one */
    int k = hint == j ? hint + 1 : hint - 1;
    if (!open) k = k < 0 ? k + n : (k >= n ? k - n : k);
    hint = k >= 0 && k < fp_ring_faces(n, open) && fp_face_survives(n, open, j, k) ? k : -1;
  }
  if (hint >= 0 && fp_face_survives(n, open, j, hint)) {
    if (fp_ball_meets_tri(c, FEAPREP_ZONE_KEEP * r, &tri[hint])) return hint;
  }
  int best = -1;
  real best_d2 = 0;
  int nf = fp_ring_faces(n, open);
  for (int k = 0; k < nf; ++k) {
    if (!fp_face_survives(n, open, j, k)) continue;
    if (!fp_sphere_tri_box_overlap(c, r, &tri[k])) continue;
    real d2 = fp_point_tri_dist2(c, &tri[k]);
    if (d2 <= r2 && (best < 0 || d2 < best_d2)) {
      best = k;
      best_d2 = d2;
    }
  }
  return best;
}

/* fp_zone_face_tris for a single zone (the new triangles made here). */
FP_FN int fp_zone_face(int n, int open, const real3* ring, int j, real3 c, real r, int hint) {
  fp_tri tri[FEAPREP_MAX_VALENCE];
  fp_new_tris(n, open, ring, j, tri);
  return fp_zone_face_tris(n, open, tri, j, c, r, hint);
}

/* Orders the edges that passed the flip test by |volume variation|, smallest first
 * (paper 4.3: the local volume change chooses among the sharp edges); ties keep the
 * master-value order. order[] receives indices into slots/dvol. Returns the count. */
FP_FN int fp_rank_edges(int count, const real* dvol, const int* flip_ok, int* order) {
  int m = 0;
  for (int e = 0; e < count; ++e) {
    if (!flip_ok[e]) continue;
    int pos = m;
    while (pos > 0 && fp_abs(dvol[order[pos - 1]]) > fp_abs(dvol[e])) {
      order[pos] = order[pos - 1];
      --pos;
    }
    order[pos] = e;
    ++m;
  }
  return m;
}

/* The edges a candidate tries, by volume (paper 5.4, 4.3): the ring's face normals nrm, the
 * up-to-FEAPREP_EDGES_TRIED sharpest allowed edges (slots), their volume variations (dvol) and
 * the order of all of them by |dV|, smallest first, ties in master order (order[] indexes slots
 * and dvol). Returns their count. The flip test is left to the caller, in that order (the edges
 * that pass it come in the order fp_rank_edges gives them alone). */
FP_FN int fp_edges_by_volume(int n, int open, real3 v, const real3* ring, unsigned int allowed, real3* nrm,
                             int* slots, real* dvol, int* order) {
  fp_ring_normals(n, open, v, ring, nrm);
  real master[FEAPREP_MAX_VALENCE];
  fp_master_values_nrm(n, open, nrm, master);
  int count = fp_pick_edges(n, master, allowed, slots);
  int any[FEAPREP_EDGES_TRIED];
  for (int e = 0; e < count; ++e) {
    dvol[e] = fp_edge_volume_nrm(n, open, v, ring, nrm, slots[e]);
    any[e] = 1;
  }
  fp_rank_edges(count, dvol, any, order);
  return count;
}

#endif /* FEAPREP_COLLAPSE_MATH_H */
