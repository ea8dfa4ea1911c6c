// simplify.h: the error-zone simplifier (paper sections 4 and 5; docs/theory/simplification.md).
//
//   while a pass removes something (and no target or pass limit is reached):
//     curvature per vertex -> candidates sorted flattest first -> greedy independent set
//     -> rows of equal valence -> kernels: choose and test the half-edge collapse
//     -> CPU, in order: volume budget, link condition, self-intersection, apply, reassign zones
//     -> (once half-edge collapse stalls) general removal of what it could not remove
//
// Guarantee: every original vertex i stays within r_i of the result (its error zone keeps
// touching an assigned face); the net volume change stays within the tolerance.
#pragma once

#include <string>
#include <vector>

#include "kernels/backend.h"
#include "simplify/mesh.h"

namespace feaprep {

struct SimplifyOptions {
  // Error-zone radius for every original vertex: a length in model units, or, when
  // zone_relative is true, a fraction of the bounding-box diagonal. Default 1.3% (the paper).
  double zone = 0.013;
  bool zone_relative = true;
  // Per-vertex radii (one per original vertex, in model units); when not empty they replace
  // `zone`. The adaptive loop passes its fitted radii here.
  std::vector<double> radii;

  // Global volume criterion: |V_out - V_in| <= volume_tol * V_ref, where V_ref is the
  // enclosed volume (default) or, with volume_ref_bbox, the bounding-box volume (the
  // paper's form). 1.0 (100%) puts the criterion out of the way.
  double volume_tol = 0.001;
  bool volume_ref_bbox = false;

  // Flip test: largest angle between the old and new normal of a surviving face (paper 4.3).
  double max_flip_angle_deg = 80.0;
  // New faces with area below this times their longest edge squared are rejected.
  double min_area_ratio = 1e-8;

  // Open surfaces: boundary vertices stay unless this is set; then they move only along the
  // boundary.
  bool collapse_boundary = false;

  // General removal (paper 4.2): once a half-edge pass removes less than
  // general_removal_start of the live vertices, vertices that no half-edge collapse can
  // remove are tried with a general re-triangulation of their hole under the same tests.
  bool general_removal = true;
  double general_removal_start = 0.02;

  // Between passes the working mesh drops its deleted slots once fewer than this share of its
  // vertex slots are live: each pass deletes about a quarter of the vertices, and a mesh spread over memory with holes is
  // slower to walk. The result does not depend on it, only the time. 0: never.
  double compact_below = 0.5;

  // A small surface is first simplified in `parts` stretches across its longest axis, side by
  // side (simplify/parts.cpp: its passes are too short to share between threads otherwise),
  // then as a whole. Only for surfaces of parts_min_faces .. parts_max_faces faces, and not
  // with a target face count or a pass limit. The result depends on these, never on the
  // thread count. parts = 1: never. Larger surfaces have passes large enough to apply in up to
  // 8 slabs side by side (pass.cpp), which two parts would hold to two threads.
  int parts = 2;
  long parts_min_faces = 2000, parts_max_faces = 50000;

  long target_faces = 0;  // stop once the face count is at or below this; 0 = no target
  int max_passes = 0;     // 0 = until a pass removes nothing
  int threads = 0;        // CPU threads; 0 = all hardware threads

  // Returns false and says which field, which value and which rule when invalid.
  bool is_valid(std::string* why) const;
};

// Why the passes stopped.
enum class Termination { NothingRemovable, TargetReached, PassLimit };
const char* to_string(Termination t);

// One row per pass.
struct PassRecord {
  long candidates = 0, removed = 0, faces_after = 0;
  bool compacted = false;  // the pass began by compacting the mesh (SimplifyOptions::compact_below)
  double t_select = 0, t_gather = 0, t_kernels = 0, t_apply = 0;
  bool streamed = false;  // the kernels began while the host gathered (Backend::begin_stream)
  int part = -1;          // the part it ran on (simplify/parts.cpp); -1: the whole surface
  bool on_host = false;   // OpenCL left this small pass to the CPU backend (Backend::last_on_host)
};

struct SimplifySummary {
  std::string backend = "cpu";
  std::string device;          // the OpenCL device ("" on the CPU)
  std::string backend_notice;  // why the backend fell back to the CPU during the run, if it did
  int threads_requested = 0, threads_used = -1;
  int passes = 0;          // passes over the whole surface
  int parts = 0;           // parts simplified side by side first (0: none; SimplifyOptions::parts)
  int passes_in_parts = 0; // their passes, all parts together
  double t_parts = 0;      // their wall time (the phase times add up the parts' times)
  int compactions = 0;     // times the mesh was compacted between passes (compact_below)
  int passes_streamed = 0; // passes whose kernels began while the host gathered (OpenCL on a GPU)
  int passes_on_host = 0;  // passes OpenCL left to the CPU backend, too small for the device
  double t_compact = 0;    // their time (part of t_select)
  long faces_in = -1, faces_out = -1, vertices_in = -1, vertices_out = -1;
  long half_edge_removals = 0;  // vertices removed by half-edge collapse
  long general_removals = 0;    // vertices removed by general re-triangulation (paper 4.2)
  // Candidates turned down, by the first test that refused them.
  long rejected_kernel = 0;      // no edge passed flip + zone tests
  long rejected_volume = 0;      // global volume budget
  long rejected_topology = 0;    // link condition / double face
  long rejected_intersection = 0;// new faces would cut nearby faces
  double volume_in = 0, volume_out = 0;  // enclosed volumes (closed input)
  double volume_ref = 0, volume_budget = 0;  // reference volume and the allowed |change|
  double volume_change = 0;      // V_out - V_in
  double max_zone_use = 0;       // max over original vertices of distance to its face / r_i
  double radius_min = 0, radius_max = 0;
  Termination termination = Termination::NothingRemovable;
  // Wall time per phase, seconds.
  double t_select = 0;   // curvature, sort, independent set
  double t_gather = 0;   // packing rows (positionTex / neighborTex) and zones
  double t_kernels = 0;  // backend evaluation
  double t_apply = 0;    // CPU tests and applying collapses
  double t_general = 0;  // general removal
  double t_total = 0;
  std::vector<PassRecord> pass_log;

  std::string brief() const;  // one line
  std::string full() const;   // a short multi-line report
};

// Simplifies s in place. s must come from build_surface (original ids set) and hold
// no deleted elements; on return it is garbage-collected. radii must hold one radius per
// original vertex (resolve_radii). Throws Error for invalid options.
SimplifySummary simplify(Surface* s, const std::vector<double>& radii,
                         const SimplifyOptions& options, kernels::Backend* backend);

// The radius of every original vertex from the options (uniform or per vertex).
std::vector<double> resolve_radii(const SimplifyOptions& options, long n_original_vertices,
                                  double bbox_diagonal);

// Reads a radii file: one positive radius per line per original vertex, '#' comments.
std::vector<double> read_radii_file(const std::string& path);

}  // namespace feaprep
