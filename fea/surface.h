// surface.h: the closed triangle surface the volume mesher starts from. A plain struct, so
// fea/ does not need to know how the surface was made (read, or simplified by simplify/).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace feaprep::fea {

struct TriSurface {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> faces;  // outward (counter-clockwise seen from outside)
  std::vector<int> face_region;           // per face: index into region_names; 0 = untagged
  std::vector<std::string> region_names{""};
  std::string source;                     // file name, for messages
};

}  // namespace feaprep::fea
