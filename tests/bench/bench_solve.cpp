// bench_solve: our linear-elastic solve against CalculiX (ccx) on the same P2 mesh.
// Two steps, each its own process so that run_solve_bench.py can time it and read its peak
// memory (wait4) apart from the other:
//   bench_solve prepare DIR MAX_VOLUME   mesh the 10 x 1 x 1 cantilever (clamped at x = 0,
//                                        P = 1 in -z on x = 10) with 10-node tets, write
//                                        DIR/mesh.bin and the ccx deck DIR/job.inp
//   bench_solve solve DIR [METHOD]       read DIR/mesh.bin, solve, write DIR/u.bin (doubles,
//                                        3 per node) and print a JSON summary
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "fea/ccx_deck.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "tests/fea/fea_parts.h"

using namespace feaprep;

namespace {

fea::Model cantilever() {
  fea::Model m;
  m.source = "cantilever";
  m.material.youngs_modulus = 210000;
  m.material.poisson_ratio = 0.3;
  m.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  m.loads = {{"xmax", fea::Load::Kind::Force, {0, 0, -1}, 0}};
  return m;
}

template <class T>
void put(std::ofstream& o, const std::vector<T>& v) {
  const long n = static_cast<long>(v.size());
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void get(std::ifstream& in, std::vector<T>* v) {
  long n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  v->resize(n);
  in.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(T)));
}

void save(const fea::TetMesh& m, const std::string& path) {
  std::ofstream o(path, std::ios::binary);
  o.write(reinterpret_cast<const char*>(&m.order), sizeof m.order);
  put(o, m.nodes);
  put(o, m.tets);
  put(o, m.faces);
  put(o, m.face_region);
}

fea::TetMesh load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  fea::TetMesh m;
  in.read(reinterpret_cast<char*>(&m.order), sizeof m.order);
  get(in, &m.nodes);
  get(in, &m.tets);
  get(in, &m.faces);
  get(in, &m.face_region);
  m.region_names = {"", "xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_solve prepare DIR MAX_VOLUME | bench_solve solve DIR [auto|direct|iterative]\n");
    return 2;
  }
  const std::string mode = argv[1], dir = argv[2];
  if (mode == "prepare" && argc >= 4) {
    fea::MeshOptions o;
    o.order = 2;
    o.max_volume = std::stod(argv[3]);
    fea::MeshSummary ms;
    const fea::TetMesh m = fea::mesh_surface(test::box_surface({10, 1, 1}, {40, 4, 4}), o, &ms);
    save(m, dir + "/mesh.bin");
    fea::write_ccx_deck(m, cantilever(), dir + "/job.inp");
    std::cout << nlohmann::json{{"nodes", ms.nodes}, {"tets", ms.tets}, {"dofs", 3 * ms.nodes}}.dump() << "\n";
    return 0;
  }
  if (mode == "solve") {
    const fea::TetMesh m = load(dir + "/mesh.bin");
    fea::SolveOptions o;
    if (argc >= 4 && !fea::parse_method(argv[3], &o.linear.method)) return 2;
    fea::SolveSummary s;
    const fea::Solution sol = fea::solve(m, cantilever(), o, &s);
    std::ofstream u(dir + "/u.bin", std::ios::binary);
    u.write(reinterpret_cast<const char*>(sol.u.data()), static_cast<std::streamsize>(sol.u.size() * sizeof(double)));
    std::cout << nlohmann::json{{"dofs", s.dofs},
                                {"method", s.linear.method},
                                {"iterations", s.linear.iterations},
                                {"assemble", s.t_assemble},
                                {"analyze", s.linear.seconds_analyze},
                                {"factor", s.linear.seconds_factor},
                                {"solve", s.t_solve},
                                {"recover", s.t_recover},
                                {"total", s.t_total},
                                {"factor_nonzeros", s.linear.factor_nonzeros},
                                {"balance", s.balance}}
                     .dump()
              << "\n";
    return 0;
  }
  std::fprintf(stderr, "bench_solve: unknown mode '%s'\n", mode.c_str());
  return 2;
}
