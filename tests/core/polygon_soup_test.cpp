// Tests for include/mercator/core/polygon_soup.hpp: validation finds exactly the planted problems,
// build_mesh repairs them into valid CGAL meshes and reports every change.
#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "core/test_meshes.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

using testing::grid_soup;
using testing::mesh_from;

using Ids = std::vector<std::size_t>;

//! Names of the issues with a non-zero count.
std::set<std::string> issues(const ValidationReport& r) {
  std::set<std::string> out;
  if (r.non_manifold_edges.count) out.insert("non_manifold_edges");
  if (r.non_manifold_vertices.count) out.insert("non_manifold_vertices");
  if (r.degenerate_faces.count) out.insert("degenerate_faces");
  if (r.duplicate_vertices.count) out.insert("duplicate_vertices");
  if (r.isolated_vertices.count) out.insert("isolated_vertices");
  if (r.non_finite_coordinates.count) out.insert("non_finite_coordinates");
  if (r.inconsistent_orientation.count) out.insert("inconsistent_orientation");
  if (r.out_of_range_indices.count) out.insert("out_of_range_indices");
  return out;
}

//! Three triangles on the edge (0, 1).
PolygonSoup three_faces_on_an_edge() {
  PolygonSoup s;
  s.points = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0.5, 1, 0), Point3(0.5, -1, 0),
              Point3(0.5, 0, 1)};
  s.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  return s;
}

//! Two triangles that share only vertex 0.
PolygonSoup bowtie() {
  PolygonSoup s;
  s.points = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(1, 1, 0), Point3(-1, 0, 0),
              Point3(-1, -1, 0)};
  s.triangles = {{0, 1, 2}, {0, 3, 4}};
  return s;
}

//! Every face has a consistent orientation with its neighbours (CGAL can circulate it).
void expect_valid_oriented_manifold(const SurfaceMesh& m) {
  EXPECT_TRUE(m.is_valid(false));
  for (Vertex v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    // one fan: circulating reaches as many halfedges as the vertex has edges
    std::size_t border = 0;
    for (Halfedge h : m.halfedges_around_target(m.halfedge(v)))
      if (m.is_border(h)) ++border;
    EXPECT_LE(border, 1u) << "vertex " << v.idx();
  }
}

TEST(Validate, CleanSoupsAreClean) {
  for (const PolygonSoup& s : {grid_soup(4, 3), testing::torus_soup(9, 5),
                               testing::annulus_soup(2, 12), testing::cube_soup()}) {
    const ValidationReport r = validate(s);
    EXPECT_TRUE(r.clean()) << ::testing::PrintToString(issues(r));
  }
}

TEST(Validate, FindsThreeFacesOnAnEdge) {
  const ValidationReport r = validate(three_faces_on_an_edge());
  EXPECT_EQ(issues(r), std::set<std::string>{"non_manifold_edges"});
  EXPECT_EQ(r.non_manifold_edges.count, 1u);
  EXPECT_EQ(r.non_manifold_edges.first_ids, Ids{0});
}

TEST(Validate, FindsABowtie) {
  const ValidationReport r = validate(bowtie());
  EXPECT_EQ(issues(r), std::set<std::string>{"non_manifold_vertices"});
  EXPECT_EQ(r.non_manifold_vertices.count, 1u);
  EXPECT_EQ(r.non_manifold_vertices.first_ids, Ids{0});
}

TEST(Validate, FindsTwoClosedFansMeetingAtAVertex) {
  // two tetrahedra glued at one corner: every edge is manifold, vertex 0 is not
  PolygonSoup s = testing::tetrahedron_soup();
  for (int i = 1; i < 4; ++i) {
    const Point3& p = s.points[i];
    s.points.emplace_back(-p.x(), -p.y(), -p.z());
  }
  for (int f = 0; f < 4; ++f) {
    auto t = s.triangles[f];
    for (int& i : t) i = i == 0 ? 0 : i + 3;
    s.triangles.push_back({t[0], t[2], t[1]});  // mirrored: flip to stay outward
  }
  const ValidationReport r = validate(s);
  EXPECT_EQ(issues(r), std::set<std::string>{"non_manifold_vertices"});
  EXPECT_EQ(r.non_manifold_vertices.first_ids, Ids{0});
}

TEST(Validate, FindsAFlippedFace) {
  PolygonSoup s = grid_soup(3, 3);
  const std::size_t f = 8;  // an interior face: its three edges are interior
  std::swap(s.triangles[f][1], s.triangles[f][2]);
  const ValidationReport r = validate(s);
  EXPECT_EQ(issues(r), std::set<std::string>{"inconsistent_orientation"});
  EXPECT_EQ(r.inconsistent_orientation.count, 3u);  // its three edges
  const Ids& ids = r.inconsistent_orientation.first_ids;
  EXPECT_EQ(ids.size(), 4u);  // the flipped face and its three neighbours
  EXPECT_TRUE(std::find(ids.begin(), ids.end(), f) != ids.end());
}

TEST(Validate, FindsNonFiniteDuplicateIsolatedDegenerateAndOutOfRange) {
  {
    PolygonSoup s = grid_soup(1, 1);
    s.points[2] = Point3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
    const ValidationReport r = validate(s);
    EXPECT_EQ(issues(r), std::set<std::string>{"non_finite_coordinates"});
    EXPECT_EQ(r.non_finite_coordinates.first_ids, Ids{2});
  }
  {
    // two separate triangles whose corners 1 and 4 have equal coordinates
    PolygonSoup s;
    s.points = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0, 1, 0),
                Point3(2, 0, 0), Point3(1, 0, 0), Point3(2, 1, 0)};
    s.triangles = {{0, 1, 2}, {3, 5, 4}};
    const ValidationReport r = validate(s);
    EXPECT_EQ(issues(r), std::set<std::string>{"duplicate_vertices"});
    EXPECT_EQ(r.duplicate_vertices.first_ids, Ids{4});
  }
  {
    PolygonSoup s = grid_soup(2, 1);
    s.points.emplace_back(7, 7, 7);
    const ValidationReport r = validate(s);
    EXPECT_EQ(issues(r), std::set<std::string>{"isolated_vertices"});
    EXPECT_EQ(r.isolated_vertices.first_ids, Ids{6});
  }
  {
    // a collinear face and a face with a repeated corner, away from the rest
    PolygonSoup s = grid_soup(1, 1);
    s.points.emplace_back(3, 0, 0);
    s.points.emplace_back(4, 0, 0);
    s.points.emplace_back(5, 0, 0);
    s.triangles.push_back({4, 5, 6});
    s.triangles.push_back({4, 4, 6});
    const ValidationReport r = validate(s);
    EXPECT_EQ(issues(r), std::set<std::string>{"degenerate_faces"});
    EXPECT_EQ(r.degenerate_faces.count, 2u);
    EXPECT_EQ(r.degenerate_faces.first_ids, (Ids{2, 3}));
  }
  {
    PolygonSoup s = grid_soup(1, 1);
    s.triangles.push_back({0, 2, 9});
    const ValidationReport r = validate(s);
    EXPECT_EQ(issues(r), std::set<std::string>{"out_of_range_indices"});
    EXPECT_EQ(r.out_of_range_indices.first_ids, Ids{2});
  }
}

TEST(Validate, DuplicatesCompareCoordinatesExactly) {
  // -0 equals +0; a difference in the last bit is no duplicate; many copies of one point
  PolygonSoup s;
  s.points = {Point3(0, 1, 2), Point3(-0.0, 1, 2), Point3(std::nextafter(0.0, 1.0), 1, 2)};
  for (int i = 0; i < 50; ++i) s.points.emplace_back(5, 5, 5);
  for (int i = 0; i + 2 < static_cast<int>(s.points.size()); i += 3)
    s.triangles.push_back({i, i + 1, i + 2});
  s.triangles.push_back({0, 1, 2});
  const ValidationReport r = validate(s);
  EXPECT_EQ(r.duplicate_vertices.count, 1u + 49u);
  EXPECT_EQ(r.duplicate_vertices.first_ids.front(), 1u);
  EXPECT_EQ(r.duplicate_vertices.first_ids[1], 4u);  // 3 is the first (5, 5, 5)
}

TEST(Validate, KeepsOnlyTheFirstTenIds) {
  PolygonSoup s = grid_soup(1, 1);
  for (int i = 0; i < 25; ++i) s.points.emplace_back(10 + i, 0, 0);
  const ValidationReport r = validate(s);
  EXPECT_EQ(r.isolated_vertices.count, 25u);
  ASSERT_EQ(r.isolated_vertices.first_ids.size(), 10u);
  EXPECT_EQ(r.isolated_vertices.first_ids.front(), 4u);
  EXPECT_EQ(r.isolated_vertices.first_ids.back(), 13u);
}

TEST(BuildMesh, CleanSoupIsBuiltAsIs) {
  for (const PolygonSoup& s : {grid_soup(5, 4), testing::torus_soup(7, 6), testing::cube_soup()}) {
    const BuiltMesh built = build_mesh(s);
    EXPECT_FALSE(built.repairs.any());
    const SurfaceMesh& m = built.mesh;
    expect_valid_oriented_manifold(m);
    ASSERT_EQ(m.number_of_vertices(), s.points.size());
    for (std::size_t v = 0; v < s.points.size(); ++v)
      EXPECT_EQ(m.point(Vertex(static_cast<SurfaceMesh::size_type>(v))), s.points[v]);
    // face j is soup triangle j with the same corner order
    const FlatMesh flat = flatten(m);
    ASSERT_EQ(flat.num_faces, static_cast<int>(s.triangles.size()));
    for (std::size_t f = 0; f < s.triangles.size(); ++f)
      for (int i = 0; i < 3; ++i) EXPECT_EQ(flat.triangles[3 * f + i], s.triangles[f][i]);
    // the same topology as CGAL's own add_face build
    const SurfaceMesh reference = mesh_from(s);
    EXPECT_EQ(m.number_of_edges(), reference.number_of_edges());
    EXPECT_EQ(boundary_loops(m).size(), boundary_loops(reference).size());
    EXPECT_EQ(genus(m), genus(reference));
  }
}

TEST(BuildMesh, SharedMeshesNeedNoRepairAndMatchCgal) {
  for (const auto& entry : testing::shared_meshes()) {
    SCOPED_TRACE(entry.name);
    const PolygonSoup soup = testing::read_off_soup(testing::mesh_path(entry.name));
    const BuiltMesh built = build_mesh(soup);
    // these are manifold, oriented meshes (some with zero-area faces, which are kept)
    const ValidationReport report = validate(soup);
    EXPECT_EQ(report.non_manifold_edges.count + report.non_manifold_vertices.count +
                  report.inconsistent_orientation.count + report.isolated_vertices.count,
              0u);
    EXPECT_FALSE(built.repairs.any());
    EXPECT_TRUE(built.mesh.is_valid(false));
    const SurfaceMesh reference = mesh_from(soup);
    EXPECT_EQ(built.mesh.number_of_vertices(), reference.number_of_vertices());
    EXPECT_EQ(built.mesh.number_of_edges(), reference.number_of_edges());
    EXPECT_EQ(built.mesh.number_of_faces(), entry.faces);
    EXPECT_EQ(static_cast<int>(boundary_loops(built.mesh).size()), entry.loops);
    EXPECT_EQ(genus(built.mesh), entry.genus);
    // same one-rings as the mesh CGAL builds (as sets: CGAL may start a ring elsewhere)
    for (Vertex v : reference.vertices()) {
      auto a = one_ring_ccw(reference, v), b = one_ring_ccw(built.mesh, v);
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      ASSERT_EQ(a, b) << "vertex " << v.idx();
    }
  }
}

TEST(BuildMesh, RepairsABowtieByDuplicatingTheSharedVertex) {
  const PolygonSoup s = bowtie();
  const BuiltMesh built = build_mesh(s);
  const SurfaceMesh& m = built.mesh;
  expect_valid_oriented_manifold(m);
  EXPECT_EQ(built.repairs.duplicated_vertices, 1u);
  EXPECT_EQ(built.repairs.reoriented_faces, 0u);
  EXPECT_EQ(built.repairs.warnings.size(), 1u);
  ASSERT_EQ(m.number_of_vertices(), 6u);
  for (std::size_t v = 0; v < 5; ++v)
    EXPECT_EQ(m.point(Vertex(static_cast<SurfaceMesh::size_type>(v))), s.points[v]);
  EXPECT_EQ(m.point(Vertex(5)), s.points[0]);  // the copy is appended
  EXPECT_EQ(connected_components(m), 2);
  EXPECT_EQ(boundary_loops(m).size(), 2u);
}

TEST(BuildMesh, RepairsThreeFacesOnAnEdge) {
  const PolygonSoup s = three_faces_on_an_edge();
  const BuiltMesh built = build_mesh(s);
  const SurfaceMesh& m = built.mesh;
  expect_valid_oriented_manifold(m);
  EXPECT_EQ(m.number_of_faces(), 3u);
  EXPECT_GT(built.repairs.duplicated_vertices, 0u);
  EXPECT_EQ(m.number_of_vertices(), s.points.size() + built.repairs.duplicated_vertices);
  EXPECT_TRUE(built.repairs.any());
  // no edge of the result has more than two faces (a Surface_mesh edge has at most two) and all
  // copies sit on the original edge's end points
  for (std::size_t v = s.points.size(); v < m.number_of_vertices(); ++v) {
    const Point3& p = m.point(Vertex(static_cast<SurfaceMesh::size_type>(v)));
    EXPECT_TRUE(p == s.points[0] || p == s.points[1]);
  }
}

TEST(BuildMesh, CutsAFinOffAClosedSurface) {
  // tetrahedron plus a fin triangle on its edge (0, 1): the tetrahedron stays closed
  PolygonSoup s = testing::tetrahedron_soup();
  s.points.emplace_back(0.5, -1, -1);
  s.triangles.push_back({0, 1, 4});
  const BuiltMesh built = build_mesh(s);
  const SurfaceMesh& m = built.mesh;
  expect_valid_oriented_manifold(m);
  EXPECT_EQ(built.repairs.duplicated_vertices, 2u);
  EXPECT_EQ(connected_components(m), 2);
  EXPECT_EQ(boundary_loops(m).size(), 1u);
  EXPECT_EQ(boundary_loops(m)[0].vertices.size(), 3u);
  EXPECT_EQ(genus(m), 0);
  EXPECT_EQ(euler_characteristic(m), 3);  // sphere (2) + disc (1)
}

TEST(BuildMesh, FixesAFlippedFace) {
  PolygonSoup s = grid_soup(4, 4);
  std::swap(s.triangles[11][1], s.triangles[11][2]);
  const BuiltMesh built = build_mesh(s);
  EXPECT_EQ(built.repairs.reoriented_faces, 1u);
  EXPECT_EQ(built.repairs.duplicated_vertices, 0u);
  EXPECT_EQ(built.repairs.warnings.size(), 1u);
  expect_valid_oriented_manifold(built.mesh);
  EXPECT_TRUE(is_disc(built.mesh));
  const FlatMesh flat = flatten(built.mesh);
  for (int f = 0; f < flat.num_faces; ++f) {
    const Vec3 a = flat.position(flat.triangles[3 * f]);
    const Vec3 b = flat.position(flat.triangles[3 * f + 1]);
    const Vec3 c = flat.position(flat.triangles[3 * f + 2]);
    EXPECT_GT((b - a).cross(c - a).z(), 0.0) << "face " << f;
  }
}

TEST(BuildMesh, MajorityOrientationWins) {
  // all but one face flipped: the one face is reoriented, not the others
  PolygonSoup s = grid_soup(3, 3);
  for (std::size_t f = 1; f < s.triangles.size(); ++f)
    std::swap(s.triangles[f][1], s.triangles[f][2]);
  const BuiltMesh built = build_mesh(s);
  EXPECT_EQ(built.repairs.reoriented_faces, 1u);
  const FlatMesh flat = flatten(built.mesh);
  const Vec3 a = flat.position(flat.triangles[0]), b = flat.position(flat.triangles[1]),
             c = flat.position(flat.triangles[2]);
  EXPECT_LT((b - a).cross(c - a).z(), 0.0);
}

TEST(BuildMesh, MoebiusBandIsCutIntoAnOrientableStrip) {
  // a band of n quads whose ends are glued with a half twist
  const int n = 8;
  PolygonSoup s;
  for (int i = 0; i < n; ++i) {
    const double u = 2.0 * std::numbers::pi * i / n;
    const double w = 0.5 * u;
    for (int side : {-1, 1}) {
      const double r = 2.0 + 0.5 * side * std::cos(w);
      s.points.emplace_back(r * std::cos(u), r * std::sin(u), 0.5 * side * std::sin(w));
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // twist
    s.triangles.push_back({a, c, d});
    s.triangles.push_back({a, d, b});
  }
  EXPECT_GT(validate(s).inconsistent_orientation.count, 0u);
  const BuiltMesh built = build_mesh(s);
  expect_valid_oriented_manifold(built.mesh);
  EXPECT_EQ(built.mesh.number_of_faces(), s.triangles.size());
  EXPECT_TRUE(built.repairs.any());
  EXPECT_EQ(connected_components(built.mesh), 1);
}

TEST(BuildMesh, RemovesFacesWithARepeatedCorner) {
  PolygonSoup s = grid_soup(2, 2);
  s.triangles.push_back({0, 4, 0});
  const BuiltMesh built = build_mesh(s);
  EXPECT_EQ(built.repairs.removed_faces, 1u);
  EXPECT_EQ(built.mesh.number_of_faces(), 8u);
  EXPECT_EQ(built.repairs.warnings.size(), 1u);
  EXPECT_TRUE(is_disc(built.mesh));
}

TEST(BuildMesh, MergesCoincidentCornersOfAnStlLikeSoup) {
  const PolygonSoup grid = grid_soup(4, 3);
  PolygonSoup stl;
  for (const auto& t : grid.triangles) {
    const int base = static_cast<int>(stl.points.size());
    for (int i : t) stl.points.push_back(grid.points[i]);
    stl.triangles.push_back({base, base + 1, base + 2});
  }
  const BuiltMesh separate = build_mesh(stl);
  EXPECT_EQ(connected_components(separate.mesh), static_cast<int>(grid.triangles.size()));
  BuildMeshOptions options;
  options.merge_coincident_vertices = true;
  const BuiltMesh merged = build_mesh(stl, options);
  EXPECT_EQ(merged.repairs.merged_vertices, stl.points.size() - grid.points.size());
  EXPECT_EQ(merged.mesh.number_of_vertices(), grid.points.size());
  EXPECT_TRUE(is_disc(merged.mesh));
  EXPECT_EQ(euler_characteristic(merged.mesh), 1);
  // the survivors keep the order of their first occurrence
  EXPECT_EQ(merged.mesh.point(Vertex(0)), stl.points[0]);
  EXPECT_EQ(merged.mesh.point(Vertex(1)), stl.points[1]);
}

TEST(BuildMesh, IsolatedVerticesAreKeptOrRemoved) {
  PolygonSoup s = grid_soup(2, 2);
  s.points.insert(s.points.begin() + 0, Point3(-5, -5, -5));  // vertex 0 unused
  for (auto& t : s.triangles)
    for (int& i : t) ++i;
  const BuiltMesh kept = build_mesh(s);
  EXPECT_EQ(kept.mesh.number_of_vertices(), 10u);
  EXPECT_TRUE(kept.mesh.is_isolated(Vertex(0)));
  EXPECT_EQ(kept.repairs.warnings.size(), 1u);
  BuildMeshOptions options;
  options.remove_isolated_vertices = true;
  const BuiltMesh removed = build_mesh(s, options);
  EXPECT_EQ(removed.repairs.removed_isolated_vertices, 1u);
  EXPECT_EQ(removed.mesh.number_of_vertices(), 9u);
  EXPECT_EQ(removed.mesh.point(Vertex(0)), s.points[1]);
  EXPECT_TRUE(is_disc(removed.mesh));
}

TEST(BuildMesh, RandomSoupsAlwaysGiveValidMeshes) {
  // faces drawn at random over few vertices: many non-manifold edges, bowties, flips
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 200; ++trial) {
    PolygonSoup s;
    const int nv = 4 + trial % 12;
    std::uniform_real_distribution<double> coord(-1, 1);
    for (int v = 0; v < nv; ++v) s.points.emplace_back(coord(rng), coord(rng), coord(rng));
    std::uniform_int_distribution<int> pick(0, nv - 1);
    const int nf = 1 + trial % 30;
    for (int f = 0; f < nf; ++f) s.triangles.push_back({pick(rng), pick(rng), pick(rng)});
    bool any_face = false;
    for (const auto& t : s.triangles) any_face |= t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    if (!any_face) continue;
    const BuiltMesh built = build_mesh(s);
    SCOPED_TRACE("trial " + std::to_string(trial));
    expect_valid_oriented_manifold(built.mesh);
    EXPECT_EQ(built.mesh.number_of_faces() + built.repairs.removed_faces, s.triangles.size());
    EXPECT_EQ(built.mesh.number_of_vertices(), s.points.size() + built.repairs.duplicated_vertices);
    for (std::size_t v = 0; v < s.points.size(); ++v)
      EXPECT_EQ(built.mesh.point(Vertex(static_cast<SurfaceMesh::size_type>(v))), s.points[v]);
  }
}

TEST(BuildMesh, ThrowsOnBadInput) {
  auto message = [](const PolygonSoup& s) {
    try {
      (void)build_mesh(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  PolygonSoup nan = grid_soup(1, 1);
  nan.points[1] = Point3(0, std::numeric_limits<double>::quiet_NaN(), 0);
  EXPECT_EQ(message(nan), "vertex 1 has a NaN coordinate");
  PolygonSoup inf = grid_soup(1, 1);
  inf.points[3] = Point3(0, 0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(message(inf), "vertex 3 has an infinite coordinate");
  PolygonSoup range = grid_soup(1, 1);
  range.triangles[1][2] = 7;
  EXPECT_EQ(message(range), "face 1 refers to vertex 7 but there are only 4 vertices");
  range.triangles[1][2] = -1;
  EXPECT_EQ(message(range), "face 1 refers to vertex -1 but there are only 4 vertices");
  PolygonSoup empty = grid_soup(1, 1);
  empty.triangles.clear();
  EXPECT_THROW((void)build_mesh(empty), InputError);
  PolygonSoup all_degenerate = grid_soup(1, 1);
  all_degenerate.triangles = {{0, 0, 1}, {2, 3, 3}};
  EXPECT_THROW((void)build_mesh(all_degenerate), InputError);
}

}  // namespace
}  // namespace mercator
