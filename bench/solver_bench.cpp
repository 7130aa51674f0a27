// Direct-solver benchmark: 2D-manifold Laplacians (grid, subdivided lion-head) with 2 right-hand
// sides (u and v), factorization and solve timed separately; mercator's solve_linear (CHOLMOD
// supernodal through the C API) against CHOLMOD with other fill-reducing orderings, Eigen's
// CholmodSupernodalLLT wrapper and Eigen's SimplicialLDLT. Each measurement runs in a forked
// child (own peak memory); the table gives the best of N runs (the machine may be shared).
// BLAS runs on one thread unless OPENBLAS_NUM_THREADS is set.
//
// Not built by default. Build (after `ninja -C build-numerics mercator_numerics`) and run:
//   g++ -O2 -DNDEBUG -std=c++20 -Iinclude -I/usr/include/eigen3 -I/usr/include/suitesparse \
//       bench/solver_bench.cpp build-numerics/libmercator_numerics.a \
//       -lcholmod -lumfpack -lamd -lcolamd -lcamd -lccolamd -lsuitesparseconfig -llapack -lblas \
//       -ltbb -o build-numerics/solver_bench
//   build-numerics/solver_bench [repetitions=3] [mesh=../shared/data/meshes/lion-head.off] [mode]
// mode: (none) everything; quick; nd; order (orderings: nnz(L), flops, ordering CPU time, no
// numeric factorization; the mesh subdivided 1, 2 and 3 times); order+ (the same factorized,
// and UMFPACK on a row-scaled copy).
#include <mercator/numerics/linear_solver.hpp>
#include <mercator/numerics/ordering.hpp>

#include "bench_util.hpp"

#include <cholmod.h>
#include <umfpack.h>
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

using mercator::SparseMatrix;
using Clock = std::chrono::steady_clock;
using mercator::bench::seconds_since;

//! CPU seconds of this process (one BLAS thread: the work itself, however loaded the machine).
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

//! Wall and CPU time since construction.
struct Stopwatch {
  Clock::time_point wall0 = Clock::now();
  double cpu0 = cpu_now();
  [[nodiscard]] double wall() const { return seconds_since(wall0); }
  [[nodiscard]] double cpu() const { return cpu_now() - cpu0; }
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Problem {
  std::string name;
  SparseMatrix A;
  Eigen::MatrixXd B;
};

//! Uniform graph Laplacian of the interior nodes with Dirichlet data on the boundary nodes.
Problem dirichlet_laplacian(const std::string& name, int n_nodes,
                            const std::vector<std::array<int, 2>>& edges,
                            const std::vector<char>& boundary) {
  std::vector<int> unknown(static_cast<size_t>(n_nodes), -1);
  int n = 0;
  for (int v = 0; v < n_nodes; ++v)
    if (!boundary[static_cast<size_t>(v)]) unknown[static_cast<size_t>(v)] = n++;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(edges.size() * 4 + static_cast<size_t>(n));
  std::vector<double> diag(static_cast<size_t>(n), 0.0);
  Problem p;
  p.name = name;
  p.B = Eigen::MatrixXd::Zero(n, 2);
  for (const auto& e : edges) {
    const int a = unknown[static_cast<size_t>(e[0])], b = unknown[static_cast<size_t>(e[1])];
    if (a >= 0) diag[static_cast<size_t>(a)] += 1.0;
    if (b >= 0) diag[static_cast<size_t>(b)] += 1.0;
    if (a >= 0 && b >= 0) {
      t.emplace_back(a, b, -1.0);
      t.emplace_back(b, a, -1.0);
    } else if (a >= 0 || b >= 0) {  // boundary data: a point on the unit circle per node
      const int i = a >= 0 ? a : b;
      const double phi = 0.001 * (a >= 0 ? e[1] : e[0]);
      p.B(i, 0) += std::cos(phi);
      p.B(i, 1) += std::sin(phi);
    }
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[static_cast<size_t>(i)]);
  p.A.resize(n, n);
  p.A.setFromTriplets(t.begin(), t.end());
  return p;
}

Problem grid_problem(int m) {  // (m+2)^2 nodes, m^2 unknowns
  const int w = m + 2;
  std::vector<std::array<int, 2>> edges;
  std::vector<char> boundary(static_cast<size_t>(w * w), 0);
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      boundary[static_cast<size_t>(y * w + x)] = x == 0 || y == 0 || x == w - 1 || y == w - 1;
      if (x + 1 < w) edges.push_back({y * w + x, y * w + x + 1});
      if (y + 1 < w) edges.push_back({y * w + x, (y + 1) * w + x});
    }
  return dirichlet_laplacian("grid " + std::to_string(m) + "^2", w * w, edges, boundary);
}

//! Triangles of an OFF file (connectivity only), then `levels` 1-to-4 midpoint subdivisions.
Problem mesh_problem(const std::string& path, int levels) {
  std::ifstream in(path);
  std::string magic;
  int nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  if (!in || magic != "OFF") throw std::runtime_error("cannot read OFF " + path);
  for (int i = 0; i < 3 * nv; ++i) {
    double c;
    in >> c;
  }
  std::vector<std::array<int, 3>> faces(static_cast<size_t>(nf));
  for (auto& f : faces) {
    int k;
    in >> k >> f[0] >> f[1] >> f[2];
    if (k != 3) throw std::runtime_error("not a triangle mesh: " + path);
  }
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, fresh] = mid.try_emplace(key, nv);
      if (fresh) ++nv;
      return it->second;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({a, f[1], b});
      next.push_back({c, b, f[2]});
      next.push_back({a, b, c});
    }
    faces.swap(next);
  }
  std::map<std::pair<int, int>, int> edge_faces;
  for (const auto& f : faces)
    for (int i = 0; i < 3; ++i) ++edge_faces[std::minmax(f[i], f[(i + 1) % 3])];
  std::vector<std::array<int, 2>> edges;
  std::vector<char> boundary(static_cast<size_t>(nv), 0);
  for (const auto& [e, count] : edge_faces) {
    edges.push_back({e.first, e.second});
    if (count == 1)
      boundary[static_cast<size_t>(e.first)] = boundary[static_cast<size_t>(e.second)] = 1;
  }
  const std::string base = path.substr(path.find_last_of('/') + 1);
  return dirichlet_laplacian(base + " x4^" + std::to_string(levels), nv, edges, boundary);
}

struct Timing {
  double order = 0;      //!< CPU s: mercator's ordering alone (nd only)
  double analyze = 0;    //!< CPU s: ordering + symbolic factorization
  double factorize = 0;  //!< CPU s: analyze + numeric factorization
  double solve = 0;      //!< CPU s: both right-hand sides
  double wall_factorize = 0, wall_solve = 0;
  double residual = 0, lnz = 0, flops = 0;
  double cpu = 0;  //!< user + system CPU seconds of the whole child (filled by timing_in_child)
};

//! CHOLMOD C API; ordering < 0: CHOLMOD's default strategy (nmethods = 0).
//! nd_leaf > 0: mercator's nested_dissection_ordering (timed in analyze), given to CHOLMOD.
//! Supernode relaxation (CHOLMOD's nrelax / zrelax) tried by the "nd" mode; all 0: defaults.
struct Relax {
  int n[3] = {0, 0, 0};
  double z[3] = {0, 0, 0};
  int supernodal = CHOLMOD_SUPERNODAL;
};
Relax g_relax;

//! Options of mercator's nested dissection for run_cholmod's nd_leaf > 0 (leaf_size = nd_leaf).
mercator::NestedDissectionOptions g_nd;
//! false: analyze only (ordering + symbolic; nnz(L) and flops are known then).
bool g_numeric = true;

Timing run_cholmod(const Problem& p, int ordering, int stype, int nd_leaf = 0) {
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  c.supernodal = g_relax.supernodal;
  if (g_relax.n[0] > 0)
    for (int k = 0; k < 3; ++k) {
      c.nrelax[k] = static_cast<size_t>(g_relax.n[k]);
      c.zrelax[k] = g_relax.z[k];
    }
  if (nd_leaf > 0) {
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_GIVEN;
  } else if (ordering >= 0) {
    c.nmethods = 1;
    c.method[0].ordering = ordering;
  }
  SparseMatrix lower;
  const SparseMatrix* m = &p.A;
  if (stype < 0) {
    lower = p.A.triangularView<Eigen::Lower>();
    m = &lower;
  }
  cholmod_sparse a{};
  a.nrow = a.ncol = static_cast<size_t>(m->rows());
  a.nzmax = static_cast<size_t>(m->nonZeros());
  a.p = const_cast<int*>(m->outerIndexPtr());
  a.i = const_cast<int*>(m->innerIndexPtr());
  a.x = const_cast<double*>(m->valuePtr());
  a.stype = stype;
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_REAL;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  Timing t;
  Stopwatch t0;
  cholmod_factor* L = nullptr;
  if (nd_leaf > 0) {
    mercator::NestedDissectionOptions o = g_nd;
    o.leaf_size = nd_leaf;
    std::vector<int> perm = mercator::nested_dissection_ordering(p.A, o);
    t.order = t0.cpu();
    L = cholmod_analyze_p(&a, perm.data(), nullptr, 0, &c);
  } else {
    L = cholmod_analyze(&a, &c);
  }
  t.analyze = t0.cpu();
  t.lnz = c.lnz;
  t.flops = c.fl;
  if (!g_numeric) {
    cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
    t.factorize = t.analyze;
    return t;
  }
  cholmod_factorize(&a, L, &c);
  t.factorize = t0.cpu();
  t.wall_factorize = t0.wall();
  cholmod_dense b{};
  b.nrow = static_cast<size_t>(p.B.rows());
  b.ncol = 2;
  b.nzmax = b.nrow * 2;
  b.d = b.nrow;
  b.x = const_cast<double*>(p.B.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  t0 = Stopwatch();
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, &b, &c);
  Eigen::MatrixXd X = Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(x->x), p.B.rows(), 2);
  t.solve = t0.cpu();
  t.wall_solve = t0.wall();
  t.residual = (p.B - p.A * X).norm() / p.B.norm();
  cholmod_free_dense(&x, &c);
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  return t;
}

//! The same system made non-symmetric (rows scaled; the pattern stays symmetric), as the
//! shape-preserving / mean value weights give.
Problem row_scaled(const Problem& p) {
  Problem q = p;
  for (int k = 0; k < q.A.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(q.A, k); it; ++it)
      it.valueRef() *= 1.0 + 0.5 * std::sin(static_cast<double>(it.row()));
  return q;
}

//! UMFPACK LU with the given strategy; nd: mercator's ordering given (UMFPACK_ORDERING_GIVEN).
Timing run_umfpack(const Problem& p, int strategy, bool nd) {
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  control[UMFPACK_STRATEGY] = strategy;
  const int n = static_cast<int>(p.A.rows());
  const int* ap = p.A.outerIndexPtr();
  const int* ai = p.A.innerIndexPtr();
  const double* ax = p.A.valuePtr();
  Timing t;
  Stopwatch t0;
  void* sym = nullptr;
  void* num = nullptr;
  if (nd) {
    std::vector<int> perm = mercator::nested_dissection_ordering(p.A);
    t.order = t0.cpu();
    control[UMFPACK_ORDERING] = UMFPACK_ORDERING_GIVEN;
    umfpack_di_qsymbolic(n, n, ap, ai, ax, perm.data(), &sym, control, info);
  } else {
    umfpack_di_symbolic(n, n, ap, ai, ax, &sym, control, info);
  }
  t.analyze = t0.cpu();
  umfpack_di_numeric(ap, ai, ax, sym, &num, control, info);
  t.factorize = t0.cpu();
  t.wall_factorize = t0.wall();
  t.flops = info[UMFPACK_FLOPS];
  t.lnz = info[UMFPACK_LNZ] + info[UMFPACK_UNZ];
  t0 = Stopwatch();
  Eigen::MatrixXd X(p.B.rows(), 2);
  for (int c = 0; c < 2; ++c)
    umfpack_di_solve(UMFPACK_A, ap, ai, ax, X.col(c).data(), p.B.col(c).data(), num, control, info);
  t.solve = t0.cpu();
  t.wall_solve = t0.wall();
  t.residual = (p.B - p.A * X).norm() / p.B.norm();
  umfpack_di_free_symbolic(&sym);
  umfpack_di_free_numeric(&num);
  return t;
}

Timing run_mercator(const Problem& p, bool symmetric = true) {
  mercator::SolverOptions o;
  o.symmetric = symmetric;
  const Stopwatch t0;
  const auto r = mercator::solve_linear(p.A, p.B, o);
  Timing t;  // solve_linear reports wall time per phase; the CPU time is the whole call's
  t.analyze = kNaN;
  t.factorize = t0.cpu();
  t.solve = kNaN;
  t.wall_factorize = r.stats.seconds_factorize;
  t.wall_solve = r.stats.seconds_solve;
  t.residual = r.stats.residual;
  return t;
}

Timing run_eigen_cholmod(const Problem& p) {
  Timing t;
  Stopwatch t0;
  Eigen::CholmodSupernodalLLT<SparseMatrix> llt;
  llt.analyzePattern(p.A);
  t.analyze = t0.cpu();
  llt.factorize(p.A);
  t.factorize = t0.cpu();
  t.wall_factorize = t0.wall();
  t0 = Stopwatch();
  Eigen::MatrixXd X = llt.solve(p.B);
  t.solve = t0.cpu();
  t.wall_solve = t0.wall();
  t.residual = (p.B - p.A * X).norm() / p.B.norm();
  t.lnz = llt.cholmod().lnz;
  t.flops = llt.cholmod().fl;
  return t;
}

Timing run_eigen_ldlt(const Problem& p) {
  Timing t;
  Stopwatch t0;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  ldlt.analyzePattern(p.A);
  t.analyze = t0.cpu();
  ldlt.factorize(p.A);
  t.factorize = t0.cpu();
  t.wall_factorize = t0.wall();
  t0 = Stopwatch();
  Eigen::MatrixXd X = ldlt.solve(p.B);
  t.solve = t0.cpu();
  t.wall_solve = t0.wall();
  t.residual = (p.B - p.A * X).norm() / p.B.norm();
  t.lnz = static_cast<double>(ldlt.matrixL().nestedExpression().nonZeros()) + p.A.rows();
  return t;
}

//! Runs f in a forked child (the parent never calls BLAS: OpenBLAS's thread pool does not
//! survive a fork after use) and returns its numbers and its peak memory in MB.
std::pair<Timing, double> timing_in_child(const std::function<Timing()>& f) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    Timing t;
    t.factorize = -1;
    try {
      t = f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench child failed: %s\n", e.what());
    }
    if (write(fds[1], &t, sizeof t) != static_cast<ssize_t>(sizeof t)) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  Timing t;
  t.factorize = -1;
  const ssize_t got = read(fds[0], &t, sizeof t);
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (got != static_cast<ssize_t>(sizeof t) || t.factorize < 0.0)
    throw std::runtime_error("benchmark child failed");
  t.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return {t, static_cast<double>(usage.ru_maxrss) / 1024.0};
}

//! Best (least disturbed) of `reps` child runs for each time; the machine may be shared.
void measure(const char* what, int reps, const std::function<Timing()>& f) {
  Timing b;
  b.order = b.analyze = b.factorize = b.solve = b.wall_factorize = b.wall_solve = b.cpu = 1e300;
  double mb = 0;
  auto keep = [](double& best, double x) { best = std::isnan(x) ? x : std::min(best, x); };
  for (int r = 0; r < reps; ++r) {
    const auto [t, peak] = timing_in_child(f);
    keep(b.order, t.order);
    keep(b.analyze, t.analyze);
    keep(b.factorize, t.factorize);
    keep(b.solve, t.solve);
    keep(b.wall_factorize, t.wall_factorize);
    keep(b.wall_solve, t.wall_solve);
    keep(b.cpu, t.cpu);
    b.residual = t.residual;
    b.lnz = t.lnz;
    b.flops = t.flops;
    mb = std::max(mb, peak);
  }
  std::printf(
      "| %-36s | %6.3f | %6.3f | %6.3f | %6.3f | %6.3f | %6.3f | %6.3f | %7.1e | %8.3g | %8.3g | "
      "%5.0f |\n",
      what, b.order, b.analyze, b.factorize, b.solve, b.cpu, b.wall_factorize, b.wall_solve,
      b.residual, b.lnz, b.flops, mb);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  // One BLAS thread unless the caller asks for more: the timings compare orderings and
  // factorizations, and a shared machine makes BLAS threads spin (set before BLAS starts).
  if (!std::getenv("OPENBLAS_NUM_THREADS") && argc > 0 && !std::getenv("SOLVER_BENCH_CHILD")) {
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    setenv("SOLVER_BENCH_CHILD", "1", 1);
    execv("/proc/self/exe", argv);
  }
  const int reps = argc > 1 ? std::atoi(argv[1]) : 3;
  const std::string mesh = argc > 2 ? argv[2] : "../shared/data/meshes/lion-head.off";
  std::printf("machine: %s\n\n", mercator::bench::machine_description().c_str());
  // argv[3] = "quick": the mesh problems and the orderings only.
  // argv[3] = "nd": AMD against mercator's ordering, relaxation and UMFPACK variants only.
  const bool quick = argc > 3 && std::string(argv[3]) == "quick";
  const bool nd_only = argc > 3 && std::string(argv[3]) == "nd";
  // argv[3] = "order": orderings only, analyze (ordering + symbolic) without the numeric
  // factorization: nnz(L), flops and the ordering's CPU time; "order+": with the factorization.
  const bool order_only = argc > 3 && std::string(argv[3]).rfind("order", 0) == 0;
  g_numeric = !(order_only && std::string(argv[3]) == "order");
  std::vector<Problem> problems;
  if (!quick && !nd_only && !order_only) {
    problems.push_back(grid_problem(361));  // 130 321 unknowns
    problems.push_back(grid_problem(728));  // 529 984 unknowns
  }
  try {
    if (order_only) problems.push_back(mesh_problem(mesh, 1));
    problems.push_back(mesh_problem(mesh, 2));
    problems.push_back(mesh_problem(mesh, 3));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skipping mesh problems: %s\n", e.what());
  }
  for (const Problem& p : problems) {
    std::printf("### %s: %td unknowns, %td non-zeros, 2 right-hand sides (best of %d)\n\n",
                p.name.c_str(), p.A.rows(), p.A.nonZeros(), reps);
    std::printf(
        "| solver | own ordering CPU s | analyze CPU s | factorize CPU s (incl. analyze) | solve "
        "CPU s | "
        "child CPU s | factorize wall s | solve wall s | residual | nnz(L) | flops | "
        "peak MB |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (order_only) {
      measure("CHOLMOD AMD", reps, [&] { return run_cholmod(p, CHOLMOD_AMD, 1); });
      measure("CHOLMOD METIS", reps, [&] { return run_cholmod(p, CHOLMOD_METIS, 1); });
      g_nd = {};
      measure("mercator ND (defaults)", reps,
              [&] { return run_cholmod(p, CHOLMOD_GIVEN, 1, g_nd.leaf_size); });
      g_nd.refinement_passes = 0;
      g_nd.minimum_degree_leaves = false;
      measure("mercator ND leaf 64, no FM, BFS leaves", reps,
              [&] { return run_cholmod(p, CHOLMOD_GIVEN, 1, 64); });
      g_nd = {};
      if (g_numeric) {
        const Problem q = row_scaled(p);
        measure("UMFPACK auto (non-symmetric values)", reps,
                [&] { return run_umfpack(q, UMFPACK_STRATEGY_AUTO, false); });
        measure("UMFPACK symmetric, mercator ND given", reps,
                [&] { return run_umfpack(q, UMFPACK_STRATEGY_SYMMETRIC, true); });
      }
      std::printf("\n");
      continue;
    }
    if (nd_only) {
      measure("CHOLMOD AMD (no huge pages)", reps, [&] { return run_cholmod(p, CHOLMOD_AMD, 1); });
      measure("mercator solve_linear (direct)", reps, [&] { return run_mercator(p); });
      measure("mercator solve_linear, non-symmetric", reps,
              [&] { return run_mercator(row_scaled(p), false); });
      if (std::getenv("SOLVER_BENCH_AMD_ONLY")) continue;
      measure("mercator ND (leaf 64) given", reps,
              [&] { return run_cholmod(p, CHOLMOD_GIVEN, 1, 64); });
      const Relax defaults = g_relax;
      for (const auto& [label, r] :
           {std::pair<const char*, Relax>{"AMD, nrelax 8/32/96 zrelax .8/.2/.1",
                                          Relax{{8, 32, 96}, {0.8, 0.2, 0.1}}},
            {"AMD, nrelax 16/64/128 zrelax .9/.3/.1", Relax{{16, 64, 128}, {0.9, 0.3, 0.1}}},
            {"AMD, simplicial", Relax{{0, 0, 0}, {0, 0, 0}, CHOLMOD_SIMPLICIAL}}}) {
        g_relax = r;
        measure(label, reps, [&] { return run_cholmod(p, CHOLMOD_AMD, 1); });
        if (g_relax.supernodal == CHOLMOD_SUPERNODAL)
          measure("  same, METIS", reps, [&] { return run_cholmod(p, CHOLMOD_METIS, 1); });
      }
      g_relax = defaults;
      measure("CHOLMOD METIS", reps, [&] { return run_cholmod(p, CHOLMOD_METIS, 1); });
      const Problem q = row_scaled(p);
      measure("UMFPACK auto (non-symmetric values)", reps,
              [&] { return run_umfpack(q, UMFPACK_STRATEGY_AUTO, false); });
      measure("UMFPACK symmetric strategy (AMD)", reps,
              [&] { return run_umfpack(q, UMFPACK_STRATEGY_SYMMETRIC, false); });
      measure("UMFPACK symmetric, mercator ND given", reps,
              [&] { return run_umfpack(q, UMFPACK_STRATEGY_SYMMETRIC, true); });
      continue;
    }
    measure("mercator solve_linear (direct)", reps, [&] { return run_mercator(p); });
    measure("CHOLMOD default (AMD, METIS if bad)", reps, [&] { return run_cholmod(p, -1, 1); });
    measure("CHOLMOD AMD", reps, [&] { return run_cholmod(p, CHOLMOD_AMD, 1); });
    measure("CHOLMOD METIS", reps, [&] { return run_cholmod(p, CHOLMOD_METIS, 1); });
    for (const int leaf : {32, 64, 128, 256}) {
      const std::string what = "mercator ND (leaf " + std::to_string(leaf) + ") given";
      measure(what.c_str(), reps, [&] { return run_cholmod(p, CHOLMOD_GIVEN, 1, leaf); });
    }
    if (quick) {
      std::printf("\n");
      continue;
    }
    measure("CHOLMOD METIS, lower triangle", reps,
            [&] { return run_cholmod(p, CHOLMOD_METIS, -1); });
    measure("CHOLMOD NESDIS", reps, [&] { return run_cholmod(p, CHOLMOD_NESDIS, 1); });
    measure("Eigen CholmodSupernodalLLT", reps, [&] { return run_eigen_cholmod(p); });
    measure("Eigen SimplicialLDLT (AMD)", reps, [&] { return run_eigen_ldlt(p); });
    std::printf("\n");
  }
  return 0;
}
