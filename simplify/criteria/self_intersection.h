// self_intersection.h: would the new faces of a vertex removal cut the surface? (issue 2,
// "a self-intersection test of the new faces against nearby faces"). Nearby faces come from a
// uniform grid, rebuilt when the surface has changed enough; a face changed since is written
// over its old copies in the cells it keeps and added to per-cell overflow lists in the cells
// it enters, so every query sees the current surface. The test is conservative: faces
// closer than a small tolerance count as intersecting, so the exact check in the tests
// (CGAL) never finds what this one let through. Thin walls closer than twice the zone radius
// are exactly where it fires.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "common/cache_line.h"
#include "common/error.h"

#include "simplify/mesh.h"

namespace feaprep {

using Vec3 = OpenMesh::Vec3d;

// The float next to a finite f towards -inf / +inf (std::nextafter, without the library call:
// a float's bits count up with its magnitude on either side of zero).
inline float float_below(float f) {
  if (f == 0) return -std::numeric_limits<float>::denorm_min();
  const auto bits = std::bit_cast<std::uint32_t>(f);
  return std::bit_cast<float>(f > 0 ? bits - 1 : bits + 1);
}
inline float float_above(float f) { return -float_below(-f); }
// x rounded to a float outward (boxes in float must still contain the double triangle).
inline float float_round_down(double x) {
  const float f = static_cast<float>(x);
  return f > x ? float_below(f) : f;
}
inline float float_round_up(double x) {
  const float f = static_cast<float>(x);
  return f < x ? float_above(f) : f;
}

// A triangle by vertex ids (to recognise shared corners) and positions.
struct TriRef {
  int v[3];
  Vec3 p[3];
};

// True when triangles a and b meet anywhere other than in the corners or the edge they
// share; "meet" includes coming closer than eps (no shared corners), or folding onto each
// other within a tiny angle (shared edge or corner).
bool triangles_conflict(const TriRef& a, const TriRef& b, double eps);

// A box in the grid's integer units: the quanta (1/2^shift of a cell, counted from the grid's
// origin along each axis) that hold its ends (FaceGrid::quantize). Comparisons of such boxes
// are exact, and a quantum's cell is the quantum shifted right.
struct QBox {
  int lo[3], hi[3];
};

// A face's box in quanta, stored with the face index in the grid so that a query scans memory
// in order and touches the mesh only for faces whose box overlaps: 16 bytes, half of what a box
// in float took. Each copy's version (the face's version when it was stored, FaceGrid::face_)
// sits beside it in an array of its own and is read only for a copy whose box overlaps: an
// older copy is stale (the face has changed or gone since) and is skipped without reading the
// mesh.
struct BoxedFace {
  int face;
  std::int16_t lo[3], hi[3];
};
// A free slot: no face, and a box that no query overlaps (lo above every quantum, hi below).
constexpr BoxedFace kFreeSlot = {-1, {32767, 32767, 32767}, {-32768, -32768, -32768}};
static_assert(sizeof(BoxedFace) == 16, "for_each_near reads a copy as one 16-byte vector");

// Does a stored copy's box overlap box q (both in quanta), and start at or above `from` along
// each axis (for_each_near reports a face from one cell only)? One test of all lanes at once
// (SSE2): a copy is 8 int16 lanes, the face index (0, 1), lo (2-4), hi (5-7), refused when
// lo > q.hi, or from > lo, or q.lo > hi. new_faces_intersect tests each face a query meets
// against each new face's box this way before it reads the face's corners.
struct QBoxTest {
  static constexpr int kNoFrom[3] = {-32768, -32768, -32768};
#ifdef __SSE2__
  __m128i upper, lower;  // a copy is out of range where a lane is above upper or below lower
  QBoxTest() = default;
  explicit QBoxTest(const QBox& q, const int* from = kNoFrom)
      : upper(_mm_setr_epi16(32767, 32767, static_cast<short>(q.hi[0]), static_cast<short>(q.hi[1]),
                             static_cast<short>(q.hi[2]), 32767, 32767, 32767)),
        lower(_mm_setr_epi16(-32768, -32768, static_cast<short>(from[0]), static_cast<short>(from[1]),
                             static_cast<short>(from[2]), static_cast<short>(q.lo[0]), static_cast<short>(q.lo[1]),
                             static_cast<short>(q.lo[2]))) {}
  // the same box, another `from` (for_each_near, cell by cell)
  void set_from(const QBox& q, const int* from) {
    lower = _mm_setr_epi16(-32768, -32768, static_cast<short>(from[0]), static_cast<short>(from[1]),
                           static_cast<short>(from[2]), static_cast<short>(q.lo[0]), static_cast<short>(q.lo[1]),
                           static_cast<short>(q.lo[2]));
  }
  bool overlaps(const BoxedFace& b) const {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&b));
    return _mm_movemask_epi8(_mm_or_si128(_mm_cmpgt_epi16(v, upper), _mm_cmpgt_epi16(lower, v))) == 0;
  }
#else
  QBox q;
  int from[3];
  QBoxTest() = default;
  explicit QBoxTest(const QBox& box, const int* f = kNoFrom) : q(box), from{f[0], f[1], f[2]} {}
  void set_from(const QBox&, const int* f) { from[0] = f[0], from[1] = f[1], from[2] = f[2]; }
  bool overlaps(const BoxedFace& b) const {
    return (b.lo[0] <= q.hi[0]) & (b.lo[1] <= q.hi[1]) & (b.lo[2] <= q.hi[2]) & (b.hi[0] >= q.lo[0]) &
           (b.hi[1] >= q.lo[1]) & (b.hi[2] >= q.lo[2]) & (b.lo[0] >= from[0]) & (b.lo[1] >= from[1]) &
           (b.lo[2] >= from[2]);
  }
#endif
};

// Overflow nodes of the grid, in blocks that never move: one caller may append while others
// read nodes appended before (the block table is reserved once and never reallocated). Each
// pool on cache lines of its own: the slabs of a split pass push to theirs side by side
// (common/cache_line.h).
// A node is one cache line holding up to kSlots copies of one cell: a cell's newest node is
// filled before another is chained in front of it. A query walks a cell's chain one miss per
// node, not one per copy (on the large part the chains held 112 copies per query on average,
// nearly half of all it scanned; each a cache miss while they were one per node).
class alignas(kCacheLine) NodePool {
 public:
  static constexpr int kSlots = 3;
  struct alignas(64) Node {
    BoxedFace box[kSlots];  // an unused slot is kFreeSlot (no query takes it)
    std::uint32_t version[kSlots];
    int next;  // node ref, -1 = none
  };
  static_assert(sizeof(Node) == 64, "a node is one cache line");
  static constexpr int kBlockBits = 12;
  // a node's index in its pool (FaceGrid keeps the pool above; a copy's place in a node, with
  // it, fits an int: FaceGrid::node_copy)
  static constexpr int kRefBits = 25;
  static constexpr int kMaxBlocks = 1 << (kRefBits - kBlockBits);
  NodePool() { blocks_.reserve(kMaxBlocks); }
  NodePool(const NodePool&) = delete;
  NodePool& operator=(const NodePool&) = delete;
  // a new node with b in its first slot, chained in front of next
  int push(const BoxedFace& b, std::uint32_t version, int next) {
    const size_t k = size_ >> kBlockBits;
    FEAPREP_ASSERT(k < static_cast<size_t>(kMaxBlocks));
    if (k == blocks_.size()) blocks_.emplace_back(new Node[size_t{1} << kBlockBits]);
    Node& n = blocks_[k][size_ & ((size_t{1} << kBlockBits) - 1)];
    n.box[0] = b;
    n.version[0] = version;
    for (int s = 1; s < kSlots; ++s) {
      n.box[s] = kFreeSlot;
      n.version[s] = 0;
    }
    n.next = next;
    return static_cast<int>(size_++);
  }
  const Node& operator[](int i) const { return blocks_[i >> kBlockBits][i & ((1 << kBlockBits) - 1)]; }
  Node& at(int i) { return blocks_[i >> kBlockBits][i & ((1 << kBlockBits) - 1)]; }
  size_t size() const { return size_; }  // nodes
  size_t copies = 0;                      // copies added, in cells of the lattice (FaceGrid::add)
  void clear() { size_ = copies = 0; }    // keeps the blocks

 private:
  std::vector<std::unique_ptr<Node[]>> blocks_;
  size_t size_ = 0;
};

class FaceGrid {
 public:
  // Faces added by different callers side by side go to different pools (0 .. kPools-1).
  static constexpr int kPools = 9;

  // Indexes every live face of m in cells of about the mean face extent (enlarged so that the
  // grid has at most about max_cells cells), or `coarsen` times that.
  // With `keep`, only the faces f with keep[f] != 0 (their status is read only for those: a
  // part of the surface simplified beside others keeps the faces that reach into its stretch,
  // while the others change theirs, simplify/parts.cpp).
  // The cuts of cell_boundary stay on the lattice of the mean extent whatever `coarsen`, so the
  // cells' size changes no result (a query reports a superset of the faces near it, and its
  // tests are exact), only the time. Cells twice as large take fandisk on one thread 2% fewer
  // instructions (228.1 -> 223.4 million: fewer cells walked per query, fewer copies per face
  // added or built); but then not every cut is a cell boundary, so callers adding side by side
  // need coarsen 1.
  void build(const Mesh& m, long max_cells, int threads, const std::uint8_t* keep = nullptr, int coarsen = 1);
  // [lo, hi] in the grid's quanta (clamped to the grid: a box beyond an end keeps touching that
  // end, so overlaps are never lost).
  QBox quantize(const Vec3& lo, const Vec3& hi) const;
  double quantum() const { return cell_ / (1 << shift_); }
  double cell() const { return cell_; }  // a cell's side
  double lattice() const { return lattice_; }  // the spacing of cell_boundary's cuts
  // Makes f findable at its current position (after a collapse changed it, or a new face),
  // with its corners as m has them now. Callers adding side by side use different pools and
  // cells (see cell_boundary).
  void add(const Mesh& m, Mesh::FaceHandle f, int pool = 0);
  // The same with the corners given: their ids in the face's order and their positions a, b, c.
  void add(Mesh::FaceHandle f, const std::array<int, 3>& corner, const Vec3& a, const Vec3& b, const Vec3& c,
           int pool);
  // The corner ids of face f as its current copy was stored (by build or add): in the order of
  // the face's half-edges from m.halfedge_handle(f), the first the to-vertex of that one. Valid
  // for a face reported by for_each_near (its copy is current).
  const std::array<int, 3>& corners(int f) const { return face_[f].corner; }
  // Starts fetching what add and retire of face f read first (a caller that knows the faces
  // it is about to change a while before: the records are cache misses on a large part).
  void prefetch(int f) const {
    if (f < static_cast<int>(face_.size())) {
      __builtin_prefetch(&face_[f]);
      __builtin_prefetch(&track_[f]);
    }
  }
  // Makes every copy of f stale (f was deleted).
  void retire(Mesh::FaceHandle f) {
    next_version(f.idx());
    track_[f.idx()].build = 0;  // (its copies stay, stale)
  }
  // The mesh was renumbered (compact_in_order): old face f is now face_map[f], or gone (-1),
  // and old vertex v is vertex_map[v]. Every copy follows its face; copies of faces that are
  // gone stay stale for good. The cells stay as they are.
  void rename(const std::vector<int>& face_map, const std::vector<int>& vertex_map, int n_faces, int threads);
  // Copies added since the last build (stale copies pile up; rebuild when there are many),
  // counted in cells of the lattice's size whatever the cells' (so the cells' size changes no
  // decision of the caller's).
  long added_since_build() const;
  // The copies in the grid: current (of their face's version) and stale (an older version,
  // left in their cell); free slots and copies taken out are not counted. For the tests, and
  // for looking into a grid's state: it walks every cell.
  struct Census {
    long current = 0, stale = 0;
  };
  Census census() const;
  long faces_at_build() const { return faces_at_build_; }
  // The lattice position nearest to coordinate x along axis: a cell boundary when the grid was
  // built with coarsen 1 (callers that add side by side split the surface there, so that no cell
  // is written by two of them).
  double cell_boundary(int axis, double x) const;
  // Calls fn(const BoxedFace&) for each indexed face whose current box overlaps [lo, hi] (both
  // in quanta: a face up to a quantum away may be reported too), once, until fn returns true.
  // Stale copies are skipped by their version, so fn reads only faces that lie where their box
  // says: faces that the other side of a split pass is changing lie on that side and are never
  // read (no data race). Reads only, so any number of callers may query side by side.
  template <class Fn>
  void for_each_near(const Vec3& lo, const Vec3& hi, Fn&& fn) const;

 private:
  long cell_index(int x, int y, int z) const { return x * stride_[0] + y * stride_[1] + z * stride_[2]; }
  void add(BoxedFace b, const std::array<int, 3>& corner, int pool);
  // A face's version is read by queries on one side of a split pass while the other side may
  // bump it (for a stale copy that reaches across): relaxed atomic access on both sides. A
  // face is only ever bumped by the side that owns it, and faces are added (the array grows)
  // only outside split passes. Its corners are read only through a current copy, which lies
  // on the reader's side, so never while the other side writes them.
  std::uint32_t version(int f) const {
    // (atomic_ref of a const object only comes with C++26; loading does not write)
    return std::atomic_ref<std::uint32_t>(const_cast<std::uint32_t&>(face_[f].version)).load(std::memory_order_relaxed);
  }
  std::uint32_t next_version(int f) {
    if (f >= static_cast<int>(face_.size())) {
      face_.resize(f + 4096);
      track_.resize(f + 4096);
    }
    std::atomic_ref<std::uint32_t> v(face_[f].version);
    const std::uint32_t n = v.load(std::memory_order_relaxed) + 1;
    v.store(n, std::memory_order_relaxed);
    return n;
  }
  // overflow node references: pool in the top bits, index below (a non-negative int)
  static constexpr int kPoolShift = NodePool::kRefBits;
  static_assert(kPools <= 1 << (31 - kPoolShift), "every pool's references fit an int");
  const NodePool::Node& node(int ref) const { return pools_[ref >> kPoolShift][ref & ((1 << kPoolShift) - 1)]; }
  NodePool::Node& node(int ref) { return pools_[ref >> kPoolShift].at(ref & ((1 << kPoolShift) - 1)); }
  Vec3 origin_;
  double cell_ = 1, inv_cell_ = 1;
  double lattice_ = 1, inv_lattice_ = 1;  // the mean extent's cell (build)
  // the quantization that cells of the lattice's size would have had (lattice_copies; its
  // quanta in lattice_quanta_)
  int lattice_shift_ = 0;
  // The cells of the lattice's size that a box [lo, hi] overlaps.
  long lattice_copies(const Vec3& lo, const Vec3& hi) const;
  // fn(cell index) for every cell box b overlaps (build, add). The ends and strides in locals:
  // fn writes memory, which they would be read again from.
  template <class Fn>
  void for_each_cell(const BoxedFace& b, Fn&& fn) const {
    for_each_cell_at(b, [&](long c, int, int, int) { fn(c); });
  }
  // The same with the cell's position: fn(cell index, x, y, z).
  template <class Fn>
  void for_each_cell_at(const BoxedFace& b, Fn&& fn) const {
    const int sh = shift_;
    const int x0 = b.lo[0] >> sh, x1 = b.hi[0] >> sh, y0 = b.lo[1] >> sh, y1 = b.hi[1] >> sh;
    const int z0 = b.lo[2] >> sh, z1 = b.hi[2] >> sh;
    const long sx = stride_[0], sy = stride_[1], sz = stride_[2];
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) fn(x * sx + y * sy + z * sz, x, y, z);
  }
  // Quanta of 1 / inv from origin, 0 .. qmax along each axis (quantize, lattice_copies).
  struct Quanta {
    double origin[3] = {0, 0, 0}, inv = 1, qmax[3] = {0, 0, 0};
    // The quantum of each coordinate of p: floor((p - origin) inv), clamped to 0 .. qmax, the
    // clamps taken before the conversion (a point far outside must not overflow an int; NaN
    // goes to 0). Two axes in one SSE2 lane pair and the third alone: maxpd gives its second
    // operand, 0, for t <= 0 and for NaN; minpd gives qmax for t >= qmax; the conversion
    // truncates, a floor for t >= 0.
    void of(const Vec3& p, int* out) const {
#ifdef __SSE2__
      const __m128d zero = _mm_setzero_pd(), inv2 = _mm_set1_pd(inv);
      __m128d xy = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(p.data()), _mm_loadu_pd(origin)), inv2);
      __m128d z = _mm_mul_sd(_mm_sub_sd(_mm_load_sd(p.data() + 2), _mm_load_sd(origin + 2)), inv2);
      xy = _mm_min_pd(_mm_max_pd(xy, zero), _mm_loadu_pd(qmax));
      z = _mm_min_sd(_mm_max_sd(z, zero), _mm_load_sd(qmax + 2));
      const __m128i ixy = _mm_cvttpd_epi32(xy);
      out[0] = _mm_cvtsi128_si32(ixy);
      out[1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(ixy, 1));
      out[2] = _mm_cvtsi128_si32(_mm_cvttpd_epi32(z));
#else
      for (int k = 0; k < 3; ++k) {
        const double t = (p[k] - origin[k]) * inv;
        out[k] = !(t > 0) ? 0 : (t >= qmax[k] ? static_cast<int>(qmax[k]) : static_cast<int>(t));
      }
#endif
    }
  };
  Quanta quanta_, lattice_quanta_;  // the grid's (quantize) and the lattice's (lattice_copies)
  int dim_[3] = {1, 1, 1};
  // cell (x, y, z) is at x stride_[0] + y stride_[1] + z stride_[2]: the axis with the most
  // cells outermost (build)
  long stride_[3] = {1, 1, 1};
  // quanta per cell: 2^shift_, as many as int16 holds for the longest axis (at most 2^10)
  int shift_ = 0;  // (the quanta themselves: quanta_)
  long faces_at_build_ = 0;
  std::vector<int> start_;                 // static CSR: faces per cell at build time
  std::unique_ptr<BoxedFace[]> items_;    // the static faces, cell after cell
  std::unique_ptr<std::uint32_t[]> item_version_;  // each static copy's version (beside items_)
  long items_capacity_ = 0;
  std::vector<int> live_, live_start_;     // build's scratch: the live faces
  std::vector<std::array<float, 6>> fboxes_;  // build's scratch: their boxes in float (outward)
  std::vector<BoxedFace> boxes_;           // build's scratch: the same in quanta
  std::vector<float> extent_;              // build's scratch: their boxes' longest sides
  std::vector<std::vector<int>> slot_;     // build's scratch: counts, then next slots, per part
  std::vector<int> head_;                  // overflow: first node per cell, -1 = none
  // Per face: the version of its current copy, and its corners. Together in 16 bytes: a query
  // reads the version of each face it meets, and of those it keeps, the corners, which then
  // come in the same cache line instead of from four or five places in the mesh (on the large
  // part each was a miss).
  struct FaceRecord {
    std::uint32_t version = 0;
    std::array<int, 3> corner = {-1, -1, -1};
  };
  std::vector<FaceRecord> face_;
  // Per face: where the copies of its current box are, for the first kTracked of its cells in
  // for_each_cell's order. A collapse moves a face's corners only a little, so most of its
  // cells stay the same: add() writes the new copy over the old one there and takes the old
  // copies out of the cells the new box leaves, rather than leaving stale copies behind for
  // every query to walk past. (Fandisk's queries walked 21 overflow nodes each, a cache miss
  // apiece, and 13 of their 62 copies were stale.) A face whose box spans more cells leaves the
  // copies beyond those to go stale, as every copy did before.
  // A location: an index into items_ (>= 0), or -1 - (node ref * 4 + slot) in a node; kNoCopy
  // for none. Valid only when `build` is this grid's build (build_), so a build need not touch
  // the tracks of faces it does not index.
  static constexpr int kTracked = 4;
  static constexpr std::int32_t kNoCopy = std::numeric_limits<std::int32_t>::min();
  struct Track {
    std::int16_t lo[3] = {}, hi[3] = {};  // the box of its copies
    std::uint32_t build = 0;              // the build it belongs to (0: none)
    std::int32_t at[kTracked] = {kNoCopy, kNoCopy, kNoCopy, kNoCopy};
  };
  static_assert(sizeof(Track) == 32, "two tracks to a cache line");
  std::vector<Track> track_;
  std::uint32_t build_ = 0;  // builds so far
  static std::int32_t node_copy(int ref, int slot) { return -1 - (ref * 4 + slot); }
  // The copy at location `at` (not kNoCopy) and its version.
  BoxedFace& copy_at(std::int32_t at, std::uint32_t** version) {
    if (at >= 0) {
      *version = &item_version_[at];
      return items_[at];
    }
    const int c = -1 - at;
    NodePool::Node& nd = node(c >> 2);
    *version = &nd.version[c & 3];
    return nd.box[c & 3];
  }
  // Takes the copy at `at` out of its cell: a node's slot is free again; a static copy gets the
  // free slot's box and keeps its face id (rename maps every static copy's face).
  void take_out(std::int32_t at) {
    std::uint32_t* unused;
    BoxedFace& b = copy_at(at, &unused);
    const int face = at < 0 ? kFreeSlot.face : b.face;
    b = kFreeSlot;
    b.face = face;
  }
  NodePool pools_[kPools];                 // overflow nodes, by the pool their adder used
};

inline QBox FaceGrid::quantize(const Vec3& lo, const Vec3& hi) const {
  // Each end goes to the quantum that holds it: floor((x - origin) / quantum). Subtracting and
  // multiplying by a positive constant are monotone in floating point, so x <= y gives
  // q(x) <= q(y): boxes that overlap or touch still do in quanta. Clamped to the grid, and the
  // floor taken by truncation, decided before the conversion (a box far outside the grid must
  // not overflow an int; NaN goes to 0).
  QBox q;
  quanta_.of(lo, q.lo);
  quanta_.of(hi, q.hi);
  return q;
}

// A face's copies sit in every cell its box overlaps, so a query that covers several of those
// cells meets several copies. Each face is reported from one cell only: the first cell of the
// query that holds it, the one at max(face cell, query cell) per axis. Along an axis where the
// visited cell is past the query's first, that means the face's box starts in this cell: its
// lower end, in quanta, at least the cell's first quantum. Boxes and cells are integers, so
// this is exact: each face once.
// The tests are plain comparisons and-ed together, not branches: most copies fail one of them,
// and which one is unpredictable.
template <class Fn>
void FaceGrid::for_each_near(const Vec3& lo, const Vec3& hi, Fn&& fn) const {
  const QBox q = quantize(lo, hi);
  int c0[3], c1[3];
  for (int k = 0; k < 3; ++k) {
    c0[k] = q.lo[k] >> shift_;
    c1[k] = q.hi[k] >> shift_;
  }
  int from[3];  // per axis: a copy is reported here when its box.lo >= from
  QBoxTest take(q);
  for (int z = c0[2]; z <= c1[2]; ++z) {
    from[2] = z == c0[2] ? 0 : z << shift_;
    for (int y = c0[1]; y <= c1[1]; ++y) {
      from[1] = y == c0[1] ? 0 : y << shift_;
      for (int x = c0[0]; x <= c1[0]; ++x) {
        from[0] = x == c0[0] ? 0 : x << shift_;
        take.set_from(q, from);
        const long c = cell_index(x, y, z);
        // (the cell's ends and the arrays in locals: fn writes memory, which they would be
        // read again from at every copy)
        const BoxedFace* items = items_.get();
        const std::uint32_t* item_version = item_version_.get();
        // The copies that pass the box test, picked without a branch (which copies do is
        // unpredictable: a branch on each was a misprediction every few copies), a stretch
        // at a time; then those that are current go to fn.
        constexpr int kStretch = 32;
        int picked[kStretch];
        for (int i0 = start_[c], end = start_[c + 1]; i0 < end; i0 += kStretch) {
          const int i1 = std::min(end, i0 + kStretch);
          int n_picked = 0;
          for (int i = i0; i < i1; ++i) {
            picked[n_picked] = i;
            n_picked += take.overlaps(items[i]) ? 1 : 0;
          }
          for (int k = 0; k < n_picked; ++k) {
            const int i = picked[k];
            if (item_version[i] == version(items[i].face) && fn(items[i])) return;
          }
        }
        for (int n = head_[c]; n >= 0;) {
          const NodePool::Node& nd = node(n);
          if (nd.next >= 0) __builtin_prefetch(&node(nd.next));  // the chain's next miss, meanwhile
          for (int k = 0; k < NodePool::kSlots; ++k)
            if (take.overlaps(nd.box[k]) && nd.version[k] == version(nd.box[k].face) && fn(nd.box[k])) return;
          n = nd.next;
        }
      }
    }
  }
}

// True when v and its ring u_0..u_{n-1} lie in one plane (within eps). Then a removal whose
// new faces all keep the old orientation (the flip test) re-tiles the same planar polygon
// (or a part of it, for an open ring): the surface as a point set does not grow, so it cannot
// start to cut anything, and the intersection test can be skipped. Planar regions are most of
// a CAD part, so this is most removals.
bool ring_is_flat(const Vec3& v, const Vec3* ring, int n, double eps);

// certify_ring_patch's plane geometry, exact up to its margins:
// A point, or a direction, projected onto the plane.
struct P2 {
  double x, y;
};
// Does direction b lie counter-clockwise of direction a, at a clear angle (its sine above
// kLeft, far beyond the rounding of the projected coordinates) and less than half a turn?
constexpr double kLeft = 1e-6;
inline bool turns_left(const P2& a, const P2& b) {
  const double cross = a.x * b.y - a.y * b.x;
  return cross > 0 && cross * cross > kLeft * kLeft * (a.x * a.x + a.y * a.y) * (b.x * b.x + b.y * b.y);
}
// Directions that turn left one after another go once more around when one of them passes the
// +x axis, from below (y < 0) to on or above it. A turn of less than half a turn that starts
// below the axis and ends on or above it always passes it there, never across the -x axis; so
// the passes, counted, are the winding number, with no angle computed.
inline int passes_x_axis(const P2& a, const P2& b) { return (a.y < 0) & (b.y >= 0); }
// A turn of the ring at one of its vertices, from edge direction `in` to `out`, that keeps the
// polygon convex: to the left, or straight on up to kStraight (cylinders and extrusions have
// rows of vertices on straight lines, which project to straight lines; a dent that small is far
// inside the faces' kLeft). A straight-on turn that crosses the x axis is refused: it may pass
// it the wrong way round.
constexpr double kStraight = 1e-12;
inline bool ring_turn_ok(const P2& in, const P2& out) {
  const double cross = in.x * out.y - in.y * out.x, dot = in.x * out.x + in.y * out.y;
  const double l2 = (in.x * in.x + in.y * in.y) * (out.x * out.x + out.y * out.y);
  if (dot > 0 && cross * cross <= kLeft * kLeft * l2)  // within kLeft of straight on
    return (cross >= 0 || cross * cross <= kStraight * kStraight * l2) && ((in.y < 0) == (out.y < 0) || cross > 0);
  return turns_left(in, out);
}

// How much of the patch around a removal provably lies over a plane without overlapping itself
// (a height field there), so that the pair tests can be left out:
//   shared_corners: no new face can cut a face with which it shares a corner;
//   whole_patch:    nor any face that shares a corner with the ring, nor another new face.
// fresh: the faces that replace those around `removed`, a re-triangulation of its closed ring
// that has passed the link condition. Shown by projecting along the new faces' mean normal
// (the ring's frame), or, at a ring vertex where that fails, along the mean normal of its own
// faces after the removal (its own frame: shared_corners at most):
//   (b) every new face, and every face around a ring vertex other than those around `removed`,
//       projects to a triangle that turns left at a clear angle (it is a graph over it);
//   (c) at each ring vertex, the faces around it after the removal go round it once;
//   (a) for whole_patch also: every vertex in the ring's frame, and the ring projects to a
//       convex polygon, counter-clockwise, once around.
// Why: two faces that are graphs over their projections meet only above points where both
// projections meet. By (b) and (c) the faces around a ring vertex u cover the plane around it
// once: two of them meet there only at u, or along the edge they share. By (a) and (b) the new
// faces tile the convex polygon, so two of them meet only in a shared corner or edge; and by (c)
// the other faces around u lie in the cone at u outside the polygon's corner, which meets the
// polygon only along the two ring edges at u, where a new face holds the same ring corner or
// edge. That argument holds vertex by vertex: with (a), the faces around any ring vertex that
// is in the ring's frame are clear of every new face, and the new faces of each other, whatever
// the other ring vertices (a crease through the ring often leaves one or two to their own
// frames: fandisk's shared_corners were 1,988 of its 4,564 certificates, 629 of those with (a)).
// ring: the ring's vertex ids (its order), n_ring: their count; written unless none.
// clear_fans: bit k set when the faces around ring[k] are clear in that way (all of them for
// whole_patch; none without (a)).
enum class PatchCertificate { none, shared_corners, whole_patch };
PatchCertificate certify_ring_patch(const Mesh& m, const std::vector<TriRef>& fresh, Mesh::VertexHandle removed,
                                    int* ring, int* n_ring, std::uint32_t* clear_fans);

// Do the new triangles (vertex ids into m) cut each other, or any live face of m other than
// the faces around `removed` (the faces they replace)? The pairs that certify_ring_patch
// clears are left out.
bool new_faces_intersect(const Mesh& m, const FaceGrid& grid, const std::vector<TriRef>& fresh,
                         Mesh::VertexHandle removed, double eps);

}  // namespace feaprep
