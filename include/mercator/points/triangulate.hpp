//! \file triangulate.hpp
//! Triangulating an unorganized point cloud by meshless parameterization (thesis 2.2): a
//! triangulation whose vertices are exactly the (merged) input points.
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/optimize/edge_swap.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/param/weights.hpp>
#include <mercator/points/neighbourhoods.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mercator {

enum class CloudTopology {
  automatic,  //!< disc if the widest connected set of boundary candidates spans >= 1/5 of the
              //!< bounding-box diagonal, else sphere
  disc,       //!< thesis 2.2.2: one boundary loop
  sphere,     //!< thesis 2.2.3: closed (genus 0 over a base mesh, any genus over the surface)
};

[[nodiscard]] std::string to_string(CloudTopology t);
//! \throw InputError listing the valid names.
[[nodiscard]] CloudTopology cloud_topology_from_string(const std::string& name);

struct TriangulateOptions {
  NeighbourhoodOptions neighbourhoods{};  //!< default: automatic (k = 10 nearest)
  CloudTopology topology = CloudTopology::automatic;
  //! automatic: a cloud taken for closed is refused (TopologyError) instead of partitioned as a
  //! sphere, for callers that need a disc (`mercator fit` of x y z points).
  bool refuse_closed = false;
  //! Weights of (1.15) over the neighbourhoods: uniform / centripetal / chord over E, harmonic /
  //! shape_preserving / mean_value over the ordered Delaunay neighbourhoods (thesis 2.2.2).
  Weights weights = Weights::shape_preserving;
  //! disc: the boundary map of param (circle, circle_uniform, square, rectangle: corners by arc
  //! length; project: the boundary's least-squares plane, non-convex boundaries allowed).
  BoundaryMap boundary = BoundaryMap::circle;
  //! sphere: base vertices as input point ids (four: a tetrahedron), empty: automatic.
  std::vector<int> base_ids{};
  //! sphere: a closed, connected, oriented base mesh over input point ids: genus 0, paths between
  //! its vertices; genus >= 1, one advancing-front surface region seeded per triangle (the
  //! surface must have its genus, else InputError). Empty: the tetrahedron on base_ids
  //! (automatic: farthest points, then the surface's disc regions when no tetrahedron partitions
  //! the cloud).
  std::vector<std::array<int, 3>> base_triangles{};
  //! Edge swaps after the triangulation (thesis 2.3, optimize_edge_swaps); nullopt: none.
  //! Before the swaps: flip edges of the lifted triangulation whose opposite angles in 3D sum to
  //! more than pi (a 3D Delaunay criterion; never a flip that folds).
  bool delaunay_flips = true;
  //! disc: first try the cloud as a height field over the plane of its boundary loop (points
  //! projected, constrained Delaunay), kept when it gives a disc of every point without a fold;
  //! else (and when false) the meshless parameterization.
  bool height_field = true;
  //! Before and after the swaps: flip edges where that lowers the number of folded edges (two
  //! triangles more than 120 degrees apart) around them; folds left are counted in a warning.
  bool repair_folds = true;
  std::optional<SmoothnessFunctional> optimize = SmoothnessFunctional::mean_curvature_l1;
  std::uint64_t seed = 1;  //!< for the automatic base vertices
  //! Optional progress: stage name and the fraction of the work done (0..1).
  std::function<void(const std::string& stage, double fraction)> progress{};
};

struct TriangulateSeconds {
  double merge = 0.0;           //!< duplicate points
  double neighbourhoods = 0.0;  //!< kNN / ball and E
  double boundary = 0.0;        //!< Floater-Reimers boundary points and their order
  double parameterize = 0.0;    //!< weights and the sparse solve (1.15)
  double delaunay = 0.0;        //!< 2D Delaunay of the parameter points, lifted
  double sphere = 0.0;          //!< sphere: paths, partition and patches (all of it)
  double mesh = 0.0;            //!< building the SurfaceMesh
  double optimize = 0.0;        //!< edge swaps (thesis 2.3)
  double total = 0.0;
};

struct PointTriangulation {
  //! Vertex i is merged point i (first occurrence order); every one is used, manifold,
  //! consistently oriented.
  SurfaceMesh mesh;
  CloudTopology topology = CloudTopology::disc;  //!< what was used (never automatic)
  NeighbourhoodKind neighbourhood_kind = NeighbourhoodKind::knn;  //!< what was used
  int k = 0;                                                      //!< knn: the k used
  double radius = 0.0;                                            //!< ball: the radius used
  int input_points = 0;
  int merged_points = 0;             //!< input points merged into an earlier duplicate
  std::vector<int> vertex_of_point;  //!< input point id -> mesh vertex id
  std::vector<Vec2> uv;         //!< disc: the parameter point of each mesh vertex; sphere: empty
  int boundary_points = 0;      //!< disc: points on the ordered boundary loop
  int boundary_candidates = 0;  //!< Floater-Reimers boundary points found
  bool height_field = false;    //!< disc: the projection was used, not the meshless map
  int patches = 1;
  std::vector<int> base_ids;  //!< sphere: the base vertices used (mesh vertex ids)
  //! sphere: the partition's regions came from the advancing-front surface of the points (no
  //! tetrahedron partitioned them), not from a base mesh's paths; base_ids is then empty.
  bool surface_base = false;
  int base_genus = 0;  //!< sphere: genus of the base (the surface's, or 0: tetrahedron / mesh)
  std::size_t delaunay_flips = 0;  //!< 3D Delaunay flips done before the swaps
  std::size_t fold_flips = 0;      //!< flips of the fold repair
  int folded_edges = 0;  //!< edges whose two triangles fold by more than 120 degrees (reported)
  //! edges in three or more of the triangles, counted before the mesh (which cannot hold one) is
  //! built; any makes triangulate_points throw, so a result has 0
  int non_manifold_edges = 0;
  EdgeSwapResult swaps;  //!< the optimization's functional before / after and swaps (if run)
  TriangulateSeconds seconds;
  std::vector<std::string> warnings;
};

//! Triangulates the points (thesis 2.2): duplicates within 1e-12 of the bounding box diagonal
//! merged (a warning gives the count), neighbourhoods and E (2.2.1), then
//! - disc (2.2.2): boundary points by Floater-Reimers (v' on the hull of its local Delaunay
//!   triangulation), the connected set in E of the largest extent, grown by the candidates
//!   two steps in E from it, ordered by a dividing plane and the
//!   univariate meshless parameterization of each half, mapped by `boundary`; the interior by
//!   (1.15) with `weights`; the constrained 2D Delaunay triangulation of the parameter points,
//!   lifted to the points;
//! - sphere (2.2.3): the partition over a genus-0 base mesh, each patch as a disc
//!   (points_detail). When no automatic tetrahedron partitions the cloud (genus >= 1, or paths
//!   that wall a base edge in), CGAL's advancing-front surface of the points, repaired into one
//!   closed manifold (loose pieces and non-manifold fans removed, holes filled on their own
//!   points), is cut into disc regions of about 100 points whose loops and points are the
//!   patches, triangulated anew by the meshless parameterization: any genus (the surface's).
//! \throw InputError on fewer than 4 points, non-finite coordinates, bad options (a base mesh of
//!        genus >= 1 over a cloud whose surface has another genus too), or a disconnected
//!        connectivity graph (the message gives the number of components and the fix: larger k or
//!        radius); TopologyError when the boundary cannot be found or ordered; SolverError when the
//!        sparse system fails, or a closed cloud that no tetrahedron partitions has no closed
//!        piece of its advancing-front surface left after the repair.
[[nodiscard]] PointTriangulation triangulate_points(std::span<const Vec3> points,
                                                    const TriangulateOptions& options = {});

}  // namespace mercator
