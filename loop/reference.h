// reference.h: `feaprep run --reference`. The original, un-simplified part is meshed with the
// loop's final size map and solved; how much its compliance and peak stresses differ from the
// last iteration's is the evidence that the removed details did not matter (or a warning that
// they did).
#pragma once

#include <string>
#include <vector>

#include "loop/adaptive.h"
#include "loop/loop_state.h"
#include "simplify/mesh.h"

namespace feaprep {

// original: the study's surface tagged with its regions; sizes: the final size map; last: the
// last iteration. Writes the solution to volume_path. Throws Error when TetGen cannot mesh the
// original.
ReferenceRecord analyse_reference(const Study& study, const Surface& original, const std::vector<SizeSource>& sizes,
                                  const IterationRecord& last, double target_error, const std::string& units,
                                  const std::string& volume_path, const Progress& progress);

}  // namespace feaprep
