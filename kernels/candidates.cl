/* candidates.cl: the OpenCL kernels of the simplifier (paper 5.4-5.5), thin __kernel
 * wrappers around kernels/collapse_math.h, which the host prepends to this text when it
 * builds the program (kernels/opencl_source.cpp.in). Every function that decides anything is
 * in collapse_math.h, shared with the CPU reference backend (cpu_backend.cpp), so the two
 * give the same bits.
 *
 * The candidates of a pass are laid out flat, row after row (kernels/layout.h): candidate i
 * has valence cand_n[i], its position at pos[3 i], its ring at ring[cand_ring[i]] (3 n
 * values) and its zones zone_id[cand_zone[i] .. cand_zone[i + 1]).
 *
 * A candidate with few zones (at most `whole_zones`: nearly all of an early pass) is one
 * work-item of `whole`, which does all of it. A candidate with more (late passes: a few
 * candidates with thousands of zones each) is split across work-items as in paper 5.5:
 *   edges                  one work-item per candidate: master values, the 4 sharpest edges,
 *                          volume variation and flip test, ranked by |dV| (5.4, 4.3);
 *   zones, conclude        for rounds r = 0..3: the zone tests of ranked edge r, one work-item
 *                          per chunk of `chunk` zones; then one work-item per candidate
 *                          concludes: the edge keeps every zone (chosen), or the candidate
 *                          goes on to round r + 1.
 * Either way a candidate stops where the CPU backend stops: at the first ranked edge that
 * keeps every zone. All launches of a pass are queued at once; work-items of candidates that
 * are done return at once.
 */

#define ZONES_UNTESTED 2 /* kernels::kZonesUntested */
#define FLIP_UNTESTED 3  /* kernels::kFlipUntested */

/* What the host's buffers hold: doubles, or floats for the float build (a device without
 * cl_khr_fp64 has no double at all, so the host converts). */
#ifdef FEAPREP_FLOAT
typedef float real_in;
#else
typedef double real_in;
#endif

FP_FN void load_ring(int n, __global const real_in* src, real3* ring) {
  for (int k = 0; k < n; ++k) ring[k] = v_make(src[3 * k], src[3 * k + 1], src[3 * k + 2]);
}

/* Master values, edge choice, volume variation and flip test of candidate i (paper 5.4, 4.3):
 * writes its ranked edges and resets its verdict. Returns the number of ranked edges. */
FP_FN int rank_candidate(int i, int n, int open, const real3* ring, __global const uint* cand_allowed,
                         __global const real_in* pos, real cos_max, real min_area_ratio,
                         __global int* n_edges, __global int* slot_out, __global real_in* dvol_out,
                         __global uchar* zones_ok, __global int* chosen) {
  real3 v = v_make(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
  real3 nrm[FEAPREP_MAX_VALENCE];
  int slots[FEAPREP_EDGES_TRIED], order[FEAPREP_EDGES_TRIED];
  real dvol[FEAPREP_EDGES_TRIED];
  int count = fp_edges_by_volume(n, open, v, ring, cand_allowed[i], nrm, slots, dvol, order);
  /* the edges that pass the flip test, in that order */
  int ranked = 0;
  for (int m = 0; m < count; ++m) {
    int e = order[m];
    if (!fp_edge_flip_ok_nrm(n, open, ring, nrm, slots[e], cos_max, min_area_ratio)) continue;
    slot_out[FEAPREP_EDGES_TRIED * i + ranked] = slots[e];
    dvol_out[FEAPREP_EDGES_TRIED * i + ranked] = dvol[e];
    ++ranked;
  }
  for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
    if (m >= ranked) {
      slot_out[FEAPREP_EDGES_TRIED * i + m] = 0;
      dvol_out[FEAPREP_EDGES_TRIED * i + m] = 0;
    }
    zones_ok[FEAPREP_EDGES_TRIED * i + m] = 0;
  }
  n_edges[i] = ranked;
  chosen[i] = -1;
  return ranked;
}

/* Zone tests of zones z0 .. z1-1 against the new triangles of the collapse into u_j (paper
 * 5.5: per zone the box test, intersect2D, then the exact sphere-triangle test, intersect3D,
 * both in fp_zone_face_tris). Writes each zone's new face; returns 0 at the first zone lost. */
FP_FN int test_zones(int n, int open, const fp_tri* tri, int j, int z0, int z1, __global const int* zone_id,
                     __global const char* zone_hint, __global const real_in* sphere, __global int* zone_face) {
  for (int z = z0; z < z1; ++z) {
    /* a candidate's zones lie all over a table far larger than the caches: fetch ahead (as
     * the CPU backend does) */
#ifdef FEAPREP_BUILTIN_PREFETCH
    if (z + 8 < z1) __builtin_prefetch(sphere + 4 * (size_t)zone_id[z + 8]);
#else
    if (z + 8 < z1) prefetch(sphere + 4 * (size_t)zone_id[z + 8], 4);
#endif
    __global const real_in* s = sphere + 4 * (size_t)zone_id[z];
    int k = fp_zone_face_tris(n, open, tri, j, v_make(s[0], s[1], s[2]), s[3], zone_hint[z]);
    zone_face[z] = k;
    if (k < 0) return 0;
  }
  return 1;
}

/* A candidate with at most `whole_zones` zones, whole: the CPU backend's evaluate_candidate. */
__kernel void whole(int n_cand, int whole_zones, __global const int* cand_n, __global const uchar* cand_open,
                    __global const uint* cand_allowed, __global const int* cand_ring,
                    __global const int* cand_zone, __global const real_in* pos,
                    __global const real_in* ring_all, real_in cos_max, real_in min_area_ratio,
                    __global const int* zone_id, __global const char* zone_hint,
                    __global const real_in* sphere, __global int* n_edges, __global int* slot,
                    __global real_in* dvol, __global uchar* zones_ok, __global int* chosen,
                    __global int* zone_face) {
  int i = get_global_id(0);
  if (i >= n_cand) return;
  int z0 = cand_zone[i], z1 = cand_zone[i + 1];
#ifdef FEAPREP_BUILTIN_PREFETCH
  /* the own zone of a candidate a few ahead: candidates come flattest first, so their zones
   * lie all over the table */
  if (i + 8 < n_cand) __builtin_prefetch(sphere + 4 * (size_t)zone_id[cand_zone[i + 8]]);
#endif
  if (z1 - z0 > whole_zones) return; /* split: edges, zones, conclude */
  int n = cand_n[i], open = cand_open[i];
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_all + cand_ring[i], ring);
  /* as the CPU backend's evaluate_candidate: every edge tried ranked by |dV|, then the flip
   * test and the zone tests in that order up to the first edge that passes both; the edges
   * after it listed without their flip test (FLIP_UNTESTED; the split path below lists only
   * those that pass it, ZONES_UNTESTED: the apply step tries the same edges either way) */
  real3 v = v_make(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
  real3 nrm[FEAPREP_MAX_VALENCE];
  int slots[FEAPREP_EDGES_TRIED], order[FEAPREP_EDGES_TRIED];
  real dv[FEAPREP_EDGES_TRIED];
  int count = fp_edges_by_volume(n, open, v, ring, cand_allowed[i], nrm, slots, dv, order);
  int listed = 0, won = -1;
  fp_tri tri[FEAPREP_MAX_VALENCE];
  for (int m = 0; m < count; ++m) {
    int j = slots[order[m]];
    if (won < 0 && !fp_edge_flip_ok_nrm(n, open, ring, nrm, j, cos_max, min_area_ratio)) continue;
    int at = FEAPREP_EDGES_TRIED * i + listed;
    slot[at] = j;
    dvol[at] = dv[order[m]];
    if (won >= 0) {
      zones_ok[at] = FLIP_UNTESTED;
    } else {
      fp_new_tris(n, open, ring, j, tri);
      int ok = test_zones(n, open, tri, j, z0, z1, zone_id, zone_hint, sphere, zone_face);
      zones_ok[at] = ok ? 1 : 0;
      if (ok) won = listed;
    }
    ++listed;
  }
  for (int m = listed; m < FEAPREP_EDGES_TRIED; ++m) {
    slot[FEAPREP_EDGES_TRIED * i + m] = 0;
    dvol[FEAPREP_EDGES_TRIED * i + m] = 0;
    zones_ok[FEAPREP_EDGES_TRIED * i + m] = 0;
  }
  n_edges[i] = listed;
  chosen[i] = won;
}

/* A split candidate (split[t]), step 1: its ranked edges; it starts undecided (fail = 0). */
__kernel void edges(int n_split, __global const int* split, __global const int* cand_n,
                    __global const uchar* cand_open, __global const uint* cand_allowed,
                    __global const int* cand_ring, __global const real_in* pos,
                    __global const real_in* ring_all, real_in cos_max, real_in min_area_ratio,
                    __global int* n_edges, __global int* slot, __global real_in* dvol,
                    __global uchar* zones_ok, __global int* chosen, __global int* fail) {
  int t = get_global_id(0);
  if (t >= n_split) return;
  int i = split[t];
  int n = cand_n[i], open = cand_open[i];
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_all + cand_ring[i], ring);
  rank_candidate(i, n, open, ring, cand_allowed, pos, cos_max, min_area_ratio, n_edges, slot, dvol, zones_ok,
                 chosen);
  fail[i] = 0;
}

/* Step 2, round `round`: one chunk of a split candidate's zones against ranked edge `round`,
 * unless the candidate is decided or has no such edge. A lost zone marks it failed. */
__kernel void zones(int n_items, int round, int chunk, __global const int* item_cand,
                    __global const int* item_zone, __global const int* cand_n,
                    __global const uchar* cand_open, __global const int* cand_ring,
                    __global const int* cand_zone, __global const real_in* ring_all,
                    __global const int* n_edges, __global const int* chosen, __global const int* slot,
                    __global const int* zone_id, __global const char* zone_hint,
                    __global const real_in* sphere, __global int* zone_face, volatile __global int* fail) {
  int it = get_global_id(0);
  if (it >= n_items) return;
  int i = item_cand[it];
  /* decided, no such edge, or another chunk has lost a zone already (a stale read only
   * costs the work) */
  if (chosen[i] >= 0 || round >= n_edges[i] || fail[i]) return;
  int n = cand_n[i], open = cand_open[i];
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_all + cand_ring[i], ring);
  int j = slot[FEAPREP_EDGES_TRIED * i + round];
  fp_tri tri[FEAPREP_MAX_VALENCE];
  fp_new_tris(n, open, ring, j, tri);
  int z0 = item_zone[it], z1 = min(z0 + chunk, cand_zone[i + 1]);
  if (!test_zones(n, open, tri, j, z0, z1, zone_id, zone_hint, sphere, zone_face))
    fail[i] = 1; /* every writer writes the same value */
}

/* Step 3, round `round` (concludeKernel, paper 5.5): a split candidate whose zones all hit a
 * new face chooses edge `round`; otherwise it goes on to the next round (fail reset). */
__kernel void conclude(int n_split, int round, __global const int* split, __global const int* n_edges,
                       __global uchar* zones_ok, __global int* chosen, __global int* fail) {
  int t = get_global_id(0);
  if (t >= n_split) return;
  int i = split[t];
  if (chosen[i] >= 0 || round >= n_edges[i]) return;
  if (!fail[i]) {
    zones_ok[FEAPREP_EDGES_TRIED * i + round] = 1;
    chosen[i] = round;
    for (int m = round + 1; m < n_edges[i]; ++m) zones_ok[FEAPREP_EDGES_TRIED * i + m] = ZONES_UNTESTED;
    return;
  }
  zones_ok[FEAPREP_EDGES_TRIED * i + round] = 0;
  fail[i] = 0;
}
