// loop_state.cpp: the state file is little-endian binary: a magic line, then counts and raw
// arrays, then an end marker, so a truncated file is recognised.
#include "loop/loop_state.h"

#include <algorithm>
#include <fstream>
#include <iterator>

#include "common/atomic_file.h"
#include "common/error.h"
#include "loop/size_to_radii.h"

namespace feaprep {

namespace {

const char kMagic[] = "feaprep loop state 1\n";
const uint64_t kEnd = 0x454e44u;  // "END"

struct Writer {
  std::ofstream& out;
  template <class T>
  void pod(const T& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<uint64_t>(v.size());
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
};

struct Reader {
  std::ifstream& in;
  const std::string& path;
  template <class T>
  T pod() {
    T v{};
    in.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in) fail();
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const uint64_t n = pod<uint64_t>();
    if (n > (uint64_t(1) << 34)) fail();
    std::vector<T> v(n);
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in) fail();
    return v;
  }
  [[noreturn]] void fail() { throw Error("resume", path, "", -1, "the loop state file is truncated or damaged"); }
};

}  // namespace

SizeSource boundary_sizes(const fea::TetMesh& m, const std::vector<double>& node_size, double scale) {
  SizeSource s;
  s.boundary.order = 1;
  std::vector<int> id(m.nodes.size(), -1);
  for (long f = 0; f < m.num_faces(); ++f)
    for (int a = 0; a < 3; ++a) {
      int& i = id[m.face(f)[a]];
      if (i < 0) {
        i = static_cast<int>(s.boundary.nodes.size());
        s.boundary.nodes.push_back(m.nodes[m.face(f)[a]]);
        s.size.push_back(node_size[m.face(f)[a]] * scale);
      }
      s.boundary.faces.push_back(i);
    }
  s.boundary.face_region.assign(s.boundary.faces.size() / 3, 0);
  return s;
}

std::vector<double> sizes_from(const std::vector<SizeSource>& sources, const std::vector<std::array<double, 3>>& points) {
  FEAPREP_ASSERT(!sources.empty());
  std::vector<double> h = sizes_at(points, sources[0].boundary, sources[0].size);
  for (size_t k = 1; k < sources.size(); ++k) {
    const std::vector<double> g = sizes_at(points, sources[k].boundary, sources[k].size);
    for (size_t i = 0; i < h.size(); ++i) h[i] = std::min(h[i], g[i]);
  }
  return h;
}

uint64_t fingerprint_files(const std::vector<std::string>& paths) {
  uint64_t h = 1469598103934665603ull;
  for (const std::string& p : paths) {
    std::ifstream in(p, std::ios::binary);
    for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) h = (h ^ static_cast<unsigned char>(*it)) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  }
  return h;
}

void save_state(const std::string& path, const LoopState& st) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    Writer w{out};
    out.write(kMagic, sizeof kMagic - 1);
    w.pod<int64_t>(st.iterations_done);
    w.pod<uint64_t>(st.fingerprint);
    w.vec(st.radii);
    w.vec(st.update.last_direction);
    w.vec(st.update.held);
    w.pod<uint64_t>(st.sizes.size());
    for (const SizeSource& s : st.sizes) {
      w.vec(s.boundary.nodes);
      w.vec(s.boundary.faces);
      w.vec(s.size);
    }
    w.pod(kEnd);
    out.flush();
    if (!out) throw Error("write", path, "", -1, "write failed (disk full?)");
  });
}

LoopState load_state(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("resume", path, "", -1, "cannot open the loop state file");
  std::string magic(sizeof kMagic - 1, '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic != kMagic) throw Error("resume", path, "", -1, "not a feaprep loop state file");
  Reader r{in, path};
  LoopState st;
  st.iterations_done = static_cast<int>(r.pod<int64_t>());
  st.fingerprint = r.pod<uint64_t>();
  st.radii = r.vec<double>();
  st.update.last_direction = r.vec<signed char>();
  st.update.held = r.vec<unsigned char>();
  const uint64_t ns = r.pod<uint64_t>();
  if (ns > 16) r.fail();
  for (uint64_t k = 0; k < ns; ++k) {
    SizeSource s;
    s.boundary.order = 1;
    s.boundary.nodes = r.vec<std::array<double, 3>>();
    s.boundary.faces = r.vec<int>();
    s.size = r.vec<double>();
    if (s.boundary.faces.size() % 3 || s.size.size() != s.boundary.nodes.size()) r.fail();
    for (int v : s.boundary.faces)
      if (v < 0 || static_cast<size_t>(v) >= s.boundary.nodes.size()) r.fail();
    s.boundary.face_region.assign(s.boundary.faces.size() / 3, 0);
    st.sizes.push_back(std::move(s));
  }
  if (r.pod<uint64_t>() != kEnd) r.fail();
  const size_t n = st.radii.size();
  if (st.update.last_direction.size() != n || st.update.held.size() != n) r.fail();
  return st;
}

}  // namespace feaprep
