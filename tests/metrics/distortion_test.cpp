// Tests of include/mercator/metrics/distortion.hpp against independent per-triangle computations
// (Eigen::JacobiSVD of the explicit Jacobians, the cotangent forms of thesis eq. 1.9 / 1.21) and
// the theorems of thesis 1.3.1.
#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>

#include "metrics/metrics_test_util.hpp"
#include "test_data.hpp"

#include <tbb/global_control.h>

#include <algorithm>
#include <limits>
#include <set>

namespace mercator {
namespace {

using testing::near_rel;
using testing::reference_face;
using testing::ReferenceFace;

constexpr double kTol = 1e-10;

Vec2 rotate(const Vec2& p, double angle) {
  return Eigen::Rotation2Dd(angle) * p;
}

// Aggregates computed from the reference faces, with the uv explicitly rescaled to the 3D area.
struct ReferenceMetrics {
  std::size_t flipped = 0, valid = 0, degenerate = 0;
  double mips = 0, dirichlet = 0, l2 = 0, linf = 0, angle = 0, area = 0;
  std::vector<double> per_face_mips;
};

ReferenceMetrics reference_metrics(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  ReferenceMetrics r;
  double sum_a3 = 0, sum_uv = 0;
  for (Face f : mesh.faces()) {
    const ReferenceFace t = reference_face(mesh, uv, f);
    if (t.area_uv <= 0) ++r.flipped;
    if (t.area_3d == 0) {
      ++r.degenerate;
      r.per_face_mips.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    r.dirichlet += t.dirichlet_cot;
    if (t.area_uv <= 0) {
      r.per_face_mips.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    ++r.valid;
    r.mips += t.mips_cot;
    r.per_face_mips.push_back((t.s1 * t.s1 + t.s2 * t.s2) / (t.s1 * t.s2));
    sum_a3 += t.area_3d;
    sum_uv += t.area_uv;
  }
  const double c = std::sqrt(sum_a3 / sum_uv);
  std::vector<Vec2> scaled(uv.size());
  for (std::size_t i = 0; i < uv.size(); ++i) scaled[i] = c * uv[i];
  double l2 = 0, angle = 0, area = 0;
  for (Face f : mesh.faces()) {
    const ReferenceFace t = reference_face(mesh, scaled, f);
    if (t.area_3d == 0 || t.area_uv <= 0) continue;
    l2 += t.area_3d * (t.inv_max * t.inv_max + t.inv_min * t.inv_min) / 2;
    r.linf = std::max(r.linf, t.inv_max);
    angle += t.area_3d * (t.s1 / t.s2 + t.s2 / t.s1) / 2;
    const double ratio = t.area_uv / t.area_3d;
    area += t.area_3d * (ratio + 1 / ratio) / 2;
  }
  r.l2 = std::sqrt(l2 / sum_a3);
  r.angle = angle / sum_a3;
  r.area = area / sum_a3;
  return r;
}

void expect_matches_reference(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  const DistortionMetrics m = measure_distortion(mesh, uv);
  const ReferenceMetrics r = reference_metrics(mesh, uv);
  EXPECT_EQ(m.faces, mesh.number_of_faces());
  EXPECT_EQ(m.flipped_triangles, r.flipped);
  EXPECT_EQ(m.valid_faces, r.valid);
  EXPECT_EQ(m.degenerate_faces, r.degenerate);
  EXPECT_TRUE(near_rel(m.mips_energy, r.mips, kTol));
  EXPECT_TRUE(near_rel(m.mips_energy_per_face, r.mips / double(r.valid), kTol));
  EXPECT_TRUE(near_rel(m.dirichlet_energy, r.dirichlet, kTol));
  EXPECT_TRUE(near_rel(m.stretch_l2, r.l2, kTol));
  EXPECT_TRUE(near_rel(m.stretch_linf, r.linf, kTol));
  EXPECT_TRUE(near_rel(m.angle_distortion, r.angle, kTol));
  EXPECT_TRUE(near_rel(m.area_distortion, r.area, kTol));
  ASSERT_EQ(m.per_face_mips.size(), r.per_face_mips.size());
  for (std::size_t f = 0; f < r.per_face_mips.size(); ++f) {
    if (std::isfinite(r.per_face_mips[f])) {
      ASSERT_TRUE(near_rel(m.per_face_mips[f], r.per_face_mips[f], kTol)) << "face " << f;
    } else {
      ASSERT_EQ(std::isnan(m.per_face_mips[f]), std::isnan(r.per_face_mips[f])) << "face " << f;
    }
  }
}

// Best-fit-plane projection of a mesh: a realistic uv map with some distortion.
std::vector<Vec2> plane_projection(const SurfaceMesh& mesh) {
  const int n = int(mesh.number_of_vertices());
  Eigen::MatrixXd p(n, 3);
  for (Vertex v : mesh.vertices()) p.row(v.idx()) = testing::position(mesh, v).transpose();
  const Eigen::RowVector3d mean = p.colwise().mean();
  p.rowwise() -= mean;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(p, Eigen::ComputeThinV);
  std::vector<Vec2> uv(n);
  for (int i = 0; i < n; ++i) {
    uv[i] = Vec2(p.row(i).dot(svd.matrixV().col(0)), p.row(i).dot(svd.matrixV().col(1)));
  }
  // Orient the axes so that most of the uv area is counter-clockwise.
  double area = 0;
  for (Face f : mesh.faces()) area += reference_face(mesh, uv, f).area_uv;
  if (area < 0) {
    for (Vec2& q : uv) q.y() = -q.y();
  }
  return uv;
}

TEST(TriangleDistortion, MatchesJacobiSvdOnRandomTriangles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 p0(d(rng), d(rng), d(rng)), p1(d(rng), d(rng), d(rng)), p2(d(rng), d(rng), d(rng));
    const Vec2 u0(d(rng), d(rng)), u1(d(rng), d(rng)), u2(d(rng), d(rng));
    const TriangleDistortion t = triangle_distortion(p0, p1, p2, u0, u1, u2);
    const ReferenceFace r = reference_face(p0, p1, p2, u0, u1, u2);
    ASSERT_TRUE(near_rel(t.area_3d, r.area_3d, kTol));
    ASSERT_TRUE(near_rel(t.area_uv, r.area_uv, kTol));
    ASSERT_TRUE(near_rel(t.sigma_max, r.s1, kTol)) << trial;
    ASSERT_TRUE(near_rel(std::abs(t.sigma_min), r.s2, kTol * r.s1 / r.s2)) << trial;
    ASSERT_EQ(t.sigma_min > 0, r.area_uv > 0);
    // The inverse map's singular values are the reciprocals (Sander's Gamma, gamma).
    ASSERT_TRUE(near_rel(1.0 / std::abs(t.sigma_min), r.inv_max, kTol * r.s1 / r.s2));
    ASSERT_TRUE(near_rel(1.0 / t.sigma_max, r.inv_min, kTol));
    if (r.area_uv > 0) {
      const double e2 = t.mips();
      ASSERT_TRUE(near_rel(e2, (r.s1 * r.s1 + r.s2 * r.s2) / (r.s1 * r.s2), kTol)) << trial;
      ASSERT_TRUE(near_rel(e2, r.mips_cot, kTol)) << trial;  // eq. 1.21
      ASSERT_GE(e2, 2.0);                                    // Cor. 1.4: E_2(rho) = rho + 1/rho
    } else {
      ASSERT_EQ(t.mips(), std::numeric_limits<double>::infinity());
    }
    // Lemma 1.1 and eq. 1.22: 2 E_D = E_2 * area(psi(T)).
    ASSERT_TRUE(near_rel(0.5 * t.area_3d * t.frobenius2, r.dirichlet_cot, kTol));
    // Lemma 1.2: E_D >= area of the image.
    ASSERT_GE(0.5 * t.area_3d * t.frobenius2, std::abs(t.area_uv) * (1 - 1e-12));
  }
}

TEST(TriangleDistortion, SimilarTriangleHasMipsExactlyTwo) {
  // Cor. 1.4 / Thm. 1.11: a rotation plus uniform scale plus translation of the triangle's own
  // plane coordinates has rho = 1, E_2 = 2, and E_D = area of the image (Lemma 1.2).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p0(d(rng), d(rng), d(rng)), p1(d(rng), d(rng), d(rng)), p2(d(rng), d(rng), d(rng));
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const Vec3 a = e1.normalized(), b = e1.cross(e2).cross(e1).normalized();
    const double s = std::exp(2 * d(rng)), angle = 3 * d(rng);
    const Vec2 t(d(rng), d(rng));
    auto map = [&](const Vec3& p) {
      return Vec2(s * rotate(Vec2((p - p0).dot(a), (p - p0).dot(b)), angle) + t);
    };
    const TriangleDistortion td = triangle_distortion(p0, p1, p2, map(p0), map(p1), map(p2));
    EXPECT_NEAR(td.mips(), 2.0, 1e-12);
    EXPECT_TRUE(near_rel(td.sigma_max, s, 1e-12));
    EXPECT_TRUE(near_rel(td.sigma_min, s, 1e-12));
    EXPECT_TRUE(near_rel(0.5 * td.area_3d * td.frobenius2, td.area_uv, 1e-12));
  }
}

TEST(TriangleDistortion, DegenerateTriangle) {
  const TriangleDistortion t =
      triangle_distortion({0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {0, 0}, {1, 0}, {0, 1});
  EXPECT_EQ(t.area_3d, 0.0);
  EXPECT_EQ(t.mips(), std::numeric_limits<double>::infinity());
}

TEST(MeasureDistortion, IdentityOfPlanarMeshIsIsometric) {
  const SurfaceMesh mesh = testing::grid_mesh(12, 9);
  const std::vector<Vec2> uv = testing::xy_of(mesh);
  const DistortionMetrics m = measure_distortion(mesh, uv);
  const double faces = double(mesh.number_of_faces());
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_TRUE(m.flipped_faces.empty());
  EXPECT_TRUE(m.boundary_simple);
  EXPECT_TRUE(m.boundary_winding_ok);
  EXPECT_TRUE(m.bijective);
  EXPECT_TRUE(near_rel(m.mips_energy, 2 * faces, 1e-12));  // E_M = 2|T|
  EXPECT_TRUE(near_rel(m.mips_energy_per_face, 2.0, 1e-12));
  EXPECT_TRUE(near_rel(m.dirichlet_energy, 12.0 * 9.0, 1e-12));  // Lemma 1.2: = area
  EXPECT_TRUE(near_rel(m.stretch_l2, 1.0, 1e-12));
  EXPECT_TRUE(near_rel(m.stretch_linf, 1.0, 1e-12));
  EXPECT_TRUE(near_rel(m.angle_distortion, 1.0, 1e-12));
  EXPECT_TRUE(near_rel(m.area_distortion, 1.0, 1e-12));
  for (std::size_t f = 0; f < m.faces; ++f) {
    EXPECT_TRUE(near_rel(m.per_face_area_ratio[f], 1.0, 1e-12));
    EXPECT_TRUE(near_rel(m.per_face_sigma_max[f], 1.0, 1e-7));
    EXPECT_TRUE(near_rel(m.per_face_sigma_min[f], 1.0, 1e-7));
  }
}

TEST(MeasureDistortion, InPlaneCoordinatesOfTiltedPlaneAreIsometricUpToScale) {
  // The plane z = 0.3 x - 0.7 y, uv = 3 * rotated in-plane orthonormal coordinates.
  const Vec3 n = Vec3(-0.3, 0.7, 1.0).normalized();
  const Vec3 a = Vec3(1, 0, 0.3).normalized(), b = n.cross(a);
  const SurfaceMesh mesh =
      testing::grid_mesh(10, 7, [](double x, double y) { return Vec3(x, y, 0.3 * x - 0.7 * y); });
  std::vector<Vec2> uv(mesh.number_of_vertices());
  for (Vertex v : mesh.vertices()) {
    const Vec3 p = testing::position(mesh, v);
    uv[v.idx()] = 3.0 * rotate(Vec2(p.dot(a), p.dot(b)), 0.4) + Vec2(5, -2);
  }
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_TRUE(m.bijective);
  EXPECT_TRUE(near_rel(m.mips_energy, 2.0 * double(mesh.number_of_faces()), 1e-11));
  EXPECT_TRUE(near_rel(m.stretch_l2, 1.0, 1e-11));
  EXPECT_TRUE(near_rel(m.stretch_linf, 1.0, 1e-11));
  EXPECT_TRUE(near_rel(m.angle_distortion, 1.0, 1e-11));
  EXPECT_TRUE(near_rel(m.area_distortion, 1.0, 1e-11));
  // Dirichlet energy is not scale invariant: 9 times the 3D area.
  const double area3d = 10.0 * 7.0 * std::sqrt(1 + 0.3 * 0.3 + 0.7 * 0.7);
  EXPECT_TRUE(near_rel(m.dirichlet_energy, 9.0 * area3d, 1e-11));
  expect_matches_reference(mesh, uv);
}

TEST(MeasureDistortion, MatchesIndependentComputationOnRealMeshes) {
  for (const char* name : {"lion-head.off", "nefertiti.off", "holes.off", "mesh_with_border.off"}) {
    SCOPED_TRACE(name);
    const SurfaceMesh mesh = testing::read_off(testing::mesh_path(name));
    ASSERT_GT(mesh.number_of_faces(), 0u);
    std::vector<Vec2> uv = plane_projection(mesh);
    expect_matches_reference(mesh, uv);
    // A less regular map: random perturbation (some faces flip).
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    double scale = 0;
    for (Edge e : mesh.edges()) {
      scale += (uv[mesh.source(mesh.halfedge(e)).idx()] - uv[mesh.target(mesh.halfedge(e)).idx()])
                   .norm();
    }
    scale /= double(mesh.number_of_edges());
    for (Vec2& p : uv) p += 0.2 * scale * Vec2(noise(rng), noise(rng));
    expect_matches_reference(mesh, uv);
  }
}

TEST(MeasureDistortion, DirichletEnergyEqualsCotangentEdgeSum) {
  // Eq. 1.9: E_D = 1/2 sum over edges of 1/2 D_vw |psi(v) - psi(w)|^2, eq. 1.10 weights; it is a
  // quadratic form in uv, flipped faces included.
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("lion-head.off"));
  std::vector<Vec2> uv = plane_projection(mesh);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  for (Vec2& p : uv) p += Vec2(d(rng), d(rng));
  // Harmonic weights D_vw per edge (eq. 1.10), then the sum over the edges, each counted twice
  // as [v, w] and [w, v] (the remark under eq. 1.2).
  auto cot_opposite = [&](Halfedge h) {
    if (mesh.is_border(h)) return 0.0;
    const Vec3 o = testing::position(mesh, mesh.target(mesh.next(h)));
    const Vec3 s = testing::position(mesh, mesh.source(h)) - o;
    const Vec3 t = testing::position(mesh, mesh.target(h)) - o;
    return s.dot(t) / s.cross(t).norm();
  };
  double sum = 0.0;
  for (Halfedge h : mesh.halfedges()) {  // ordered pairs (v, w)
    const double d_vw = 0.5 * (cot_opposite(h) + cot_opposite(mesh.opposite(h)));
    sum += 0.5 * 0.5 * d_vw * (uv[mesh.source(h).idx()] - uv[mesh.target(h).idx()]).squaredNorm();
  }
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_GT(m.flipped_triangles, 0u);
  EXPECT_TRUE(near_rel(m.dirichlet_energy, sum, 1e-10));
}

TEST(MeasureDistortion, SimilarityOfUvLeavesShapeMeasuresUnchanged) {
  // Thm. 1.11: E_M, angle distortion and (normalized) stretch depend on s1/s2 only after scaling.
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("nefertiti.off"));
  const std::vector<Vec2> uv = plane_projection(mesh);
  const DistortionMetrics m = measure_distortion(mesh, uv);
  for (const auto& [s, angle] : {std::pair(3.5, 0.0), std::pair(1.0, 2.0), std::pair(0.01, -1.3)}) {
    std::vector<Vec2> uv2(uv.size());
    for (std::size_t i = 0; i < uv.size(); ++i) uv2[i] = s * rotate(uv[i], angle) + Vec2(-7, 4);
    const DistortionMetrics m2 = measure_distortion(mesh, uv2);
    EXPECT_EQ(m2.flipped_triangles, m.flipped_triangles);
    EXPECT_EQ(m2.bijective, m.bijective);
    EXPECT_TRUE(near_rel(m2.mips_energy, m.mips_energy, 1e-10));
    EXPECT_TRUE(near_rel(m2.angle_distortion, m.angle_distortion, 1e-10));
    EXPECT_TRUE(near_rel(m2.area_distortion, m.area_distortion, 1e-10));
    EXPECT_TRUE(near_rel(m2.stretch_l2, m.stretch_l2, 1e-10));
    EXPECT_TRUE(near_rel(m2.stretch_linf, m.stretch_linf, 1e-10));
    EXPECT_TRUE(near_rel(m2.dirichlet_energy, s * s * m.dirichlet_energy, 1e-10));
    for (std::size_t f = 0; f < m.faces; ++f) {
      if (!std::isfinite(m.per_face_mips[f])) continue;
      ASSERT_TRUE(near_rel(m2.per_face_mips[f], m.per_face_mips[f], 1e-10));
      ASSERT_TRUE(near_rel(m2.per_face_area_ratio[f], m.per_face_area_ratio[f], 1e-10));
      ASSERT_TRUE(near_rel(m2.per_face_sigma_max[f], s * m.per_face_sigma_max[f], 1e-10));
    }
  }
}

TEST(MeasureDistortion, MeasuresAreBoundedBelowByOne) {
  // Jensen / AM-GM: with the areas normalized, L2 stretch, angle and area distortion are >= 1.
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("lion-head.off"));
  const DistortionMetrics m = measure_distortion(mesh, plane_projection(mesh));
  EXPECT_GE(m.stretch_l2, 1.0);
  EXPECT_GE(m.stretch_linf, m.stretch_l2);
  EXPECT_GE(m.angle_distortion, 1.0);
  EXPECT_GE(m.area_distortion, 1.0);
  EXPECT_GE(m.mips_energy_per_face, 2.0);
}

TEST(MeasureDistortion, TutteEmbeddingOfRealDiscIsBijective) {
  // Tutte's theorem: uniform weights with a convex boundary give a bijective map.
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("lion-head.off"));
  const std::vector<Vec2> uv = testing::tutte_embedding(mesh);
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_TRUE(m.boundary_simple);
  EXPECT_TRUE(m.boundary_winding_ok);
  EXPECT_TRUE(m.bijective);
  expect_matches_reference(mesh, uv);
}

TEST(MeasureDistortion, FlippedTrianglesAreCountedAndExcluded) {
  SurfaceMesh mesh = testing::grid_mesh(6, 6);
  std::vector<Vec2> uv = testing::xy_of(mesh);
  uv[3 * 7 + 3] = Vec2(5.5, 1.2);  // drag interior vertex (3, 3) over its neighbours
  std::set<int> expected;
  for (Face f : mesh.faces()) {
    if (reference_face(mesh, uv, f).area_uv <= 0) expected.insert(int(f.idx()));
  }
  ASSERT_FALSE(expected.empty());
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.flipped_triangles, expected.size());
  EXPECT_EQ(std::set<int>(m.flipped_faces.begin(), m.flipped_faces.end()), expected);
  EXPECT_TRUE(std::is_sorted(m.flipped_faces.begin(), m.flipped_faces.end()));
  EXPECT_TRUE(m.boundary_simple);
  EXPECT_FALSE(m.bijective);
  for (int f : expected) {
    EXPECT_EQ(m.per_face_mips[f], std::numeric_limits<double>::infinity());
    EXPECT_LE(m.per_face_sigma_min[f], 0.0);
    EXPECT_LE(m.per_face_area_ratio[f], 0.0);
  }
  EXPECT_EQ(m.valid_faces, mesh.number_of_faces() - expected.size());
  expect_matches_reference(mesh, uv);
}

TEST(MeasureDistortion, MirroredUvFlipsEverything) {
  const SurfaceMesh mesh = testing::grid_mesh(4, 3);
  std::vector<Vec2> uv = testing::xy_of(mesh);
  for (Vec2& p : uv) p.x() = -p.x();
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.flipped_triangles, mesh.number_of_faces());
  EXPECT_TRUE(m.boundary_simple);       // the polygon is simple ...
  EXPECT_FALSE(m.boundary_winding_ok);  // ... but runs clockwise
  EXPECT_FALSE(m.bijective);
  EXPECT_EQ(m.valid_faces, 0u);
  EXPECT_EQ(m.mips_energy, 0.0);
  EXPECT_EQ(m.stretch_l2, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(near_rel(m.dirichlet_energy, 12.0, 1e-12));  // still the quadratic form
}

TEST(MeasureDistortion, SingleTriangle) {
  SurfaceMesh mesh;
  const Vertex a = mesh.add_vertex(Point3(0, 0, 0)), b = mesh.add_vertex(Point3(2, 0, 0)),
               c = mesh.add_vertex(Point3(0, 1, 1));
  mesh.add_face(a, b, c);
  std::vector<Vec2> uv{{0, 0}, {1, 0}, {0, 3}};
  DistortionMetrics m = measure_distortion(mesh, uv);
  const ReferenceFace r = reference_face(mesh, uv, Face(0));
  EXPECT_TRUE(m.bijective);
  EXPECT_TRUE(near_rel(m.mips_energy, (r.s1 * r.s1 + r.s2 * r.s2) / (r.s1 * r.s2), kTol));
  EXPECT_TRUE(near_rel(m.area_distortion, 1.0, 1e-12));  // one face: always its own share
  std::swap(uv[1], uv[2]);
  m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.flipped_triangles, 1u);
  EXPECT_EQ(m.flipped_faces, std::vector<int>{0});
  EXPECT_FALSE(m.bijective);
}

TEST(MeasureDistortion, DegenerateFacesAreSkippedAndCounted) {
  SurfaceMesh mesh = testing::grid_mesh(3, 3);
  // Add a zero-area face along the bottom edge: the new vertex lies on the segment (0,0)-(1,0)
  // but below it in uv, a sliver cap glued to the boundary edge.
  const Vertex p = mesh.add_vertex(Point3(0.5, 0, 0));
  ASSERT_NE(mesh.add_face(Vertex(1), Vertex(0), p), SurfaceMesh::null_face());
  std::vector<Vec2> uv = testing::xy_of(mesh);
  uv[p.idx()] = Vec2(0.5, -0.2);
  const DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.degenerate_faces, 1u);
  EXPECT_EQ(m.valid_faces, 18u);
  EXPECT_TRUE(near_rel(m.mips_energy, 36.0, 1e-12));
  EXPECT_TRUE(std::isnan(m.per_face_mips.back()));
  EXPECT_TRUE(std::isnan(m.per_face_area_ratio.back()));
  EXPECT_TRUE(near_rel(m.stretch_l2, 1.0, 1e-12));
  EXPECT_TRUE(m.bijective);
}

// A strip [0, n] x [-w, w] in 3D laid out in uv along the curve c(t), t = t0 + k dt, with
// offset along the curve's left normal: no face flips while w is below the radius of curvature.
struct Strip {
  SurfaceMesh mesh;
  std::vector<Vec2> uv;
};
Strip curve_strip(int n, double t0, double dt, double w, const std::function<Vec2(double)>& c) {
  Strip s;
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + k * dt;
    const Vec2 tangent = (c(t + 1e-6) - c(t - 1e-6)).normalized();
    const Vec2 normal(-tangent.y(), tangent.x());
    s.mesh.add_vertex(Point3(k * dt, w, 0));   // left: 2k
    s.mesh.add_vertex(Point3(k * dt, -w, 0));  // right: 2k + 1
    s.uv.push_back(c(t) + w * normal);
    s.uv.push_back(c(t) - w * normal);
  }
  for (int k = 0; k < n; ++k) {
    const Vertex l0(2 * k), r0(2 * k + 1), l1(2 * k + 2), r1(2 * k + 3);
    s.mesh.add_face(r0, r1, l0);
    s.mesh.add_face(l0, r1, l1);
  }
  return s;
}

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  using P = Kernel::Point_2;
  return CGAL::do_intersect(Kernel::Segment_2(P(a.x(), a.y()), P(b.x(), b.y())),
                            Kernel::Segment_2(P(c.x(), c.y()), P(d.x(), d.y())));
}

TEST(MeasureDistortion, FigureEightBoundaryIsNotSimpleWithoutFlips) {
  // The strip follows the figure eight (sin t, sin t cos t) and crosses itself at the origin.
  const double pi = std::numbers::pi;
  const int n = 400;
  const Strip s = curve_strip(n, -pi / 2 + 0.3, (2 * pi - 0.6) / n, 0.04, [](double t) {
    return Vec2(std::sin(t), std::sin(t) * std::cos(t));
  });
  std::size_t flips = 0;
  for (Face f : s.mesh.faces()) flips += reference_face(s.mesh, s.uv, f).area_uv <= 0;
  ASSERT_EQ(flips, 0u);
  const DistortionMetrics m = measure_distortion(s.mesh, s.uv);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_FALSE(m.boundary_simple);
  EXPECT_FALSE(m.bijective);
  ASSERT_TRUE(m.boundary_crossing.has_value());
  const auto& c = *m.boundary_crossing;
  EXPECT_TRUE(segments_intersect(s.uv[c[0]], s.uv[c[1]], s.uv[c[2]], s.uv[c[3]]));
  // Both edges are near the origin, where the strip crosses itself.
  EXPECT_LT(s.uv[c[0]].norm(), 0.2);
  EXPECT_LT(s.uv[c[2]].norm(), 0.2);
  // Only the middle part: a simple "U", bijective.
  const Strip half = curve_strip(n, 0.3, (pi - 0.6) / n, 0.04, [](double t) {
    return Vec2(std::sin(t), std::sin(t) * std::cos(t));
  });
  EXPECT_TRUE(measure_distortion(half.mesh, half.uv).bijective);
}

TEST(MeasureDistortion, OverlappingCoilIsNotSimpleWithoutFlips) {
  // 1.25 turns around a circle: the end of the strip lies on top of its start.
  const int n = 500;
  const Strip s = curve_strip(n, 0.0, 2.5 * std::numbers::pi / n, 0.1,
                              [](double t) { return Vec2(std::cos(t), std::sin(t)); });
  const DistortionMetrics m = measure_distortion(s.mesh, s.uv);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_FALSE(m.boundary_simple);
  EXPECT_FALSE(m.bijective);
}

// An annulus of nr x nt quads between radii 1 and 2 (mapped to 3D as a cone), uv the plane.
SurfaceMesh annulus(int nr, int nt, std::vector<Vec2>& uv, double r0 = 1.0, double r1 = 2.0) {
  SurfaceMesh mesh;
  uv.clear();
  for (int i = 0; i <= nr; ++i) {
    for (int j = 0; j < nt; ++j) {
      const double r = r0 + (r1 - r0) * i / nr, t = 2 * std::numbers::pi * j / nt;
      uv.emplace_back(r * std::cos(t), r * std::sin(t));
      mesh.add_vertex(Point3(r * std::cos(t), r * std::sin(t), 0.5 * r));
    }
  }
  auto id = [&](int i, int j) { return Vertex(i * nt + (j % nt)); };
  for (int i = 0; i < nr; ++i) {
    for (int j = 0; j < nt; ++j) {
      mesh.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      mesh.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return mesh;
}

TEST(CheckUvBoundary, AnnulusHasTwoConsistentLoops) {
  std::vector<Vec2> uv;
  const SurfaceMesh mesh = annulus(3, 40, uv);
  const UvBoundaryCheck b = check_uv_boundary(mesh, uv);
  EXPECT_EQ(b.loops, 2u);
  EXPECT_TRUE(b.simple);
  EXPECT_TRUE(b.winding_ok);
  EXPECT_TRUE(measure_distortion(mesh, uv).bijective);
}

TEST(CheckUvBoundary, NestedComponentsCoverPointsTwice) {
  // Two grids; the second placed inside the first (no boundary crossing, no flips).
  SurfaceMesh mesh = testing::grid_mesh(5, 5);
  const SurfaceMesh other = testing::grid_mesh(2, 2);
  const std::size_t offset = mesh.number_of_vertices();
  CGAL::copy_face_graph(other, mesh);
  std::vector<Vec2> uv = testing::xy_of(mesh);
  for (std::size_t i = offset; i < uv.size(); ++i) uv[i] = 0.5 * uv[i] + Vec2(2.1, 2.3);
  DistortionMetrics m = measure_distortion(mesh, uv);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_TRUE(m.boundary_simple);
  EXPECT_FALSE(m.boundary_winding_ok);
  EXPECT_FALSE(m.bijective);
  // Side by side they are fine.
  for (std::size_t i = offset; i < uv.size(); ++i) uv[i] += Vec2(10, 0);
  m = measure_distortion(mesh, uv);
  EXPECT_TRUE(m.boundary_winding_ok);
  EXPECT_TRUE(m.bijective);
  // Crossing each other's boundary.
  for (std::size_t i = offset; i < uv.size(); ++i) uv[i] -= Vec2(10 + 2.6, 0);
  m = measure_distortion(mesh, uv);
  EXPECT_FALSE(m.boundary_simple);
  EXPECT_FALSE(m.bijective);
}

TEST(CheckUvBoundary, AnnulusInsideHoleIsFine) {
  // A disc in the hole of an annulus: three loops, nested correctly.
  std::vector<Vec2> uv;
  SurfaceMesh mesh = annulus(2, 30, uv);
  const SurfaceMesh disc = testing::grid_mesh(2, 2);
  const std::size_t offset = mesh.number_of_vertices();
  CGAL::copy_face_graph(disc, mesh);
  for (std::size_t i = offset; i < mesh.number_of_vertices(); ++i) {
    uv.push_back(0.3 * testing::position(mesh, Vertex(i)).head<2>() - Vec2(0.3, 0.3));
  }
  UvBoundaryCheck b = check_uv_boundary(mesh, uv);
  EXPECT_EQ(b.loops, 3u);
  EXPECT_TRUE(b.simple);
  EXPECT_TRUE(b.winding_ok);
  // Move the disc onto the annulus' faces: covered twice.
  for (std::size_t i = offset; i < uv.size(); ++i) uv[i] += Vec2(1.5, 0.0);
  b = check_uv_boundary(mesh, uv);
  EXPECT_TRUE(b.simple);
  EXPECT_FALSE(b.winding_ok);
}

// Brute force: every pair of boundary edges of a fan's single loop (vertices 1..m in order).
bool brute_force_simple(const std::vector<Vec2>& uv, int m) {
  using P = Kernel::Point_2;
  auto pt = [&](int k) { return P(uv[1 + (k % m)].x(), uv[1 + (k % m)].y()); };
  for (int i = 0; i < m; ++i) {
    if (pt(i) == pt(i + 1)) return false;
    // consecutive edges (i, i+1), (i+1, i+2): fold back?
    if (CGAL::collinear(pt(i), pt(i + 1), pt(i + 2)) &&
        CGAL::angle(pt(i), pt(i + 1), pt(i + 2)) == CGAL::ACUTE) {
      return false;
    }
    for (int j = i + 2; j < m; ++j) {
      if ((j + 1) % m == i) continue;  // consecutive through the wrap
      if (CGAL::do_intersect(Kernel::Segment_2(pt(i), pt(i + 1)),
                             Kernel::Segment_2(pt(j), pt(j + 1)))) {
        return false;
      }
    }
  }
  return true;
}

TEST(CheckUvBoundary, AgreesWithBruteForceOnRandomPolygons) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> d(0.0, 1.0);
  int simple = 0, not_simple = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 3 + int(d(rng) * 120);
    const SurfaceMesh mesh = testing::fan_mesh(m);
    std::vector<Vec2> uv(m + 1, Vec2::Zero());
    const double jitter = d(rng) * 2.0 / m * 2 * std::numbers::pi;
    const bool clustered = trial % 3 == 0;
    for (int k = 0; k < m; ++k) {
      // Angles increasing with jitter (may go back: crossings); radii spread; in clustered
      // trials most vertices crowd into a small arc (edges of very different lengths).
      double t = 2 * std::numbers::pi * k / m;
      if (clustered) t = k < m - 3 ? 0.05 * t : t;
      t += jitter * (d(rng) - 0.5);
      const double r = 0.3 + 0.7 * d(rng);
      uv[1 + k] = Vec2(r * std::cos(t), r * std::sin(t));
    }
    if (trial % 7 == 0 && m > 5) uv[3] = 0.5 * (uv[1] + uv[2]);         // folds back onto edge 1-2
    if (trial % 11 == 0 && m > 8) uv[6] = 0.25 * uv[1] + 0.75 * uv[2];  // touches edge 1-2
    const bool expected = brute_force_simple(uv, m);
    const UvBoundaryCheck b = check_uv_boundary(mesh, uv);
    ASSERT_EQ(b.simple, expected) << "trial " << trial << " m " << m;
    if (!b.simple) {
      ASSERT_TRUE(b.crossing.has_value());
      const auto& c = *b.crossing;
      const bool consecutive = c[1] == c[2] || c[3] == c[0];
      if (!consecutive) {
        ASSERT_TRUE(segments_intersect(uv[c[0]], uv[c[1]], uv[c[2]], uv[c[3]]));
      }
    }
    (expected ? simple : not_simple)++;
  }
  EXPECT_GT(simple, 30);  // both outcomes exercised
  EXPECT_GT(not_simple, 30);
}

TEST(CheckUvBoundary, LargeAnnulus) {
  const int nt = testing::sanitized() ? 20000 : 200000;
  std::vector<Vec2> uv;
  const SurfaceMesh mesh = annulus(1, nt, uv);
  UvBoundaryCheck b = check_uv_boundary(mesh, uv);
  EXPECT_EQ(b.loops, 2u);
  EXPECT_TRUE(b.simple);
  EXPECT_TRUE(b.winding_ok);
  // Pull one outer vertex inside the inner circle: its two edges cross the inner loop.
  const int moved = nt + nt / 3;
  uv[moved] *= 0.2;
  b = check_uv_boundary(mesh, uv);
  EXPECT_FALSE(b.simple);
  ASSERT_TRUE(b.crossing.has_value());
  const auto& c = *b.crossing;
  EXPECT_TRUE(segments_intersect(uv[c[0]], uv[c[1]], uv[c[2]], uv[c[3]]));
  EXPECT_TRUE(std::find(c.begin(), c.end(), moved) != c.end());
}

TEST(MeasureDistortion, DoesNotDependOnThreadCount) {
  // More faces than one block of the parallel loop.
  const SurfaceMesh mesh = testing::grid_mesh(
      120, 90, [](double x, double y) { return Vec3(x, y, std::sin(0.1 * x * y)); });
  const std::vector<Vec2> uv = testing::xy_of(mesh);
  const DistortionMetrics a = measure_distortion(mesh, uv);
  DistortionMetrics b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = measure_distortion(mesh, uv);
  }
  EXPECT_EQ(a.mips_energy, b.mips_energy);
  EXPECT_EQ(a.dirichlet_energy, b.dirichlet_energy);
  EXPECT_EQ(a.stretch_l2, b.stretch_l2);
  EXPECT_EQ(a.area_distortion, b.area_distortion);
  EXPECT_EQ(a.per_face_mips, b.per_face_mips);
  expect_matches_reference(mesh, uv);
}

TEST(MeasureDistortion, OptionsSkipPerFaceAndBoundary) {
  const SurfaceMesh mesh = testing::read_off(testing::mesh_path("nefertiti.off"));
  const std::vector<Vec2> uv = plane_projection(mesh);
  const DistortionMetrics full = measure_distortion(mesh, uv);
  const DistortionMetrics lean =
      measure_distortion(mesh, uv, {.per_face = false, .check_boundary = false});
  EXPECT_TRUE(lean.per_face_mips.empty());
  EXPECT_TRUE(lean.per_face_area_ratio.empty());
  EXPECT_EQ(lean.mips_energy, full.mips_energy);
  EXPECT_EQ(lean.stretch_linf, full.stretch_linf);
  EXPECT_EQ(lean.flipped_faces, full.flipped_faces);
}

TEST(MeasureDistortion, RejectsBadInput) {
  SurfaceMesh mesh = testing::grid_mesh(2, 2);
  std::vector<Vec2> uv = testing::xy_of(mesh);
  std::vector<Vec2> short_uv(uv.begin(), uv.end() - 1);
  EXPECT_THROW((void)measure_distortion(mesh, short_uv), InputError);
  EXPECT_THROW((void)check_uv_boundary(mesh, short_uv), InputError);
  uv[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)measure_distortion(mesh, uv), InputError);
  uv[4].y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)measure_distortion(mesh, uv), InputError);
  try {
    (void)measure_distortion(mesh, uv);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 4"), std::string::npos) << e.what();
  }
  // A quad face.
  SurfaceMesh quad;
  std::vector<Vertex> v;
  for (int i = 0; i < 4; ++i) v.push_back(quad.add_vertex(Point3(i % 2, i / 2, 0)));
  quad.add_face(v[0], v[1], v[3], v[2]);
  EXPECT_THROW((void)measure_distortion(quad, std::vector<Vec2>(4, Vec2::Zero())), InputError);
  // Removed elements.
  mesh.remove_face(Face(0));
  EXPECT_THROW((void)measure_distortion(mesh, testing::xy_of(mesh)), InputError);
}

}  // namespace
}  // namespace mercator
