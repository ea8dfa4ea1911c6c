// collapse_math_probe.cl: calls every function of kernels/collapse_math.h from a __kernel, so
// that compiling this file as OpenCL C 1.2 (double and -DFEAPREP_FLOAT) shows the header is
// valid OpenCL C. Syntax check only (clang -x cl); the OpenCL backend itself is issue 6.
#include "kernels/collapse_math.h"
__kernel void probe(__global const double* ring_in, __global double* out) {
  real3 ring[FEAPREP_MAX_VALENCE];
  real master[FEAPREP_MAX_VALENCE];
  for (int k = 0; k < 6; ++k) ring[k] = v_make(ring_in[3*k], ring_in[3*k+1], ring_in[3*k+2]);
  real3 v = v_make(0, 0, 0);
  fp_master_values(6, 0, v, ring, master);
  int slots[FEAPREP_EDGES_TRIED];
  int c = fp_pick_edges(6, master, 0x3fu, slots);
  real dv[FEAPREP_EDGES_TRIED]; int ok[FEAPREP_EDGES_TRIED]; int order[FEAPREP_EDGES_TRIED];
  for (int e = 0; e < c; ++e) { dv[e] = fp_edge_volume(6, 0, v, ring, slots[e]); ok[e] = fp_edge_flip_ok(6, 0, v, ring, slots[e], 0.17, 1e-8); }
  int m = fp_rank_edges(c, dv, ok, order);
  out[0] = fp_zone_face(6, 0, ring, slots[0], v, 0.1, 1) + m + fp_point_triangle_dist2(v, ring[0], ring[1], ring[2]) + fp_ball_meets_triangle(v, 0.1, ring[0], ring[1], ring[2]);
}
