// error_zones.cpp: zone bookkeeping (error_zones.h).
#include "simplify/error_zones.h"

#include <algorithm>
#include <cmath>

#include "common/counting_sort.h"
#include "common/parallel_for.h"
#include "kernels/collapse_math.h"

namespace feaprep {

void ErrorZones::init(const Surface& s, const std::vector<double>& radii, int threads) {
  const long n = static_cast<long>(s.mesh.n_vertices());
  sphere.resize(4 * n);
  face.assign(n, -1);
  of_vertex.resize(n);
  for (long z = 0; z < n; ++z) of_vertex[z] = static_cast<int>(z);
  parallel_for(n, threads, 16384, [&](long z) {
    const Mesh::VertexHandle v(static_cast<int>(z));
    const auto& p = s.mesh.point(v);
    for (int c = 0; c < 3; ++c) sphere[4 * z + c] = p[c];
    sphere[4 * z + 3] = s.mesh.status(v).deleted() ? 0.0 : radii[s.mesh.property(s.original_vertex, v)];
  });
}

void ZoneIndex::by_face(const ErrorZones& zones, long n_faces, int threads, const std::vector<int>* subset) {
  compact = false;
  const std::vector<int>& face = zones.face;
  const long n = subset ? static_cast<long>(subset->size()) : static_cast<long>(face.size());
  auto zone = [&](long t) { return subset ? (*subset)[t] : static_cast<int>(t); };
  auto face_of = [&](long t, auto&& fn) {
    if (face[zone(t)] >= 0) fn(face[zone(t)]);
  };
  counting_sort_in_parts(n, n_faces, counting_sort_parts(n, threads), threads, face_of,
                         [&](long total) { items.resize(total); }, [&](long at, long t) { items[at] = zone(t); },
                         &start, &next_scratch);
}

void ZoneIndex::faces(const ErrorZones& zones, const std::vector<int>& faces, long n_faces, int threads,
                      const std::vector<int>* subset) {
  compact = true;
  slot.resize(n_faces, -1);
  for (int f : indexed) slot[f] = -1;  // the last pass's set
  indexed.clear();
  for (int f : faces)
    if (slot[f] < 0) slot[f] = static_cast<int>(indexed.size()), indexed.push_back(f);
  const long n_slots = static_cast<long>(indexed.size());
  // every late pass reads the whole zone table here: in parts side by side
  const std::vector<int>& face = zones.face;
  const long n = subset ? static_cast<long>(subset->size()) : static_cast<long>(face.size());
  auto zone = [&](long t) { return subset ? (*subset)[t] : static_cast<int>(t); };
  auto slot_of = [&](long t, auto&& fn) {
    const int f = face[zone(t)];
    if (f >= 0 && slot[f] >= 0) fn(slot[f]);
  };
  counting_sort_in_parts(n, n_slots, counting_sort_parts(n, threads), threads, slot_of,
                         [&](long total) { items.resize(total); }, [&](long at, long t) { items[at] = zone(t); },
                         &start, &next_scratch);
}

double max_zone_use(const Mesh& m, const ErrorZones& zones, int threads) {
  // a maximum: the same for any split into parts
  const long n = static_cast<long>(zones.face.size());
  const int parts = static_cast<int>(std::clamp<long>(n / 65536, 1, 4L * std::max(threads, 1)));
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
