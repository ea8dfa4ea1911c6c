// regions.h: face tags set on the ORIGINAL surface by geometric selectors, for boundary
// conditions and loads later. A face belongs to a selector when all three of its vertices do
// (for the normal cone: when its normal does). The first region whose selector takes a face
// wins; untagged faces are region 0. Regions survive simplification (simplify.cpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "simplify/mesh.h"

namespace feaprep {

struct RegionSelector {
  enum class Kind { Plane, Box, Cylinder, Sphere, NormalCone };
  std::string name;
  Kind kind = Kind::Plane;
  // Plane: point p, normal n, tolerance tol (distance to the plane).
  // Box: min corner p, max corner q.
  // Cylinder: axis point p, axis direction n, radius r; solid (inside), optional tol added.
  // Sphere: center p, radius r; solid.
  // NormalCone: direction n, half-angle r in degrees.
  std::array<double, 3> p{0, 0, 0}, q{0, 0, 0}, n{0, 0, 1};
  double r = 0, tol = 0;
  // where it was defined, for messages: a study file and the line of its [[region]]
  // (empty and -1 for a --region option)
  std::string source;
  long line = -1;
};

// Parses "NAME=KIND:v1,v2,..." where KIND and its numbers are
//   plane:px,py,pz,nx,ny,nz[,tol]      box:xmin,ymin,zmin,xmax,ymax,zmax
//   cylinder:px,py,pz,ax,ay,az,r[,tol] sphere:cx,cy,cz,r[,tol]    cone:nx,ny,nz,deg
// tol defaults to 1e-6 of the part's size (applied by tag_regions). Throws Error.
RegionSelector parse_region(const std::string& spec);

// Tags every face of s (s.region, s.region_names). Returns the face count per region
// (index 0 = untagged). Throws Error when a selector takes no face.
std::vector<long> tag_regions(Surface* s, const std::vector<RegionSelector>& selectors,
                              double bbox_diagonal);

// The live faces of s per region (index 0 = untagged).
std::vector<long> count_region_faces(const Surface& s);

}  // namespace feaprep
