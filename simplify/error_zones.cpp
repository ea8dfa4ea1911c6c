// error_zones.cpp: zone bookkeeping (error_zones.h).
#include "simplify/error_zones.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/parallel_for.h"
#include "kernels/collapse_math.h"

namespace feaprep {

void ErrorZones::init(const Surface& s, const std::vector<double>& radii, int threads) {
  const long n = static_cast<long>(s.mesh.n_vertices());
  sphere.resize(4 * n);
  face.assign(n, -1);
  next.assign(n, -1);
  first.assign(s.mesh.n_faces(), -1);
  count.assign(s.mesh.n_faces(), 0);
  of_vertex.resize(n);
  for (long z = 0; z < n; ++z) of_vertex[z] = static_cast<int>(z);
  parallel_for(n, threads, 2048, [&](long z) {
    const Mesh::VertexHandle v(static_cast<int>(z));
    const auto& p = s.mesh.point(v);
    for (int c = 0; c < 3; ++c) sphere[4 * z + c] = p[c];
    sphere[4 * z + 3] = s.mesh.status(v).deleted() ? 0.0 : radii[s.mesh.property(s.original_vertex, v)];
  });
}

void ErrorZones::index_faces(long n_faces) {
  first.assign(n_faces, -1);
  count.assign(n_faces, 0);
  next.assign(face.size(), -1);
  // from the last zone to the first, each in front: every list in increasing order
  for (long z = static_cast<long>(face.size()) - 1; z >= 0; --z) {
    const int f = face[z];
    if (f < 0) continue;
    FEAPREP_ASSERT(f < n_faces);
    next[z] = first[f];
    first[f] = static_cast<int>(z);
    ++count[f];
  }
}

void ErrorZones::move_ring(const int* cleared, int n_cleared, const int* ids, const int* to, int n) {
  for (int k = 0; k < n_cleared; ++k) {
    const int f = cleared[k];
    if (f < static_cast<int>(first.size())) {
      first[f] = -1;
      count[f] = 0;
    }
  }
  // (the new faces at the front, in reverse: the order of a list is of no consequence, every
  // zone of a ring is tested whatever its place)
  for (int i = 0; i < n; ++i) {
    const int z = ids[i], f = to[i];
    if (f >= static_cast<int>(first.size())) {
      first.resize(f + 4096, -1);
      count.resize(f + 4096, 0);
    }
    face[z] = f;
    next[z] = first[f];
    first[f] = z;
    ++count[f];
  }
}

bool ErrorZones::lists_match_faces() const {
  // every zone reached from a face says it is there, and the lists hold every active zone
  long listed = 0;
  for (size_t f = 0; f < first.size(); ++f) {
    int n = 0;
    for (int z = first[f]; z >= 0; z = next[z]) {
      if (face[z] != static_cast<int>(f) || ++n > count[f]) return false;
    }
    if (n != count[f]) return false;
    listed += n;
  }
  const long active = std::count_if(face.begin(), face.end(), [](int f) { return f >= 0; });
  return listed == active;
}

double max_zone_use(const Mesh& m, const ErrorZones& zones, int threads) {
  // a maximum: the same for any split into parts
  const long n = static_cast<long>(zones.face.size());
  // (a few thousand zones are already worth a second thread: fandisk's 6,475 took 0.4 ms on one)
  const int parts = static_cast<int>(std::clamp<long>(n / 2048, 1, 4L * std::max(threads, 1)));
  std::vector<double> part_worst(parts, 0.0);
  parallel_for(parts, threads, 1, [&](long part) {
    double worst = 0;
    for (long z = n * part / parts; z < n * (part + 1) / parts; ++z) {
      if (zones.face[z] < 0) continue;
      real3 t[3];
      int k = 0;
      for (auto v : m.fv_range(Mesh::FaceHandle(zones.face[z]))) {
        const auto& p = m.point(v);
        t[k++] = v_make(p[0], p[1], p[2]);
      }
      const auto c = zones.center(static_cast<int>(z));
      const double d2 = fp_point_triangle_dist2(v_make(c[0], c[1], c[2]), t[0], t[1], t[2]);
      worst = std::max(worst, std::sqrt(d2) / zones.radius(static_cast<int>(z)));
    }
    part_worst[part] = worst;
  });
  return *std::max_element(part_worst.begin(), part_worst.end());
}

}  // namespace feaprep
