// Tests of the MIPS optimizers (thesis 1.3): the formulas of Prop. 1.5 / 1.6 against independent
// computations, the thesis's small examples (Fig. 1.28, eq. 1.25), and the invariants of the
// optimizers on real disc meshes (no flip ever, E_M never increases, below the harmonic map).
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "param/mips_detail.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

bool sanitized() {
  return std::getenv("MERCATOR_SANITIZED") != nullptr;
}

// A minimal OFF reader (triangles only), so these tests do not depend on the io module.
SurfaceMesh read_off_mesh(const std::string& name) {
  std::ifstream in(testing::mesh_path(name));
  if (!in) throw std::runtime_error("cannot open " + testing::mesh_path(name).string());
  std::string header;
  in >> header;
  std::size_t nv = 0, nf = 0, ne = 0;
  in >> nv >> nf >> ne;
  SurfaceMesh mesh;
  for (std::size_t i = 0; i < nv; ++i) {
    double x, y, z;
    in >> x >> y >> z;
    mesh.add_vertex(Point3(x, y, z));
  }
  for (std::size_t i = 0; i < nf; ++i) {
    int k, a, b, c;
    in >> k >> a >> b >> c;
    if (k != 3) throw std::runtime_error("not a triangle mesh");
    if (mesh.add_face(Vertex(a), Vertex(b), Vertex(c)) == SurfaceMesh::null_face())
      throw std::runtime_error("non-manifold face");
  }
  return mesh;
}

// A jittered n x n grid in the plane z = 0 (a disc), each square split along a diagonal.
SurfaceMesh planar_grid(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  SurfaceMesh mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool border = i == 0 || j == 0 || i == n || j == n;
      const double x = i + (border ? 0.0 : jitter(rng)), y = j + (border ? 0.0 : jitter(rng));
      mesh.add_vertex(Point3(x, y, 0.0));
    }
  auto id = [n](int i, int j) { return Vertex(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      mesh.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return mesh;
}

std::vector<Vec2> initial_map(const SurfaceMesh& mesh, Weights w = Weights::shape_preserving) {
  LinearParamOptions o;
  o.weights = w;
  o.boundary = BoundaryMap::circle;
  return parameterize_linear(mesh, o).uv;
}

// Triangles of `tris` that are not counter-clockwise in uv.
std::size_t flipped(const std::vector<int>& tris, const std::vector<Vec2>& uv) {
  std::size_t flips = 0;
  for (std::size_t f = 0; f < tris.size() / 3; ++f) {
    const Vec2 e1 = uv[tris[3 * f + 1]] - uv[tris[3 * f]],
               e2 = uv[tris[3 * f + 2]] - uv[tris[3 * f]];
    if (!(e1.x() * e2.y() - e1.y() * e2.x() > 0)) ++flips;
  }
  return flips;
}

Vec3 point(const SurfaceMesh& mesh, int v) {
  const Point3& p = mesh.point(Vertex(v));
  return {p.x(), p.y(), p.z()};
}

// ---------------------------------------------------------------- formulas

// Fig. 1.28: alpha = 90 deg, beta = gamma = 45 deg, psi(v) = (0,-1), psi(w) = (0,1) give
// F_T(x, y) = (x^2 + y^2 + 1) / |x| with minima (1, 0) and (-1, 0); Newton reaches the one of the
// half-plane it starts in.
TEST(MipsLocal, Figure128NewtonReachesTheMinimumOfItsHalfPlane) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(0.05, 6.0), uy(-6.0, 6.0);
  const std::vector<Eigen::Vector3d> cots{Eigen::Vector3d(0.0, 1.0, 1.0)};
  for (int trial = 0; trial < 200; ++trial) {
    const double x = ux(rng), y = uy(rng);
    // x > 0: [u, w, v] is counter-clockwise; x < 0: [u, v, w].
    const MipsVertexStep right =
        minimize_local_energy(Vec2(x, y), {Vec2(0, 1)}, {Vec2(0, -1)}, cots, 100);
    EXPECT_NEAR(right.energy_before, (x * x + y * y + 1) / x, 1e-12 * right.energy_before);
    EXPECT_NEAR(right.position.x(), 1.0, 1e-8) << "start " << x << ", " << y;
    EXPECT_NEAR(right.position.y(), 0.0, 1e-8) << "start " << x << ", " << y;
    EXPECT_NEAR(right.energy_after, 2.0, 1e-12);
    const MipsVertexStep left =
        minimize_local_energy(Vec2(-x, y), {Vec2(0, -1)}, {Vec2(0, 1)}, cots, 100);
    EXPECT_NEAR(left.position.x(), -1.0, 1e-8) << "start " << -x << ", " << y;
    EXPECT_NEAR(left.position.y(), 0.0, 1e-8) << "start " << -x << ", " << y;
  }
  // The start must lie in the kernel.
  EXPECT_THROW((void)minimize_local_energy(Vec2(1, 0), {Vec2(0, -1)}, {Vec2(0, 1)}, cots),
               InputError);
}

// F_T from eq. 1.21 written out directly (psi(u) = x).
double f_t(const Vec2& x, const Vec2& v, const Vec2& w, const Eigen::Vector3d& c) {
  const Vec2 b = w - x, cc = v - x;
  return (c[0] * (v - w).squaredNorm() + c[1] * b.squaredNorm() + c[2] * cc.squaredNorm()) /
         std::abs(b.x() * cc.y() - b.y() * cc.x());
}

TEST(MipsLocal, Proposition16MatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0;
  while (tested < 1000) {
    // A random 3D triangle gives the cotangents of alpha (at u), beta (at v), gamma (at w).
    const Vec3 pu(u(rng), u(rng), u(rng)), pv(u(rng), u(rng), u(rng)), pw(u(rng), u(rng), u(rng));
    auto cot = [](const Vec3& a, const Vec3& b, const Vec3& c) {
      return (b - a).dot(c - a) / (b - a).cross(c - a).norm();
    };
    const Eigen::Vector3d c(cot(pu, pv, pw), cot(pv, pw, pu), cot(pw, pu, pv));
    if (c.cwiseAbs().maxCoeff() > 5.0) continue;  // avoid needle triangles
    const Vec2 v(u(rng), u(rng)), w(u(rng), u(rng));
    const double m = w.x() * v.y() - w.y() * v.x();
    if (std::abs(m) < 0.1) continue;  // keep the origin away from the line vw
    ++tested;
    const MipsLocalTerm t = mips_local_term(v, w, c[0], c[1], c[2]);
    const Vec2 o = Vec2::Zero();
    EXPECT_NEAR(t.value, f_t(o, v, w, c), 1e-12 * std::abs(t.value));
    const double h = 1e-5;
    Vec2 g;
    for (int k = 0; k < 2; ++k) {
      const Vec2 e = Vec2::Unit(k) * h;
      g[k] = (f_t(o + e, v, w, c) - f_t(o - e, v, w, c)) / (2 * h);
    }
    EXPECT_LE((t.gradient - g).norm(), 1e-6 * std::max(1.0, g.norm())) << "triangle " << tested;
    // Hessian: central differences of the gradient; psi(u) = x is psi(v), psi(w) shifted by -x.
    Eigen::Matrix2d hess;
    for (int k = 0; k < 2; ++k) {
      const Vec2 e = Vec2::Unit(k) * h;
      const Vec2 gp = mips_local_term(v - e, w - e, c[0], c[1], c[2]).gradient;
      const Vec2 gm = mips_local_term(v + e, w + e, c[0], c[1], c[2]).gradient;
      hess.col(k) = (gp - gm) / (2 * h);
    }
    EXPECT_LE((t.hessian - hess).norm(), 1e-6 * std::max(1.0, hess.norm()))
        << "triangle " << tested;
  }
}

// The closed-form eigensystem of the Hessian of E_2(J) = |J|_F^2 / det J (global Newton's
// per-face Hessian) against second central differences of E_2 and against a numerical
// eigen-decomposition, on random Jacobians and on exactly and nearly conformal ones (s1 = s2,
// where the anticonformal eigenvectors are a free choice).
TEST(MipsGlobal, ClosedFormHessianOfE2MatchesFiniteDifferencesAndEigenSolver) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  auto e2 = [](const Eigen::Vector4d& x) { return x.squaredNorm() / (x[0] * x[3] - x[1] * x[2]); };
  std::vector<Eigen::Vector4d> jacobians = {{1, 0, 0, 1}, {0.3, -2, 2, 0.3}, {1, 1e-9, 0, 1}};
  while (jacobians.size() < 1000) {
    const Eigen::Vector4d x(u(rng), u(rng), u(rng), u(rng));
    if (x[0] * x[3] - x[1] * x[2] > 0.05) jacobians.push_back(x);
  }
  for (const Eigen::Vector4d& x : jacobians) {
    const mips_detail::JacobianHessian exact =
        mips_detail::jacobian_hessian(x[0], x[1], x[2], x[3], false);
    Eigen::Matrix4d basis;
    basis << exact.twist, exact.flip, exact.conformal, exact.anticonformal;
    EXPECT_LE((basis.transpose() * basis - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_LE(exact.twist_value, 0.0);
    EXPECT_GT(exact.flip_value, 0.0);
    const Eigen::Matrix4d h = exact.matrix();
    // The step scales with the smaller singular value (about det J / |J|): E_2 varies on that
    // scale.
    const double step = 1e-3 * (x[0] * x[3] - x[1] * x[2]) / x.norm();
    Eigen::Matrix4d fd;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const Eigen::Vector4d a = Eigen::Vector4d::Unit(i) * step;
        const Eigen::Vector4d b = Eigen::Vector4d::Unit(j) * step;
        fd(i, j) =
            (e2(x + a + b) - e2(x + a - b) - e2(x - a + b) + e2(x - a - b)) / (4 * step * step);
      }
    EXPECT_LE((h - fd).norm(), 1e-5 * h.norm()) << x.transpose();
    // The absolute-value modification equals |lambda| of a numerical eigen-decomposition.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(h);
    const Eigen::Matrix4d expected = eig.eigenvectors() *
                                     eig.eigenvalues().cwiseAbs().asDiagonal() *
                                     eig.eigenvectors().transpose();
    const Eigen::Matrix4d modified =
        mips_detail::jacobian_hessian(x[0], x[1], x[2], x[3], true).matrix();
    EXPECT_LE((modified - expected).norm(), 1e-10 * expected.norm()) << x.transpose();
  }
}

// E_2 from the singular values of the Jacobian in an orthonormal frame of the 3D triangle.
double e2_by_svd(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec2& u0, const Vec2& u1,
                 const Vec2& u2) {
  const Vec3 x = (p1 - p0).normalized();
  const Vec3 y = ((p2 - p0) - (p2 - p0).dot(x) * x).normalized();
  Eigen::Matrix2d a, b;
  a << (p1 - p0).dot(x), (p2 - p0).dot(x), (p1 - p0).dot(y), (p2 - p0).dot(y);
  b << u1 - u0, u2 - u0;
  const Eigen::Matrix2d j = b * a.inverse();
  const Vec2 s = Eigen::JacobiSVD<Eigen::Matrix2d>(j).singularValues();
  return (s[0] * s[0] + s[1] * s[1]) / (s[0] * s[1]);
}

TEST(MipsEnergy, E2IsAProperShapeDeformationFunctional) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ang(0.0, 2 * std::numbers::pi),
      sc(0.01, 100.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng)), p2(u(rng), u(rng), u(rng));
    const Vec2 a(u(rng), u(rng)), b(u(rng), u(rng)), c(u(rng), u(rng));
    const double e = mips_triangle_energy(p0, p1, p2, a, b, c);
    // Cor. 1.4: (s1^2 + s2^2) / (s1 s2) >= 2, also by an independent SVD and by the metrics.
    EXPECT_GE(e, 2.0 - 1e-12);
    EXPECT_NEAR(e, e2_by_svd(p0, p1, p2, a, b, c), 1e-8 * e);
    EXPECT_NEAR(e, triangle_distortion(p0, p1, p2, a, b, c).mips(),
                1e-8 * e + (triangle_distortion(p0, p1, p2, a, b, c).area_uv > 0 ? 0 : INFINITY));
    // (*1) - (*3) and reflections: translation, rotation, reflection, uniform scaling.
    const Vec2 shift(u(rng) * 10, u(rng) * 10);
    const double phi = ang(rng), s = sc(rng);
    Eigen::Matrix2d r;
    r << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
    Eigen::Matrix2d mirror;
    mirror << 1, 0, 0, -1;
    auto map = [&](const Eigen::Matrix2d& m, const Vec2& x) { return Vec2(s * (m * x) + shift); };
    EXPECT_NEAR(mips_triangle_energy(p0, p1, p2, a + shift, b + shift, c + shift), e, 1e-9 * e);
    EXPECT_NEAR(mips_triangle_energy(p0, p1, p2, map(r, a), map(r, b), map(r, c)), e, 1e-9 * e);
    EXPECT_NEAR(mips_triangle_energy(p0, p1, p2, map(mirror * r, a), map(mirror * r, b),
                                     map(mirror * r, c)),
                e, 1e-9 * e);
    // A similar image triangle (rotated, scaled, possibly mirrored copy of the 3D one) gives 2.
    const Vec3 x = (p1 - p0).normalized();
    const Vec3 y = ((p2 - p0) - (p2 - p0).dot(x) * x).normalized();
    auto flat = [&](const Vec3& p) { return Vec2((p - p0).dot(x), (p - p0).dot(y)); };
    EXPECT_NEAR(
        mips_triangle_energy(p0, p1, p2, map(r, flat(p0)), map(r, flat(p1)), map(r, flat(p2))), 2.0,
        1e-9);
    EXPECT_NEAR(mips_triangle_energy(p0, p1, p2, map(mirror, flat(p0)), map(mirror, flat(p1)),
                                     map(mirror, flat(p2))),
                2.0, 1e-9);
  }
}

// The thesis's non-convexity example (eq. 1.25, Fig. 1.31).
class Equation125 : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const Vec2& p : {Vec2(1, -1), Vec2(2, 0), Vec2(0, 0), Vec2(0, 2)})
      mesh_.add_vertex(Point3(p.x(), p.y(), 0.0));
    mesh_.add_face(Vertex(0), Vertex(1), Vertex(2));
    mesh_.add_face(Vertex(3), Vertex(2), Vertex(1));
  }
  std::vector<Vec2> line(double t) const {
    const Vec2 psi0[4] = {Vec2(-1, -2), Vec2(1, 0), Vec2(-1, 2), Vec2(1, 1)};
    const Vec2 psi[4] = {Vec2(1, -2), Vec2(2, 1), Vec2(1, 0), Vec2(1, 2)};
    std::vector<Vec2> uv(4);
    for (int i = 0; i < 4; ++i) uv[i] = psi0[i] + t * psi[i];
    return uv;
  }
  double energy(double t) const {
    const std::vector<Vec2> uv = line(t);
    return mips_triangle_energy(point(mesh_, 0), point(mesh_, 1), point(mesh_, 2), uv[0], uv[1],
                                uv[2]) +
           mips_triangle_energy(point(mesh_, 3), point(mesh_, 2), point(mesh_, 1), uv[3], uv[2],
                                uv[1]);
  }
  static double closed_form(double t) {
    return (7 * t * t + 16 * t + 12) / ((t + 2) * (t + 2)) +
           (6 * t * t - 4 * t + 13) / std::abs(2 * t * t + t + 2);
  }
  // Golden-section search for a minimum of sign * energy on [a, b].
  double extremum(double a, double b, double sign) const {
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int i = 0; i < 200; ++i) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (sign * energy(c) < sign * energy(d)) {
        b = d;
      } else {
        a = c;
      }
    }
    return 0.5 * (a + b);
  }
  SurfaceMesh mesh_;
};

TEST_F(Equation125, EnergyAlongTheLineEqualsTheClosedForm) {
  for (int i = 0; i < 50; ++i) {
    const double t = -1.9 + 4.9 * i / 49.0;
    EXPECT_NEAR(energy(t), closed_form(t), 1e-10 * closed_form(t)) << "t = " << t;
    // E_M of a whole map agrees wherever both triangles keep their orientation.
    const std::vector<Vec2> uv = line(t);
    const double e = mips_energy(mesh_, uv);
    const DistortionMetrics m = measure_distortion(mesh_, uv);
    if (m.flipped_triangles == 0) {
      EXPECT_NEAR(e, closed_form(t), 1e-10 * closed_form(t)) << "t = " << t;
    } else {
      EXPECT_EQ(e, std::numeric_limits<double>::infinity());
    }
  }
}

TEST_F(Equation125, HasTwoLocalMinimaAndALocalMaximum) {
  EXPECT_NEAR(extremum(-1.5, -0.6, 1.0), -0.8997, 1e-3);
  EXPECT_NEAR(extremum(0.5, 2.5, 1.0), 1.3819, 1e-3);
  EXPECT_NEAR(extremum(-0.8, -0.2, -1.0), -0.5328, 1e-3);
}

// ---------------------------------------------------------------- optimizers

TEST(MipsOptimize, PlanarDiscReachesAnIsometry) {
  const SurfaceMesh mesh = planar_grid(10, 2);
  const std::vector<Vec2> init = initial_map(mesh, Weights::uniform);
  const double isometry = 2.0 * static_cast<double>(mesh.number_of_faces());
  ASSERT_GT(mips_energy(mesh, init), isometry * 1.05);  // the start is far from it
  for (MipsOptimizer opt :
       {MipsOptimizer::global, MipsOptimizer::hierarchical, MipsOptimizer::local}) {
    MipsOptions o;
    o.optimizer = opt;
    o.tolerance = opt == MipsOptimizer::global ? 1e-12 : 1e-13;
    o.max_sweeps = 20000;
    const MipsResult r = optimize_mips(mesh, init, o);
    EXPECT_NEAR(r.final_energy, isometry, 1e-6 * isometry) << to_string(opt);
    const DistortionMetrics m = measure_distortion(mesh, r.uv);
    EXPECT_EQ(m.flipped_triangles, 0u);
    EXPECT_NEAR(m.mips_energy, r.final_energy, 1e-9 * r.final_energy);
    // An isometry up to scale reproduces the planar mesh: every E_2 is 2.
    for (double e : m.per_face_mips) EXPECT_NEAR(e, 2.0, 1e-4) << to_string(opt);
  }
}

struct DiscCase {
  const char* mesh;
  MipsOptimizer optimizer;
  bool finest_newton = false;  //!< hierarchical: Newton on the finest level
};

class MipsOnDiscs : public ::testing::TestWithParam<DiscCase> {};

// Every sweep keeps every triangle counter-clockwise (reinsertion included) and never increases
// E_M on a level; the end is below the harmonic map with circle boundary.
TEST_P(MipsOnDiscs, NoFlipsMonotoneAndBelowHarmonic) {
  const DiscCase c = GetParam();
  if (sanitized() && std::string(c.mesh) == "lion-head.off") GTEST_SKIP() << "slow when sanitized";
  const SurfaceMesh mesh = read_off_mesh(c.mesh);
  ASSERT_TRUE(is_disc(mesh));
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions o;
  o.optimizer = c.optimizer;
  o.finest_newton = c.finest_newton;
  o.max_sweeps = c.optimizer == MipsOptimizer::local ? 300 : 1000;
  MipsSolver solver(mesh, init, o);
  DistortionOptions quick;
  quick.per_face = false;
  quick.check_boundary = false;
  int level = solver.level();
  double last = solver.energy();
  int steps = 0;
  while (solver.step()) {
    ++steps;
    ASSERT_EQ(flipped(solver.level_triangles(), solver.uv()), 0u)
        << c.mesh << " level " << solver.level() << " step " << steps;
    if (solver.level() == level) {
      EXPECT_LE(solver.energy(), last * (1 + 1e-12)) << c.mesh << " step " << steps;
    }
    level = solver.level();
    last = solver.energy();
  }
  const MipsResult r = solver.finish();
  const DistortionMetrics m = measure_distortion(mesh, r.uv);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_NEAR(m.mips_energy, r.final_energy, 1e-9 * r.final_energy);
  EXPECT_LT(r.final_energy, r.initial_energy);
  for (std::size_t i = 1; i < r.energy_trace.size(); ++i)
    EXPECT_LE(r.energy_trace[i], r.energy_trace[i - 1] * (1 + 1e-12));
  const double harmonic =
      measure_distortion(mesh, initial_map(mesh, Weights::harmonic), quick).mips_energy;
  EXPECT_LT(r.final_energy, harmonic) << c.mesh;
  EXPECT_GE(r.final_energy, 2.0 * static_cast<double>(mesh.number_of_faces()));
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, MipsOnDiscs,
    ::testing::Values(DiscCase{"nefertiti.off", MipsOptimizer::local},
                      DiscCase{"nefertiti.off", MipsOptimizer::hierarchical},
                      DiscCase{"nefertiti.off", MipsOptimizer::global},
                      DiscCase{"mesh_with_border.off", MipsOptimizer::hierarchical},
                      DiscCase{"mesh_with_border.off", MipsOptimizer::global},
                      DiscCase{"patch-01.off", MipsOptimizer::hierarchical},
                      DiscCase{"patch-01.off", MipsOptimizer::global},
                      DiscCase{"nefertiti.off", MipsOptimizer::hierarchical, true},
                      DiscCase{"patch-01.off", MipsOptimizer::hierarchical, true},
                      DiscCase{"mushroom.off", MipsOptimizer::hierarchical},
                      DiscCase{"mushroom.off", MipsOptimizer::global},
                      DiscCase{"three_peaks.off", MipsOptimizer::local},
                      DiscCase{"three_peaks.off", MipsOptimizer::hierarchical},
                      DiscCase{"three_peaks.off", MipsOptimizer::hierarchical, true},
                      DiscCase{"three_peaks.off", MipsOptimizer::global},
                      DiscCase{"lion-head.off", MipsOptimizer::global}),
    [](const auto& param_info) {
      std::string name = param_info.param.mesh;
      name = name.substr(0, name.find('.'));
      for (char& ch : name)
        if (ch == '-') ch = '_';
      return name + "_" + to_string(param_info.param.optimizer) +
             (param_info.param.finest_newton ? "_newton" : "");
    });

// The three optimizers find the same minimum (thesis: "optimize yielded the same minimum for
// various initial values") for two seeds. On lion-head (8.4k vertices) flat local sweeps need
// thousands of sweeps for that, so there this test checks the hierarchical optimizer, with local
// sweeps and with Newton on the finest level, against the global one, and
// MipsLocalOnLionHead checks the local one. Each run's own time (MipsResult::seconds_total)
// lies within the wall-clock time of the call and covers its hierarchy and levels.
class MipsAgreement : public ::testing::TestWithParam<const char*> {};

TEST_P(MipsAgreement, OptimizersEndWithinOneThousandth) {
  const std::string name = GetParam();
  const bool large = name == "lion-head.off";
  if (sanitized() && large) GTEST_SKIP() << "slow when sanitized";
  const SurfaceMesh mesh = read_off_mesh(name);
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions g;
  g.optimizer = MipsOptimizer::global;
  g.tolerance = 1e-9;
  const double reference = optimize_mips(mesh, init, g).final_energy;
  auto check = [&](MipsOptions o, const std::string& what) {
    // The finest level's energy never increases.
    double last = std::numeric_limits<double>::infinity();
    o.progress = [&](const MipsProgress& p) {
      if (!p.finest) return;
      EXPECT_LE(p.energy, last * (1 + 1e-12)) << what;
      last = p.energy;
    };
    const auto start = std::chrono::steady_clock::now();
    const MipsResult r = optimize_mips(mesh, init, o);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LE(r.seconds_total, wall) << what;
    double parts = r.seconds_hierarchy;
    for (double s : r.seconds_per_level) parts += s;
    EXPECT_LE(parts, r.seconds_total * (1 + 1e-9)) << what;
    EXPECT_TRUE(r.converged) << what;
    EXPECT_EQ(measure_distortion(mesh, r.uv).flipped_triangles, 0u) << what;
    EXPECT_NEAR(r.final_energy, reference, 1e-3 * reference) << what;
    EXPECT_GE(r.final_energy, reference * (1 - 1e-6)) << what << ": the global minimum is lower";
  };
  for (std::uint64_t seed : {1u, 2u}) {
    const std::string s = ", seed " + std::to_string(seed);
    MipsOptions o;
    o.seed = seed;
    o.optimizer = MipsOptimizer::hierarchical;
    o.finest_newton = true;
    check(o, "hierarchical + Newton" + s);
    // Local sweeps on every level (the thesis's hierarchical optimize), Anderson-accelerated:
    // lion-head ends 0.02% above the minimum in about 800 sweeps (without: 0.08-0.10%, 3,700).
    o.finest_newton = false;
    check(o, "hierarchical" + s);
    if (large) continue;
    o.optimizer = MipsOptimizer::local;
    o.tolerance = 1e-8;
    o.max_sweeps = 5000;
    check(o, "local" + s);
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, MipsAgreement, ::testing::Values("nefertiti.off", "lion-head.off"),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           n = n.substr(0, n.find('.'));
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// Flat local sweeps (accelerated, the default) on lion-head reach 0.1% above the global
// minimum too, for two seeds, with no flip after any sweep and E_M never increasing. That took
// 7,449 and 8,736 sweeps (seeds 1 and 2, 1.5-2 minutes each; hierarchical: under 900), and
// 4,909 and 6,535 from the start map of UMFPACK's solve with iterative refinement (a rounding
// difference): the accelerated sweeps' history is that sensitive, so the cap leaves room (BLAS
// kernels differ between CPUs).
class MipsLocalOnLionHead : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(MipsLocalOnLionHead, ReachesTheGlobalMinimumWithinOneThousandth) {
  if (sanitized()) GTEST_SKIP() << "slow when sanitized";
  const SurfaceMesh mesh = read_off_mesh("lion-head.off");
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions g;
  g.optimizer = MipsOptimizer::global;
  g.tolerance = 1e-9;
  const double target = optimize_mips(mesh, init, g).final_energy * (1 + 1e-3);
  MipsOptions o;
  o.optimizer = MipsOptimizer::local;
  o.seed = GetParam();
  o.tolerance = 0.0;
  o.max_sweeps = 30000;
  MipsSolver solver(mesh, init, o);
  double last = solver.energy();
  int sweeps = 0;
  while (solver.energy() > target && solver.step()) {
    ++sweeps;
    ASSERT_LE(solver.energy(), last * (1 + 1e-12)) << "sweep " << sweeps;
    last = solver.energy();
    ASSERT_EQ(flipped(solver.level_triangles(), solver.uv()), 0u) << "sweep " << sweeps;
  }
  EXPECT_LE(solver.energy(), target) << "after " << sweeps << " sweeps";
  EXPECT_EQ(measure_distortion(mesh, solver.uv()).flipped_triangles, 0u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MipsLocalOnLionHead, ::testing::Values(1u, 2u));

// Anderson acceleration (MipsOptions::anderson_depth) removes the smooth error that plain
// sweeps leave: after the same number of flat local sweeps the gap to the minimum is far smaller,
// while E_M still never increases and no triangle flips.
TEST(MipsOptimize, AndersonAccelerationClosesTheGapFaster) {
  const SurfaceMesh mesh = read_off_mesh("nefertiti.off");
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions g;
  g.optimizer = MipsOptimizer::global;
  g.tolerance = 1e-9;
  const double minimum = optimize_mips(mesh, init, g).final_energy;
  auto gap_after_sweeps = [&](int depth, int& accelerated) {
    MipsOptions o;
    o.optimizer = MipsOptimizer::local;
    o.tolerance = 0.0;
    o.max_sweeps = 60;
    o.anderson_depth = depth;
    double last = std::numeric_limits<double>::infinity();
    o.progress = [&](const MipsProgress& p) {
      EXPECT_LE(p.energy, last) << "depth " << depth << ", sweep " << p.sweep;
      last = p.energy;
    };
    const MipsResult r = optimize_mips(mesh, init, o);
    EXPECT_EQ(measure_distortion(mesh, r.uv).flipped_triangles, 0u) << "depth " << depth;
    accelerated = r.accelerated_sweeps;
    return (r.final_energy - minimum) / minimum;
  };
  int plain_accelerated = -1, accelerated = -1;
  const double plain = gap_after_sweeps(0, plain_accelerated);
  const double fast = gap_after_sweeps(10, accelerated);
  EXPECT_EQ(plain_accelerated, 0);
  EXPECT_GT(accelerated, 0);
  EXPECT_LT(fast, 0.25 * plain) << "plain gap " << plain << ", accelerated gap " << fast;
}

// A coloured sweep (large levels, each colour's vertices on all cores) is the serial sweep of
// thesis 1.3.2 in the coloured order, bit for bit: no two vertices of a colour share a triangle.
TEST(MipsSweep, ColoredSweepIsTheSerialSweepInColourOrder) {
  const SurfaceMesh mesh = planar_grid(sanitized() ? 60 : 160, 4);  // 3,721 / 25,921 vertices
  const std::vector<Vec2> init = initial_map(mesh, Weights::uniform);
  const FlatMesh flat = flatten(mesh);
  const mips_detail::LevelMesh level = mips_detail::make_level(
      flat.num_vertices, flat.triangles, flat.positions, flat.on_boundary, true);
  std::vector<int> order = level.vertices;
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  const mips_detail::ColoredOrder colored = mips_detail::color_order(level, order);
  std::vector<int> sorted = colored.vertices, expected = order;
  std::sort(sorted.begin(), sorted.end());
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(sorted, expected);
  std::vector<int> color(static_cast<std::size_t>(flat.num_vertices), -1);
  for (std::size_t c = 0; c + 1 < colored.color_start.size(); ++c)
    for (int i = colored.color_start[c]; i < colored.color_start[c + 1]; ++i)
      color[colored.vertices[i]] = static_cast<int>(c);
  for (std::size_t f = 0; f < level.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_NE(color[level.tris[3 * f + k]], color[level.tris[3 * f + (k + 1) % 3]]) << f;
  EXPECT_LE(colored.color_start.size(), 12u);  // greedy on a 6-regular graph: a handful

  std::vector<Vec2> parallel = init, serial = init;
  for (int sweep = 0; sweep < 2; ++sweep) {
    mips_detail::colored_sweep(level, colored, parallel, 8);
    mips_detail::local_sweep(level, colored.vertices, serial, 8);
  }
  for (std::size_t v = 0; v < init.size(); ++v) ASSERT_EQ(parallel[v], serial[v]) << v;
  EXPECT_EQ(mips_detail::level_flips(level, parallel), 0u);
  EXPECT_LT(mips_detail::level_energy(level, parallel), mips_detail::level_energy(level, init));
}

TEST(MipsOptimize, SameSeedSameResult) {
  const SurfaceMesh mesh = read_off_mesh("patch-01.off");
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions o;
  o.seed = 7;
  o.max_sweeps = 30;
  const MipsResult a = optimize_mips(mesh, init, o);
  const MipsResult b = optimize_mips(mesh, init, o);
  ASSERT_EQ(a.uv.size(), b.uv.size());
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]) << "vertex " << i;
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_EQ(a.rejected_collapses, b.rejected_collapses);
  EXPECT_EQ(a.energy_trace, b.energy_trace);
}

// Fig. 1.33: each level has about 25% fewer triangles (|T^i| ~ 4/3 |T^(i-1)|).
TEST(MipsHierarchy, LevelsShrinkByAboutAQuarter) {
  const SurfaceMesh mesh = read_off_mesh("patch-01.off");
  MipsOptions o;
  o.max_sweeps = 1;
  const MipsResult r = optimize_mips(mesh, initial_map(mesh), o);
  ASSERT_GE(r.levels, 4);
  ASSERT_EQ(r.level_stats.size(), static_cast<std::size_t>(r.levels));
  EXPECT_EQ(r.level_stats.back().faces, mesh.number_of_faces());
  EXPECT_EQ(r.level_stats.back().vertices, mesh.number_of_vertices());
  double log_ratio = 0.0;
  for (int i = 1; i < r.levels; ++i) {
    const double ratio = static_cast<double>(r.level_stats[i].faces) /
                         static_cast<double>(r.level_stats[i - 1].faces);
    EXPECT_GT(ratio, 1.0);
    log_ratio += std::log(ratio);
    // Every level is a closed-up disc: Euler characteristic V - E + F = 1 with E = (3F + B) / 2
    // needs V - F/2 - B/2 = 1, so 2V - F = B + 2 >= 5.
    EXPECT_GE(2.0 * r.level_stats[i].vertices - r.level_stats[i].faces, 5.0);
  }
  const double mean_ratio = std::exp(log_ratio / (r.levels - 1));
  EXPECT_GT(mean_ratio, 1.15);
  EXPECT_LT(mean_ratio, 1.6);
}

// No level of the hierarchy has a 3D triangle of mean ratio below 0.05 unless the input has one
// as poor (each collapse keeps that bound). On three_peaks.off, whose grid rows are straight,
// collapses along a row made slivers of collinear vertices; their MIPS-optimal parameter
// triangles were slivers too, and a vertex could then not be reinserted.
TEST(MipsHierarchy, CollapsesMakeNoSlivers) {
  const SurfaceMesh mesh = read_off_mesh("three_peaks.off");
  const FlatMesh flat = flatten(mesh);
  auto ratio = [&](const std::vector<int>& tris, std::size_t f) {
    const Vec3 a = point(mesh, tris[3 * f]), b = point(mesh, tris[3 * f + 1]),
               c = point(mesh, tris[3 * f + 2]);
    const double len2 = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
    return 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / len2;
  };
  double input_worst = 1.0;
  for (std::size_t f = 0; f < flat.triangles.size() / 3; ++f)
    input_worst = std::min(input_worst, ratio(flat.triangles, f));
  ASSERT_GT(input_worst, 0.05);  // so the bound is 0.05 itself
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    mips_detail::Rng rng(seed);
    const mips_detail::Hierarchy h =
        mips_detail::build_hierarchy(flat.num_vertices, flat.triangles, flat.positions,
                                     flat.on_boundary, initial_map(mesh), 64, 64, rng);
    ASSERT_GE(h.level_tris.size(), 4u);
    for (std::size_t level = 0; level < h.level_tris.size(); ++level)
      for (std::size_t f = 0; f < h.level_tris[level].size() / 3; ++f)
        ASSERT_GE(ratio(h.level_tris[level], f), 0.05)
            << "seed " << seed << " level " << level << " face " << f;
  }
}

// Fig. 1.32: keeping the MIPS boundary and solving the interior harmonically gives a slightly
// larger E_M; on a planar mesh the harmonic interior of the identity map is the identity.
TEST(MipsHarmonicInterior, ReproducesPlanarAndIsAboveTheMinimum) {
  const SurfaceMesh plane = planar_grid(8, 4);
  std::vector<Vec2> identity;
  for (Vertex v : plane.vertices()) identity.emplace_back(plane.point(v).x(), plane.point(v).y());
  std::vector<Vec2> shifted = identity;
  const std::vector<Vertex> interior = interior_vertices(plane);
  for (Vertex v : interior) shifted[v.idx()] += Vec2(0.1, -0.05);
  const std::vector<Vec2> back = harmonic_interior(plane, shifted);
  for (std::size_t i = 0; i < back.size(); ++i)
    EXPECT_LE((back[i] - identity[i]).norm(), 1e-9) << "vertex " << i;

  const SurfaceMesh mesh = read_off_mesh("nefertiti.off");
  MipsOptions o;
  o.optimizer = MipsOptimizer::global;
  o.tolerance = 1e-10;
  const MipsResult r = optimize_mips(mesh, initial_map(mesh), o);
  const std::vector<Vec2> h = harmonic_interior(mesh, r.uv);
  for (Vertex v : boundary_vertices(mesh)) EXPECT_EQ(h[v.idx()], r.uv[v.idx()]);
  const double eh = measure_distortion(mesh, h).mips_energy;
  EXPECT_GE(eh, r.final_energy * (1 - 1e-9));
  EXPECT_LT(eh, r.final_energy * 1.05);
}

TEST(MipsOptimize, FixedBoundaryKeepsTheBoundary) {
  const SurfaceMesh mesh = read_off_mesh("nefertiti.off");
  const std::vector<Vec2> init = initial_map(mesh);
  MipsOptions o;
  o.free_boundary = false;
  o.optimizer = MipsOptimizer::global;
  const MipsResult fixed = optimize_mips(mesh, init, o);
  for (Vertex v : boundary_vertices(mesh)) EXPECT_EQ(fixed.uv[v.idx()], init[v.idx()]);
  o.free_boundary = true;
  const MipsResult free = optimize_mips(mesh, init, o);
  EXPECT_LT(free.final_energy, fixed.final_energy);
  EXPECT_LT(fixed.final_energy, fixed.initial_energy);
}

TEST(MipsOptimize, MirroredStartIsAccepted) {
  const SurfaceMesh mesh = read_off_mesh("nefertiti.off");
  std::vector<Vec2> init = initial_map(mesh);
  for (Vec2& p : init) p.y() = -p.y();
  MipsOptions o;
  o.max_sweeps = 5;
  const MipsResult r = optimize_mips(mesh, init, o);
  EXPECT_FALSE(r.warnings.empty());
  EXPECT_EQ(measure_distortion(mesh, r.uv).flipped_triangles, 0u);
}

TEST(MipsOptimize, RejectsBadInput) {
  const SurfaceMesh mesh = read_off_mesh("nefertiti.off");
  std::vector<Vec2> init = initial_map(mesh);
  EXPECT_THROW((void)optimize_mips(mesh, std::vector<Vec2>(3, Vec2::Zero())), InputError);
  std::vector<Vec2> nan = init;
  nan[5] = Vec2(std::nan(""), 0.0);
  EXPECT_THROW((void)optimize_mips(mesh, nan), InputError);
  // One flipped triangle: move an interior vertex far outside its one-ring.
  std::vector<Vec2> flipped = init;
  flipped[interior_vertices(mesh).front().idx()] = Vec2(50.0, 50.0);
  EXPECT_THROW((void)optimize_mips(mesh, flipped), InputError);
  MipsOptions bad;
  bad.tolerance = -1.0;
  EXPECT_THROW((void)optimize_mips(mesh, init, bad), InputError);
  bad = {};
  bad.coarse_tolerance = std::nan("");
  EXPECT_THROW((void)optimize_mips(mesh, init, bad), InputError);
  bad = {};
  bad.anderson_depth = -1;
  EXPECT_THROW((void)optimize_mips(mesh, init, bad), InputError);
  EXPECT_THROW((void)mips_optimizer_from_string("newton"), InputError);
  EXPECT_EQ(mips_optimizer_from_string("global"), MipsOptimizer::global);
  EXPECT_THROW((void)mips_energy(mesh, std::vector<Vec2>(2)), InputError);
  const SurfaceMesh closed = read_off_mesh("sphere966.off");
  EXPECT_THROW((void)harmonic_interior(closed, std::vector<Vec2>(closed.number_of_vertices())),
               TopologyError);
  EXPECT_THROW((void)harmonic_interior(mesh, std::vector<Vec2>(2)), InputError);
}

}  // namespace
}  // namespace mercator
