// Tests of the base mesh (thesis 1.4, step 1): simplify_to_base_mesh keeps the topology (checked
// independently: edge and vertex-link manifoldness, Euler characteristic, boundary loops), uses
// input vertices only, never makes a degenerate or inside-out face, and its regions are connected
// corridors; base_mesh_from_mesh matches a given base to the mesh.
#include <mercator/atlas/atlas.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "param/param_test_meshes.hpp"

namespace mercator {
namespace {

Vec3 position(const SurfaceMesh& mesh, int v) {
  const Point3& p = mesh.point(Vertex(static_cast<SurfaceMesh::size_type>(v)));
  return {p.x(), p.y(), p.z()};
}

//! The base as a SurfaceMesh at the input positions (CGAL refuses non-manifold faces).
SurfaceMesh base_as_mesh(const SurfaceMesh& mesh, const BaseMesh& base) {
  SurfaceMesh out;
  for (int v : base.vertices) {
    const Vec3 p = position(mesh, v);
    out.add_vertex(Point3(p.x(), p.y(), p.z()));
  }
  for (const auto& f : base.faces)
    if (out.add_face(Vertex(f[0]), Vertex(f[1]), Vertex(f[2])) == SurfaceMesh::null_face())
      ADD_FAILURE() << "base face (" << f[0] << ", " << f[1] << ", " << f[2] << ") is not manifold";
  return out;
}

//! Independent manifold check on the face list: every undirected edge in one or two faces, used
//! at most once per direction, every vertex link one cycle (interior) or one chain (boundary).
//! Returns the number of boundary loops (cycles of boundary edges).
int check_manifold(const std::vector<std::array<int, 3>>& faces, int num_vertices) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  std::map<int, int> boundary_next;  // boundary edge a -> b (no face on b -> a)
  for (const auto& [e, count] : directed) {
    EXPECT_EQ(count, 1) << "edge " << e.first << "-" << e.second << " used twice in one direction";
    if (!directed.count({e.second, e.first})) {
      EXPECT_FALSE(boundary_next.count(e.first))
          << "vertex " << e.first << " has two boundary gaps";
      boundary_next[e.first] = e.second;
    }
  }
  // Vertex links: the edges (a, b) of the faces (v, a, b) form one path or one cycle.
  std::vector<std::map<int, int>> link(num_vertices);  // a -> b
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) link[f[k]][f[(k + 1) % 3]] = f[(k + 2) % 3];
  for (int v = 0; v < num_vertices; ++v) {
    const auto& l = link[v];
    EXPECT_FALSE(l.empty()) << "base vertex " << v << " has no face";
    if (l.empty()) continue;
    std::set<int> targets;
    for (const auto& [a, b] : l) targets.insert(b);
    int start = l.begin()->first, starts = 0;
    for (const auto& [a, b] : l)
      if (!targets.count(a)) start = a, ++starts;
    EXPECT_LE(starts, 1) << "base vertex " << v << ": several fans";
    std::size_t walked = 0;
    for (int cur = start; l.count(cur) && walked <= l.size(); cur = l.at(cur)) {
      ++walked;
      if (starts == 0 && l.at(cur) == start) break;
    }
    EXPECT_EQ(walked, l.size()) << "base vertex " << v << ": link is not one fan";
    EXPECT_GE(l.size() + (starts == 1 ? 1 : 0), 3u) << "base vertex " << v << " has valence < 3";
  }
  int loops = 0;
  std::set<int> seen;
  for (const auto& [a, b] : boundary_next) {
    if (seen.count(a)) continue;
    ++loops;
    int steps = 0;
    for (int cur = a; !seen.count(cur); cur = boundary_next.at(cur)) {
      seen.insert(cur);
      ++steps;
    }
    EXPECT_GE(steps, 3) << "a boundary loop of the base has fewer than three vertices";
  }
  return loops;
}

double signed_volume(const SurfaceMesh& mesh, const std::vector<int>& vertex_of,
                     const std::vector<std::array<int, 3>>& faces) {
  double vol = 0.0;
  for (const auto& f : faces)
    vol += position(mesh, vertex_of[f[0]])
               .dot(position(mesh, vertex_of[f[1]]).cross(position(mesh, vertex_of[f[2]])));
  return vol / 6.0;
}

//! Everything a valid base of `mesh` satisfies.
void check_base(const SurfaceMesh& mesh, const BaseMesh& base, int target) {
  const int n = static_cast<int>(mesh.number_of_vertices());
  const int v0 = static_cast<int>(base.vertices.size());
  // Vertices: distinct input vertices (the positions are the input's by construction).
  std::set<int> distinct(base.vertices.begin(), base.vertices.end());
  EXPECT_EQ(static_cast<int>(distinct.size()), v0);
  for (int v : base.vertices) ASSERT_TRUE(v >= 0 && v < n);
  for (const auto& f : base.faces)
    for (int c : f) ASSERT_TRUE(c >= 0 && c < v0);
  // Face count: at most the target, at most two below it (a collapse removes one or two).
  EXPECT_LE(static_cast<int>(base.faces.size()), target);
  EXPECT_GE(static_cast<int>(base.faces.size()), target - 2);
  EXPECT_TRUE(base.warnings.empty()) << base.warnings.front();
  // Topology: manifold, Euler characteristic and loops of the input.
  const int loops = check_manifold(base.faces, v0);
  const int in_loops = static_cast<int>(boundary_loops(mesh).size());
  const int in_genus = genus(mesh);
  EXPECT_EQ(loops, in_loops);
  EXPECT_EQ(base.boundary_loops, in_loops);
  EXPECT_EQ(base.genus, in_genus);
  std::set<std::pair<int, int>> edges;
  for (const auto& f : base.faces)
    for (int k = 0; k < 3; ++k)
      edges.insert({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
  const int chi = v0 - static_cast<int>(edges.size()) + static_cast<int>(base.faces.size());
  EXPECT_EQ(chi, 2 - 2 * in_genus - in_loops);
  const SurfaceMesh as_mesh = base_as_mesh(mesh, base);
  EXPECT_EQ(connected_components(as_mesh), 1);
  // No near-degenerate face: quality 4 sqrt(3) A / sum l^2 (1 = equilateral) well above zero.
  for (const auto& f : base.faces) {
    const Vec3 a = position(mesh, base.vertices[f[0]]), b = position(mesh, base.vertices[f[1]]),
               c = position(mesh, base.vertices[f[2]]);
    const double q = 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() /
                     ((b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm());
    EXPECT_GT(q, 0.04) << "base face (" << f[0] << ", " << f[1] << ", " << f[2] << ")";
  }
  // Orientation: a closed base encloses its volume with the input's orientation.
  if (in_loops == 0) {
    std::vector<int> identity(n);
    for (int i = 0; i < n; ++i) identity[i] = i;
    std::vector<std::array<int, 3>> input_faces;
    for (Face f : mesh.faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (Vertex v : mesh.vertices_around_face(mesh.halfedge(f)))
        t[k++] = static_cast<int>(v.idx());
      input_faces.push_back(t);
    }
    const double vin = signed_volume(mesh, identity, input_faces);
    const double vbase = signed_volume(mesh, base.vertices, base.faces);
    EXPECT_GT(vin * vbase, 0.0);
  }
  // Regions: cover all vertices, each contains its base vertex and is connected on the input.
  ASSERT_EQ(static_cast<int>(base.region.size()), n);
  for (int r : base.region) ASSERT_TRUE(r >= 0 && r < v0);
  for (int i = 0; i < v0; ++i) EXPECT_EQ(base.region[base.vertices[i]], i);
  std::vector<std::uint8_t> reached(n, 0);
  for (int i = 0; i < v0; ++i) {
    std::vector<int> stack{base.vertices[i]};
    reached[base.vertices[i]] = 1;
    while (!stack.empty()) {
      const Vertex v(static_cast<SurfaceMesh::size_type>(stack.back()));
      stack.pop_back();
      for (Vertex w : mesh.vertices_around_target(mesh.halfedge(v))) {
        const int wi = static_cast<int>(w.idx());
        if (!reached[wi] && base.region[wi] == i) {
          reached[wi] = 1;
          stack.push_back(wi);
        }
      }
    }
  }
  for (int v = 0; v < n; ++v) EXPECT_TRUE(reached[v]) << "vertex " << v << " cut off its region";
  EXPECT_EQ(base.collapses, n - v0);
}

struct Case {
  const char* mesh;
  int target;
};

class BaseMeshOnData : public ::testing::TestWithParam<Case> {};

TEST_P(BaseMeshOnData, KeepsTopologyShapeAndRegions) {
  const SurfaceMesh mesh = testing::load(GetParam().mesh);
  BaseMeshOptions options;
  options.target_faces = GetParam().target;
  const BaseMesh base = simplify_to_base_mesh(mesh, options);
  check_base(mesh, base, options.target_faces);
}

INSTANTIATE_TEST_SUITE_P(Meshes, BaseMeshOnData,
                         ::testing::Values(Case{"fandisk.off", 100}, Case{"fandisk.off", 114},
                                           Case{"elk.off", 100}, Case{"knot1.off", 100},
                                           Case{"eight.off", 100}, Case{"elephant.off", 100},
                                           Case{"holes.off", 100}, Case{"pig.off", 100},
                                           Case{"head.off", 60}, Case{"mushroom.off", 20}),
                         [](const auto& param_info) {
                           std::string name = param_info.param.mesh;
                           name = name.substr(0, name.find('.'));
                           return name + "_" + std::to_string(param_info.param.target);
                         });

TEST(BaseMesh, SameSeedSameOutputOtherSeedValid) {
  const SurfaceMesh mesh = testing::load("knot1.off");
  BaseMeshOptions options;
  const BaseMesh a = simplify_to_base_mesh(mesh, options);
  const BaseMesh b = simplify_to_base_mesh(mesh, options);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.region, b.region);
  options.seed = 12345;
  const BaseMesh c = simplify_to_base_mesh(mesh, options);
  check_base(mesh, c, options.target_faces);
}

TEST(BaseMesh, SeedBreaksTiesOnASymmetricMesh) {
  // A flat grid with integer coordinates: every interior collapse of the same shape has exactly
  // the same cost, so the seed decides between them.
  const int n = 12;
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.emplace_back(i, j, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      triangles.push_back({a, a + 1, a + n + 2});
      triangles.push_back({a, a + n + 2, a + n + 1});
    }
  const SurfaceMesh mesh = testing::make_mesh(points, triangles);
  BaseMeshOptions options;
  options.target_faces = 40;
  std::set<std::vector<int>> outcomes;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    options.seed = seed;
    const BaseMesh base = simplify_to_base_mesh(mesh, options);
    check_base(mesh, base, options.target_faces);
    outcomes.insert(base.vertices);
  }
  EXPECT_GT(outcomes.size(), 1u);
}

TEST(BaseMesh, TargetAboveFaceCountKeepsTheMesh) {
  const SurfaceMesh mesh = testing::load("eight.off");
  BaseMeshOptions options;
  options.target_faces = 100000;
  const BaseMesh base = simplify_to_base_mesh(mesh, options);
  EXPECT_EQ(base.faces.size(), mesh.number_of_faces());
  EXPECT_EQ(base.vertices.size(), mesh.number_of_vertices());
  EXPECT_EQ(base.collapses, 0);
  for (std::size_t v = 0; v < base.region.size(); ++v)
    EXPECT_EQ(base.vertices[base.region[v]], static_cast<int>(v));
}

TEST(BaseMesh, SmallDiscReachesItsTarget) {
  const SurfaceMesh mesh = testing::load("nefertiti.off");
  BaseMeshOptions options;
  options.target_faces = 8;
  const BaseMesh base = simplify_to_base_mesh(mesh, options);
  check_base(mesh, base, options.target_faces);
}

// ---------------------------------------------------------------------------------------------
// Errors

SurfaceMesh tetrahedron(const Vec3& offset) {
  return testing::make_mesh({offset + Vec3(0, 0, 0), offset + Vec3(1, 0, 0), offset + Vec3(0, 1, 0),
                             offset + Vec3(0, 0, 1)},
                            {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

TEST(BaseMesh, TwoComponentsAreATopologyError) {
  const SurfaceMesh mesh = testing::make_mesh(
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(5, 0, 0), Vec3(6, 0, 0),
       Vec3(5, 1, 0), Vec3(5, 0, 1)},
      {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 6, 5}, {4, 5, 7}, {4, 7, 6}, {5, 6, 7}});
  try {
    (void)simplify_to_base_mesh(mesh);
    FAIL() << "no exception";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("2 components"), std::string::npos) << e.what();
  }
}

TEST(BaseMesh, NonFiniteCoordinateIsAnInputError) {
  SurfaceMesh mesh = testing::load("eight.off");
  mesh.point(Vertex(7)) = Point3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_THROW((void)simplify_to_base_mesh(mesh), InputError);
}

TEST(BaseMesh, TooSmallTargetIsAnInputError) {
  BaseMeshOptions options;
  options.target_faces = 3;  // a closed genus-0 surface has at least 4 (the tetrahedron)
  EXPECT_THROW((void)simplify_to_base_mesh(tetrahedron(Vec3::Zero()), options), InputError);
  options.target_faces = 4;
  const BaseMesh tet = simplify_to_base_mesh(tetrahedron(Vec3::Zero()), options);
  EXPECT_EQ(tet.faces.size(), 4u);
  options.target_faces = 13;  // a torus needs 14 (Csaszar's 7-vertex torus)
  try {
    (void)simplify_to_base_mesh(testing::load("knot1.off"), options);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("14"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// base_mesh_from_mesh

//! Same cyclic face (corner order up to rotation).
bool same_face(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  for (int r = 0; r < 3; ++r)
    if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return true;
  return false;
}

TEST(BaseMeshFromMesh, RoundTripsASimplifiedBase) {
  const SurfaceMesh mesh = testing::load("elk.off");
  const BaseMesh simplified = simplify_to_base_mesh(mesh);
  const BaseMesh given = base_mesh_from_mesh(mesh, base_as_mesh(mesh, simplified));
  EXPECT_EQ(given.vertices, simplified.vertices);
  ASSERT_EQ(given.faces.size(), simplified.faces.size());
  for (std::size_t f = 0; f < given.faces.size(); ++f)
    EXPECT_TRUE(same_face(given.faces[f], simplified.faces[f])) << "face " << f;
  EXPECT_EQ(given.genus, 1);
  EXPECT_EQ(given.boundary_loops, 0);
  EXPECT_TRUE(given.warnings.empty());
  EXPECT_EQ(given.region, std::vector<int>(mesh.number_of_vertices(), -1));
}

TEST(BaseMeshFromMesh, FlipsABaseOrientedAgainstTheMesh) {
  const SurfaceMesh mesh = testing::load("holes.off");
  const BaseMesh simplified = simplify_to_base_mesh(mesh);
  BaseMesh reversed = simplified;
  for (auto& f : reversed.faces) std::swap(f[1], f[2]);
  const BaseMesh given = base_mesh_from_mesh(mesh, base_as_mesh(mesh, reversed));
  EXPECT_EQ(given.warnings.size(), 1u);
  ASSERT_EQ(given.faces.size(), simplified.faces.size());
  for (std::size_t f = 0; f < given.faces.size(); ++f)
    EXPECT_TRUE(same_face(given.faces[f], simplified.faces[f])) << "face " << f;
}

TEST(BaseMeshFromMesh, VertexOffTheMeshIsAnInputError) {
  const SurfaceMesh mesh = testing::load("elk.off");
  SurfaceMesh given = base_as_mesh(mesh, simplify_to_base_mesh(mesh));
  const Point3 p = given.point(Vertex(5));
  given.point(Vertex(5)) = Point3(p.x() + 1e-3, p.y(), p.z());
  try {
    (void)base_mesh_from_mesh(mesh, given);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base vertex 5 "), std::string::npos) << e.what();
  }
}

TEST(BaseMeshFromMesh, WrongGenusIsATopologyError) {
  const SurfaceMesh mesh = testing::load("elk.off");  // genus 1
  const std::vector<int> corners = {0, 100, 200, 300};
  std::vector<Vec3> points;
  for (int v : corners) points.push_back(position(mesh, v));
  const SurfaceMesh tet = testing::make_mesh(points, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  try {
    (void)base_mesh_from_mesh(mesh, tet);
    FAIL() << "no exception";
  } catch (const TopologyError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("genus 0"), std::string::npos) << what;
    EXPECT_NE(what.find("genus 1"), std::string::npos) << what;
  }
}

TEST(BaseMeshFromMesh, TwoBaseVerticesOnOneMeshVertexAreAnInputError) {
  const SurfaceMesh mesh = tetrahedron(Vec3::Zero());
  const SurfaceMesh base =
      testing::make_mesh({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 0)},
                         {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  EXPECT_THROW((void)base_mesh_from_mesh(mesh, base), InputError);
}

}  // namespace
}  // namespace mercator
