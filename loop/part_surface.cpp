// part_surface.cpp: see part_surface.h.
#include "loop/part_surface.h"

#include "common/error.h"
#include "simplify/mesh_io.h"
#include "simplify/validate.h"

namespace feaprep {

fea::TriSurface to_tri_surface(const Surface& s, const std::string& source) {
  const Mesh& m = s.mesh;
  fea::TriSurface t;
  t.source = source;
  t.region_names = s.region_names;
  std::vector<int> id(m.n_vertices(), -1);
  for (auto v : m.vertices()) {
    if (m.status(v).deleted()) continue;
    id[v.idx()] = static_cast<int>(t.points.size());
    const auto& p = m.point(v);
    t.points.push_back({p[0], p[1], p[2]});
  }
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    std::array<int, 3> tri{};
    int k = 0;
    for (auto v : m.fv_range(f)) tri[k++] = id[v.idx()];
    t.faces.push_back(tri);
    t.face_region.push_back(m.property(s.region, f));
  }
  return t;
}

fea::TriSurface read_part_surface(const std::string& path, const std::vector<RegionSelector>& regions,
                                  std::vector<long>* face_counts) {
  TriangleSoup soup = read_soup(path);
  const ValidationReport rep = validate_soup(soup, path);
  if (!rep.closed())
    throw Error("mesh", path, "", -1,
                "the surface is open (" + std::to_string(rep.boundary_edges) +
                    " boundary edges): only a closed solid can be meshed");
  Surface s;
  build_surface(soup, &s);
  std::vector<long> counts;
  if (!regions.empty()) counts = tag_regions(&s, regions, rep.bbox_diagonal);
  if (face_counts) *face_counts = counts;
  return to_tri_surface(s, path);
}

}  // namespace feaprep
