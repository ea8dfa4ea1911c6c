// mesh.h: the surface the simplifier works on: an OpenMesh triangle mesh in double precision
// plus what every element remembers of the original part (vertex id, face id, region).
#pragma once

#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace feaprep {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

// A surface with its provenance. Half-edge collapse keeps vertex positions and face
// identities, so every simplified vertex is an original vertex and every simplified face
// keeps the original face index it descends from; that is how regions survive.
struct Surface {
  Mesh mesh;
  OpenMesh::VPropHandleT<int> original_vertex;  // index of the vertex in the input
  OpenMesh::FPropHandleT<int> original_face;    // index of the face it descends from
  OpenMesh::FPropHandleT<int> region;           // index into region_names; 0 = untagged
  std::vector<std::string> region_names{""};

  Surface() {
    mesh.add_property(original_vertex, "original_vertex");
    mesh.add_property(original_face, "original_face");
    mesh.add_property(region, "region");
  }
  Surface(const Surface&) = delete;
  Surface& operator=(const Surface&) = delete;
};

// Collapses the half-edge h = (v -> d): v and h's edge go, and with them the faces on either
// side of h (collapse_halfedge.cpp). Exactly the changes OpenMesh's Mesh::collapse makes, at a
// fraction of its cost; the caller has checked the collapse (link condition). closed: m has no
// boundary at all (a collapse never makes one), so no vertex needs a boundary half-edge found.
void collapse_halfedge(Mesh& m, Mesh::HalfedgeHandle h, bool closed = false);

// Drops the deleted elements of s->mesh, keeping the live ones in their order with their
// properties (compact_surface.cpp; far faster than Mesh::garbage_collection after a
// simplification has deleted nearly everything). Handles into the old mesh become invalid.
void compact_surface(Surface* s);

// Drops the deleted elements of s->mesh in place, keeping the live ones in their order and the
// half-edge structure as it is: every vertex keeps its outgoing half-edge, every edge its two
// half-edges in their order, every face its first half-edge (compact_state.cpp; used between
// passes, where an order that changed would change the result). vertex_map and face_map get
// the new index of every old slot, -1 for a deleted one.
void compact_in_order(Surface* s, std::vector<int>* vertex_map, std::vector<int>* face_map, int threads = 1);

}  // namespace feaprep
