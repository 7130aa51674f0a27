// Triangle soups: validation, and the build of a manifold, oriented SurfaceMesh with repairs.
//
// Both validation and the build work on an edge table made by bucketing the faces' sides by their
// smaller vertex (a counting sort, O(F)), so a clean million-face soup is checked and turned into
// a Surface_mesh in a few linear passes. Repairs (non-manifold edges and vertices, orientation)
// only run when that check fails.
#include <mercator/core/polygon_soup.hpp>
#include <mercator/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

namespace mercator {

namespace {

using Tri = std::array<int, 3>;

//! Side s = 3f + i of a face is its directed edge corner i -> corner i+1.
inline int side_from(const std::vector<Tri>& t, int s) {
  return t[s / 3][s % 3];
}
inline int side_to(const std::vector<Tri>& t, int s) {
  return t[s / 3][(s % 3 + 1) % 3];
}

//! Undirected edges of a soup: the sides of each edge stored contiguously.
struct EdgeTable {
  std::vector<int> offsets;  //!< edge e has sides sides[offsets[e] .. offsets[e+1])
  std::vector<int> sides;
  [[nodiscard]] int num_edges() const { return static_cast<int>(offsets.size()) - 1; }
  [[nodiscard]] int count(int e) const { return offsets[e + 1] - offsets[e]; }
};

//! Groups the sides of the faces not marked in `skip` by undirected edge. Edges come out ordered
//! by (smaller vertex, larger vertex), sides of one edge by side index.
EdgeTable build_edge_table(std::size_t num_points, const std::vector<Tri>& tris,
                           const std::vector<std::uint8_t>* skip) {
  const std::size_t nf = tris.size();
  std::vector<int> bucket(num_points + 1, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (skip && (*skip)[f]) continue;
    for (int i = 0; i < 3; ++i) ++bucket[std::min(tris[f][i], tris[f][(i + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < num_points; ++v) bucket[v + 1] += bucket[v];
  // key = (larger vertex << 32) | side: sorting a bucket by key orders it by edge, then side.
  std::vector<std::uint64_t> keys(static_cast<std::size_t>(bucket[num_points]));
  {
    std::vector<int> fill(bucket.begin(), bucket.end() - 1);
    for (std::size_t f = 0; f < nf; ++f) {
      if (skip && (*skip)[f]) continue;
      for (int i = 0; i < 3; ++i) {
        const int a = tris[f][i], b = tris[f][(i + 1) % 3];
        keys[fill[std::min(a, b)]++] = (static_cast<std::uint64_t>(std::max(a, b)) << 32) |
                                       static_cast<std::uint32_t>(3 * f + i);
      }
    }
  }
  EdgeTable table;
  table.offsets.reserve(keys.size() / 2 + 2);
  table.sides.resize(keys.size());
  for (std::size_t v = 0; v < num_points; ++v) {
    const int b = bucket[v], e = bucket[v + 1];
    // Buckets are small (about three sides per vertex): insertion sort.
    for (int i = b + 1; i < e; ++i) {
      const std::uint64_t k = keys[i];
      int j = i - 1;
      while (j >= b && keys[j] > k) {
        keys[j + 1] = keys[j];
        --j;
      }
      keys[j + 1] = k;
    }
    for (int i = b; i < e; ++i) {
      if (i == b || (keys[i] >> 32) != (keys[i - 1] >> 32)) table.offsets.push_back(i);
      table.sides[i] = static_cast<int>(keys[i] & 0xffffffffu);
    }
  }
  table.offsets.push_back(static_cast<int>(keys.size()));
  return table;
}

//! Collects the ids of one kind of problem; keeps the ten smallest.
struct IssueCollector {
  std::size_t count = 0;
  std::vector<std::size_t> ids;
  void add(std::size_t id) {
    ++count;
    ids.push_back(id);
  }
  void add_id_only(std::size_t id) { ids.push_back(id); }
  ValidationIssue finish() {
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    if (ids.size() > 10) ids.resize(10);
    return {count, std::move(ids)};
  }
};

bool finite(const Point3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

//! Squared diagonal of the bounding box of the finite points.
double squared_diagonal(const std::vector<Point3>& pts) {
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  bool any = false;
  for (const Point3& p : pts) {
    if (!finite(p)) continue;
    any = true;
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  if (!any) return 0.0;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return d2;
}

double triangle_area(const Point3& a, const Point3& b, const Point3& c) {
  const double ux = b.x() - a.x(), uy = b.y() - a.y(), uz = b.z() - a.z();
  const double vx = c.x() - a.x(), vy = c.y() - a.y(), vz = c.z() - a.z();
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  return 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
}

bool repeated_corner(const Tri& t) {
  return t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
}

//! For each point, the smallest index of a point with exactly the same coordinates (itself when it
//! is the first); non-finite points are their own representatives. Points are bucketed by a hash
//! of their coordinates (sorting 64-bit keys is much faster than sorting points), then each bucket
//! of equal hashes is sorted exactly.
std::vector<int> coincident_representatives(const std::vector<Point3>& pts) {
  auto bits = [](double x) {
    if (x == 0.0) x = 0.0;  // -0 == +0
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  auto mix = [](std::uint64_t h) {  // splitmix64 finalizer
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    return h ^ (h >> 31);
  };
  std::vector<std::pair<std::uint64_t, int>> keys;
  keys.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Point3& p = pts[i];
    if (!finite(p)) continue;
    const std::uint64_t h = mix(mix(mix(bits(p.x())) ^ bits(p.y())) ^ bits(p.z()));
    keys.emplace_back(h, static_cast<int>(i));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int> rep(pts.size());
  std::iota(rep.begin(), rep.end(), 0);
  auto less = [&](int a, int b) {
    const Point3 &p = pts[a], &q = pts[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::vector<int> run;
  for (std::size_t b = 0; b < keys.size();) {
    std::size_t e = b + 1;
    while (e < keys.size() && keys[e].first == keys[b].first) ++e;
    if (e - b > 1) {
      run.clear();
      for (std::size_t k = b; k < e; ++k) run.push_back(keys[k].second);
      std::sort(run.begin(), run.end(), less);
      for (std::size_t k = 1; k < run.size(); ++k)
        if (pts[run[k - 1]] == pts[run[k]]) rep[run[k]] = rep[run[k - 1]];
    }
    b = e;
  }
  return rep;
}

//! Small union-find over 0..n-1.
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;  // the smaller index is the root
  }
};

}  // namespace

bool ValidationReport::clean() const {
  return non_manifold_edges.count == 0 && non_manifold_vertices.count == 0 &&
         degenerate_faces.count == 0 && duplicate_vertices.count == 0 &&
         isolated_vertices.count == 0 && non_finite_coordinates.count == 0 &&
         inconsistent_orientation.count == 0 && out_of_range_indices.count == 0;
}

ValidationReport validate(const PolygonSoup& soup) {
  ValidationReport report;
  const std::size_t nv = soup.points.size();
  const std::size_t nf = soup.triangles.size();
  const auto& tris = soup.triangles;

  IssueCollector non_finite, duplicates, isolated, out_of_range, degenerate, nm_edges, nm_vertices,
      orientation;
  for (std::size_t v = 0; v < nv; ++v)
    if (!finite(soup.points[v])) non_finite.add(v);
  const std::vector<int> rep = coincident_representatives(soup.points);
  for (std::size_t v = 0; v < nv; ++v)
    if (rep[v] != static_cast<int>(v)) duplicates.add(v);

  // Faces that take part in the edge and vertex analysis: indices in range, three corners.
  std::vector<std::uint8_t> skip(nf, 0);
  std::vector<std::uint8_t> used(nv, 0);
  const double area_tolerance = 1e-14 * squared_diagonal(soup.points);
  for (std::size_t f = 0; f < nf; ++f) {
    const Tri& t = tris[f];
    bool in_range = true;
    for (int i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= nv) in_range = false;
    if (!in_range) {
      out_of_range.add(f);
      skip[f] = 1;
      continue;
    }
    for (int i : t) used[i] = 1;
    if (repeated_corner(t)) {
      degenerate.add(f);
      skip[f] = 1;
      continue;
    }
    const double area = triangle_area(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]]);
    if (area <= area_tolerance) degenerate.add(f);  // NaN area compares false: not counted
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (!used[v]) isolated.add(v);

  const EdgeTable edges = build_edge_table(nv, tris, &skip);
  for (int e = 0; e < edges.num_edges(); ++e) {
    const int c = edges.count(e);
    const int* s = &edges.sides[edges.offsets[e]];
    if (c >= 3) {
      nm_edges.add(static_cast<std::size_t>(s[0] / 3));
    } else if (c == 2 && side_from(tris, s[0]) == side_from(tris, s[1])) {
      orientation.add(static_cast<std::size_t>(s[0] / 3));
      orientation.add_id_only(static_cast<std::size_t>(s[1] / 3));
    }
  }

  // Bowties: the faces around v, linked through their edges at v, form several fans. The faces
  // are the edges of v's link graph (on the neighbours of v); count its components.
  std::vector<int> vf_offsets(nv + 1, 0);
  for (std::size_t f = 0; f < nf; ++f)
    if (!skip[f])
      for (int i : tris[f]) ++vf_offsets[i + 1];
  for (std::size_t v = 0; v < nv; ++v) vf_offsets[v + 1] += vf_offsets[v];
  std::vector<int> vf(static_cast<std::size_t>(vf_offsets[nv]));
  {
    std::vector<int> fill(vf_offsets.begin(), vf_offsets.end() - 1);
    for (std::size_t f = 0; f < nf; ++f)
      if (!skip[f])
        for (int i : tris[f]) vf[fill[i]++] = static_cast<int>(f);
  }
  std::vector<int> nbrs;
  std::vector<int> parent;
  for (std::size_t v = 0; v < nv; ++v) {
    const int b = vf_offsets[v], e = vf_offsets[v + 1];
    if (e - b < 2) continue;
    nbrs.clear();
    for (int k = b; k < e; ++k)
      for (int i : tris[vf[k]])
        if (i != static_cast<int>(v)) nbrs.push_back(i);
    std::sort(nbrs.begin(), nbrs.end());
    nbrs.erase(std::unique(nbrs.begin(), nbrs.end()), nbrs.end());
    parent.resize(nbrs.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    auto local = [&](int w) {
      return static_cast<int>(std::lower_bound(nbrs.begin(), nbrs.end(), w) - nbrs.begin());
    };
    int components = static_cast<int>(nbrs.size());
    for (int k = b; k < e; ++k) {
      int ends[2], n = 0;
      for (int i : tris[vf[k]])
        if (i != static_cast<int>(v)) ends[n++] = local(i);
      const int ra = find(ends[0]), rb = find(ends[1]);
      if (ra != rb) {
        parent[ra] = rb;
        --components;
      }
    }
    if (components > 1) nm_vertices.add(v);
  }

  report.non_manifold_edges = nm_edges.finish();
  report.non_manifold_vertices = nm_vertices.finish();
  report.degenerate_faces = degenerate.finish();
  report.duplicate_vertices = duplicates.finish();
  report.isolated_vertices = isolated.finish();
  report.non_finite_coordinates = non_finite.finish();
  report.inconsistent_orientation = orientation.finish();
  report.out_of_range_indices = out_of_range.finish();
  return report;
}

namespace {

//! What stopped a direct build: sides on edges that are non-manifold or used twice in the same
//! direction, and vertices where several fans meet.
struct BuildProblems {
  std::vector<int> bad_sides;
  std::vector<int> bad_vertices;
  [[nodiscard]] bool none() const { return bad_sides.empty() && bad_vertices.empty(); }
};

//! Builds `mesh` directly from halfedge connectivity when the soup is an oriented manifold
//! (every edge has one face, or two using it in opposite directions; every vertex one fan).
//! Otherwise returns the problems and leaves `mesh` unspecified. Face f gets halfedge(f) = the
//! halfedge from corner 0 to corner 1, vertex i is vertex i.
BuildProblems try_build_direct(const std::vector<Point3>& pts, const std::vector<Tri>& tris,
                               SurfaceMesh& mesh) {
  BuildProblems problems;
  const std::size_t nv = pts.size();
  const std::size_t nf = tris.size();
  const EdgeTable edges = build_edge_table(nv, tris, nullptr);
  const int ne = edges.num_edges();
  for (int e = 0; e < ne; ++e) {
    const int c = edges.count(e);
    const int* s = &edges.sides[edges.offsets[e]];
    if (c > 2 || (c == 2 && side_from(tris, s[0]) == side_from(tris, s[1])))
      for (int k = 0; k < c; ++k) problems.bad_sides.push_back(s[k]);
  }
  if (!problems.none()) return problems;

  // A vertex with two outgoing border halfedges is a bowtie between two open fans.
  // (With consistent orientation every vertex has as many border halfedges in as out; checked
  // anyway, the border cycles below rely on it.)
  std::vector<int> border_out(nv, 0), border_in(nv, 0);
  for (int e = 0; e < ne; ++e)
    if (edges.count(e) == 1) {
      const int s = edges.sides[edges.offsets[e]];
      ++border_out[side_to(tris, s)];
      ++border_in[side_from(tris, s)];
    }
  for (std::size_t v = 0; v < nv; ++v)
    if (border_out[v] > 1 || border_in[v] != border_out[v])
      problems.bad_vertices.push_back(static_cast<int>(v));
  if (!problems.none()) return problems;

  // Elements are created in bulk (resize) and linked by hand: vertex i, edge e = halfedges 2e and
  // 2e + 1, face f.
  using Index = SurfaceMesh::size_type;
  mesh.clear();
  mesh.resize(static_cast<Index>(nv), static_cast<Index>(ne), static_cast<Index>(nf));
  for (std::size_t v = 0; v < nv; ++v) mesh.point(Vertex(static_cast<Index>(v))) = pts[v];
  std::vector<Halfedge> side_halfedge(3 * nf);
  std::vector<Halfedge> border;
  std::vector<int> edge_degree(nv, 0);
  for (int e = 0; e < ne; ++e) {
    const int* s = &edges.sides[edges.offsets[e]];
    const int a = side_from(tris, s[0]), b = side_to(tris, s[0]);
    ++edge_degree[a];
    ++edge_degree[b];
    const Halfedge h(static_cast<Index>(2 * e));  // a -> b
    const Halfedge o(static_cast<Index>(2 * e + 1));
    mesh.set_target(h, Vertex(static_cast<Index>(b)));
    mesh.set_target(o, Vertex(static_cast<Index>(a)));
    side_halfedge[s[0]] = h;
    if (edges.count(e) == 2) {
      side_halfedge[s[1]] = o;
    } else {
      mesh.set_face(o, mesh.null_face());
      border.push_back(o);
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const Face face(static_cast<Index>(f));
    const Halfedge* h = &side_halfedge[3 * f];
    for (int i = 0; i < 3; ++i) {
      mesh.set_face(h[i], face);
      mesh.set_next(h[i], h[(i + 1) % 3]);
      mesh.set_halfedge(mesh.target(h[i]), h[i]);
    }
    mesh.set_halfedge(face, h[0]);
  }
  // Border cycles: the border halfedge into v continues with the one border halfedge out of v.
  std::vector<Halfedge> out_border(nv, mesh.null_halfedge());
  for (Halfedge b : border) out_border[mesh.source(b).idx()] = b;
  for (Halfedge b : border) {
    const Vertex t = mesh.target(b);
    mesh.set_next(b, out_border[t.idx()]);
    mesh.set_halfedge(t, b);  // CGAL's convention: a boundary vertex's halfedge is a border one
  }
  // Several closed (or one open and some closed) fans at a vertex: a circulation around it does
  // not reach all its edges.
  for (std::size_t v = 0; v < nv; ++v) {
    if (edge_degree[v] == 0) continue;
    const Halfedge start = mesh.halfedge(Vertex(static_cast<Index>(v)));
    Halfedge h = start;
    int steps = 0;
    do {
      h = mesh.opposite(mesh.next(h));
      ++steps;
    } while (h != start && steps <= edge_degree[v]);
    if (steps != edge_degree[v]) problems.bad_vertices.push_back(static_cast<int>(v));
  }
  return problems;
}

//! Repairs a soup that failed the direct build. Faces are glued along edges with exactly two
//! faces, oriented consistently per glued component (flipping the minority), and each vertex is
//! split into one copy per fan of glued corners; copies are appended to `pts`. Returns the mesh;
//! `flipped` and the growth of `pts` report what changed.
SurfaceMesh repair_and_build(std::vector<Point3>& pts, std::vector<Tri>& tris, std::size_t& flipped,
                             std::size_t& non_manifold_edges) {
  const std::size_t nv = pts.size();
  const std::size_t nf = tris.size();
  const EdgeTable edges = build_edge_table(nv, tris, nullptr);
  // partner[s]: the side glued to side s, or -1.
  std::vector<int> partner(3 * nf, -1);
  non_manifold_edges = 0;
  for (int e = 0; e < edges.num_edges(); ++e) {
    const int* s = &edges.sides[edges.offsets[e]];
    if (edges.count(e) == 2) {
      partner[s[0]] = s[1];
      partner[s[1]] = s[0];
    } else if (edges.count(e) > 2) {
      ++non_manifold_edges;
    }
  }

  // Orientation: breadth-first over glued faces; a glue that contradicts the orientation found
  // so far (a Moebius band) is cut.
  std::vector<std::int8_t> flip(nf, -1);
  std::vector<int> queue, component;
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    queue.assign(1, static_cast<int>(seed));
    component.clear();
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int f = queue[head];
      component.push_back(f);
      for (int i = 0; i < 3; ++i) {
        const int s = 3 * f + i;
        const int p = partner[s];
        if (p < 0) continue;
        const int g = p / 3;
        const bool same_direction = side_from(tris, s) == side_from(tris, p);
        const std::int8_t want = static_cast<std::int8_t>(flip[f] ^ (same_direction ? 1 : 0));
        if (flip[g] < 0) {
          flip[g] = want;
          queue.push_back(g);
        } else if (flip[g] != want) {
          partner[s] = partner[p] = -1;
        }
      }
    }
    std::size_t flipped_here = 0;
    for (int f : component) flipped_here += static_cast<std::size_t>(flip[f]);
    if (2 * flipped_here > component.size())
      for (int f : component) flip[f] = static_cast<std::int8_t>(1 - flip[f]);
  }

  const std::vector<Point3> original_points = pts;
  const std::vector<Tri> original = tris;
  std::vector<std::uint8_t> detached(nf, 0);
  SurfaceMesh mesh;
  for (int round = 0;; ++round) {
    // Corner classes: corners of one vertex glued across paired sides.
    UnionFind classes(3 * nf);
    for (std::size_t f = 0; f < nf; ++f) {
      if (detached[f]) continue;
      for (int i = 0; i < 3; ++i) {
        const int s = static_cast<int>(3 * f) + i;
        const int p = partner[s];
        if (p < s || detached[p / 3]) continue;
        const int pf = p / 3, pi = p % 3;
        const int corner_from = s, corner_to = 3 * static_cast<int>(f) + (i + 1) % 3;
        const int p_from = p, p_to = 3 * pf + (pi + 1) % 3;
        if (original[f][i] == original[pf][pi]) {
          classes.unite(corner_from, p_from);
          classes.unite(corner_to, p_to);
        } else {
          classes.unite(corner_from, p_to);
          classes.unite(corner_to, p_from);
        }
      }
    }
    // The class with the smallest corner of a vertex keeps its index; others get copies.
    pts.assign(original_points.begin(), original_points.end());
    std::vector<int> class_vertex(3 * nf, -1);
    std::vector<int> first_class(nv, -1);
    for (std::size_t c = 0; c < 3 * nf; ++c) {
      const int root = classes.find(static_cast<int>(c));
      if (class_vertex[root] >= 0) continue;
      const int v = original[c / 3][c % 3];
      if (first_class[v] < 0) {
        first_class[v] = root;
        class_vertex[root] = v;
      } else {
        class_vertex[root] = static_cast<int>(pts.size());
        pts.push_back(original_points[v]);
      }
    }
    for (std::size_t f = 0; f < nf; ++f) {
      Tri t;
      for (int i = 0; i < 3; ++i) t[i] = class_vertex[classes.find(static_cast<int>(3 * f) + i)];
      if (flip[f]) std::swap(t[1], t[2]);
      tris[f] = t;
    }
    const BuildProblems problems = try_build_direct(pts, tris, mesh);
    if (problems.none()) break;
    // Rare leftovers (faces still meeting at a shared pair of copies): first cut the glue of the
    // offending sides, then detach whole faces; each round detaches more, so this terminates.
    for (int s : problems.bad_sides) {
      if (round == 0 && partner[s] >= 0) {
        partner[partner[s]] = -1;
        partner[s] = -1;
      } else {
        detached[s / 3] = 1;
      }
    }
    if (!problems.bad_vertices.empty()) {
      std::vector<std::uint8_t> bad(pts.size(), 0);
      for (int v : problems.bad_vertices) bad[v] = 1;
      for (std::size_t f = 0; f < nf; ++f)
        for (int i : tris[f])
          if (bad[i]) detached[f] = 1;
    }
  }
  flipped = 0;
  for (std::size_t f = 0; f < nf; ++f) flipped += static_cast<std::size_t>(flip[f]);
  return mesh;
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

BuiltMesh build_mesh(PolygonSoup soup, const BuildMeshOptions& options) {
  const std::size_t nv = soup.points.size();
  if (soup.triangles.empty())
    throw InputError("the soup has no faces; there is nothing to build a mesh from");
  for (std::size_t v = 0; v < nv; ++v) {
    const Point3& p = soup.points[v];
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(p[k]))
        throw InputError("vertex " + std::to_string(v) + " has a NaN coordinate");
      if (std::isinf(p[k]))
        throw InputError("vertex " + std::to_string(v) + " has an infinite coordinate");
    }
  }
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || static_cast<std::size_t>(i) >= nv)
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(i) +
                         " but there are only " + std::to_string(nv) + " vertices");

  BuiltMesh out;
  RepairReport& rep = out.repairs;
  std::vector<Point3>& pts = soup.points;
  std::vector<Tri>& tris = soup.triangles;

  if (options.merge_coincident_vertices) {
    const std::vector<int> first = coincident_representatives(pts);
    std::vector<int> new_index(nv, -1);
    std::size_t kept = 0;
    for (std::size_t v = 0; v < nv; ++v)
      if (first[v] == static_cast<int>(v)) {
        new_index[v] = static_cast<int>(kept);
        pts[kept++] = pts[v];
      }
    if (kept < nv) {
      for (std::size_t v = 0; v < nv; ++v) new_index[v] = new_index[first[v]];
      pts.resize(kept);
      for (Tri& t : tris)
        for (int& i : t) i = new_index[i];
      rep.merged_vertices = nv - kept;
      rep.warnings.push_back("Merged " + plural(rep.merged_vertices, "vertex", "vertices") +
                             " with exactly the same coordinates as an earlier vertex.");
    }
  }

  {
    std::size_t kept = 0;
    for (const Tri& t : tris)
      if (!repeated_corner(t)) tris[kept++] = t;
    rep.removed_faces = tris.size() - kept;
    tris.resize(kept);
    if (rep.removed_faces > 0)
      rep.warnings.push_back("Removed " + plural(rep.removed_faces, "face", "faces") +
                             " with a repeated corner (no area, no orientation).");
    if (tris.empty())
      throw InputError("every face of the soup has a repeated corner; there is no surface");
  }

  if (options.remove_isolated_vertices) {
    std::vector<int> new_index(pts.size(), -1);
    for (const Tri& t : tris)
      for (int i : t) new_index[i] = 0;
    std::size_t kept = 0;
    for (std::size_t v = 0; v < pts.size(); ++v)
      if (new_index[v] == 0) {
        new_index[v] = static_cast<int>(kept);
        pts[kept++] = pts[v];
      }
    rep.removed_isolated_vertices = pts.size() - kept;
    if (rep.removed_isolated_vertices > 0) {
      pts.resize(kept);
      for (Tri& t : tris)
        for (int& i : t) i = new_index[i];
      rep.warnings.push_back(
          "Removed " +
          plural(rep.removed_isolated_vertices, "isolated vertex", "isolated vertices") +
          " that belong to no face.");
    }
  }

  const std::size_t points_before = pts.size();
  const BuildProblems problems = try_build_direct(pts, tris, out.mesh);
  if (!problems.none()) {
    std::size_t non_manifold_edges = 0;
    out.mesh = repair_and_build(pts, tris, rep.reoriented_faces, non_manifold_edges);
    rep.duplicated_vertices = pts.size() - points_before;
    if (rep.duplicated_vertices > 0)
      rep.warnings.push_back(
          "Duplicated " + plural(rep.duplicated_vertices, "vertex", "vertices") +
          " to split non-manifold edges (" + std::to_string(non_manifold_edges) +
          " with three or more faces) and vertices where several fans of faces meet.");
    if (rep.reoriented_faces > 0)
      rep.warnings.push_back("Flipped " + plural(rep.reoriented_faces, "face", "faces") +
                             " to give each connected part one consistent orientation.");
  }

  if (!options.remove_isolated_vertices) {
    std::size_t isolated = 0;
    for (Vertex v : out.mesh.vertices())
      if (out.mesh.is_isolated(v)) ++isolated;
    if (isolated > 0)
      rep.warnings.push_back("Kept " + plural(isolated, "isolated vertex", "isolated vertices") +
                             " that belong to no face (remove_isolated_vertices drops them).");
  }
  return out;
}

}  // namespace mercator
