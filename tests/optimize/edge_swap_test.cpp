// Edge-swap optimization (thesis 2.3.2): the functional never increases, the result is a local
// minimum checked by flipping every edge with CGAL, the mesh stays manifold with its boundary,
// the convex hull beats every optimized scramble on convex data, and Fig. 2.19's trap.
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/optimize/edge_swap.hpp>

#include "optimize/detail/halfedge_arrays.hpp"
#include "optimize/optimize_test_util.hpp"

#include <CGAL/boost/graph/helpers.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <numbers>
#include <random>
#include <set>

namespace mercator::testing {
namespace {

constexpr SmoothnessFunctional kAll[] = {SmoothnessFunctional::mean_curvature_l2,
                                         SmoothnessFunctional::mean_curvature_l1,
                                         SmoothnessFunctional::gauss_curvature_l1};

std::array<double, 3> as_array(const Vec3& p) {
  return {p.x(), p.y(), p.z()};
}
std::array<double, 3> as_array(const Point3& p) {
  return {p.x(), p.y(), p.z()};
}

// The faces of m as vertex triples, each rotated to start at its smallest vertex, sorted.
std::vector<std::array<int, 3>> faces_of(const SurfaceMesh& m) {
  std::vector<std::array<int, 3>> faces;
  for (Face f : m.faces()) {
    EXPECT_EQ(m.degree(f), 3u);
    std::array<int, 3> t{};
    int k = 0;
    for (Vertex v : CGAL::vertices_around_face(m.halfedge(f), m))
      if (k < 3) t[k++] = static_cast<int>(v);
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    faces.push_back(t);
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

// The parallel rounds: the same swaps (so the same triangles and the same functional, bit for
// bit) on 1, 2 and 4 threads. The scrambled icosphere's candidates are evaluated in parallel
// chunks (for_each_chunk's grain is 4096); the functional after equals the independent CGAL
// recomputation.
TEST(EdgeSwap, SameSwapsOnAnyNumberOfThreads) {
  SurfaceMesh start = icosphere(5, 1.0);
  scramble(start, 12000, 9);
  for (SmoothnessFunctional f : kAll) {
    std::vector<std::array<int, 3>> first_faces;
    EdgeSwapResult first;
    for (int threads : {1, 2, 4}) {
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      SurfaceMesh m = start;
      const EdgeSwapResult r = optimize_edge_swaps(m, {.functional = f});
      EXPECT_LT(r.functional_after, r.functional_before);
      EXPECT_NEAR(r.functional_after, smoothness_functional(m, f), 1e-9 * r.functional_after);
      if (threads == 1) {
        EXPECT_GT(r.swaps, 5000u) << to_string(f);
        first = r, first_faces = faces_of(m);
        continue;
      }
      EXPECT_EQ(r.swaps, first.swaps) << to_string(f) << " " << threads;
      EXPECT_EQ(r.evaluations, first.evaluations) << to_string(f) << " " << threads;
      EXPECT_EQ(r.functional_after, first.functional_after) << to_string(f) << " " << threads;
      EXPECT_TRUE(faces_of(m) == first_faces) << to_string(f) << " " << threads;
    }
  }
}

// The write-back flips a round's swaps on the SurfaceMesh in parallel once a round has 4096 of
// them: the scrambled level-7 icosphere's first rounds have more. The mesh after is a valid
// halfedge structure with the same faces on 1 and 2 threads.
TEST(EdgeSwap, ParallelWriteBackGivesTheSameValidMesh) {
  SurfaceMesh start = icosphere(7, 1.0);
  scramble(start, 40000, 4);
  std::vector<std::array<int, 3>> first_faces;
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    SurfaceMesh m = start;
    const EdgeSwapResult r =
        optimize_edge_swaps(m, {.functional = SmoothnessFunctional::mean_curvature_l1});
    EXPECT_GT(r.swaps, 20000u);
    EXPECT_TRUE(CGAL::is_valid_polygon_mesh(m));
    EXPECT_NEAR(r.functional_after,
                smoothness_functional(m, SmoothnessFunctional::mean_curvature_l1),
                1e-9 * r.functional_after);
    if (threads == 1)
      first_faces = faces_of(m);
    else
      EXPECT_TRUE(faces_of(m) == first_faces);
  }
}

// The swaps' Z-ordered arrays describe the mesh they came from: opposite halfedges pair up and
// run backwards, each edge id names one mesh edge (mesh_edge a permutation) with the same two
// end points, and the triangles are the mesh's faces as point triples (vertices renumbered).
TEST(SpatialHalfedges, DescribeTheMeshTheyCameFrom) {
  SurfaceMesh mesh = shared_mesh("mesh_with_border.off");
  scramble(mesh, 400, 3);
  const optimize_detail::SpatialHalfedges s = optimize_detail::spatial_halfedges_from_mesh(mesh);
  const optimize_detail::HalfedgeArrays& a = s.arrays;
  ASSERT_EQ(a.num_faces(), static_cast<int>(mesh.number_of_faces()));
  ASSERT_EQ(a.num_edges(), static_cast<int>(mesh.number_of_edges()));
  ASSERT_EQ(a.num_vertices, static_cast<int>(mesh.number_of_vertices()));
  using optimize_detail::next_half;
  for (int h = 0; h < 3 * a.num_faces(); ++h) {
    const int e = a.edge_of[h];
    EXPECT_TRUE(a.edge_half[e] == h || a.edge_half[e] == a.opp[h]) << h;
    if (a.opp[h] < 0) continue;
    EXPECT_EQ(a.opp[a.opp[h]], h);
    EXPECT_EQ(a.edge_of[a.opp[h]], e);
    EXPECT_EQ(a.tri[a.opp[h]], a.tri[next_half(h)]);
    EXPECT_EQ(a.tri[next_half(a.opp[h])], a.tri[h]);
  }
  std::vector<int> seen(mesh.number_of_edges(), 0);
  for (int e = 0; e < a.num_edges(); ++e) {
    const int me = s.mesh_edge[e];
    ASSERT_TRUE(me >= 0 && me < static_cast<int>(seen.size()));
    ++seen[me];
    const Edge edge(static_cast<SurfaceMesh::size_type>(me));
    const std::set<std::array<double, 3>> ends{as_array(mesh.point(mesh.vertex(edge, 0))),
                                               as_array(mesh.point(mesh.vertex(edge, 1)))};
    const int h = a.edge_half[e];
    ASSERT_GE(h, 0);
    const std::set<std::array<double, 3>> ours{as_array(a.point(a.tri[h])),
                                               as_array(a.point(a.tri[next_half(h)]))};
    EXPECT_EQ(ends, ours) << e;
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int n) { return n == 1; }));
  std::multiset<std::set<std::array<double, 3>>> faces, ours;
  for (Face f : mesh.faces()) {
    std::set<std::array<double, 3>> t;
    for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      t.insert(as_array(mesh.point(v)));
    faces.insert(t);
  }
  for (int f = 0; f < a.num_faces(); ++f)
    ours.insert({as_array(a.point(a.tri[3 * f])), as_array(a.point(a.tri[3 * f + 1])),
                 as_array(a.point(a.tri[3 * f + 2]))});
  EXPECT_EQ(faces, ours);
}

TEST(DihedralSides, LowerBoundNeverExceedsTheAngle) {
  // The F2 swap values refuse a swap on these bounds: they must hold for every angle in [0, pi],
  // and angle() must be dihedral_angle's value.
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  double closest = 1.0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 n1 = Vec3(g(rng), g(rng), g(rng)).normalized();
    Vec3 n2 = Vec3(g(rng), g(rng), g(rng)).normalized();
    if (i % 4 == 1) n2 = (n1 + 1e-3 * n2).normalized();   // nearly flat
    if (i % 4 == 2) n2 = (-n1 + 1e-3 * n2).normalized();  // nearly folded back
    const optimize_detail::DihedralSides s = optimize_detail::dihedral_sides(n1, n2);
    const double angle = optimize_detail::dihedral_angle(n1, n2);
    EXPECT_EQ(s.angle(), angle);
    EXPECT_LE(s.lower_bound(), angle + 1e-15) << n1.transpose() << " / " << n2.transpose();
    closest = std::min(closest, (angle - s.lower_bound()) / std::max(angle, 1e-300));
  }
  EXPECT_LT(closest, 1e-6);  // tight for small angles
  const optimize_detail::DihedralSides flat = optimize_detail::dihedral_sides(Vec3::UnitZ(),
                                                                              Vec3::UnitZ()),
                                       folded = optimize_detail::dihedral_sides(Vec3::UnitZ(),
                                                                                -Vec3::UnitZ()),
                                       right = optimize_detail::dihedral_sides(Vec3::UnitZ(),
                                                                               Vec3::UnitX());
  EXPECT_EQ(flat.lower_bound(), 0.0);
  EXPECT_DOUBLE_EQ(folded.lower_bound(), std::numbers::pi);
  EXPECT_DOUBLE_EQ(right.lower_bound(), 1.0);
}

TEST(EdgeSwap, FunctionalNamesRoundTrip) {
  for (SmoothnessFunctional f : kAll) EXPECT_EQ(functional_from_string(to_string(f)), f);
  EXPECT_EQ(to_string(SmoothnessFunctional::mean_curvature_l1), "F2");
  EXPECT_THROW((void)functional_from_string("F4"), InputError);
}

TEST(EdgeSwap, FunctionalIsTheSumOfFormula21) {
  // F2 = Σ |H̄| = 1/2 Σ_e ||e|| |β|: a hinge of two triangles folded by 90 degrees.
  SurfaceMesh m;
  const Vertex a = m.add_vertex(Point3(0, 0, 0)), b = m.add_vertex(Point3(2, 0, 0));
  const Vertex c = m.add_vertex(Point3(1, 1, 0)), d = m.add_vertex(Point3(1, 0, 1));
  m.add_face(a, b, c);
  m.add_face(b, a, d);
  EXPECT_NEAR(smoothness_functional(m, SmoothnessFunctional::mean_curvature_l1),
              0.5 * 2.0 * std::numbers::pi / 2, 1e-14);
}

//! Boundary loops as vertex id sequences.
std::vector<std::vector<int>> loops_of(const SurfaceMesh& m) {
  std::vector<std::vector<int>> out;
  for (const BoundaryLoop& l : boundary_loops(m)) {
    std::vector<int> ids;
    for (Vertex v : l.vertices) ids.push_back(static_cast<int>(v.idx()));
    out.push_back(ids);
  }
  return out;
}

void expect_valid_optimization(SurfaceMesh mesh, SmoothnessFunctional f, const std::string& what) {
  const SurfaceMesh before = mesh;
  const auto loops = loops_of(mesh);
  const EdgeSwapResult r = optimize_edge_swaps(mesh, {.functional = f});
  EXPECT_NEAR(r.functional_before, smoothness_functional(before, f), 1e-9 * r.functional_before);
  // The written-back mesh has exactly the functional the flat arrays ended with.
  const double after = smoothness_functional(mesh, f);
  EXPECT_NEAR(r.functional_after, after, 1e-9 * r.functional_before) << what;
  EXPECT_LE(after, r.functional_before) << what;
  if (r.swaps > 0) {
    EXPECT_LT(after, r.functional_before) << what;
  }
  EXPECT_GE(r.evaluations, mesh.number_of_edges());
  EXPECT_TRUE(mesh.is_valid(false)) << what;
  EXPECT_EQ(vertex_pairs(mesh).size(), mesh.number_of_edges()) << what << ": repeated edge";
  EXPECT_EQ(mesh.number_of_faces(), before.number_of_faces());
  EXPECT_EQ(euler_characteristic(mesh), euler_characteristic(before));
  EXPECT_EQ(loops_of(mesh), loops) << what << ": boundary changed";
  for (Vertex v : mesh.vertices()) EXPECT_EQ(mesh.point(v), before.point(v));
  for (Face fc : mesh.faces()) {
    std::set<Vertex> corners;
    for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(fc), mesh)) corners.insert(v);
    EXPECT_EQ(corners.size(), 3u);
  }
}

TEST(EdgeSwap, NeverIncreasesAndKeepsAManifoldWithItsBoundary) {
  for (SmoothnessFunctional f : kAll) {
    for (const char* name : {"nefertiti.off", "three_peaks.off", "hand.off", "pig.off"})
      expect_valid_optimization(shared_mesh(name), f, std::string(name) + " " + to_string(f));
    SurfaceMesh scrambled = shared_mesh("mesh_with_border.off");
    scramble(scrambled, 400, 11);
    expect_valid_optimization(scrambled, f, "scrambled mesh_with_border " + to_string(f));
  }
}

TEST(EdgeSwap, EndsInALocalMinimumThatEveryCgalFlipConfirms) {
  // Independent: flip each flippable edge with CGAL and recompute the functional from scratch.
  for (SmoothnessFunctional f : kAll) {
    for (const char* name : {"nefertiti.off", "eight.off"}) {  // a disc, a closed genus-2 mesh
      SurfaceMesh m = shared_mesh(name);
      scramble(m, 200, 3);
      const EdgeSwapResult r = optimize_edge_swaps(m, {.functional = f});
      EXPECT_GT(r.swaps, 0u);
      const double at = smoothness_functional(m, f);
      int checked = 0;
      for (Edge e : m.edges()) {
        if (!flippable(m, e)) continue;
        SurfaceMesh copy = m;
        CGAL::Euler::flip_edge(copy.halfedge(e), copy);
        EXPECT_GE(smoothness_functional(copy, f), at - 1e-9 * at)
            << name << " " << to_string(f) << " edge " << e;
        ++checked;
      }
      EXPECT_GT(checked, 300) << name;
    }
  }
}

TEST(EdgeSwap, MaxSwapsStopsEarlyWithAWarning) {
  SurfaceMesh m = shared_mesh("nefertiti.off");
  scramble(m, 200, 4);
  std::vector<double> progress;
  const EdgeSwapResult r = optimize_edge_swaps(
      m, {.max_swaps = 5, .progress = [&](double x) { progress.push_back(x); }});
  EXPECT_EQ(r.swaps, 5u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("max_swaps"), std::string::npos);
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
}

TEST(EdgeSwap, ConvexHullIsNoWorseThanAnyOptimizedScramble) {
  // Thesis 2.3.2: on convex data the convex triangulation was the global optimum of F2 and F3.
  for (unsigned seed : {1u, 2u, 3u}) {
    const SurfaceMesh hull = ellipsoid_hull(200, seed, 1.0, 1.5, 0.7);
    for (SmoothnessFunctional f :
         {SmoothnessFunctional::mean_curvature_l1, SmoothnessFunctional::gauss_curvature_l1}) {
      const double convex = smoothness_functional(hull, f);
      SurfaceMesh start = hull;
      scramble(start, 150 * static_cast<int>(seed), seed);
      const double scrambled = smoothness_functional(start, f);
      EXPECT_GT(scrambled, convex);
      const EdgeSwapResult r = optimize_edge_swaps(start, {.functional = f});
      EXPECT_GE(r.functional_after, convex - 1e-9 * convex) << to_string(f) << " seed " << seed;
      SurfaceMesh from_hull = hull;  // the hull itself is a local minimum
      EXPECT_EQ(optimize_edge_swaps(from_hull, {.functional = f}).swaps, 0u) << to_string(f);
    }
  }
}

//! Seven points on an ellipsoid (semi-axes 1, 1.497, 1.433) and a non-convex closed
//! triangulation of them, found by searching all triangulations reachable by flips from the hull.
//! The thesis gives Fig. 2.19 as a picture only; this is a configuration of the same kind.
SurfaceMesh figure_219_trap() {
  const double p[7][3] = {{-0.525232, -1.27343, 0.0379218}, {0.0369748, 0.868867, 1.16544},
                          {0.178621, 1.2133, -0.799365},    {0.724284, -0.961147, -0.360388},
                          {0.206774, 0.279155, -1.37591},   {-0.876451, 0.172511, -0.669723},
                          {0.486678, -0.267703, -1.22496}};
  const int f[10][3] = {{5, 0, 3}, {4, 5, 3}, {6, 2, 3}, {1, 2, 4}, {6, 0, 5},
                        {3, 0, 6}, {3, 1, 4}, {3, 2, 1}, {6, 4, 2}, {5, 4, 6}};
  SurfaceMesh m;
  for (const auto& q : p) m.add_vertex(Point3(q[0], q[1], q[2]));
  for (const auto& t : f) m.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2]));
  return m;
}

TEST(EdgeSwap, Figure219NonConvexTriangulationOfConvexDataIsALocalMinimum) {
  const SurfaceMesh trap = figure_219_trap();
  ASSERT_TRUE(trap.is_valid(false));
  ASSERT_EQ(trap.number_of_faces(), 10u);
  std::vector<Point3> points(trap.points().begin(), trap.points().end());
  SurfaceMesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  ASSERT_EQ(hull.number_of_vertices(), 7u);  // convex data: every point is a hull vertex
  for (SmoothnessFunctional f : kAll) {
    const double at = smoothness_functional(trap, f);
    // Second row of the figure: the convex triangulation is better ...
    EXPECT_LT(smoothness_functional(hull, f), at) << to_string(f);
    // ... but no single flip (CGAL, recomputed from scratch) lowers the functional,
    int flips = 0;
    for (Edge e : trap.edges()) {
      if (!flippable(trap, e)) continue;
      SurfaceMesh copy = trap;
      CGAL::Euler::flip_edge(copy.halfedge(e), copy);
      EXPECT_GT(smoothness_functional(copy, f), at) << to_string(f) << " edge " << e;
      ++flips;
    }
    EXPECT_GT(flips, 0);
    // ... so the greedy swaps are trapped there and do nothing.
    SurfaceMesh m = trap;
    const EdgeSwapResult r = optimize_edge_swaps(m, {.functional = f});
    EXPECT_EQ(r.swaps, 0u) << to_string(f);
    EXPECT_DOUBLE_EQ(r.functional_after, r.functional_before);
  }
}

TEST(EdgeSwap, RejectsMeshesItCannotSwap) {
  SurfaceMesh quad;
  std::vector<Vertex> v;
  for (int i = 0; i < 4; ++i) v.push_back(quad.add_vertex(Point3(i % 2, i / 2, 0)));
  quad.add_face(v[0], v[1], v[3], v[2]);
  EXPECT_THROW((void)optimize_edge_swaps(quad), InputError);
  SurfaceMesh garbage = shared_mesh("nefertiti.off");
  garbage.remove_face(*garbage.faces().begin());
  EXPECT_THROW((void)optimize_edge_swaps(garbage), InputError);
}

}  // namespace
}  // namespace mercator::testing
