// part_surface.h: a part's surface file -> the closed, region-tagged triangle surface the
// volume mesher takes (read, validated, tagged by the region selectors).
#pragma once

#include <string>
#include <vector>

#include "fea/surface.h"
#include "simplify/mesh.h"
#include "simplify/regions.h"

namespace feaprep {

// The surface of s as a plain triangle list (its live faces, with their regions).
fea::TriSurface to_tri_surface(const Surface& s, const std::string& source);

// Reads and validates path, tags the regions and requires a closed surface (the volume
// stages need a solid). Throws Error naming the file. face_counts (optional): per region.
fea::TriSurface read_part_surface(const std::string& path, const std::vector<RegionSelector>& regions,
                                  std::vector<long>* face_counts = nullptr);

}  // namespace feaprep
