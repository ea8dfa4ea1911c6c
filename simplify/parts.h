// parts.h: a small surface simplified first in parts side by side (parts.cpp).
#pragma once

#include "kernels/backend.h"
#include "simplify/pass.h"
#include "simplify/simplify.h"

namespace feaprep {

// Cuts the surface of `whole` into SimplifyOptions::parts stretches across its longest axis
// and runs passes on each part on its own until a pass removes nothing, the parts side by side
// (Backend::single_threaded; in order where the backend cannot make one); then books what they
// did into `whole` and `sum`, whose passes go on over the whole surface. Does nothing for a surface outside the sizes
// SimplifyOptions names, or when a pass limit or target face count is set.
void simplify_in_parts(PassState* whole, const SimplifyOptions& options, kernels::Backend* backend,
                       SimplifySummary* sum);

}  // namespace feaprep
