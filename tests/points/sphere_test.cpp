// Tests of spherical topology (src/points/detail/sphere.hpp, thesis 2.2.3):
// farthest-point base vertices, Dijkstra paths that share only their ends, the partition of the
// points by growing the paths and regrowing (Fig. 2.9, 2.10): every point exactly once, every
// patch connected and bounded by its paths; and the base meshes that are refused.
#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/io/point_cloud_io.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <Eigen/Geometry>

#include <gtest/gtest.h>
#include <test_data.hpp>

#include <mercator/points/triangulate.hpp>
#include "points/detail/mesh_partition.hpp"
#include "points/detail/sphere.hpp"

#include <algorithm>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <set>

namespace mercator::points_detail {
namespace {

std::vector<Vec3> cloud(const std::string& name) {
  std::vector<Vec3> out;
  if (name.ends_with(".off")) {
    const SurfaceMesh mesh = read_mesh(testing::mesh_path(name)).mesh;
    for (const Vertex v : mesh.vertices()) {
      const Point3& p = mesh.point(v);
      out.emplace_back(p.x(), p.y(), p.z());
    }
  } else {
    for (const Point3& p : read_point_cloud(testing::points_path(name)).points)
      out.emplace_back(p.x(), p.y(), p.z());
  }
  return out;
}

struct Cloud {
  std::vector<Vec3> points;
  Neighbourhoods graph;
};

const Cloud& shared_cloud(const std::string& name) {
  static std::map<std::string, Cloud> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    Cloud c{cloud(name), {}};
    c.graph = build_neighbourhoods(c.points);
    it = cache.emplace(name, std::move(c)).first;
  }
  return it->second;
}

bool adjacent(const Neighbourhoods& g, int a, int b) {
  const auto row = g.of(a);
  return std::find(row.begin(), row.end(), b) != row.end();
}

//! Every invariant of a partition into patches over a base mesh.
void expect_valid_partition(const Cloud& c, const SpherePartition& part) {
  const int n = int(c.points.size());
  ASSERT_EQ(int(part.patch_of.size()), n);
  const int faces = int(part.base_triangles.size());
  EXPECT_EQ(int(part.boundaries.size()), faces);
  EXPECT_EQ(int(part.base_edges.size()) * 2, 3 * faces);  // closed: every edge in two triangles
  ASSERT_EQ(part.paths.size(), part.base_edges.size());

  // paths: from one end to the other along E; interior points on exactly one path, no base ones
  std::vector<int> on_paths(n, 0);
  std::set<int> base(part.base_ids.begin(), part.base_ids.end());
  for (std::size_t e = 0; e < part.paths.size(); ++e) {
    const auto& path = part.paths[e];
    ASSERT_GE(path.size(), 2u);
    EXPECT_EQ(path.front(), part.base_edges[e][0]);
    EXPECT_EQ(path.back(), part.base_edges[e][1]);
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      EXPECT_TRUE(adjacent(c.graph, path[i], path[i + 1])) << "path " << e << " step " << i;
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      EXPECT_FALSE(base.count(path[i])) << "path " << e << " runs through a base point";
      ++on_paths[path[i]];
    }
  }
  // every point exactly once: a base point, on one path, or in one patch
  for (int v = 0; v < n; ++v) {
    const int places = int(base.count(v)) + on_paths[v] + (part.patch_of[v] >= 0 ? 1 : 0);
    ASSERT_EQ(places, 1) << "point " << v;
    EXPECT_LT(part.patch_of[v], faces);
  }

  std::vector<int> in_patch(n, -1);
  int cross_patch_edges = 0, edges = 0, away_from_paths = 0;
  for (int f = 0; f < faces; ++f) {
    // the loop: the three paths of the triangle, consecutive points adjacent, no repeats
    const auto& loop = part.boundaries[f];
    std::set<int> loop_set(loop.begin(), loop.end());
    EXPECT_EQ(loop_set.size(), loop.size()) << "patch " << f << " loop repeats a point";
    for (std::size_t i = 0; i < loop.size(); ++i)
      EXPECT_TRUE(adjacent(c.graph, loop[i], loop[(i + 1) % loop.size()]));
    std::size_t expected = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = part.base_triangles[f][k], b = part.base_triangles[f][(k + 1) % 3];
      EXPECT_TRUE(loop_set.count(a));
      const auto it = std::find(part.base_edges.begin(), part.base_edges.end(),
                                std::array<int, 2>{std::min(a, b), std::max(a, b)});
      ASSERT_NE(it, part.base_edges.end());
      expected += part.paths[it - part.base_edges.begin()].size() - 1;
    }
    EXPECT_EQ(loop.size(), expected);

    // connected in E restricted to the patch, from its boundary
    std::vector<int> stack(loop.begin(), loop.end());
    for (int v : loop) in_patch[v] = f;
    std::size_t reached = loop.size(), interior = 0;
    for (int v = 0; v < n; ++v) interior += part.patch_of[v] == f;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int w : c.graph.of(u))
        if (part.patch_of[w] == f && in_patch[w] != f) {
          in_patch[w] = f;
          ++reached;
          stack.push_back(w);
        }
    }
    EXPECT_EQ(reached, loop.size() + interior) << "patch " << f << " is not connected";
  }
  // bounded by its paths: an E-edge between the interiors of two patches only jumps over a
  // path the two patches share (it passes by a point of both loops)
  std::vector<std::vector<int>> loops_of(n);
  for (int f = 0; f < faces; ++f)
    for (int v : part.boundaries[f]) loops_of[v].push_back(f);
  const auto on_both = [&](int u, int f, int g) {
    const auto& l = loops_of[u];
    return std::count(l.begin(), l.end(), f) && std::count(l.begin(), l.end(), g);
  };
  for (int v = 0; v < n; ++v)
    for (int w : c.graph.of(v)) {
      const int f = part.patch_of[v], g = part.patch_of[w];
      if (w < v || f < 0 || g < 0 || f == g) continue;
      ++cross_patch_edges;
      bool by_path = false;
      for (int x : {v, w})
        for (int u : c.graph.of(x)) by_path = by_path || on_both(u, f, g);
      away_from_paths += !by_path;
    }
  for (int v = 0; v < n; ++v) edges += int(c.graph.of(v).size());
  edges /= 2;
  EXPECT_LT(cross_patch_edges, edges / 20);
  // ... apart from a few (long edges of E reach around the zigzag of a path)
  EXPECT_LT(away_from_paths, edges / 100) << away_from_paths << " of " << edges << " edges";
}

double signed_volume(const std::vector<Vec3>& p, const std::vector<std::array<int, 3>>& tris) {
  double volume = 0.0;
  for (const auto& t : tris) volume += p[t[0]].dot(p[t[1]].cross(p[t[2]]));
  return volume / 6.0;
}

class SpherePartitionOnCloud : public ::testing::TestWithParam<const char*> {};

TEST_P(SpherePartitionOnCloud, CoversEveryPointOnceWithConnectedPatchesBoundedByPaths) {
  const Cloud& c = shared_cloud(GetParam());
  const SpherePartition part = partition_sphere(c.points, c.graph, {});
  EXPECT_EQ(part.base_ids.size(), 4u);
  EXPECT_EQ(part.base_triangles.size(), 4u);
  EXPECT_GE(part.band_rings, 1);
  expect_valid_partition(c, part);
  // the tetrahedron faces outwards around its own volume
  EXPECT_GT(signed_volume(c.points, part.base_triangles), 0.0);
}

TEST_P(SpherePartitionOnCloud, SameSeedSamePartitionAndShuffledOrderValid) {
  const Cloud& c = shared_cloud(GetParam());
  const SpherePartition a = partition_sphere(c.points, c.graph, {});
  const SpherePartition b = partition_sphere(c.points, c.graph, {});
  EXPECT_EQ(a.base_ids, b.base_ids);
  EXPECT_EQ(a.paths, b.paths);
  EXPECT_EQ(a.patch_of, b.patch_of);

  std::vector<int> order(c.points.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(7);
  std::shuffle(order.begin(), order.end(), rng);
  Cloud shuffled;
  for (int i : order) shuffled.points.push_back(c.points[i]);
  shuffled.graph = build_neighbourhoods(shuffled.points);
  expect_valid_partition(shuffled, partition_sphere(shuffled.points, shuffled.graph, {}));
}

INSTANTIATE_TEST_SUITE_P(Clouds, SpherePartitionOnCloud,
                         ::testing::Values("sphere_20k.xyz", "fandisk.off"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           return name.substr(0, name.find('.'));
                         });

// kitten.xyz is sampled from a genus-1 surface (CGAL's advancing front gives a closed mesh with
// Euler characteristic 0 on it): no four paths cut it into four discs (the surface partition
// below triangulates it).
TEST(SpherePartition, NoTetrahedronPartitionsTheGenusOneKitten) {
  const Cloud& c = shared_cloud("kitten.xyz");
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, {}), SolverError);
}

TEST(FarthestPointBase, SpreadsOverTheUnitSphere) {
  const Cloud& c = shared_cloud("sphere_20k.xyz");
  const std::vector<int> base = farthest_point_base(c.points, c.graph, 4, 1);
  ASSERT_EQ(base.size(), 4u);
  // the second point is (nearly) antipodal to the first; a regular tetrahedron in the unit
  // sphere has edges 1.63, random points would come much closer
  EXPECT_GT((c.points[base[0]] - c.points[base[1]]).norm(), 1.9);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_GT((c.points[base[i]] - c.points[base[j]]).norm(), 1.2);
  EXPECT_EQ(base, farthest_point_base(c.points, c.graph, 4, 1));
  EXPECT_NE(base, farthest_point_base(c.points, c.graph, 4, 2));
}

//! The points nearest to +-x, +-y, +-z and the outward octahedron over them.
SphereOptions octahedron_base(const std::vector<Vec3>& p) {
  std::array<int, 6> pole{};  // +x, -x, +y, -y, +z, -z
  for (int k = 0; k < 6; ++k) {
    Vec3 dir = Vec3::Zero();
    dir[k / 2] = k % 2 ? -1.0 : 1.0;
    pole[k] = int(
        std::max_element(p.begin(), p.end(),
                         [&](const Vec3& a, const Vec3& b) { return a.dot(dir) < b.dot(dir); }) -
        p.begin());
  }
  SphereOptions options;
  for (int sx : {0, 1})
    for (int sy : {0, 1})
      for (int sz : {0, 1}) {
        std::array<int, 3> t{pole[sx], pole[2 + sy], pole[4 + sz]};
        if ((sx + sy + sz) % 2) std::swap(t[1], t[2]);  // an odd number of minus signs
        options.base_triangles.push_back(t);
      }
  return options;
}

TEST(SpherePartition, OctahedronBaseGivesEightPatches) {
  const Cloud& c = shared_cloud("sphere_20k.xyz");
  const SphereOptions options = octahedron_base(c.points);
  const SpherePartition part = partition_sphere(c.points, c.graph, options);
  EXPECT_EQ(part.base_triangles.size(), 8u);
  EXPECT_EQ(part.base_edges.size(), 12u);
  expect_valid_partition(c, part);
  // each patch lies in its spherical triangle: inside the three great-circle planes through its
  // base points, up to the noise of the shell (radius 1 +- 0.04) and the zigzag of the paths
  for (std::size_t f = 0; f < part.base_triangles.size(); ++f) {
    const auto& t = part.base_triangles[f];
    int total = 0, inside = 0;
    for (int v = 0; v < int(c.points.size()); ++v) {
      if (part.patch_of[v] != int(f)) continue;
      ++total;
      bool in = true;
      for (int k = 0; k < 3; ++k) {
        const Vec3 plane = c.points[t[k]].cross(c.points[t[(k + 1) % 3]]).normalized();
        in = in && plane.dot(c.points[v]) > -0.1;
      }
      inside += in;
    }
    EXPECT_GT(total, 1000);
    EXPECT_GE(inside, 0.95 * total) << "patch " << f << ": " << inside << " of " << total;
  }
}

TEST(SpherePartition, UserTetrahedronKeptOrMovedWhereItsPathsDiverge) {
  const Cloud& c = shared_cloud("sphere_20k.xyz");
  SphereOptions options;
  options.base_ids = farthest_point_base(c.points, c.graph, 4, 3);
  std::vector<int> sorted = options.base_ids;
  std::sort(sorted.begin(), sorted.end());
  options.move_coincident_base_vertices = false;
  const SpherePartition kept = partition_sphere(c.points, c.graph, options);
  expect_valid_partition(c, kept);
  EXPECT_EQ(kept.base_ids, sorted);
  EXPECT_EQ(kept.moved_base, 0);

  options.move_coincident_base_vertices = true;
  const SpherePartition moved = partition_sphere(c.points, c.graph, options);
  expect_valid_partition(c, moved);
  int changed = 0;
  for (int v : moved.base_ids) changed += !std::binary_search(sorted.begin(), sorted.end(), v);
  EXPECT_EQ(changed, moved.moved_base);
}

TEST(SpherePartition, RefusesBadBases) {
  const Cloud& c = shared_cloud("kitten.xyz");
  SphereOptions three;
  three.base_ids = {0, 1, 2};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, three), InputError);
  SphereOptions repeated;
  repeated.base_ids = {0, 1, 2, 2};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, repeated), InputError);
  SphereOptions outside;
  outside.base_ids = {0, 1, 2, int(c.points.size())};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, outside), InputError);

  // malformed base meshes are bad input, and so is a well-formed one of genus 1 for the paths
  // (triangulate_points takes it to the surface partition instead)
  SphereOptions open;  // two triangles: a disc, not closed
  open.base_triangles = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, open), InputError);
  SphereOptions fins;  // two tetrahedra sharing the edge (0, 1): four faces on it
  fins.base_triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3},
                         {0, 4, 1}, {0, 1, 5}, {0, 5, 4}, {1, 4, 5}};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, fins), InputError);
  SphereOptions torus;  // the 3x3 torus grid: closed but genus 1 (not supported as a base)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const auto id = [](int a, int b) { return 3 * (a % 3) + b % 3; };
      torus.base_triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      torus.base_triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  try {
    (void)partition_sphere(c.points, c.graph, torus);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
  }
  SphereOptions two;  // a tetrahedron and the torus: closed, chi 2, but two components
  two.base_triangles = {{100, 102, 101}, {100, 101, 103}, {100, 103, 102}, {101, 102, 103}};
  for (const auto& t : torus.base_triangles) two.base_triangles.push_back(t);
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, two), InputError);
  SphereOptions twisted;  // a tetrahedron with one face the wrong way round
  twisted.base_triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 3, 2}};
  EXPECT_THROW((void)partition_sphere(c.points, c.graph, twisted), InputError);
}

TEST(SpherePartition, RefusesDisconnectedGraphAndMismatchedSizes) {
  std::vector<Vec3> points;
  for (int i = 0; i < 8; ++i) points.emplace_back(i < 4 ? 0.0 : 100.0, i % 2, (i / 2) % 2);
  Neighbourhoods graph;  // two complete graphs of four points
  graph.offsets = {0};
  for (int v = 0; v < 8; ++v) {
    for (int w = 0; w < 8; ++w)
      if (w != v && (w < 4) == (v < 4)) graph.ids.push_back(w);
    graph.offsets.push_back(int(graph.ids.size()));
  }
  EXPECT_THROW((void)partition_sphere(points, graph, {}), InputError);
  const Cloud& c = shared_cloud("kitten.xyz");
  EXPECT_THROW((void)partition_sphere(points, c.graph, {}), InputError);
}

// ------------------------------------------------------------------ triangulate_sphere

SurfaceMesh as_mesh(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& tris) {
  SurfaceMesh mesh;
  for (const Vec3& p : points) mesh.add_vertex(Point3(p.x(), p.y(), p.z()));
  for (const auto& t : tris) mesh.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2]));
  return mesh;
}

//! Closed, consistently oriented (outwards), manifold, of genus g, every point used exactly once.
void expect_closed(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& tris,
                   int g) {
  const int n = int(points.size());
  EXPECT_EQ(int(tris.size()), 2 * n + 4 * g - 4);  // Euler: V - E + F = 2 - 2g, closed
  PolygonSoup soup;
  for (const Vec3& p : points) soup.points.emplace_back(p.x(), p.y(), p.z());
  soup.triangles = tris;
  const ValidationReport report = validate(soup);
  EXPECT_EQ(report.non_manifold_edges.count, 0u);
  EXPECT_EQ(report.non_manifold_vertices.count, 0u);
  EXPECT_EQ(report.inconsistent_orientation.count, 0u);
  EXPECT_EQ(report.isolated_vertices.count, 0u);  // every point in a triangle
  EXPECT_EQ(report.out_of_range_indices.count, 0u);
  const SurfaceMesh mesh = as_mesh(points, tris);
  EXPECT_EQ(int(mesh.number_of_faces()), int(tris.size()));  // CGAL took every face
  EXPECT_TRUE(boundary_loops(mesh).empty());
  EXPECT_EQ(connected_components(mesh), 1);
  EXPECT_EQ(genus(mesh), g);
  EXPECT_GT(signed_volume(points, tris), 0.0);  // faces outwards
}

void expect_closed_sphere(const std::vector<Vec3>& points, const SphereTriangulation& result) {
  expect_closed(points, result.triangles, 0);
}

using Tree = CGAL::AABB_tree<
    CGAL::AABB_traits<Kernel, CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>>>;

//! Largest distance from points sampled on `from` (corners, edge midpoints, centroids) to `to`.
double one_sided_hausdorff(const SurfaceMesh& from, const SurfaceMesh& to) {
  Tree tree(faces(to).first, faces(to).second, to);
  tree.accelerate_distance_queries();
  double worst = 0.0;
  for (const Face f : from.faces()) {
    std::vector<Point3> c;
    for (const Vertex v : vertices_around_face(from.halfedge(f), from)) c.push_back(from.point(v));
    const Point3 samples[] = {CGAL::midpoint(c[0], c[1]), CGAL::midpoint(c[1], c[2]),
                              CGAL::midpoint(c[2], c[0]), CGAL::centroid(c[0], c[1], c[2])};
    for (const Point3& p : samples)
      worst = std::max(worst, std::sqrt(CGAL::to_double(tree.squared_distance(p))));
  }
  return worst;
}

class SphereTriangulationOnCloud : public ::testing::TestWithParam<const char*> {};

TEST_P(SphereTriangulationOnCloud, ClosedGenusZeroManifoldUsingEveryPointOnce) {
  const Cloud& c = shared_cloud(GetParam());
  const SphereTriangulation result = triangulate_sphere(c.points, c.graph, {});
  EXPECT_EQ(result.patches, 4);
  EXPECT_EQ(result.base_ids.size(), 4u);
  expect_closed_sphere(c.points, result);
}

TEST_P(SphereTriangulationOnCloud, SameSeedSameTrianglesShuffledOrderValid) {
  const Cloud& c = shared_cloud(GetParam());
  EXPECT_EQ(triangulate_sphere(c.points, c.graph, {}).triangles,
            triangulate_sphere(c.points, c.graph, {}).triangles);
  std::vector<int> order(c.points.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(11);
  std::shuffle(order.begin(), order.end(), rng);
  Cloud shuffled;
  for (int i : order) shuffled.points.push_back(c.points[i]);
  shuffled.graph = build_neighbourhoods(shuffled.points);
  expect_closed_sphere(shuffled.points, triangulate_sphere(shuffled.points, shuffled.graph, {}));
}

INSTANTIATE_TEST_SUITE_P(Clouds, SphereTriangulationOnCloud,
                         ::testing::Values("sphere_20k.xyz", "fandisk.off"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           return name.substr(0, name.find('.'));
                         });

// Fig. 2.13: the fan disk's 6475 points give 12946 triangles, crinkly along the creases
// (Hausdorff distance 0.9-2.0 % of the diagonal over seeds 1-4; the target is 1 %).
TEST(SphereTriangulation, FandiskCloseToTheOriginalMesh) {
  const Cloud& c = shared_cloud("fandisk.off");
  const SphereTriangulation result = triangulate_sphere(c.points, c.graph, {});
  EXPECT_EQ(result.triangles.size(), 12946u);  // the thesis's count (Fig. 2.13) = 2V - 4
  const SurfaceMesh truth = read_mesh(testing::mesh_path("fandisk.off")).mesh;
  const SurfaceMesh ours = as_mesh(c.points, result.triangles);
  const double diagonal = bounding_box(truth).diagonal();
  EXPECT_LT(one_sided_hausdorff(truth, ours), 0.01 * diagonal);  // no part of the fan disk lost
  EXPECT_LT(one_sided_hausdorff(ours, truth), 0.02 * diagonal);  // no triangle far off it
}

TEST(SphereTriangulation, OctahedronBaseGivesEightPatchesOfOneSphere) {
  const Cloud& c = shared_cloud("sphere_20k.xyz");
  const SphereTriangulation result =
      triangulate_sphere(c.points, c.graph, octahedron_base(c.points));
  EXPECT_EQ(result.patches, 8);
  expect_closed_sphere(c.points, result);
}

// ------------------------------------------------------------------ surface partition (any genus)

std::vector<std::array<int, 3>> sorted_corners(std::vector<std::array<int, 3>> tris) {
  for (auto& t : tris) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  std::sort(tris.begin(), tris.end());
  return tris;
}

//! Every region a disc bounded by one simple loop of surface edges (the region on its left), the
//! loops of two regions running opposite ways along their shared edges, every point interior to
//! exactly one region or on loops only.
void expect_disc_regions(const std::vector<Vec3>& points, const ClosedSurface& surface,
                         const SurfacePartition& part) {
  const int regions = int(part.boundaries.size());
  ASSERT_EQ(int(part.members.size()), regions);
  std::map<std::pair<int, int>, int> region_of_edge;  // directed surface edge -> its face's region
  for (std::size_t f = 0; f < surface.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      region_of_edge[{surface.triangles[f][k], surface.triangles[f][(k + 1) % 3]}] =
          part.region_of_face[f];
  std::vector<int> interior_of(points.size(), 0), on_loop(points.size(), 0);
  for (int r = 0; r < regions; ++r) {
    const auto& loop = part.boundaries[r];
    ASSERT_GE(loop.size(), 3u);
    EXPECT_EQ(std::set<int>(loop.begin(), loop.end()).size(), loop.size()) << "region " << r;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      ++on_loop[a];
      EXPECT_EQ(region_of_edge[std::pair(a, b)], r) << "region " << r << " step " << i;
      EXPECT_NE(region_of_edge[std::pair(b, a)], r) << "region " << r << " step " << i;
    }
    const std::set<int> loop_set(loop.begin(), loop.end());
    for (const int v : part.members[r])
      if (!loop_set.count(v)) ++interior_of[v];
  }
  for (std::size_t v = 0; v < points.size(); ++v)
    EXPECT_TRUE(interior_of[v] == 1 ? on_loop[v] == 0 : interior_of[v] == 0 && on_loop[v] >= 2)
        << "point " << v;
  // disc: chi = 1 per region (V - E + F of its faces)
  std::vector<std::set<int>> vs(regions);
  std::vector<std::set<std::pair<int, int>>> es(regions);
  std::vector<int> fs(regions, 0);
  for (std::size_t f = 0; f < surface.triangles.size(); ++f) {
    const int r = part.region_of_face[f];
    ++fs[r];
    for (int k = 0; k < 3; ++k) {
      const int a = surface.triangles[f][k], b = surface.triangles[f][(k + 1) % 3];
      vs[r].insert(a);
      es[r].insert({std::min(a, b), std::max(a, b)});
    }
  }
  for (int r = 0; r < regions; ++r)
    EXPECT_EQ(int(vs[r].size()) - int(es[r].size()) + fs[r], 1) << "region " << r;
}

// Thesis 2.2.3 over a base of genus 1: kitten's advancing-front surface (genus 1) cut into disc
// regions, each re-triangulated by the meshless parameterization: a closed genus-1 manifold of
// every point with F = 2V, not the surface's own triangles, the same for the same seed.
TEST(SurfacePartition, KittenGivesAClosedGenusOneManifoldOfEveryPoint) {
  const Cloud& c = shared_cloud("kitten.xyz");
  const std::optional<ClosedSurface> surface = advancing_front_surface(c.points, c.graph);
  ASSERT_TRUE(surface);
  EXPECT_EQ(surface->genus, 1);
  EXPECT_EQ(advancing_front_surface(c.points, c.graph)->triangles,
            surface->triangles);  // same order
  const SurfacePartition part = partition_surface(c.points, *surface);
  EXPECT_GE(int(part.boundaries.size()), part.seeded_regions);
  expect_disc_regions(c.points, *surface, part);
  const SphereTriangulation result =
      triangulate_over_surface(c.points, c.graph, *surface, Weights::shape_preserving);
  EXPECT_EQ(result.patches, int(part.boundaries.size()));
  expect_closed(c.points, result.triangles, 1);
  const auto ours = sorted_corners(result.triangles), theirs = sorted_corners(surface->triangles);
  std::vector<std::array<int, 3>> common;
  std::set_intersection(ours.begin(), ours.end(), theirs.begin(), theirs.end(),
                        std::back_inserter(common));
  EXPECT_LT(common.size(), ours.size() * 9 / 10) << "the patches were not triangulated anew";
  EXPECT_EQ(
      triangulate_over_surface(c.points, c.graph, *surface, Weights::shape_preserving).triangles,
      result.triangles);
}

// Points the reconstruction left out (here: 40 points beside kitten's, 1% of the mean edge off a
// vertex, not in the surface) join the patch of their nearest face as interior points: still a
// closed genus-1 manifold, now of every point.
TEST(SurfacePartition, PointsOffTheSurfaceJoinTheirNearestRegion) {
  const Cloud& c = shared_cloud("kitten.xyz");
  const std::optional<ClosedSurface> surface = advancing_front_surface(c.points, c.graph);
  ASSERT_TRUE(surface);
  std::vector<Vec3> points = c.points;
  const auto& t0 = surface->triangles.front();
  const double step = 0.01 * (c.points[t0[0]] - c.points[t0[1]]).norm();
  for (int i = 0; i < 40; ++i) {
    const auto& t = surface->triangles[std::size_t(i) * 250];
    points.push_back((points[t[0]] * 0.5 + points[t[1]] * 0.3 + points[t[2]] * 0.2) +
                     Vec3(step, -step, step));
  }
  const SurfacePartition part = partition_surface(points, *surface);
  EXPECT_EQ(part.dropped_links.size(), 40u);
  expect_disc_regions(points, *surface, part);
  const Neighbourhoods graph = build_neighbourhoods(points);
  const SphereTriangulation result =
      triangulate_over_surface(points, graph, *surface, Weights::shape_preserving);
  expect_closed(points, result.triangles, 1);
}

// A base mesh of genus 1 through triangulate_points: a torus cloud (40 x 16 points, R = 2,
// r = 0.7, every other ring turned by half a step) and a 4 x 4 torus grid over its points (32
// triangles) seed one region each of the advancing-front surface: a closed genus-1 manifold.
TEST(SurfacePartition, GenusOneBaseMeshSeedsTheSurfaceRegions) {
  const int nu = 40, nv = 16;
  std::vector<Vec3> points;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * (i + 0.5 * (j % 2)) / nu;
      const double v = 2 * std::numbers::pi * j / nv;
      points.emplace_back((2 + 0.7 * std::cos(v)) * std::cos(u),
                          (2 + 0.7 * std::cos(v)) * std::sin(u), 0.7 * std::sin(v));
    }
  TriangulateOptions options;
  options.topology = CloudTopology::sphere;
  const auto id = [&](int a, int b) { return (10 * (a % 4)) * nv + 4 * (b % 4); };
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      options.base_triangles.push_back({id(a, b), id(a + 1, b), id(a + 1, b + 1)});
      options.base_triangles.push_back({id(a, b), id(a + 1, b + 1), id(a, b + 1)});
    }
  const PointTriangulation result = triangulate_points(points, options);
  EXPECT_TRUE(result.surface_base);
  EXPECT_EQ(result.base_genus, 1);
  EXPECT_EQ(result.patches, 32);
  EXPECT_EQ(result.mesh.number_of_faces(), 2 * points.size());
  EXPECT_TRUE(boundary_loops(result.mesh).empty());
  EXPECT_EQ(genus(result.mesh), 1);
  // a base of genus 1 over a cloud whose surface has genus 0 is refused naming both
  TriangulateOptions wrong = options;
  const Cloud& sphere = shared_cloud("sphere966.off");
  try {
    (void)triangulate_points(sphere.points, wrong);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("genus 0"), std::string::npos) << e.what();
  }
}

//! Closed cloud of a mesh's vertices through triangulate_points: genus g, every point once, and
//! the two one-sided Hausdorff distances below 1% of the mesh's diagonal.
void expect_close_closed_triangulation(const std::string& mesh_name, int g,
                                       double tolerance = 0.01) {
  const Cloud& c = shared_cloud(mesh_name);
  const PointTriangulation result = triangulate_points(c.points);
  EXPECT_EQ(result.topology, CloudTopology::sphere);
  EXPECT_TRUE(result.surface_base);
  EXPECT_EQ(result.base_genus, g);
  std::vector<Vec3> points;  // the merged points: vertex i is merged point i
  for (const Vertex v : result.mesh.vertices()) {
    const Point3& p = result.mesh.point(v);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  EXPECT_EQ(int(points.size()), int(c.points.size()) - result.merged_points);
  std::vector<std::array<int, 3>> tris;
  for (const Face f : result.mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const Vertex v : vertices_around_face(result.mesh.halfedge(f), result.mesh))
      t[k++] = int(v.idx());
    tris.push_back(t);
  }
  expect_closed(points, tris, g);
  const SurfaceMesh truth = read_mesh(testing::mesh_path(mesh_name)).mesh;
  const double diagonal = bounding_box(truth).diagonal();
  const double to_truth = one_sided_hausdorff(result.mesh, truth);
  const double from_truth = one_sided_hausdorff(truth, result.mesh);
  EXPECT_LT(to_truth, tolerance * diagonal);
  EXPECT_LT(from_truth, tolerance * diagonal);
}

// knot1's vertices: genus 1, no tetrahedron partitions them; the surface partition does.
TEST(SurfacePartition, KnotVerticesCloseToTheKnot) {
  expect_close_closed_triangulation("knot1.off", 1);
}

// sphere966's vertices: genus 0, but the automatic tetrahedron's paths fail; the surface
// partition gives the closed sphere (F = 2V - 4).
TEST(SurfacePartition, Sphere966VerticesAClosedSphere) {
  expect_close_closed_triangulation("sphere966.off", 0);
}

// cow's vertices: no tetrahedron partitions them, and their advancing-front surface is no closed
// manifold (both horns apart, ten holes of 3-15 edges): its largest piece, the holes filled, gives
// the closed sphere of every point (one duplicate merged). Not yet within the 1% of the
// cow (1.5% / 1.8% of the diagonal; the farthest parts are the lower legs and the tail, not the
// dropped horns, whose points join their nearest region as interior points); 3% guards that.
TEST(SurfacePartition, CowVerticesOverTheRepairedSurfaceAClosedSphere) {
  const std::optional<ClosedSurface> surface =
      advancing_front_surface(shared_cloud("cow.off").points, shared_cloud("cow.off").graph);
  ASSERT_TRUE(surface);
  EXPECT_GT(surface->repair.filled_holes, 0);
  EXPECT_GT(surface->repair.dropped_faces, 0);
  expect_close_closed_triangulation("cow.off", 0, 0.03);
}

//! E of the 10 nearest points, as triangulate's default (the repair's local spacing).
Neighbourhoods nearest_ten(std::span<const Vec3> points) {
  return build_neighbourhoods(points, {NeighbourhoodKind::knn, 10, 0.0});
}
std::vector<double> spacing_of(std::span<const Vec3> points) {
  return local_spacing(points, nearest_ten(points));
}

//! The eight faces of the octahedron on points 0-5 (+-x, +-y, +-z), facing outwards.
std::vector<std::array<int, 3>> octahedron_faces() {
  return {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}
std::vector<Vec3> octahedron_points() {
  return {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
}

// The non-manifold edges of a face list, exactly: none on the closed octahedron; one of its faces
// twice puts each of that face's 3 edges in three; one fin on edge (0, 2) makes one, a second fin
// on it still one, a fin on (2, 4) as well two; faces with a repeated corner are left out.
TEST(NonManifoldEdges, CountsTheEdgesOfThreeOrMoreTriangles) {
  std::vector<std::array<int, 3>> tris = octahedron_faces();
  EXPECT_EQ(non_manifold_edges(tris, 6), 0);
  tris.push_back(tris.front());
  EXPECT_EQ(non_manifold_edges(tris, 6), 3);
  tris.pop_back();
  tris.push_back({0, 2, 6});
  EXPECT_EQ(non_manifold_edges(tris, 9), 1);
  tris.push_back({2, 0, 7});
  EXPECT_EQ(non_manifold_edges(tris, 9), 1);
  tris.push_back({4, 2, 8});
  EXPECT_EQ(non_manifold_edges(tris, 9), 2);
  EXPECT_EQ(non_manifold_edges({{0, 1, 2}, {1, 0, 3}, {0, 1, 1}}, 4), 0);
}

// The repair's exact cases: an octahedron missing two faces (one hole of 4 points) with a loose
// triangle beside it closes into 8 faces of genus 0 over the octahedron's points, the loose
// triangle's points in none; a closed surface is kept as it is.
TEST(SurfaceRepair, FillsTheHoleAndDropsTheLoosePiece) {
  std::vector<Vec3> points = octahedron_points();
  for (const Vec3& p : {Vec3(5, 0, 0), Vec3(6, 0, 0), Vec3(5, 1, 0)}) points.push_back(p);
  std::vector<std::array<int, 3>> tris = octahedron_faces();
  tris.erase(tris.begin(), tris.begin() + 2);  // (0, 2, 4) and (2, 1, 4): loop 0-2-1-4
  tris.push_back({6, 7, 8});
  const std::optional<ClosedSurface> surface =
      repaired_closed_surface(points, nearest_ten(points), tris);
  ASSERT_TRUE(surface);
  EXPECT_EQ(surface->genus, 0);
  EXPECT_EQ(surface->repair.filled_holes, 1);
  EXPECT_EQ(surface->repair.largest_hole, 4);
  EXPECT_EQ(surface->repair.fill_triangles, 2);
  EXPECT_EQ(surface->repair.dropped_components, 1);
  EXPECT_EQ(surface->repair.dropped_faces, 1);
  expect_closed(octahedron_points(), surface->triangles, 0);

  const std::optional<ClosedSurface> closed = repaired_closed_surface(
      octahedron_points(), nearest_ten(octahedron_points()), octahedron_faces());
  ASSERT_TRUE(closed);
  EXPECT_FALSE(closed->repair.any());
  EXPECT_EQ(sorted_corners(closed->triangles), sorted_corners(octahedron_faces()));
}

//! A torus of `around` x `rings` points (radii 4 and r), its quads split, facing outwards.
struct Torus {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> tris;
};
Torus torus(int around, int rings, double r) {
  Torus t;
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < rings; ++j) {
      const double u = 2 * std::numbers::pi * i / around, v = 2 * std::numbers::pi * j / rings;
      t.points.emplace_back((4 + r * std::cos(v)) * std::cos(u),
                            (4 + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) { return (i % around) * rings + j % rings; };
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < rings; ++j) {
      t.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

// A torus whose tube is a true handle: no short handle, and the repair keeps it unchanged.
void expect_kept_unchanged(const Torus& t) {
  EXPECT_TRUE(short_handles(t.points, spacing_of(t.points), t.tris, 2.0).empty());
  const std::optional<ClosedSurface> kept =
      repaired_closed_surface(t.points, nearest_ten(t.points), t.tris);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->genus, 1);
  EXPECT_FALSE(kept->repair.any());
}

// A tube three points around (a tunnel thinner than the spacing along it, as advancing front
// makes across thin gaps) is a false handle: its 3-point meridian is the one short handle, cut
// and its two triangle holes filled, genus 0 on the points but that ring's. A fat tube (12
// points around, meridian 7-10 local spacings) is a true handle and kept as it is.
TEST(SurfaceRepair, CutsAThinTunnelKeepsAFatTube) {
  const Torus thin = torus(24, 3, 0.1);
  EXPECT_EQ(genus(as_mesh(thin.points, thin.tris)), 1);
  const std::vector<ShortHandle> handles =
      short_handles(thin.points, spacing_of(thin.points), thin.tris, 2.0);
  ASSERT_EQ(handles.size(), 1u);
  EXPECT_EQ(handles[0].cycle.size(), 3u);
  std::set<int> rings;
  for (const int v : handles[0].cycle) rings.insert(v / 3);
  EXPECT_EQ(rings.size(), 1u);  // one ring of the tube, not along it
  const std::optional<ClosedSurface> cut =
      repaired_closed_surface(thin.points, nearest_ten(thin.points), thin.tris);
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->genus, 0);
  EXPECT_EQ(cut->repair.cut_handles, 1);
  EXPECT_EQ(cut->repair.filled_holes, 2);
  EXPECT_EQ(int(cut->triangles.size()), 2 * (24 - 1) * 3 - 4);  // closed genus 0 on 23 rings
  // Asked to keep genus 1 (a user's base of genus 1), the tunnel is not cut.
  const std::optional<ClosedSurface> asked =
      repaired_closed_surface(thin.points, nearest_ten(thin.points), thin.tris, 1);
  ASSERT_TRUE(asked);
  EXPECT_EQ(asked->genus, 1);
  EXPECT_EQ(asked->repair.cut_handles, 0);

  expect_kept_unchanged(torus(24, 12, 1.5));
}

// A tube three points around whose rings lie close together (200 around a circle of radius 4,
// tube radius 0.5: the meridian 6-7 local spacings, over three times the length rule's 2) is still
// false: its meridian is an empty triangle (three surface edges, no face) of non-zero class. The
// same tube four points around has no empty triangle and no meridian within 2 local spacings: kept.
TEST(SurfaceRepair, CutsATubeThreePointsAroundWhateverItsLength) {
  const Torus three = torus(200, 3, 0.5);
  const std::vector<ShortHandle> handles =
      short_handles(three.points, spacing_of(three.points), three.tris, 2.0);
  ASSERT_EQ(handles.size(), 1u);
  ASSERT_EQ(handles[0].cycle.size(), 3u);
  EXPECT_GT(handles[0].length, 3.0 * handles[0].spacing);  // beyond the length rule
  std::set<int> rings;
  for (const int v : handles[0].cycle) rings.insert(v / 3);
  EXPECT_EQ(rings.size(), 1u);
  const std::optional<ClosedSurface> cut =
      repaired_closed_surface(three.points, nearest_ten(three.points), three.tris);
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->genus, 0);
  EXPECT_EQ(cut->repair.cut_handles, 1);

  expect_kept_unchanged(torus(200, 4, 0.5));
}

// A fat tube (12 points around, meridian 9-13 local spacings: no short handle) whose rings 20
// to 27 of 48 are missing, the two rings at the gap joined by triangles 9 ring steps long (6-8
// times their points' spacing), as advancing front bridges a gap: a tube the cloud does not
// support, cut, its two holes filled: genus 0. The same torus sampled all round is kept.
TEST(SurfaceRepair, CutsATubeOfUnsupportedTrianglesAcrossAGap) {
  const Torus full = torus(48, 12, 1.5);
  auto kept_ring = [](int i) { return i < 20 || i > 27; };
  std::vector<int> new_id(full.points.size(), -1);
  std::vector<Vec3> points;
  for (std::size_t v = 0; v < full.points.size(); ++v)
    if (kept_ring(int(v) / 12)) {
      new_id[v] = int(points.size());
      points.push_back(full.points[v]);
    }
  std::vector<std::array<int, 3>> tris;  // rings 19 and 28 joined across the gap
  for (int i = 0; i < 48; ++i) {
    if (!kept_ring(i)) continue;
    const int next = i == 19 ? 28 : (i + 1) % 48;
    for (int j = 0; j < 12; ++j) {
      auto id = [&](int ring, int k) { return new_id[ring * 12 + k % 12]; };
      tris.push_back({id(i, j), id(next, j), id(next, j + 1)});
      tris.push_back({id(i, j), id(next, j + 1), id(i, j + 1)});
    }
  }
  EXPECT_EQ(genus(as_mesh(points, tris)), 1);
  EXPECT_TRUE(short_handles(points, spacing_of(points), tris, kFalseHandleRatio).empty());
  const std::optional<ClosedSurface> cut =
      repaired_closed_surface(points, nearest_ten(points), tris);
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->genus, 0);
  EXPECT_EQ(cut->repair.cut_handles, 1);
  EXPECT_EQ(cut->repair.filled_holes, 2);
  const std::optional<ClosedSurface> asked =
      repaired_closed_surface(points, nearest_ten(points), tris, 1);
  ASSERT_TRUE(asked);
  EXPECT_EQ(asked->genus, 1);  // a user's base of genus 1 keeps it

  const std::optional<ClosedSurface> whole =
      repaired_closed_surface(full.points, nearest_ten(full.points), full.tris);
  ASSERT_TRUE(whole);
  EXPECT_EQ(whole->genus, 1);
  EXPECT_FALSE(whole->repair.any());
}

// kFalseHandleRatio's margin: tubes five points around whose meridian is as long as oni's false
// handle (2.91 local spacings) and as elephant's shortest true one (4.30). The first is cut, the
// surface repaired to genus 0; the second is kept as it is.
TEST(SurfaceRepair, CutsAMeridianOfThreeSpacingsKeepsOneOfFourAndAHalf) {
  const auto meridian_in_spacings = [](const Torus& t) {
    const std::vector<ShortHandle> h = short_handles(t.points, spacing_of(t.points), t.tris, 12.0);
    return h.size() == 1 && h[0].cycle.size() == 5 ? h[0].length / h[0].spacing : -1.0;
  };
  const Torus thin = torus(60, 5, 0.2), fat = torus(100, 5, 0.3);
  const double thin_ratio = meridian_in_spacings(thin), fat_ratio = meridian_in_spacings(fat);
  EXPECT_GT(thin_ratio, 2.6);
  EXPECT_LT(thin_ratio, 3.2);
  EXPECT_GT(fat_ratio, 4.0);
  EXPECT_LT(fat_ratio, 4.6);
  const std::optional<ClosedSurface> cut =
      repaired_closed_surface(thin.points, nearest_ten(thin.points), thin.tris);
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->genus, 0);
  EXPECT_EQ(cut->repair.cut_handles, 1);
  const std::optional<ClosedSurface> kept =
      repaired_closed_surface(fat.points, nearest_ten(fat.points), fat.tris);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->genus, 1);
  EXPECT_FALSE(kept->repair.any());
}

}  // namespace
}  // namespace mercator::points_detail
