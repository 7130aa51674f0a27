// remesh_subdivision (thesis 3.2): face counts |T0| 4^J, valence 6 off the base and the boundary,
// nested levels, every vertex on the input surface (checked with CGAL's AABB tree) and every
// boundary vertex on the input boundary, the input's topology for discs and through the atlas for
// closed, higher-genus and holed meshes, the thesis's histogram finding (Fig. 3.14 / 3.15), planar
// == spatial for a planar mesh mapped by projection, and the documented throws.
#include <mercator/atlas/atlas.hpp>
#include <mercator/error.hpp>
#include <mercator/remesh/quality.hpp>
#include <mercator/remesh/subdivision.hpp>
#include <mercator/remesh/subdivision_remesh.hpp>

#include "param/param_test_meshes.hpp"
#include "remesh/remesh_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

namespace mercator::testing {
namespace {

void expect_on_surface(const SurfaceMesh& input, const SurfaceMesh& remesh) {
  EXPECT_LE(max_distance_to_surface(input, vertex_points(remesh)), 1e-9 * diagonal(input));
}

void expect_boundary_on_input_boundary(const SurfaceMesh& input, const SurfaceMesh& remesh) {
  std::vector<Vec3> boundary;
  for (Vertex v : boundary_vertices(remesh))
    boundary.emplace_back(remesh.point(v).x(), remesh.point(v).y(), remesh.point(v).z());
  ASSERT_FALSE(boundary.empty());
  EXPECT_LE(max_distance_to_boundary(input, boundary), 1e-9 * diagonal(input));
}

void expect_same_topology(const SurfaceMesh& input, const SurfaceMesh& remesh) {
  EXPECT_TRUE(remesh.is_valid(false));
  EXPECT_EQ(connected_components(remesh), 1);
  EXPECT_EQ(genus(remesh), genus(input));
  EXPECT_EQ(boundary_loops(remesh).size(), boundary_loops(input).size());
}

// Faces |T0| 4^k per level; vertices born at a level >= 1 have valence 6 unless on the boundary.
void expect_subdivision_connectivity(const SubdivisionRemesh& r) {
  const std::size_t f0 = r.level_triangles[0].size() / 3;
  for (std::size_t k = 0; k < r.level_triangles.size(); ++k)
    EXPECT_EQ(r.level_triangles[k].size() / 3, f0 << (2 * k)) << "level " << k;
  EXPECT_EQ(r.mesh.number_of_faces(), f0 << (2 * (r.level_triangles.size() - 1)));
  int checked = 0;
  for (Vertex v : r.mesh.vertices()) {
    if (static_cast<int>(v.idx()) < r.level_vertices[0] || r.mesh.is_border(v)) continue;
    EXPECT_EQ(r.mesh.degree(v), 6u) << "vertex " << v.idx();
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// T^k is nested in T^k+1: every edge (a, b) of T^k is split by one new vertex m of T^k+1 with
// edges (a, m), (m, b); T^k has the first level_vertices[k] vertices of T^J at the same places.
void expect_nested_levels(const SubdivisionRemesh& r) {
  for (std::size_t k = 0; k + 1 < r.level_triangles.size(); ++k) {
    std::map<std::pair<int, int>, std::set<int>> fine;  // vertex -> neighbours in T^k+1
    std::map<int, std::set<int>> nbr;
    const auto& t1 = r.level_triangles[k + 1];
    for (std::size_t f = 0; f < t1.size(); f += 3)
      for (int e = 0; e < 3; ++e) {
        nbr[t1[f + e]].insert(t1[f + (e + 1) % 3]);
        nbr[t1[f + (e + 1) % 3]].insert(t1[f + e]);
      }
    const auto& t0 = r.level_triangles[k];
    for (std::size_t f = 0; f < t0.size(); f += 3)
      for (int e = 0; e < 3; ++e) {
        const int a = t0[f + e], b = t0[f + (e + 1) % 3];
        ASSERT_LT(a, r.level_vertices[k]);
        int mids = 0;
        for (int m : nbr[a])
          if (m >= r.level_vertices[k] && m < r.level_vertices[k + 1] && nbr[b].count(m)) ++mids;
        EXPECT_GE(mids, 1) << "level " << k << " edge " << a << "-" << b;
        EXPECT_EQ(nbr[a].count(b), 0u) << "the coarse edge survived the split";
      }
    const SurfaceMesh coarse = r.level_mesh(static_cast<int>(k));
    ASSERT_EQ(coarse.number_of_vertices(), static_cast<std::size_t>(r.level_vertices[k]));
    for (Vertex v : coarse.vertices()) EXPECT_EQ(coarse.point(v), r.mesh.point(v));
  }
}

TEST(RemeshSubdivision, HexagonOnNefertitiHasSubdivisionConnectivityOnTheSurface) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  SubdivisionRemeshOptions o;
  o.levels = 3;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  EXPECT_EQ(r.base, RemeshBase::hexagon);
  EXPECT_EQ(r.level_triangles[0].size(), 18u);  // Fig. 3.7 d: six triangles
  expect_subdivision_connectivity(r);
  expect_nested_levels(r);
  expect_same_topology(input, r.mesh);
  expect_on_surface(input, r.mesh);
  expect_boundary_on_input_boundary(input, r.mesh);
  EXPECT_EQ(r.uv.size(), r.mesh.number_of_vertices());
}

TEST(RemeshSubdivision, UniformWeightsPutEachInteriorVertexAtItsNeighboursBarycentre) {
  // (3.1) with lambda = 1 / |N_v| in the parameter domain.
  const SurfaceMesh input = load_mesh("nefertiti.off");
  SubdivisionRemeshOptions o;
  o.levels = 3;
  o.weights = RemeshWeights::uniform;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  for (Vertex v : r.mesh.vertices()) {
    if (r.mesh.is_border(v)) continue;
    Vec2 sum = Vec2::Zero();
    int n = 0;
    for (Vertex w : CGAL::vertices_around_target(r.mesh.halfedge(v), r.mesh)) {
      sum += r.uv[w.idx()];
      ++n;
    }
    EXPECT_LE((sum / n - r.uv[v.idx()]).norm(), 1e-9) << "vertex " << v.idx();
  }
}

// Arc-length position along the input's loop of the point of the loop nearest to p.
double arc_position(const BoundaryLoop& loop, const SurfaceMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity(), at = 0.0, run = 0.0;
  for (std::size_t i = 0; i < loop.vertices.size(); ++i) {
    const Point3& qa = m.point(loop.vertices[i]);
    const Point3& qb = m.point(loop.vertices[(i + 1) % loop.vertices.size()]);
    const Vec3 a(qa.x(), qa.y(), qa.z()), b(qb.x(), qb.y(), qb.z());
    const double len = (b - a).norm();
    const double s = std::clamp((p - a).dot(b - a) / std::max(len * len, 1e-300), 0.0, 1.0);
    const double d = (a + s * (b - a) - p).norm();
    if (d < best) {
      best = d;
      at = run + s * len;
    }
    run += len;
  }
  return at;
}

TEST(RemeshSubdivision, NewBoundaryVerticesAreHalfWayAlongTheBoundary) {
  // Spatial: the six hexagon vertices are evenly spaced along dT and every boundary edge is
  // halved J times along dT, so consecutive boundary vertices of T^J are L / (6 2^J) apart in arc
  // length of the input's boundary.
  const SurfaceMesh input = load_mesh("nefertiti.off");
  SubdivisionRemeshOptions o;
  o.levels = 2;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  const auto loops = boundary_loops(r.mesh);
  ASSERT_EQ(loops.size(), 1u);
  ASSERT_EQ(loops[0].vertices.size(), 24u);
  const BoundaryLoop in = boundary_loops(input)[0];
  for (std::size_t i = 0; i < 24; ++i) {
    const Point3& a = r.mesh.point(loops[0].vertices[i]);
    const Point3& b = r.mesh.point(loops[0].vertices[(i + 1) % 24]);
    double d = arc_position(in, input, Vec3(b.x(), b.y(), b.z())) -
               arc_position(in, input, Vec3(a.x(), a.y(), a.z()));
    if (d < 0.0) d += in.length;
    EXPECT_NEAR(d, in.length / 24.0, 1e-9 * in.length) << "edge " << i;
  }
}

TEST(RemeshSubdivision, DelaunayBaseOnEveryDiscMesh) {
  for (const char* name : {"lion-head.off", "mushroom.off", "three_peaks.off"}) {
    SCOPED_TRACE(name);
    const SurfaceMesh input = load_mesh(name);
    SubdivisionRemeshOptions o;
    o.levels = 2;
    o.boundary = BoundaryMap::square;
    const SubdivisionRemesh r = remesh_subdivision(input, o);
    EXPECT_EQ(r.base, RemeshBase::delaunay);
    int corners = 0;
    for (int v : r.base_input_vertex) corners += v >= 0;
    EXPECT_EQ(corners, o.corners);
    expect_subdivision_connectivity(r);
    expect_same_topology(input, r.mesh);
    expect_on_surface(input, r.mesh);
    expect_boundary_on_input_boundary(input, r.mesh);
  }
}

TEST(RemeshSubdivision, SingleTriangleBaseGivesFourToTheJFaces) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  SubdivisionRemeshOptions o;
  o.levels = 3;
  o.base = RemeshBase::triangle;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  EXPECT_EQ(r.mesh.number_of_faces(), 64u);
  expect_subdivision_connectivity(r);
  expect_on_surface(input, r.mesh);
}

TEST(RemeshSubdivision, AreaWeightsConvergeAndEvenOutTheTriangleSizes) {
  // The thesis's finding (Fig. 3.14 / 3.15): area weights give a narrower relative-size
  // histogram (log-size standard deviation), uniform weights a narrower shape histogram (mean E_2;
  // on nefertiti the standard deviation of E_2 is the smaller one with area weights).
  for (const char* name : {"nefertiti.off", "lion-head.off"}) {
    SCOPED_TRACE(name);
    const SurfaceMesh input = load_mesh(name);
    SubdivisionRemeshOptions o;
    o.levels = 4;
    o.curvature_adaptation = 0.0;  // the thesis's weights (3.2) as solved; the default adds
    o.snap = false;                // curvature and snapping
    o.weights = RemeshWeights::uniform;
    const SubdivisionRemesh uniform = remesh_subdivision(input, o);
    o.weights = RemeshWeights::area;
    const SubdivisionRemesh area = remesh_subdivision(input, o);
    EXPECT_TRUE(area.converged);
    EXPECT_GT(area.iterations, 1);
    const RemeshQuality qu = measure_remesh_quality(input, uniform.mesh);
    const RemeshQuality qa = measure_remesh_quality(input, area.mesh);
    EXPECT_LT(qa.relative_size_spread, qu.relative_size_spread);
    // The shape histogram starts at E_2 = 2 (equilateral); its width is the mean excess over 2.
    EXPECT_LT(qu.shape_mean, qa.shape_mean);
    expect_on_surface(input, area.mesh);
  }
}

// a_w of eq. 3.2 from the remesh itself: fan area of the lifted triangles, times 2 pi / angle
// sum at boundary vertices.
std::vector<double> lifted_fan_areas(const SurfaceMesh& m) {
  std::vector<double> area(m.number_of_vertices(), 0.0), angle(m.number_of_vertices(), 0.0);
  for (Face f : m.faces()) {
    std::vector<Vertex> c;
    for (Vertex v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(v);
    const double a = std::sqrt(CGAL::squared_area(m.point(c[0]), m.point(c[1]), m.point(c[2])));
    for (int k = 0; k < 3; ++k) {
      area[c[k].idx()] += a;
      const auto e1 = m.point(c[(k + 1) % 3]) - m.point(c[k]);
      const auto e2 = m.point(c[(k + 2) % 3]) - m.point(c[k]);
      angle[c[k].idx()] +=
          std::atan2(std::sqrt(CGAL::cross_product(e1, e2).squared_length()), e1 * e2);
    }
  }
  for (Vertex v : m.vertices())
    if (m.is_border(v)) area[v.idx()] *= 2.0 * std::numbers::pi / angle[v.idx()];
  return area;
}

TEST(RemeshSubdivision, AreaWeightsReachTheFixedPointOfEquation3_2OnTheFinestLevel) {
  // Lion-head J = 6: levels up to 5 by exact solves, level 6 (12k vertices) by sweeps. At the
  // result every interior vertex is (to the tolerance) the average of its neighbours' parameter
  // points weighted by their lifted fan areas, recomputed here from the output alone.
  const SurfaceMesh input = load_mesh("lion-head.off");
  SubdivisionRemeshOptions o;
  o.levels = 6;
  o.curvature_adaptation = 0.0;  // (3.2) itself
  o.snap = false;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  ASSERT_EQ(o.weights, RemeshWeights::area);  // the default
  EXPECT_TRUE(r.converged);
  const std::vector<double> a = lifted_fan_areas(r.mesh);
  Vec2 lo = r.uv[0], hi = r.uv[0];
  for (const Vec2& p : r.uv) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = (hi - lo).norm();
  double worst = 0.0;
  for (Vertex v : r.mesh.vertices()) {
    if (r.mesh.is_border(v)) continue;
    Vec2 sum = Vec2::Zero();
    double total = 0.0;
    for (Vertex w : CGAL::vertices_around_target(r.mesh.halfedge(v), r.mesh)) {
      sum += a[w.idx()] * r.uv[w.idx()];
      total += a[w.idx()];
    }
    worst = std::max(worst, (sum / total - r.uv[v.idx()]).norm());
  }
  EXPECT_LE(worst, 4.0 * o.area_iteration.tolerance * size);
}

TEST(RemeshSubdivision, AreaWeightsBringTheRemeshCloserToTheSurfaceThanUniformWeights) {
  // The shape-preserving map compresses parts of lion-head by factors of hundreds; uniform
  // weights sample them with triangles hundreds of times the mean area (Hausdorff distance a few
  // percent of the diagonal at 24k faces); the area weights even the sizes out.
  const SurfaceMesh input = load_mesh("lion-head.off");
  SubdivisionRemeshOptions o;
  o.levels = 6;
  const RemeshQuality area = measure_remesh_quality(input, remesh_subdivision(input, o).mesh);
  o.weights = RemeshWeights::uniform;
  const RemeshQuality uniform = measure_remesh_quality(input, remesh_subdivision(input, o).mesh);
  EXPECT_LT(area.hausdorff_input_to_remesh, 0.4 * uniform.hausdorff_input_to_remesh);
  EXPECT_LT(area.hausdorff_remesh_to_input, 0.4 * uniform.hausdorff_remesh_to_input);
  EXPECT_LT(area.hausdorff_input_to_remesh, 0.02);  // 1.5% measured, uniform 6.1%
  EXPECT_LT(area.hausdorff_remesh_to_input, 0.02);  // 0.8% measured, uniform 3.9%
}

TEST(RemeshSubdivision, CurvatureAdaptationBringsTheRemeshCloserWhereTheSurfaceBends) {
  // With the area weights alone the triangles have nearly equal areas, and the farthest points
  // both ways sit where lion-head loop1 bends most (one fold, inside, away from the boundary and
  // the base vertices); scaling a_u by the curvature shrinks the triangles there and the
  // Hausdorff distance drops both ways (98k faces: 0.47% / 0.51% -> 0.18% / 0.18% with beta 3).
  // The iteration settles (its moves stop shrinking) without a warning.
  SurfaceMesh input = load_mesh("lion-head.off");
  (void)loop_subdivide(input, {1});
  SubdivisionRemeshOptions o;
  o.levels = 6;
  o.snap = false;  // the curvature density alone
  o.curvature_adaptation = 0.0;
  const RemeshQuality plain = measure_remesh_quality(input, remesh_subdivision(input, o).mesh);
  o.curvature_adaptation = 3.0;
  const SubdivisionRemesh adapted = remesh_subdivision(input, o);
  const RemeshQuality q = measure_remesh_quality(input, adapted.mesh);
  EXPECT_LT(q.hausdorff_input_to_remesh, 0.9 * plain.hausdorff_input_to_remesh);
  EXPECT_LT(q.hausdorff_remesh_to_input, plain.hausdorff_remesh_to_input);
  EXPECT_EQ(adapted.mesh.number_of_faces(), 6u * 4096u);  // hexagon, J = 6
  EXPECT_TRUE(adapted.converged);
  EXPECT_TRUE(adapted.warnings.empty());
  EXPECT_LT(adapted.iterations, 6 * o.area_iteration.max_iterations);
  o.curvature_adaptation = -1.0;
  EXPECT_THROW((void)remesh_subdivision(input, o), InputError);
}

TEST(RemeshSubdivision, DiscRemeshSnapsOntoATipBetweenItsVertices) {
  // A planar grid with one interior vertex raised into a tip: the remesh's vertices, placed by
  // (3.1) and lifted, fall beside the tip and cut it off; the snap moves the nearest remesh
  // vertex onto the tip's parameter point, so that the remesh passes through it exactly, with
  // the connectivity (valence 6) and every vertex on the surface kept.
  PlanarMesh grid = jittered_square(12, 7);
  int tip = -1;
  for (std::size_t v = 0; v < grid.points.size(); ++v)
    if (tip < 0 || (grid.points[v] - Vec3(0.37, 0.41, 0)).norm() <
                       (grid.points[tip] - Vec3(0.37, 0.41, 0)).norm())
      tip = static_cast<int>(v);
  grid.points[tip].z() = 0.2;
  const SurfaceMesh input = make_mesh(grid.points, grid.triangles);
  SubdivisionRemeshOptions o;
  o.levels = 3;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  EXPECT_GE(r.snapped, 1);
  EXPECT_LE(max_distance_to_surface(r.mesh, {grid.points[tip]}), 1e-9 * diagonal(input));
  expect_on_surface(input, r.mesh);
  expect_subdivision_connectivity(r);
  expect_same_topology(input, r.mesh);
  o.curvature_adaptation = 0.0;
  const SubdivisionRemesh plain = remesh_subdivision(input, o);
  EXPECT_LE(max_distance_to_surface(plain.mesh, {grid.points[tip]}), 1e-9 * diagonal(input));
  o.snap = false;  // the vertices where (3.1) puts them cut the tip off
  const SubdivisionRemesh unsnapped = remesh_subdivision(input, o);
  EXPECT_EQ(unsnapped.snapped, 0);
  EXPECT_GT(max_distance_to_surface(unsnapped.mesh, {grid.points[tip]}), 1e-3 * diagonal(input));
}

TEST(RemeshSubdivision, PlanarEqualsSpatialForAPlanarMeshMappedByProjection) {
  // With phi a rigid motion (project boundary, shape-preserving weights reproduce a planar mesh,
  // Thm. 1.7) lengths, angles and areas agree in S and T, so both variants give the same remesh.
  const PlanarMesh grid = jittered_square(12, 7);
  const SurfaceMesh input = make_mesh(rotated_into_3d(grid.points), grid.triangles);
  SubdivisionRemeshOptions o;
  o.levels = 3;
  o.boundary = BoundaryMap::project;
  o.base = RemeshBase::hexagon;  // the Delaunay mesher's Steiner points on a square's
                                 // cocircular corners depend on the last bit of the input
  o.weights = RemeshWeights::area;
  o.space = RemeshSpace::planar;
  const SubdivisionRemesh planar = remesh_subdivision(input, o);
  o.space = RemeshSpace::spatial;
  const SubdivisionRemesh spatial = remesh_subdivision(input, o);
  ASSERT_EQ(planar.mesh.number_of_vertices(), spatial.mesh.number_of_vertices());
  double worst = 0.0;
  for (Vertex v : planar.mesh.vertices())
    worst = std::max(
        worst, std::sqrt(CGAL::squared_distance(planar.mesh.point(v), spatial.mesh.point(v))));
  EXPECT_LE(worst, 1e-8 * diagonal(input));
  expect_on_surface(input, spatial.mesh);
}

TEST(RemeshSubdivision, ClosedAndHigherGenusMeshesGoThroughTheAtlas) {
  for (const char* name : {"eight.off", "sphere966.off", "head.off"}) {
    SCOPED_TRACE(name);
    const SurfaceMesh input = load_mesh(name);
    SubdivisionRemeshOptions o;
    o.levels = 2;
    o.atlas_base_faces = 60;
    const SubdivisionRemesh r = remesh_subdivision(input, o);
    EXPECT_EQ(r.base, RemeshBase::atlas);
    EXPECT_TRUE(r.uv.empty());
    expect_subdivision_connectivity(r);
    expect_nested_levels(r);
    expect_same_topology(input, r.mesh);  // one manifold: no cracks along the base edges
    expect_on_surface(input, r.mesh);
    for (std::size_t i = 0; i < r.base_input_vertex.size(); ++i) {
      if (r.base_input_vertex[i] >= 0) {
        EXPECT_EQ(r.mesh.point(Vertex(i)), input.point(Vertex(r.base_input_vertex[i])));
      }
    }
  }
}

// The vertices splitting a base edge at levels 1 and 2 have barycentric coordinates (1/2, 1/2)
// and (3/4, 1/4) on it, so the patch map (chord length along the edge's surface path, thesis 1.4)
// puts them on that path at a half and a quarter of its length from the first corner. Lifting
// pairs the patch's corner coordinates with the corners' positions.
TEST(RemeshSubdivision, AtlasEdgeVerticesLieAtTheirChordLengthOnTheSurfacePaths) {
  const SurfaceMesh input = load_mesh("elephant.off");
  SubdivisionRemeshOptions o;
  o.levels = 2;
  o.atlas_base_faces = 60;
  o.surface_relaxation = 0;  // the patch maps' points
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  AtlasOptions ao;
  ao.base.target_faces = o.atlas_base_faces;
  ao.base.seed = ao.paths.seed = o.seed;
  const Atlas atlas = build_atlas(input, ao);
  ASSERT_EQ(atlas.base.faces.size() * 3, r.level_triangles[0].size());
  std::map<std::pair<int, int>, int> edge_index;
  for (std::size_t e = 0; e < atlas.paths.base_edges.size(); ++e)
    edge_index[{atlas.paths.base_edges[e][0], atlas.paths.base_edges[e][1]}] = static_cast<int>(e);
  const SurfaceMesh& refined = atlas.paths.refined;
  const auto point = [&](int v) {
    const Point3& q = refined.point(Vertex(v));
    return Vec3(q.x(), q.y(), q.z());
  };
  // The point at the fraction `at` of the path's length, walking from base vertex `from`.
  const auto along = [&](int from, int to, double at) {
    std::vector<int> path = edge_index.count({from, to})
                                ? atlas.paths.paths[edge_index[{from, to}]]
                                : atlas.paths.paths[edge_index[{to, from}]];
    if (from > to) std::reverse(path.begin(), path.end());
    std::vector<double> s{0.0};
    for (std::size_t i = 1; i < path.size(); ++i)
      s.push_back(s.back() + (point(path[i]) - point(path[i - 1])).norm());
    const double length = at * s.back();
    const std::size_t seg = std::min<std::size_t>(
        std::upper_bound(s.begin(), s.end(), length) - s.begin(), path.size() - 1);
    const double f = (length - s[seg - 1]) / (s[seg] - s[seg - 1]);
    return Vec3(point(path[seg - 1]) + f * (point(path[seg]) - point(path[seg - 1])));
  };
  const auto remesh_point = [&](int v) {
    const Point3& q = r.mesh.point(Vertex(v));
    return Vec3(q.x(), q.y(), q.z());
  };
  const auto& t0 = r.level_triangles[0];
  double worst = 0.0;
  for (std::size_t t = 0; t * 3 < t0.size(); ++t) {
    // child 0 of (v1, v2, v3) is (v1, w3, w2), w3 the midpoint of v1 v2: at level 1 triangle 4t,
    // at level 2 triangle 16t (its w3 a quarter of the way from v1 to v2)
    const int a = t0[3 * t], b = t0[3 * t + 1];
    const int half = r.level_triangles[1][12 * t + 1], quarter = r.level_triangles[2][48 * t + 1];
    worst = std::max(worst, (remesh_point(half) - along(a, b, 0.5)).norm());
    worst = std::max(worst, (remesh_point(quarter) - along(a, b, 0.25)).norm());
  }
  EXPECT_LE(worst, 1e-9 * diagonal(input));
}

// A leg or a trunk inside one patch is squeezed into a corner of its base triangle and sampled
// by a few of the 4^J points; the automatic base size (J = 3) keeps the patches small.
TEST(RemeshSubdivision, AutomaticAtlasBaseSizeKeepsTheRemeshCloseToTheSurface) {
  const SurfaceMesh input = load_mesh("elephant.off");
  SubdivisionRemeshOptions o;
  o.target_faces = 25000;
  const SubdivisionRemesh fine = remesh_subdivision(input, o);
  EXPECT_EQ(fine.levels, 3);
  EXPECT_EQ(fine.atlas_base_target, 25000 / 64);
  o.atlas_base_faces = 100;
  const SubdivisionRemesh coarse = remesh_subdivision(input, o);
  const RemeshQuality qf = measure_remesh_quality(input, fine.mesh);
  const RemeshQuality qc = measure_remesh_quality(input, coarse.mesh);
  EXPECT_LT(qf.hausdorff_input_to_remesh, 0.5 * qc.hausdorff_input_to_remesh);
  EXPECT_LT(qf.hausdorff_input_to_remesh, 0.03);
  EXPECT_LT(qf.hausdorff_remesh_to_input, 0.013);
}

// The remesh builds its atlas without packing the charts (AtlasOptions::pack): the patch maps it
// reads are those of the packed atlas.
TEST(RemeshSubdivision, AtlasWithoutPackingHasThePackedAtlasPatchMaps) {
  const SurfaceMesh input = load_mesh("elephant.off");
  AtlasOptions o;
  o.base.target_faces = 200;
  const Atlas packed = build_atlas(input, o);
  o.pack = false;
  const Atlas unpacked = build_atlas(input, o);
  EXPECT_EQ(packed.corner_uv.size(), packed.corner_barycentric.size());
  EXPECT_TRUE(unpacked.corner_uv.empty());
  ASSERT_EQ(unpacked.corner_barycentric.size(), packed.corner_barycentric.size());
  for (std::size_t f = 0; f < packed.corner_barycentric.size(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(unpacked.corner_barycentric[f][k], packed.corner_barycentric[f][k]);
  EXPECT_EQ(unpacked.paths.face_patch, packed.paths.face_patch);
}

// Through the atlas the area weights (3.2) act inside each patch: they even out the triangle
// sizes that the uniform barycentric split inherits from the patch maps (the thesis's finding for
// discs, Fig. 3.14), and the base-edge vertices stay where both patches put them.
TEST(RemeshSubdivision, AreaWeightsInsideThePatchesEvenOutTheTriangleSizes) {
  const SurfaceMesh input = load_mesh("elephant.off");
  SubdivisionRemeshOptions o;
  o.target_faces = 25000;
  o.surface_relaxation = 0;  // the patch maps' points
  o.weights = RemeshWeights::uniform;
  const SubdivisionRemesh uniform = remesh_subdivision(input, o);
  o.weights = RemeshWeights::area;
  const SubdivisionRemesh area = remesh_subdivision(input, o);
  EXPECT_TRUE(area.converged);
  EXPECT_GT(area.iterations, 0);
  expect_same_topology(input, area.mesh);
  expect_on_surface(input, area.mesh);
  const RemeshQuality qu = measure_remesh_quality(input, uniform.mesh);
  const RemeshQuality qa = measure_remesh_quality(input, area.mesh);
  EXPECT_LT(qa.relative_size_spread, qu.relative_size_spread);
  // vertices on base edges (shared by two patches) are not moved by the per-patch solves
  const std::vector<int>& t0 = area.level_triangles[0];
  const std::vector<int>& t1 = area.level_triangles[1];
  for (std::size_t t = 0; t * 3 < t0.size(); ++t) {
    const Vertex mid(t1[12 * t + 1]);
    EXPECT_EQ(area.mesh.point(mid), uniform.mesh.point(mid));
  }
}

// The patch maps squeeze the surface near the base paths and inside protrusions, where the
// uniform split gives slivers (elephant: minimum angle below 0.1 degree). Relaxing the lifted
// vertices on the surface with the weights (3.2), and snapping onto the input vertices the remesh
// misses, brings it closer both ways and opens the angles; connectivity, topology and the
// vertices' place on the surface stay.
TEST(RemeshSubdivision, SurfaceRelaxationThroughTheAtlasOpensTheAnglesAndFollowsTheSurface) {
  const SurfaceMesh input = load_mesh("elephant.off");
  SubdivisionRemeshOptions o;
  o.target_faces = 25000;
  o.surface_relaxation = 0;
  const SubdivisionRemesh lifted = remesh_subdivision(input, o);
  o.surface_relaxation = SubdivisionRemeshOptions{}.surface_relaxation;
  ASSERT_GT(o.surface_relaxation, 0);  // the default
  const SubdivisionRemesh relaxed = remesh_subdivision(input, o);
  expect_subdivision_connectivity(relaxed);
  expect_nested_levels(relaxed);
  expect_same_topology(input, relaxed.mesh);
  expect_on_surface(input, relaxed.mesh);
  const RemeshQuality ql = measure_remesh_quality(input, lifted.mesh);
  const RemeshQuality qr = measure_remesh_quality(input, relaxed.mesh);
  EXPECT_LT(qr.hausdorff_input_to_remesh, ql.hausdorff_input_to_remesh);
  EXPECT_LT(qr.hausdorff_remesh_to_input, ql.hausdorff_remesh_to_input);
  EXPECT_GT(qr.min_angle_degrees, 0.8);
  EXPECT_GT(qr.min_angle_degrees, 4.0 * ql.min_angle_degrees);
}

// After the relaxation through the atlas, snap moves the nearest remesh vertex onto the input
// vertices and edge midpoints the remesh still misses by more than a quarter edge (elephant at
// 40k faces: the trunk's and ears' ridges), without opening a gap elsewhere: closer both ways,
// angles kept, every vertex still on the surface.
TEST(RemeshSubdivision, AtlasRemeshSnapsOntoTheRidgesItMisses) {
  const SurfaceMesh input = load_mesh("elephant.off");
  SubdivisionRemeshOptions o;
  o.target_faces = 40000;
  o.snap = false;
  const SubdivisionRemesh relaxed = remesh_subdivision(input, o);
  o.snap = true;
  ASSERT_EQ(o.snap, SubdivisionRemeshOptions{}.snap);  // the default
  const SubdivisionRemesh snapped = remesh_subdivision(input, o);
  expect_subdivision_connectivity(snapped);
  expect_same_topology(input, snapped.mesh);
  expect_on_surface(input, snapped.mesh);
  EXPECT_GT(snapped.snapped, relaxed.snapped);
  const RemeshQuality qr = measure_remesh_quality(input, relaxed.mesh);
  const RemeshQuality qs = measure_remesh_quality(input, snapped.mesh);
  EXPECT_LT(qs.hausdorff_input_to_remesh, 0.9 * qr.hausdorff_input_to_remesh);
  EXPECT_LT(qs.hausdorff_remesh_to_input, qr.hausdorff_remesh_to_input);
  EXPECT_GE(qs.min_angle_degrees, qr.min_angle_degrees);
}

// The snaps around the relaxation may turn a fan triangle by 70 degrees: with 60 camel at 50k
// faces keeps a remesh edge across its hind end 0.49% of the diagonal off the input (0.34% with
// 70); every vertex still on the input, the topology kept.
TEST(RemeshSubdivision, CamelAtlasRemeshStaysCloseToItsSurface) {
  const SurfaceMesh input = load_mesh("camel.off");
  SubdivisionRemeshOptions o;
  o.target_faces = 50000;
  const SubdivisionRemesh r = remesh_subdivision(input, o);
  expect_same_topology(input, r.mesh);
  expect_on_surface(input, r.mesh);
  const RemeshQuality q = measure_remesh_quality(input, r.mesh);
  // Measured 0.336% / 0.823% / 1.02 degrees; the figures move with the last bits of phi
  // (build, BLAS threads), so the bounds leave room while 60 degrees' 0.49% still fails.
  EXPECT_LT(q.hausdorff_remesh_to_input, 0.0045);
  EXPECT_LT(q.hausdorff_input_to_remesh, 0.012);
  EXPECT_GT(q.min_angle_degrees, 0.5);
}

TEST(RemeshSubdivision, RefusesTooManyLevelsBeforeAllocating) {
  const SurfaceMesh input = load_mesh("nefertiti.off");
  SubdivisionRemeshOptions o;
  o.levels = 12;  // 6 * 4^12 = 100M faces
  o.max_memory_bytes = 4e9;
  EXPECT_THROW((void)remesh_subdivision(input, o), InputError);
  o.levels = 13;
  EXPECT_THROW((void)remesh_subdivision(input, o), InputError);
  o.levels = -1;
  EXPECT_THROW((void)remesh_subdivision(input, o), InputError);
  EXPECT_GT(remesh_memory_estimate(1e8), 4e9);
}

TEST(RemeshSubdivision, DiscBasesNeedADisc) {
  const SurfaceMesh closed = load_mesh("sphere966.off");
  SubdivisionRemeshOptions o;
  o.base = RemeshBase::hexagon;
  EXPECT_THROW((void)remesh_subdivision(closed, o), InputError);
  EXPECT_THROW((void)remesh_subdivision(SurfaceMesh{}, {}), InputError);
}

TEST(RemeshSubdivision, NamesRoundTrip) {
  for (RemeshBase b : {RemeshBase::automatic, RemeshBase::hexagon, RemeshBase::triangle,
                       RemeshBase::delaunay, RemeshBase::atlas})
    EXPECT_EQ(remesh_base_from_string(to_string(b)), b);
  EXPECT_THROW((void)remesh_base_from_string("square"), InputError);
}

}  // namespace
}  // namespace mercator::testing
