// loop_state.h: what one iteration of the adaptive loop hands to the next. It is saved after
// every iteration (iter_NNN_state.bin, written atomically) so that `feaprep run --resume`
// continues an interrupted study exactly where it stopped: the resumed run computes the same
// numbers as an uninterrupted one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fea/tet_mesh.h"
#include "loop/radii_update.h"

namespace feaprep {

// A size map on the boundary of a tet mesh: an order-1 mesh of its boundary triangles only
// (no tets) and one size per node. The next surface's points take their sizes from it.
struct SizeSource {
  fea::TetMesh boundary;
  std::vector<double> size;
};

// The boundary of `mesh` with node_size * scale at its corners.
SizeSource boundary_sizes(const fea::TetMesh& mesh, const std::vector<double>& node_size, double scale);

// sizes at `points`: the smallest over the sources (sizes_at of size_to_radii.h).
std::vector<double> sizes_from(const std::vector<SizeSource>& sources, const std::vector<std::array<double, 3>>& points);

struct LoopState {
  int iterations_done = 0;
  uint64_t fingerprint = 0;        // of the study file and the surface it names
  std::vector<double> radii;       // for the next iteration, one per original vertex
  RadiusUpdateState update;
  std::vector<SizeSource> sizes;   // the next mesh's size map (empty: the study's [mesh] size)
};

// FNV-1a over the bytes of the given files; a resumed run refuses a study that changed.
uint64_t fingerprint_files(const std::vector<std::string>& paths);

void save_state(const std::string& path, const LoopState& state);
// Throws Error("resume", path, ...) for a missing, truncated or foreign file.
LoopState load_state(const std::string& path);

}  // namespace feaprep
