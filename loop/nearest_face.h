// nearest_face.h: the face of a triangle set nearest to a point, exactly: a uniform grid of
// the faces' bounding boxes (cells about one edge long), searched in growing rings of cells
// until the best distance found lies inside the box searched. Used to read the size map at a
// point (size_to_radii.h) and to attribute volume changes to the simplified faces.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

namespace feaprep {

class NearestFace {
 public:
  struct Hit {
    long face = -1;
    std::array<double, 3> weights{};  // barycentric, of the face's three corners
    double distance2 = 0;
  };

  // points and faces are referenced, not copied: they must outlive the query object.
  NearestFace(const std::vector<std::array<double, 3>>& points, const std::vector<std::array<int, 3>>& faces);
  Hit query(const std::array<double, 3>& x) const;

 private:
  long index(double x, int k) const;
  const std::vector<std::array<double, 3>>& points_;
  const std::vector<std::array<int, 3>>& faces_;
  std::array<double, 3> lo_{}, hi_{};
  double cell_ = 1, extent_ = 1;
  std::unordered_map<long, std::vector<long>> grid_;
};

// Closest point of triangle (a, b, c) to p as barycentric weights, by Voronoi regions
// (Ericson, "Real-Time Collision Detection", 5.1.5); returns the squared distance.
double closest_on_triangle(const std::array<double, 3>& p, const std::array<double, 3>& a,
                           const std::array<double, 3>& b, const std::array<double, 3>& c,
                           std::array<double, 3>* weights);

}  // namespace feaprep
