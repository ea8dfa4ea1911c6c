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
 * One pass runs
 *   edges                   one work-item per candidate: master values, the 4 sharpest
 *                           edges, volume variation and flip test, ranked by |dV| (5.4);
 *   zones, conclude         per round r = 0..3, for the candidates still undecided: the zone
 *                           tests of ranked edge r (5.5), one work-item per chunk of at most
 *                           a fixed number of zones of one candidate (a late candidate with
 *                           thousands of zones is spread over many work-items, so they stay
 *                           balanced); then one work-item per candidate concludes: the edge
 *                           keeps every zone (chosen) or the candidate goes on to round r+1.
 * The rounds stop where the CPU backend stops: at the first edge that keeps every zone.
 */

#define ZONES_UNTESTED 2 /* kernels::kZonesUntested */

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

/* Paper 5.4 (master values, edge ordering) and 4.3 (volume variation, flip test). Writes the
 * ranked edges of every candidate and lists those with at least one edge for round 0. */
__kernel void edges(int n_cand, __global const int* cand_n, __global const uchar* cand_open,
                    __global const uint* cand_allowed, __global const int* cand_ring,
                    __global const real_in* pos, __global const real_in* ring_all, real_in cos_max,
                    real_in min_area_ratio, __global int* n_edges, __global int* slot_out,
                    __global real_in* dvol_out, __global uchar* zones_ok, __global int* chosen,
                    __global int* fail, __global int* list, __global int* list_count) {
  int i = get_global_id(0);
  if (i >= n_cand) return;
  int n = cand_n[i], open = cand_open[i];
  real3 ring[FEAPREP_MAX_VALENCE];
  real master[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_all + cand_ring[i], ring);
  real3 v = v_make(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);

  fp_master_values(n, open, v, ring, master);
  int slots[FEAPREP_EDGES_TRIED];
  int count = fp_pick_edges(n, master, cand_allowed[i], slots);
  real dvol[FEAPREP_EDGES_TRIED];
  int flip_ok[FEAPREP_EDGES_TRIED];
  for (int e = 0; e < count; ++e) {
    dvol[e] = fp_edge_volume(n, open, v, ring, slots[e]);
    flip_ok[e] = fp_edge_flip_ok(n, open, v, ring, slots[e], cos_max, min_area_ratio);
  }
  int order[FEAPREP_EDGES_TRIED];
  int ranked = fp_rank_edges(count, dvol, flip_ok, order);
  for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
    slot_out[FEAPREP_EDGES_TRIED * i + m] = m < ranked ? slots[order[m]] : 0;
    dvol_out[FEAPREP_EDGES_TRIED * i + m] = m < ranked ? dvol[order[m]] : 0;
    zones_ok[FEAPREP_EDGES_TRIED * i + m] = 0;
  }
  n_edges[i] = ranked;
  chosen[i] = -1;
  fail[i] = 0;
  if (ranked > 0) list[atomic_inc(list_count)] = i;
}

/* Paper 5.5, the zone tests of ranked edge `round` for one chunk of one candidate's zones:
 * for each zone the box test (intersect2D) and then the exact sphere-triangle test
 * (intersect3D), both in fp_zone_face_tris. The box test is not a launch of its own: that
 * would write a box mask per zone and face to global memory only to read it back. A lost zone
 * marks the candidate failed for this round. */
__kernel void zones(int n_items, int round, __global const int* item_cand, __global const int* item_zone,
                    int chunk, __global const int* cand_n, __global const uchar* cand_open,
                    __global const int* cand_ring, __global const int* cand_zone,
                    __global const real_in* ring_all, __global const int* slot,
                    __global const int* zone_id, __global const char* zone_hint,
                    __global const real_in* sphere, __global int* zone_face, __global int* fail) {
  int it = get_global_id(0);
  if (it >= n_items) return;
  int i = item_cand[it];
  int n = cand_n[i], open = cand_open[i];
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_all + cand_ring[i], ring);
  int j = slot[FEAPREP_EDGES_TRIED * i + round];
  fp_tri tri[FEAPREP_MAX_VALENCE];
  fp_new_tris(n, open, ring, j, tri);
  int z0 = item_zone[it], z1 = min(z0 + chunk, cand_zone[i + 1]);
  for (int z = z0; z < z1; ++z) {
    __global const real_in* s = sphere + 4 * (size_t)zone_id[z];
    int k = fp_zone_face_tris(n, open, tri, j, v_make(s[0], s[1], s[2]), s[3], zone_hint[z]);
    zone_face[z] = k;
    if (k < 0) {
      fail[i] = 1; /* every writer writes the same value */
      return;
    }
  }
}

/* concludeKernel (paper 5.5): a listed candidate whose zones all hit a new face chooses edge
 * `round`; the others go on to the next round if they have another ranked edge. */
__kernel void conclude(int n_list, int round, __global const int* list, __global const int* n_edges,
                       __global uchar* zones_ok, __global int* chosen, __global int* fail,
                       __global int* next_list, __global int* next_count) {
  int t = get_global_id(0);
  if (t >= n_list) return;
  int i = list[t];
  if (!fail[i]) {
    zones_ok[FEAPREP_EDGES_TRIED * i + round] = 1;
    chosen[i] = round;
    for (int m = round + 1; m < n_edges[i]; ++m) zones_ok[FEAPREP_EDGES_TRIED * i + m] = ZONES_UNTESTED;
    return;
  }
  zones_ok[FEAPREP_EDGES_TRIED * i + round] = 0;
  fail[i] = 0;
  if (round + 1 < n_edges[i]) next_list[atomic_inc(next_count)] = i;
}
