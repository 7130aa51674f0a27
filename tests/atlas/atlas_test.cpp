// Tests of build_atlas / build_atlas_from_paths (include/mercator/atlas/atlas.hpp, thesis 1.4):
// the patch maps over the base triangles are bijective (Cor. 1.3), continuous across the paths
// (both sides name the same point of the base edge, and lift to the same surface point),
// reproduce every vertex when their barycentric coordinates are lifted back, reproduce planar
// patches exactly (Thm. 1.7), and the charts are disjoint, inside the unit square and sized by
// surface area. First on hand-made paths (subdivided octahedra), then end to end on the shared
// meshes.
#include <mercator/atlas/atlas.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>

#include <Eigen/Geometry>

#include <gtest/gtest.h>
#include <test_data.hpp>

#include "atlas_test_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

namespace mercator {
namespace {

using testing::octahedron_atlas_input;

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Vec3 position(const SurfaceMesh& m, int v) {
  const Point3& p = m.point(Vertex(v));
  return {p.x(), p.y(), p.z()};
}

//! Corners of face f in FlatMesh order (source(halfedge(f)) first), the order of the atlas.
std::array<int, 3> corners(const SurfaceMesh& m, int f) {
  const Halfedge h = m.halfedge(Face(f));
  return {int(m.source(h).idx()), int(m.target(h).idx()), int(m.target(m.next(h)).idx())};
}

//! Barycentric coordinates as a point of the standard triangle (0,0), (1,0), (0,1).
Vec2 plane(const Vec3& b) {
  return {b[1], b[2]};
}

//! Barycentric coordinates of p in the triangle t.
Vec3 barycentric_in(const std::array<Vec2, 3>& t, const Vec2& p) {
  const double det = cross2(t[1] - t[0], t[2] - t[0]);
  const double b1 = cross2(p - t[0], t[2] - t[0]) / det, b2 = cross2(t[1] - t[0], p - t[0]) / det;
  return {1.0 - b1 - b2, b1, b2};
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

bool inside(const std::array<Vec2, 3>& t, const Vec2& p) {
  const Vec3 b = barycentric_in(t, p);
  return b.minCoeff() >= 0.0;
}

//! Euclidean distance of two triangles in the plane (0 when they overlap).
double triangle_distance(const std::array<Vec2, 3>& s, const std::array<Vec2, 3>& t) {
  for (int i = 0; i < 3; ++i) {
    if (inside(s, t[i]) || inside(t, s[i])) return 0.0;
    for (int j = 0; j < 3; ++j)
      if (segments_cross(s[i], s[(i + 1) % 3], t[j], t[(j + 1) % 3])) return 0.0;
  }
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      d = std::min(d, segment_distance(s[i], t[j], t[(j + 1) % 3]));
      d = std::min(d, segment_distance(t[i], s[j], s[(j + 1) % 3]));
    }
  return d;
}

double area(const std::array<Vec2, 3>& t) {
  return 0.5 * cross2(t[1] - t[0], t[2] - t[0]);
}

//! The patch map of one base face as triangles in barycentric coordinates, for point location.
struct PatchMap {
  std::vector<int> faces;
  std::vector<std::array<Vec2, 3>> param;  //!< per face, corners in the standard triangle
};

std::vector<PatchMap> patch_maps(const Atlas& atlas) {
  std::vector<PatchMap> maps(atlas.base.faces.size());
  for (std::size_t f = 0; f < atlas.paths.face_patch.size(); ++f) {
    PatchMap& m = maps[atlas.paths.face_patch[f]];
    m.faces.push_back(static_cast<int>(f));
    const auto& b = atlas.corner_barycentric[f];
    m.param.push_back({plane(b[0]), plane(b[1]), plane(b[2])});
  }
  return maps;
}

//! The point of a base edge at b (one zero coordinate) on a boundary edge of the patch map: the
//! patch face with two corners on that base edge whose segment contains b, interpolated along it
//! (exact; general point location loses accuracy in slivers next to the paths).
std::optional<Vec3> lift_on_edge(const Atlas& atlas, const PatchMap& m, const Vec3& b, int zero) {
  const int along = (zero + 1) % 3;  // the coordinate that moves along the edge
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    const auto c = corners(atlas.paths.refined, m.faces[i]);
    const auto& fb = atlas.corner_barycentric[static_cast<std::size_t>(m.faces[i])];
    for (int k = 0; k < 3; ++k) {
      const Vec3 &p = fb[k], &q = fb[(k + 1) % 3];
      if (p[zero] != 0.0 || q[zero] != 0.0) continue;
      const double lo = std::min(p[along], q[along]), hi = std::max(p[along], q[along]);
      if (b[along] < lo || b[along] > hi || hi == lo) continue;
      const double s = (b[along] - p[along]) / (q[along] - p[along]);
      return (1 - s) * position(atlas.paths.refined, c[k]) +
             s * position(atlas.paths.refined, c[(k + 1) % 3]);
    }
  }
  return std::nullopt;
}

//! The surface point of barycentric coordinates b in base face `patch`: the face of the patch
//! map containing b (with a tolerance), its corners' 3D positions interpolated.
std::optional<Vec3> lift(const Atlas& atlas, const std::vector<PatchMap>& maps, int patch,
                         const Vec3& b) {
  const PatchMap& m = maps[patch];
  for (int zero = 0; zero < 3; ++zero)
    if (b[zero] == 0.0) return lift_on_edge(atlas, m, b, zero);
  int best = -1;
  double best_min = -std::numeric_limits<double>::infinity();
  Vec3 best_lambda = Vec3::Zero();
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    const Vec3 lambda = barycentric_in(m.param[i], plane(b));
    if (lambda.minCoeff() > best_min) {
      best_min = lambda.minCoeff();
      best = static_cast<int>(i);
      best_lambda = lambda;
    }
  }
  if (best < 0 || best_min < -1e-9) return std::nullopt;
  const auto c = corners(atlas.paths.refined, m.faces[best]);
  return best_lambda[0] * position(atlas.paths.refined, c[0]) +
         best_lambda[1] * position(atlas.paths.refined, c[1]) +
         best_lambda[2] * position(atlas.paths.refined, c[2]);
}

//! Everything the atlas promises (thesis 1.4), checked from its fields alone.
//! \param stride lift every stride-th vertex only (point location is brute force per patch)
void expect_valid_atlas(const Atlas& atlas, double padding, int stride = 1, unsigned seed = 7) {
  const SurfaceMesh& mesh = atlas.paths.refined;
  const int nv = static_cast<int>(mesh.number_of_vertices());
  const int nf = static_cast<int>(mesh.number_of_faces());
  const int np = static_cast<int>(atlas.base.faces.size());
  const double scale = bounding_box(mesh).diagonal();
  ASSERT_EQ(atlas.corner_barycentric.size(), std::size_t(nf));
  ASSERT_EQ(atlas.corner_uv.size(), std::size_t(nf));
  ASSERT_EQ(atlas.vertex_base_face.size(), std::size_t(nv));
  ASSERT_EQ(atlas.charts.size(), std::size_t(np));

  // Bijective patch maps (Cor. 1.3): no flipped triangle anywhere.
  EXPECT_EQ(atlas.flipped_triangles, 0);
  for (const AtlasChart& c : atlas.charts) EXPECT_EQ(c.flipped_triangles, 0) << c.base_face;

  // Where each vertex lies: base vertex, inside one path, or inside one patch.
  std::vector<int> base_of(nv, -1), path_of(nv, -1);
  for (std::size_t b = 0; b < atlas.base.vertices.size(); ++b) base_of[atlas.base.vertices[b]] = b;
  for (std::size_t e = 0; e < atlas.paths.paths.size(); ++e)
    for (std::size_t k = 1; k + 1 < atlas.paths.paths[e].size(); ++k)
      path_of[atlas.paths.paths[e][k]] = static_cast<int>(e);
  std::map<std::pair<int, int>, std::set<int>> faces_of_edge;
  std::vector<std::set<int>> faces_of_base_vertex(atlas.base.vertices.size());
  for (int i = 0; i < np; ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = atlas.base.faces[i][k], b = atlas.base.faces[i][(k + 1) % 3];
      faces_of_edge[{std::min(a, b), std::max(a, b)}].insert(i);
      faces_of_base_vertex[a].insert(i);
    }
  std::vector<std::set<int>> patches_of(nv);
  for (int f = 0; f < nf; ++f)
    for (int v : corners(mesh, f)) patches_of[v].insert(atlas.paths.face_patch[f]);
  int wrong_membership = 0;
  for (int v = 0; v < nv; ++v) {
    std::set<int> expected;
    if (base_of[v] >= 0) {
      expected = faces_of_base_vertex[base_of[v]];
    } else if (path_of[v] >= 0) {
      const auto [a, b] = atlas.paths.base_edges[path_of[v]];
      expected = faces_of_edge[{a, b}];
    } else if (patches_of[v].size() == 1) {
      expected = patches_of[v];
    }
    wrong_membership += patches_of[v] != expected;
  }
  EXPECT_EQ(wrong_membership, 0);

  // Barycentric coordinates: in the base triangle, zero on the opposite corner for path
  // vertices, a unit vector at base vertices, positive inside (convex combinations).
  int bad_bary = 0;
  for (int f = 0; f < nf; ++f) {
    const auto c = corners(mesh, f);
    const auto& face = atlas.base.faces[atlas.paths.face_patch[f]];
    for (int k = 0; k < 3; ++k) {
      const Vec3& b = atlas.corner_barycentric[f][k];
      bad_bary += std::abs(b.sum() - 1.0) > 1e-12 || b.minCoeff() < -1e-12;
      if (base_of[c[k]] >= 0) {
        const int j = int(std::find(face.begin(), face.end(), base_of[c[k]]) - face.begin());
        bad_bary += j == 3 || b[j] != 1.0;
      } else if (path_of[c[k]] >= 0) {
        const auto [a, e] = atlas.paths.base_edges[path_of[c[k]]];
        const int ja = int(std::find(face.begin(), face.end(), a) - face.begin());
        const int je = int(std::find(face.begin(), face.end(), e) - face.begin());
        bad_bary += ja == 3 || je == 3 || b[3 - ja - je] != 0.0 || !(b[ja] > 0 && b[je] > 0);
      } else {
        bad_bary += !(b.minCoeff() > 0.0);
      }
    }
  }
  EXPECT_EQ(bad_bary, 0);

  // Continuity: every corner at a path vertex names the same point of the base edge, and that
  // point is the chord-length parameter of the path (thesis 1.2.1), computed here independently.
  double worst_t = 0.0;
  std::vector<double> chord(nv, -1.0);
  for (std::size_t e = 0; e < atlas.paths.paths.size(); ++e) {
    const std::vector<int>& p = atlas.paths.paths[e];
    double total = 0;
    for (std::size_t k = 1; k < p.size(); ++k)
      total += (position(mesh, p[k]) - position(mesh, p[k - 1])).norm();
    double s = 0;
    for (std::size_t k = 1; k + 1 < p.size(); ++k) {
      s += (position(mesh, p[k]) - position(mesh, p[k - 1])).norm();
      chord[p[k]] = s / total;
    }
  }
  for (int f = 0; f < nf; ++f) {
    const auto c = corners(mesh, f);
    const auto& face = atlas.base.faces[atlas.paths.face_patch[f]];
    for (int k = 0; k < 3; ++k) {
      if (path_of[c[k]] < 0) continue;
      const int hi = atlas.paths.base_edges[path_of[c[k]]][1];
      const int j = int(std::find(face.begin(), face.end(), hi) - face.begin());
      worst_t = std::max(worst_t, std::abs(atlas.corner_barycentric[f][k][j] - chord[c[k]]));
    }
  }
  EXPECT_LT(worst_t, 1e-9);

  // vertex_base_face / vertex_barycentric: one of the patches of the vertex, the same
  // coordinates as its corners there.
  for (int f = 0; f < nf; ++f) {
    const auto c = corners(mesh, f);
    for (int k = 0; k < 3; ++k)
      if (atlas.vertex_base_face[c[k]] == atlas.paths.face_patch[f]) {
        ASSERT_LT((atlas.vertex_barycentric[c[k]] - atlas.corner_barycentric[f][k]).norm(), 1e-15);
      }
  }
  for (int v = 0; v < nv; ++v) ASSERT_TRUE(patches_of[v].count(atlas.vertex_base_face[v])) << v;

  // Each patch map covers its base triangle exactly once: all parameter triangles positive and
  // their areas sum to the triangle's (with the boundary mapped onto the triangle's boundary,
  // the degree argument makes the map bijective).
  const std::vector<PatchMap> maps = patch_maps(atlas);
  for (int i = 0; i < np; ++i) {
    double sum = 0.0;
    int nonpositive = 0;
    for (const auto& t : maps[i].param) {
      sum += area(t);
      nonpositive += !(area(t) > 0.0);
    }
    EXPECT_EQ(nonpositive, 0) << "patch " << i;
    EXPECT_NEAR(sum, 0.5, 1e-9) << "patch " << i;
  }

  // Lifting: the barycentric coordinates of every vertex, located in its patch map and
  // interpolated, give back the vertex (1e-9).
  double worst_lift = 0.0;
  for (int v = 0; v < nv; v += stride) {
    const auto p = lift(atlas, maps, atlas.vertex_base_face[v], atlas.vertex_barycentric[v]);
    ASSERT_TRUE(p.has_value()) << v;
    worst_lift = std::max(worst_lift, (*p - position(mesh, v)).norm());
  }
  EXPECT_LT(worst_lift, 1e-9 * scale);

  // Continuity of the lifted map: random points of each inner base edge lift to the same
  // surface point from both adjacent patches.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_seam = 0.0;
  for (const auto& [edge, faces] : faces_of_edge) {
    if (faces.size() != 2) continue;
    for (int sample = 0; sample < 3; ++sample) {
      const double t = unit(rng);
      std::vector<Vec3> lifted;
      for (int i : faces) {
        const auto& face = atlas.base.faces[i];
        Vec3 b = Vec3::Zero();
        b[std::find(face.begin(), face.end(), edge.first) - face.begin()] = 1.0 - t;
        b[std::find(face.begin(), face.end(), edge.second) - face.begin()] = t;
        const auto p = lift(atlas, maps, i, b);
        ASSERT_TRUE(p.has_value());
        lifted.push_back(*p);
      }
      worst_seam = std::max(worst_seam, (lifted[0] - lifted[1]).norm());
    }
  }
  EXPECT_LT(worst_seam, 1e-9 * scale);

  // Charts: counter-clockwise, inside [0,1]^2, at least `padding` apart, area proportional to
  // the patch's surface area, the base triangle's shape.
  std::vector<std::array<Vec2, 3>> charts;
  double ratio_min = std::numeric_limits<double>::infinity(), ratio_max = 0.0;
  for (const AtlasChart& c : atlas.charts) {
    charts.push_back(c.corners);
    EXPECT_GT(area(c.corners), 0.0);
    for (const Vec2& p : c.corners) {
      EXPECT_GE(p.minCoeff(), padding * (1 - 1e-9));
      EXPECT_LE(p.maxCoeff(), 1.0 - padding * (1 - 1e-9));
    }
    const double r = area(c.corners) / c.surface_area;
    ratio_min = std::min(ratio_min, r);
    ratio_max = std::max(ratio_max, r);
    const auto& face = atlas.base.faces[c.base_face];
    std::array<double, 3> edge_ratio{};
    for (int k = 0; k < 3; ++k)
      edge_ratio[k] = (c.corners[(k + 1) % 3] - c.corners[k]).norm() /
                      (position(mesh, atlas.base.vertices[face[(k + 1) % 3]]) -
                       position(mesh, atlas.base.vertices[face[k]]))
                          .norm();
    const Vec3 a = position(mesh, atlas.base.vertices[face[0]]);
    const Vec3 b = position(mesh, atlas.base.vertices[face[1]]);
    const Vec3 d = position(mesh, atlas.base.vertices[face[2]]);
    const double longest = std::max({(b - a).norm(), (d - b).norm(), (a - d).norm()});
    if ((b - a).cross(d - a).norm() > 1e-12 * longest * longest) {  // else: equilateral stand-in
      EXPECT_NEAR(edge_ratio[1] / edge_ratio[0], 1.0, 1e-9);
      EXPECT_NEAR(edge_ratio[2] / edge_ratio[0], 1.0, 1e-9);
    }
  }
  EXPECT_NEAR(ratio_max / ratio_min, 1.0, 1e-9);
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < charts.size(); ++i)
    for (std::size_t j = i + 1; j < charts.size(); ++j)
      closest = std::min(closest, triangle_distance(charts[i], charts[j]));
  if (charts.size() > 1) {
    EXPECT_GE(closest, padding * (1 - 1e-6));
  }

  // corner_uv is the chart's affine image of corner_barycentric.
  double worst_uv = 0.0;
  for (int f = 0; f < nf; ++f) {
    const auto& c = atlas.charts[atlas.paths.face_patch[f]].corners;
    for (int k = 0; k < 3; ++k) {
      const Vec3& b = atlas.corner_barycentric[f][k];
      worst_uv = std::max(
          worst_uv, (atlas.corner_uv[f][k] - (b[0] * c[0] + b[1] * c[1] + b[2] * c[2])).norm());
    }
  }
  EXPECT_LT(worst_uv, 1e-12);
  // E_M per patch = the sum of its faces' E_2 >= 2 (degenerate faces, NaN, left out).
  std::vector<double> mips(np, 0.0);
  int below_two = 0;
  for (int f = 0; f < nf; ++f) {
    const double e = atlas.face_mips[f];
    if (std::isnan(e)) continue;
    below_two += !(e >= 2.0 * (1 - 1e-12));
    mips[atlas.paths.face_patch[f]] += e;
  }
  EXPECT_EQ(below_two, 0);
  for (int i = 0; i < np; ++i)
    EXPECT_NEAR(atlas.charts[i].mips_energy, mips[i], 1e-9 * mips[i]) << "patch " << i;
}

// ---------------------------------------------------------------- hand-made paths

TEST(AtlasPatchMaps, SphericalOctahedronGivesAValidAtlas) {
  testing::OctahedronAtlasInput in = octahedron_atlas_input(0, 4, true);
  AtlasOptions options;
  std::vector<std::string> stages;
  options.progress = [&](const std::string& stage, double fraction) {
    EXPECT_GE(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
    if (stages.empty() || stages.back() != stage) stages.push_back(stage);
  };
  const Atlas atlas = build_atlas_from_paths(in.base, in.paths, options);
  expect_valid_atlas(atlas, options.chart_padding);
  EXPECT_EQ(stages, (std::vector<std::string>{"patch maps", "packing"}));
  EXPECT_EQ(atlas.charts.size(), 8u);
  for (const AtlasChart& c : atlas.charts) {
    EXPECT_EQ(c.faces, 256);
    EXPECT_EQ(c.vertices, 153);                                        // (16 + 1)(16 + 2) / 2
    EXPECT_NEAR(c.surface_area, atlas.charts[0].surface_area, 1e-12);  // symmetric
  }
}

// pack = false: the same patch maps, no packing stage, no packed corners.
TEST(AtlasPatchMaps, WithoutPackingTheSamePatchMaps) {
  testing::OctahedronAtlasInput in = octahedron_atlas_input(0, 4, true);
  const Atlas packed = build_atlas_from_paths(in.base, in.paths, AtlasOptions{});
  AtlasOptions options;
  options.pack = false;
  std::vector<std::string> stages;
  options.progress = [&](const std::string& stage, double) {
    if (stages.empty() || stages.back() != stage) stages.push_back(stage);
  };
  const Atlas atlas = build_atlas_from_paths(in.base, in.paths, options);
  EXPECT_EQ(stages, (std::vector<std::string>{"patch maps"}));
  EXPECT_TRUE(atlas.corner_uv.empty());
  EXPECT_FALSE(packed.corner_uv.empty());
  EXPECT_EQ(atlas.corner_barycentric, packed.corner_barycentric);
  ASSERT_EQ(atlas.charts.size(), packed.charts.size());
  for (const AtlasChart& c : atlas.charts)
    for (const Vec2& corner : c.corners) EXPECT_EQ(corner, Vec2::Zero());
}

TEST(AtlasPatchMaps, ManyChartsOnASphereAndAHemisphereWithBoundary) {
  for (bool half : {false, true}) {
    SCOPED_TRACE(half ? "hemisphere" : "sphere");
    testing::OctahedronAtlasInput in = octahedron_atlas_input(2, 1, true, half);
    AtlasOptions options;
    options.chart_padding = 0.004;
    const Atlas atlas = build_atlas_from_paths(in.base, in.paths, options);
    EXPECT_EQ(atlas.charts.size(), half ? 64u : 128u);
    expect_valid_atlas(atlas, options.chart_padding);
  }
}

TEST(AtlasPatchMaps, PlanarPatchesAreReproducedExactly) {
  // Thm. 1.7: over a flat octahedron each patch is its base triangle, subdivided; the
  // shape-preserving map with the chord-length boundary (uniform here) is the identity, so
  // every vertex gets its grid coordinates and every face E_2 = 2 (a similarity).
  const int levels = 3, n = 1 << levels;
  testing::OctahedronAtlasInput in = octahedron_atlas_input(0, levels, false);
  const Atlas atlas = build_atlas_from_paths(in.base, in.paths);
  expect_valid_atlas(atlas, AtlasOptions{}.chart_padding);
  double worst = 0.0;
  for (int f = 0; f < int(in.mesh.number_of_faces()); ++f) {
    const auto c = corners(in.mesh, f);
    const auto& face = in.base.faces[in.paths.face_patch[f]];
    for (int k = 0; k < 3; ++k) {
      // the vertex is sum_j b_j corner_j, and b is a multiple of 1/n
      const Vec3& b = atlas.corner_barycentric[f][k];
      Vec3 p = Vec3::Zero();
      for (int j = 0; j < 3; ++j) p += b[j] * position(in.mesh, face[j]);
      worst = std::max(worst, (p - position(in.mesh, c[k])).norm());
      for (int j = 0; j < 3; ++j)
        worst = std::max(worst, std::abs(b[j] * n - std::round(b[j] * n)));
    }
  }
  EXPECT_LT(worst, 1e-12);
  for (const AtlasChart& c : atlas.charts) EXPECT_NEAR(c.mips_energy, 2.0 * c.faces, 1e-9);
  for (double e : atlas.face_mips) EXPECT_NEAR(e, 2.0, 1e-9);
}

TEST(AtlasPatchMaps, SameInputGivesTheSameAtlas) {
  testing::OctahedronAtlasInput in = octahedron_atlas_input(1, 2, true);
  const Atlas a = build_atlas_from_paths(in.base, in.paths);
  const Atlas b = build_atlas_from_paths(in.base, in.paths);
  ASSERT_EQ(a.corner_uv.size(), b.corner_uv.size());
  for (std::size_t f = 0; f < a.corner_uv.size(); ++f)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a.corner_uv[f][k], b.corner_uv[f][k]);
}

TEST(AtlasPatchMaps, InconsistentPathsAreRejected) {
  const testing::OctahedronAtlasInput in = octahedron_atlas_input(0, 2, true);
  {
    SurfacePaths p = in.paths;
    p.face_patch.pop_back();
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), InputError);
  }
  {
    SurfacePaths p = in.paths;
    p.face_patch[0] = 99;
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), InputError);
  }
  {
    SurfacePaths p = in.paths;
    std::reverse(p.paths[0].begin(), p.paths[0].end());  // must run from a to b
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), InputError);
  }
  {
    SurfacePaths p = in.paths;
    p.paths[1][1] = p.paths[0][1];  // two paths through one vertex
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), InputError);
  }
  {
    SurfacePaths p = in.paths;
    p.paths.pop_back();
    p.base_edges.pop_back();  // a base face edge without a path
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), InputError);
  }
  {
    SurfacePaths p = in.paths;
    // a face next to a path moved into the patch across it: the patches are no longer
    // bounded by their paths
    const int f = 0;
    p.face_patch[f] = (p.face_patch[f] + 4) % 8;
    EXPECT_THROW((void)build_atlas_from_paths(in.base, p), SolverError);
  }
  {
    AtlasOptions options;
    options.chart_padding = 0.5;
    EXPECT_THROW((void)build_atlas_from_paths(in.base, in.paths, options), InputError);
  }
}

// ---------------------------------------------------------------- end to end, shared meshes

//! The base mesh as a mesh of its own (vertices at their mesh positions).
SurfaceMesh base_surface(const Atlas& atlas, bool& manifold) {
  SurfaceMesh base;
  for (int v : atlas.base.vertices) base.add_vertex(atlas.paths.refined.point(Vertex(v)));
  manifold = true;
  for (const auto& f : atlas.base.faces)
    manifold &= base.add_face(Vertex(f[0]), Vertex(f[1]), Vertex(f[2])) != base.null_face();
  return base;
}

struct SharedCase {
  const char* name;
  int base_faces;
  bool repeat;  //!< build twice and compare (same seed, same atlas)
};

class AtlasEndToEnd : public ::testing::TestWithParam<SharedCase> {};

TEST_P(AtlasEndToEnd, BaseTopologyBijectiveContinuousLiftsAndPacks) {
  const SharedCase c = GetParam();
  const ReadMeshResult in = read_mesh(testing::mesh_path(c.name));
  AtlasOptions options;
  options.base.target_faces = c.base_faces;
  const Atlas atlas = build_atlas(in.mesh, options);

  // The base mesh: manifold, the input's topology; its vertices are input vertices, and T'
  // starts with the input's vertices, unmoved.
  bool manifold = false;
  const SurfaceMesh base = base_surface(atlas, manifold);
  EXPECT_TRUE(manifold);
  EXPECT_EQ(genus(base), genus(in.mesh));
  EXPECT_EQ(boundary_loops(base).size(), boundary_loops(in.mesh).size());
  EXPECT_EQ(connected_components(base), 1);
  EXPECT_EQ(atlas.base.genus, genus(in.mesh));
  EXPECT_LE(int(atlas.base.faces.size()), c.base_faces);
  ASSERT_GE(atlas.paths.refined.number_of_vertices(), in.mesh.number_of_vertices());
  for (const Vertex v : in.mesh.vertices())
    ASSERT_EQ(atlas.paths.refined.point(v), in.mesh.point(v));
  EXPECT_EQ(genus(atlas.paths.refined), genus(in.mesh));
  EXPECT_GT(atlas.seconds_total, 0.0);
  // The refinement keeps edges of a sane length (knot1 once got 1e-11 edges from repeated
  // straightening, and degenerate patch triangles with them).
  auto edge_lengths = [](const SurfaceMesh& m) {
    double shortest = std::numeric_limits<double>::infinity(), sum = 0.0;
    for (const Edge e : m.edges()) {
      const double l = std::sqrt(CGAL::squared_distance(m.point(m.source(m.halfedge(e))),
                                                        m.point(m.target(m.halfedge(e)))));
      shortest = std::min(shortest, l);
      sum += l;
    }
    return std::pair{shortest, sum / static_cast<double>(m.number_of_edges())};
  };
  const double mean_input = edge_lengths(in.mesh).second;
  EXPECT_GT(edge_lengths(atlas.paths.refined).first, 1e-4 * mean_input);

  expect_valid_atlas(atlas, options.chart_padding, 5);

  // The same seed gives the same atlas.
  if (!c.repeat) return;
  const Atlas again = build_atlas(in.mesh, options);
  ASSERT_EQ(again.corner_uv.size(), atlas.corner_uv.size());
  EXPECT_EQ(again.base.faces, atlas.base.faces);
  EXPECT_EQ(again.paths.paths, atlas.paths.paths);
  bool same = true;
  for (std::size_t f = 0; f < atlas.corner_uv.size(); ++f)
    for (int k = 0; k < 3; ++k) same &= again.corner_uv[f][k] == atlas.corner_uv[f][k];
  EXPECT_TRUE(same);
}

INSTANTIATE_TEST_SUITE_P(
    Atlas, AtlasEndToEnd,
    ::testing::Values(SharedCase{"fandisk.off", 114, false},  // the thesis's base (Fig. 1.40)
                      SharedCase{"elk.off", 100, false}, SharedCase{"knot1.off", 100, false},
                      SharedCase{"eight.off", 60, true}, SharedCase{"elephant.off", 100, false},
                      SharedCase{"holes.off", 100, true}),
    [](const ::testing::TestParamInfo<SharedCase>& param_info) {
      std::string name = param_info.param.name;
      name = name.substr(0, name.find('.'));
      return name;
    });

TEST(AtlasEndToEnd, GivenBaseMeshIsUsedAsItIs) {
  const ReadMeshResult in = read_mesh(testing::mesh_path("eight.off"));
  AtlasOptions options;
  options.base.target_faces = 60;
  const Atlas first = build_atlas(in.mesh, options);
  bool manifold = false;
  const SurfaceMesh base_mesh = base_surface(first, manifold);
  const BaseMesh base = base_mesh_from_mesh(in.mesh, base_mesh);
  const Atlas atlas = build_atlas(in.mesh, base, options);
  EXPECT_EQ(atlas.base.faces.size(), first.base.faces.size());
  for (std::size_t i = 0; i < base.vertices.size(); ++i)
    EXPECT_EQ(in.mesh.point(Vertex(base.vertices[i])), base_mesh.point(Vertex(int(i))));
  expect_valid_atlas(atlas, options.chart_padding);
}

}  // namespace
}  // namespace mercator
