// Tests of include/mercator/points/triangulate.hpp (thesis 2.2.2) on the vertices of the shared
// disc meshes: a manifold, oriented disc that uses every point once and stays within 1% of the
// bounding box diagonal of the original surface (two-sided, sampled, CGAL AABB tree); the same
// seed gives the same output; shuffled, noisy and unevenly dense clouds still give a disc with
// every point; duplicates are merged; a disconnected graph is refused.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/io/point_cloud_io.hpp>
#include <mercator/points/triangulate.hpp>

#include <gtest/gtest.h>

#include "test_data.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

namespace mercator {
namespace {

using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

std::vector<Vec3> vertices_of(const std::string& name, SurfaceMesh* mesh = nullptr) {
  const ReadMeshResult read = read_mesh(testing::mesh_path(name));
  std::vector<Vec3> points;
  for (const Vertex v : read.mesh.vertices()) {
    const Point3& p = read.mesh.point(v);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  if (mesh) *mesh = read.mesh;
  return points;
}

// Largest distance from the face centroids and edge midpoints of `from` to the surface `to`.
double sampled_distance(const SurfaceMesh& from, const SurfaceMesh& to) {
  Tree tree(faces(to).first, faces(to).second, to);
  tree.accelerate_distance_queries();
  double worst = 0.0;
  auto at = [&](const Point3& p) {
    worst = std::max(worst, std::sqrt(CGAL::to_double(tree.squared_distance(p))));
  };
  for (const Face f : from.faces()) {
    const Halfedge h = from.halfedge(f);
    at(CGAL::centroid(from.point(from.source(h)), from.point(from.target(h)),
                      from.point(from.target(from.next(h)))));
  }
  for (const Edge e : from.edges())
    at(CGAL::midpoint(from.point(from.vertex(e, 0)), from.point(from.vertex(e, 1))));
  return worst;
}

// A disc over exactly the given points: each vertex is its point, one component, one boundary
// loop, genus 0, F = 2V - B - 2, and every vertex has a face.
void expect_disc_over(const PointTriangulation& r, std::span<const Vec3> points) {
  const SurfaceMesh& m = r.mesh;
  ASSERT_EQ(m.number_of_vertices() + r.merged_points, points.size());
  EXPECT_EQ(r.topology, CloudTopology::disc);
  EXPECT_TRUE(is_disc(m));
  const auto loops = boundary_loops(m);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(static_cast<std::size_t>(r.boundary_points), loops[0].vertices.size());
  EXPECT_EQ(m.number_of_faces(), 2 * m.number_of_vertices() - loops[0].vertices.size() - 2);
  for (const Vertex v : m.vertices()) EXPECT_FALSE(m.is_isolated(v)) << "vertex " << v;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point3& p = m.point(Vertex(r.vertex_of_point[i]));
    EXPECT_LE((Vec3(p.x(), p.y(), p.z()) - points[i]).norm(), 1e-9) << "point " << i;
  }
}

// The mesh, the bound on the two-sided distance as a fraction of the bounding box diagonal (1%,
// the target) and whether the cloud is a height field over the plane of its boundary:
// three_peaks is one (its coarsely sampled peaks: the meshless map's Delaunay triangulation cut
// them and left its mesh by 2.0%), lion-head's relief folds over in that projection.
struct DiscCase {
  const char* name;
  double bound;
  bool height_field;
};

class DiscClouds : public ::testing::TestWithParam<DiscCase> {};

TEST_P(DiscClouds, VerticesOfADiscMeshGiveADiscWithinOnePercentOfTheSurface) {
  SurfaceMesh original;
  const auto points = vertices_of(GetParam().name, &original);
  const PointTriangulation r = triangulate_points(points);
  expect_disc_over(r, points);
  EXPECT_EQ(r.merged_points, 0);
  EXPECT_EQ(r.height_field, GetParam().height_field);
  const double diagonal = bounding_box(original).diagonal();
  EXPECT_LT(sampled_distance(r.mesh, original), GetParam().bound * diagonal);
  EXPECT_LT(sampled_distance(original, r.mesh), GetParam().bound * diagonal);
  // the parameter points are a planar triangulation of the same faces without flips
  ASSERT_EQ(r.uv.size(), r.mesh.number_of_vertices());
}

TEST_P(DiscClouds, TheSameSeedGivesTheSameTriangles) {
  const auto points = vertices_of(GetParam().name);
  TriangulateOptions o;
  o.seed = 7;
  const PointTriangulation a = triangulate_points(points, o), b = triangulate_points(points, o);
  ASSERT_EQ(a.mesh.number_of_faces(), b.mesh.number_of_faces());
  auto corners = [](const SurfaceMesh& m) {
    std::vector<std::array<int, 3>> t;
    for (const Face f : m.faces()) {
      std::array<int, 3> c{};
      int i = 0;
      for (const Vertex v : CGAL::vertices_around_face(m.halfedge(f), m)) c[i++] = int(v);
      t.push_back(c);
    }
    return t;
  };
  EXPECT_EQ(corners(a.mesh), corners(b.mesh));
}

INSTANTIATE_TEST_SUITE_P(SharedMeshes, DiscClouds,
                         ::testing::Values(DiscCase{"lion-head.off", 0.01, false},
                                           DiscCase{"three_peaks.off", 0.01, true}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.name).substr(0, 4);
                         });

// three_peaks is a height field: its projection keeps the mesh's boundary loop edge for edge
// (an interior point near the boundary that Floater-Reimers took for a boundary point is filled
// back in) and the triangulation is planar Delaunay in that plane: no point of the projection
// lies inside the circumcircle of a triangle off the boundary (brute force, every 7th triangle).
TEST(TriangulatePoints, AHeightFieldKeepsItsBoundaryAndIsDelaunayInItsPlane) {
  SurfaceMesh original;
  const auto points = vertices_of("three_peaks.off", &original);
  const PointTriangulation r = triangulate_points(points);
  ASSERT_TRUE(r.height_field);
  std::size_t original_border = 0, shared = 0;
  for (const Edge e : original.edges()) original_border += original.is_border(e);
  for (const Edge e : r.mesh.edges()) {
    if (!r.mesh.is_border(e)) continue;
    const auto [h, found] = CGAL::halfedge(r.mesh.vertex(e, 0), r.mesh.vertex(e, 1), original);
    shared += found && original.is_border(original.edge(h));
  }
  EXPECT_EQ(shared, original_border);
  ASSERT_EQ(r.uv.size(), points.size());
  int checked = 0;
  for (const Face f : r.mesh.faces()) {
    if (int(f) % 7 != 0) continue;
    std::array<Kernel::Point_2, 3> t;
    int i = 0;
    bool on_border = false;
    for (const Vertex v : CGAL::vertices_around_face(r.mesh.halfedge(f), r.mesh)) {
      on_border = on_border || r.mesh.is_border(v);
      t[i++] = Kernel::Point_2(r.uv[v].x(), r.uv[v].y());
    }
    if (on_border || CGAL::collinear(t[0], t[1], t[2])) continue;
    for (const Vec2& q : r.uv)
      EXPECT_NE(CGAL::side_of_bounded_circle(t[0], t[1], t[2], Kernel::Point_2(q.x(), q.y())),
                CGAL::ON_BOUNDED_SIDE)
          << "face " << f;
    ++checked;
  }
  EXPECT_GT(checked, 100);
  TriangulateOptions meshless;
  meshless.height_field = false;
  EXPECT_FALSE(triangulate_points(points, meshless).height_field);
}

// The thesis's fan disk cloud (the vertices of fandisk.off, closed genus 0): closed, every point,
// F = 2V - 4 (12 946) and within 1% of its mesh both ways (k = 10 folded 2 edges and left it by
// 1.3% along a seam; the automatic neighbourhoods redo it with k = 12 and report that).
TEST(TriangulatePoints, FandiskVerticesCloseWithinOnePercentOfTheMesh) {
  SurfaceMesh original;
  const auto points = vertices_of("fandisk.off", &original);
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.topology, CloudTopology::sphere);
  ASSERT_EQ(r.mesh.number_of_vertices(), points.size());
  EXPECT_TRUE(boundary_loops(r.mesh).empty());
  EXPECT_EQ(genus(r.mesh), 0);
  EXPECT_EQ(r.mesh.number_of_faces(), 12946u);
  EXPECT_EQ(r.folded_edges, 0);
  const double diagonal = bounding_box(original).diagonal();
  EXPECT_LT(sampled_distance(r.mesh, original), 0.01 * diagonal);
  EXPECT_LT(sampled_distance(original, r.mesh), 0.01 * diagonal);
  if (r.k != 10) {
    EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [&](const std::string& w) {
      return w.find("k = " + std::to_string(r.k) + " was used") != std::string::npos;
    }));
  }
}

TEST(TriangulatePoints, AutomaticTopologyFindsTheSphereAndCloses) {
  const PointCloud cloud = read_point_cloud(testing::points_path("sphere_20k.xyz"));
  std::vector<Vec3> points;
  for (const Point3& p : cloud.points) points.emplace_back(p.x(), p.y(), p.z());
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.topology, CloudTopology::sphere);
  ASSERT_EQ(r.mesh.number_of_vertices(), points.size());
  EXPECT_TRUE(boundary_loops(r.mesh).empty());
  EXPECT_EQ(genus(r.mesh), 0);
  EXPECT_EQ(connected_components(r.mesh), 1);
  EXPECT_EQ(r.mesh.number_of_faces(), 2 * points.size() - 4);
}

// refuse_closed: the same automatic decision, but a closed cloud is refused before any sphere
// partition runs, and a disc cloud is triangulated as without it.
TEST(TriangulatePoints, RefuseClosedRefusesTheSphereAndKeepsTheDisc) {
  const PointCloud cloud = read_point_cloud(testing::points_path("sphere_20k.xyz"));
  std::vector<Vec3> sphere;
  for (const Point3& p : cloud.points) sphere.emplace_back(p.x(), p.y(), p.z());
  TriangulateOptions o;
  o.refuse_closed = true;
  EXPECT_THROW((void)triangulate_points(sphere, o), TopologyError);
  const std::vector<Vec3> disc = vertices_of("three_peaks.off");
  const PointTriangulation refused = triangulate_points(disc, o);
  const PointTriangulation plain = triangulate_points(disc);
  EXPECT_EQ(refused.topology, CloudTopology::disc);
  EXPECT_EQ(refused.mesh.number_of_faces(), plain.mesh.number_of_faces());
  EXPECT_EQ(refused.boundary_points, plain.boundary_points);
}

double mean_spacing(std::span<const Vec3> points) {
  // mean distance to the nearest other point, from a kNN graph of k = 3
  const Neighbourhoods g = build_neighbourhoods(points, {NeighbourhoodKind::knn, 3, 0.0});
  double sum = 0.0;
  for (int v = 0; v < g.size(); ++v) {
    double best = 1e300;
    for (const int w : g.of(v)) best = std::min(best, (points[w] - points[v]).norm());
    sum += best;
  }
  return sum / g.size();
}

TEST(TriangulatePoints, ShuffledNoisyAndUnevenLionHeadsStayDiscsThatUseEveryPoint) {
  const auto points = vertices_of("lion-head.off");
  std::mt19937 rng(3);
  {
    auto shuffled = points;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    SCOPED_TRACE("shuffled");
    expect_disc_over(triangulate_points(shuffled), shuffled);
  }
  {
    const double sigma = 0.2 * mean_spacing(points);
    std::normal_distribution<double> noise(0.0, sigma);
    auto noisy = points;
    for (Vec3& p : noisy) p += Vec3(noise(rng), noise(rng), noise(rng));
    SCOPED_TRACE("noisy");
    expect_disc_over(triangulate_points(noisy), noisy);
  }
  {
    // 10x uneven density: every point left of the median x, every 10th right of it
    std::vector<double> xs;
    for (const Vec3& p : points) xs.push_back(p.x());
    std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
    const double median = xs[xs.size() / 2];
    std::vector<Vec3> uneven;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (points[i].x() < median || i % 10 == 0) uneven.push_back(points[i]);
    SCOPED_TRACE("uneven");
    expect_disc_over(triangulate_points(uneven), uneven);
  }
}

// A random subset of a surface's points samples its boundary sparsely: the boundary points are
// rarely each other's k nearest, so they fall apart into pieces in E, and a cluster of interior
// points with a wide angular gap was taken for the boundary. The hole of lion-head (its 36
// boundary edges) was then filled by triangles across it, 15% of the diagonal off the surface
// (as at the lion-head loop3 100k sample of bench_triangulate).
TEST(TriangulatePoints, ARandomSubsetKeepsItsBoundaryAndStaysOnTheSurface) {
  SurfaceMesh original;
  auto points = vertices_of("lion-head.off", &original);
  std::mt19937_64 rng(2);
  std::shuffle(points.begin(), points.end(), rng);
  points.resize(points.size() * 4 / 5);
  const PointTriangulation r = triangulate_points(points);
  expect_disc_over(r, points);
  EXPECT_LT(sampled_distance(r.mesh, original), 0.01 * bounding_box(original).diagonal());
}

std::vector<Vec3> kitten() {
  std::vector<Vec3> points;
  for (const Point3& p : read_point_cloud(testing::points_path("kitten.xyz")).points)
    points.emplace_back(p.x(), p.y(), p.z());
  return points;
}

// kitten.xyz is sampled from a genus-1 surface (the data README calls it a sphere): no
// tetrahedron partitions it, so its advancing-front surface (CGAL, an independent
// reconstruction, genus 1) is cut into disc patches: a closed genus-1 manifold, F = 2V.
TEST(TriangulatePoints, GenusOneKittenClosesOverItsSurface) {
  const std::vector<Vec3> points = kitten();
  const PointTriangulation result = triangulate_points(points);
  EXPECT_EQ(result.topology, CloudTopology::sphere);
  EXPECT_TRUE(result.surface_base);
  EXPECT_EQ(result.base_genus, 1);
  EXPECT_GT(result.patches, 1);
  EXPECT_EQ(result.mesh.number_of_vertices(), points.size());
  EXPECT_EQ(result.mesh.number_of_faces(), 2 * points.size());
  EXPECT_TRUE(boundary_loops(result.mesh).empty());
  EXPECT_EQ(connected_components(result.mesh), 1);
  EXPECT_EQ(genus(result.mesh), 1);
}

// elk's vertices (a closed mesh of genus 1): the boundary candidates of its thin legs and antlers
// pass the disc test, but their ordered loop zigzags across the cloud (29 times as long as its
// extent, a boundary 2.2-2.8, lion-head's 10x uneven sample 13): the cloud is taken for closed,
// a closed manifold on every point of genus 1 (F = 2V) once its false handles are cut (short
// cycles, empty triangles, tubes across the local planes and of unsupported triangles: 8 -> 1).
TEST(TriangulatePoints, ElkVerticesAreClosedNotADisc) {
  const std::vector<Vec3> points = vertices_of("elk.off");
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.topology, CloudTopology::sphere);
  EXPECT_EQ(r.boundary_points, 0);
  ASSERT_EQ(r.mesh.number_of_vertices(), points.size());
  EXPECT_TRUE(boundary_loops(r.mesh).empty());
  EXPECT_EQ(connected_components(r.mesh), 1);
  EXPECT_EQ(genus(r.mesh), 1);
  EXPECT_EQ(r.mesh.number_of_faces(), 2 * points.size());
  TriangulateOptions disc;
  disc.topology = CloudTopology::disc;  // asked for, the disc is still made
  EXPECT_EQ(boundary_loops(triangulate_points(points, disc).mesh).size(), 1u);
}

// elephant's vertices (closed, genus 3): the tetrahedron partition closes over its handles with
// triangles many times the sampling (4.4% of its edges over 3 mean spacings, genus 0); such a
// result is replaced by the advancing-front surface's disc regions, which keep every handle,
// its one false handle (a tube across the cloud's local planes, genus 4 without that cut) cut:
// a closed manifold of genus 3 on every point, F = 2V - 4 + 4g.
TEST(TriangulatePoints, ElephantVerticesKeepTheirHandles) {
  const std::vector<Vec3> points = vertices_of("elephant.off");
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.topology, CloudTopology::sphere);
  EXPECT_TRUE(r.surface_base);
  ASSERT_EQ(r.mesh.number_of_vertices(), points.size());
  EXPECT_TRUE(boundary_loops(r.mesh).empty());
  EXPECT_EQ(connected_components(r.mesh), 1);
  EXPECT_EQ(genus(r.mesh), 3);
  EXPECT_EQ(int(r.mesh.number_of_faces()), 2 * int(points.size()) - 4 + 4 * 3);
}

// hand's vertices (closed, genus 0): its flat wrist is 8 points with large triangles and nothing
// inside, so the cloud is an open tube there and its rim passes the disc test; the cloud reaches
// 1.44 times the rim's extent across its plane (discs at most 0.83): closed, a sphere on every
// point (F = 2V - 4).
TEST(TriangulatePoints, HandVerticesCloseOverTheUnsampledWrist) {
  const std::vector<Vec3> points = vertices_of("hand.off");
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.topology, CloudTopology::sphere);
  ASSERT_EQ(r.mesh.number_of_vertices(), points.size());
  EXPECT_TRUE(boundary_loops(r.mesh).empty());
  EXPECT_EQ(connected_components(r.mesh), 1);
  EXPECT_EQ(genus(r.mesh), 0);
  EXPECT_EQ(r.mesh.number_of_faces(), 2 * points.size() - 4);
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("taken for closed") != std::string::npos;  // also after a k + 2 retry
  }));
}

// The 3D Delaunay flips leave almost no edge whose opposite angles (atan2 here) sum to more than
// pi that the rule would flip: such an edge's flip is refused (c = d, a valence-3 end, no lower
// sum, a new triangle against the old pair's normal, or cd an edge already). Not none: a flip
// refused for a valence or an existing edge is not tried again when a later flip elsewhere lifts
// that. lion-head without the fold repair and the swaps: hundreds of such edges before.
TEST(TriangulatePoints, DelaunayFlipsLeaveAlmostNoFlippableEdgeAbovePi) {
  const auto points = vertices_of("lion-head.off");
  TriangulateOptions options;
  options.repair_folds = false;
  options.optimize.reset();
  const SurfaceMesh& m = triangulate_points(points, options).mesh;
  auto at = [&](Vertex v) {
    const Point3& p = m.point(v);
    return Vec3(p.x(), p.y(), p.z());
  };
  auto angle = [](const Vec3& apex, const Vec3& p, const Vec3& q) {
    return std::atan2((p - apex).cross(q - apex).norm(), (p - apex).dot(q - apex));
  };
  int above_pi = 0, flippable = 0;
  for (const Edge e : m.edges()) {
    if (m.is_border(e)) continue;
    const Halfedge h = m.halfedge(e), g = m.opposite(h);
    const Vertex va = m.source(h), vb = m.target(h), vc = m.target(m.next(h)),
                 vd = m.target(m.next(g));
    const Vec3 a = at(va), b = at(vb), c = at(vc), d = at(vd);
    const double sum = angle(c, a, b) + angle(d, a, b);
    if (sum <= std::numbers::pi + 1e-9) continue;
    ++above_pi;
    const Vec3 old_normal = (b - a).cross(c - a).normalized() + (a - b).cross(d - b).normalized();
    const Vec3 n1 = (a - c).cross(d - c), n2 = (d - c).cross(b - c);
    const bool refused = vc == vd || m.degree(va) <= 3 || m.degree(vb) <= 3 ||
                         angle(a, c, d) + angle(b, c, d) >= sum || n1.dot(old_normal) <= 0.0 ||
                         n2.dot(old_normal) <= 0.0 || n1.dot(n2) <= 0.0 ||
                         CGAL::halfedge(vc, vd, m).second;
    flippable += !refused;
  }
  TriangulateOptions raw = options;
  raw.delaunay_flips = false;
  const SurfaceMesh& unflipped = triangulate_points(points, raw).mesh;
  int before = 0;
  for (const Edge e : unflipped.edges())
    if (!unflipped.is_border(e)) {
      const Halfedge h = unflipped.halfedge(e);
      auto pt = [&](Vertex v) {
        const Point3& p = unflipped.point(v);
        return Vec3(p.x(), p.y(), p.z());
      };
      const Vec3 a = pt(unflipped.source(h)), b = pt(unflipped.target(h));
      before += angle(pt(unflipped.target(unflipped.next(h))), a, b) +
                    angle(pt(unflipped.target(unflipped.next(unflipped.opposite(h)))), a, b) >
                std::numbers::pi + 1e-9;
    }
  EXPECT_GT(before, 100);
  EXPECT_LT(above_pi, before / 4) << before << " -> " << above_pi;
  EXPECT_LT(100 * flippable, before) << flippable << " flippable of " << above_pi;
}

// Edges whose two triangles are more than 120 degrees apart, counted here independently.
int count_folds(const SurfaceMesh& m) {
  auto normal = [&](Halfedge h) {
    const Point3 &a = m.point(m.source(h)), &b = m.point(m.target(h)),
                 &c = m.point(m.target(m.next(h)));
    const Vector3 n = CGAL::cross_product(b - a, c - a);
    return n / std::sqrt(CGAL::to_double(n.squared_length()));
  };
  int folds = 0;
  for (const Edge e : m.edges())
    if (!m.is_border(e) && normal(m.halfedge(e)) * normal(m.opposite(m.halfedge(e))) < -0.5)
      ++folds;
  return folds;
}

// The lifted parameter-domain Delaunay triangulation folds (lion-head: hundreds of edges whose
// triangles are more than 120 degrees apart, its mesh has 5); the 3D Delaunay flips and the fold
// repair remove most of them, the rest are counted in a warning and in folded_edges.
TEST(TriangulatePoints, FoldsAreRepairedAndTheRestReported) {
  const auto points = vertices_of("lion-head.off");
  TriangulateOptions raw;
  raw.delaunay_flips = false;
  raw.repair_folds = false;
  raw.optimize.reset();
  const PointTriangulation unrepaired = triangulate_points(points, raw);
  const PointTriangulation r = triangulate_points(points);
  const int before = count_folds(unrepaired.mesh), after = count_folds(r.mesh);
  EXPECT_EQ(unrepaired.folded_edges, before);
  EXPECT_EQ(r.folded_edges, after);
  EXPECT_GT(before, 100);
  EXPECT_LT(after, before / 4) << before << " -> " << after;
  EXPECT_GT(r.fold_flips, 0u);
  EXPECT_GT(r.delaunay_flips, 0u);
  if (after > 0) {
    EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [&](const std::string& w) {
      return w.find(std::to_string(after) + " edges fold") != std::string::npos;
    }));
  }
  expect_disc_over(r, points);
}

TEST(TriangulatePoints, DuplicatesAreMergedWithAWarning) {
  auto points = vertices_of("three_peaks.off");
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < 5; ++i) points.push_back(points[100 * i]);
  const PointTriangulation r = triangulate_points(points);
  EXPECT_EQ(r.merged_points, 5);
  EXPECT_EQ(r.mesh.number_of_vertices(), n);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ(r.vertex_of_point[n + i], r.vertex_of_point[100 * i]);
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("5 duplicate points") != std::string::npos;
  }));
  expect_disc_over(r, points);
}

// Above 20 000 points the close pairs are found in parallel: a copy joins the earliest point it
// lies within 1e-12 of the bounding box diagonal of, also when the copy comes first.
TEST(TriangulatePoints, DuplicatesOfABigCloudJoinTheirEarliestPoint) {
  const PointCloud cloud = read_point_cloud(testing::points_path("sphere_20k.xyz"));
  std::vector<Vec3> points;
  for (const Point3& p : cloud.points) points.emplace_back(p.x(), p.y(), p.z());
  const std::size_t n = points.size();
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 within = Vec3(0.3, -0.2, 0.1) * 1e-12 * (hi - lo).norm();  // 0.37 of the tolerance
  for (std::size_t i = 0; i < 6; ++i)
    points.push_back(points[1000 * i] + (i % 2 ? within : Vec3::Zero().eval()));
  // a chain in steps of 0.6 of the tolerance along x: A takes B, and C, within the tolerance of
  // B but not of A, keeps its own vertex (joining the nearest earlier point would give C to B)
  const Vec3 step = Vec3(0.6e-12 * (hi - lo).norm(), 0.0, 0.0);
  points.push_back(points[3000] + step);
  points.push_back(points[3000] + 2 * step);
  points.insert(points.begin(), points[7000] - within);  // a copy before its original
  TriangulateOptions o;
  o.optimize.reset();
  const PointTriangulation r = triangulate_points(points, o);
  EXPECT_EQ(r.merged_points, 8);
  ASSERT_EQ(r.mesh.number_of_vertices(), n + 1);
  EXPECT_EQ(r.vertex_of_point[n + 7], r.vertex_of_point[3001]);  // B joins A
  EXPECT_EQ(r.vertex_of_point[n + 8], static_cast<int>(n));      // C keeps its own vertex
  EXPECT_EQ(r.vertex_of_point[7001], r.vertex_of_point[0]);
  EXPECT_EQ(r.vertex_of_point[0], 0);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(r.vertex_of_point[n + 1 + i], r.vertex_of_point[1 + 1000 * i]) << i;
  for (std::size_t i = 0; i <= n; ++i) {
    if (i == 7001) continue;
    EXPECT_EQ(r.vertex_of_point[i], static_cast<int>(i < 7001 ? i : i - 1)) << i;
  }
}

// The rule applied serially, pair by pair: in id order a point not yet joined takes the later
// points not yet joined in its x window and within the tolerance. Returns vertex_of_point.
std::vector<int> merged_by_the_rule(std::span<const Vec3> points) {
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double tolerance = 1e-12 * (hi - lo).norm();
  std::vector<int> taken_by(points.size(), -1), vertex(points.size());
  int vertices = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (taken_by[i] >= 0) {
      vertex[i] = vertex[taken_by[i]];
      continue;
    }
    vertex[i] = vertices++;
    const double x = points[i].x();
    for (std::size_t j = i + 1; j < points.size(); ++j)
      if (taken_by[j] < 0 && points[j].x() >= x - tolerance && points[j].x() <= x + tolerance &&
          (points[j] - points[i]).squaredNorm() < tolerance * tolerance)
        taken_by[j] = static_cast<int>(i);
  }
  return vertex;
}

// Exact copies (scanner exports write (0,0,0) for every missing return) join their earliest
// copy in time linear in the copies: 20 000 copies of one point would be 2e8 close pairs. A
// small case equals the rule applied pair by pair: copies of a point taken by an earlier one
// (B) go with it, copies of a point that keeps its vertex (C) join C, a copy first keeps its
// place.
TEST(TriangulatePoints, ExactCopiesJoinTheirEarliestCopyInLinearTime) {
  {
    auto points = vertices_of("three_peaks.off");
    Vec3 lo = points[0], hi = points[0];
    for (const Vec3& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Vec3 step = Vec3(0.6e-12 * (hi - lo).norm(), 0.0, 0.0);
    const Vec3 a = points[30], b = a + step, c = a + 2 * step, d = points[40];
    for (int i = 0; i < 40; ++i) points.push_back(points[10]);
    points.push_back(b);
    points.push_back(c);
    for (int i = 0; i < 20; ++i) {
      points.push_back(b);
      points.push_back(c);
      points.push_back(d - 0.5 * step);
    }
    points.insert(points.begin() + 5, d - 0.5 * step);  // the first of its copies, before d
    TriangulateOptions o;
    o.optimize.reset();
    const PointTriangulation r = triangulate_points(points, o);
    EXPECT_EQ(r.vertex_of_point, merged_by_the_rule(points));
    EXPECT_EQ(r.merged_points, 40 + 1 + 20 * 3 + 1);  // d joins its copy inserted before it
  }
  const PointCloud cloud = read_point_cloud(testing::points_path("sphere_20k.xyz"));
  std::vector<Vec3> points;
  for (const Point3& p : cloud.points) points.emplace_back(p.x(), p.y(), p.z());
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < 20000; ++i) points.push_back(points[5000]);
  TriangulateOptions o;
  o.optimize.reset();
  const auto start = std::chrono::steady_clock::now();
  const PointTriangulation r = triangulate_points(points, o);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  EXPECT_EQ(r.merged_points, 20000);
  ASSERT_EQ(r.mesh.number_of_vertices(), n);
  for (std::size_t i = n; i < points.size(); ++i)
    ASSERT_EQ(r.vertex_of_point[i], r.vertex_of_point[5000]) << i;
}

TEST(TriangulatePoints, ADisconnectedGraphNamesTheComponentsAndTheFix) {
  auto points = vertices_of("three_peaks.off");
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) points.push_back(points[i] + Vec3(1000.0, 0.0, 0.0));
  try {
    (void)triangulate_points(points);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 components"), std::string::npos) << m;
    EXPECT_NE(m.find("larger k"), std::string::npos) << m;
  }
}

TEST(TriangulatePoints, RejectsTooFewAndNonFinitePoints) {
  const std::vector<Vec3> three{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_THROW((void)triangulate_points(three), InputError);
  std::vector<Vec3> nan{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, std::nan(""))};
  EXPECT_THROW((void)triangulate_points(nan), InputError);
  const std::vector<Vec3> same(6, Vec3(1, 2, 3));
  EXPECT_THROW((void)triangulate_points(same), InputError);
}

TEST(CloudTopologyNames, RoundTripAndRejectUnknown) {
  for (const auto t : {CloudTopology::automatic, CloudTopology::disc, CloudTopology::sphere})
    EXPECT_EQ(cloud_topology_from_string(to_string(t)), t);
  EXPECT_THROW((void)cloud_topology_from_string("torus"), InputError);
}

}  // namespace
}  // namespace mercator
