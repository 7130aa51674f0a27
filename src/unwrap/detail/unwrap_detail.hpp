// Internal steps of unwrap(): the face graph, chart growth and disc checks, chart flattening,
// packing. Flat arrays indexed by face id (mesh.faces() order) and corner 3 f + k.
#pragma once

#include <mercator/unwrap/unwrap.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mercator::unwrap_detail {

//! Dual graph of a triangle mesh: per face its three corners (FlatMesh order), the face across
//! each edge (edge k joins corner k and k + 1) and whether a chart may cross that edge.
struct FaceGraph {
  int num_vertices = 0;
  int num_faces = 0;
  std::vector<double> positions;      //!< 3 per vertex
  std::vector<int> tri;               //!< 3 per face
  std::vector<int> across;            //!< 3 per face: neighbour face, -1 on the boundary
  std::vector<std::uint8_t> blocked;  //!< 3 per face: 1 for border, crease or user seam
  std::vector<Vec3> normal;           //!< unit normal (zero for a degenerate face)
  std::vector<Vec3> centroid;
  std::vector<double> area;
  int crease_edges = 0;
  [[nodiscard]] Vec3 point(int v) const {
    return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  }
};

//! A map from ids in [0, size) (faces or vertices) to non-negative ints, -1 where unset, on a
//! per-thread array reused between calls (charts are flattened in parallel, each in one thread):
//! set and get cost an array access instead of a hash, and the destructor clears only what was
//! set. Scopes on one thread nest (a stolen task inside a nested parallel loop runs to its end).
//! Each thread keeps its arrays (one per scope open at once, of the largest size asked) until it
//! exits.
class ScratchIndex {
 public:
  explicit ScratchIndex(std::size_t size);
  ~ScratchIndex();
  ScratchIndex(const ScratchIndex&) = delete;
  ScratchIndex& operator=(const ScratchIndex&) = delete;
  //! -1 for an unset id or id < 0.
  [[nodiscard]] int get(int id) const { return id < 0 ? -1 : (*slots_)[id]; }
  //! value >= 0.
  void set(int id, int value) {
    int& slot = (*slots_)[id];
    if (slot < 0) touched_.push_back(id);
    slot = value;
  }

 private:
  std::vector<int>* slots_;
  std::vector<int> touched_;
};

//! \throw InputError / TopologyError as unwrap() documents.
[[nodiscard]] FaceGraph build_face_graph(const SurfaceMesh& mesh, const UnwrapOptions& options);

//! Chart id per face (0 .. count - 1), each chart connected across unblocked edges.
[[nodiscard]] std::vector<int> grow_charts(const FaceGraph& graph, const UnwrapOptions& options);

//! Faces of each chart, ascending.
[[nodiscard]] std::vector<std::vector<int>> charts_as_lists(const std::vector<int>& chart_of_face,
                                                            int count);

//! Merges charts of fewer than min_faces faces into the neighbour sharing the longest unblocked
//! edge length; returns the number of merges. chart_of_face is renumbered 0 .. count - 1.
int merge_tiny_charts(const FaceGraph& graph, std::vector<int>& chart_of_face, int min_faces);

//! True when the faces form a topological disc: edge-connected, no pinched vertex (every vertex
//! has zero or two chart-boundary edges), one boundary loop and Euler characteristic 1.
[[nodiscard]] bool is_disc(const FaceGraph& graph, const std::vector<int>& faces);

//! Why the faces cannot be one chart before any flattening: "disc" (is_disc fails), "seam" (a
//! blocked edge inside, blocked_edge_inside: the chart went around the end of a crease or user
//! seam), or empty when they can.
[[nodiscard]] std::string topology_failure(const FaceGraph& graph, const std::vector<int>& faces);

//! Two halves grown from two far-apart faces of the chart (at least two faces), or from the two
//! faces of a blocked edge inside it when it has one (a crease or user seam the chart went
//! around), so that the halves meet there.
[[nodiscard]] std::array<std::vector<int>, 2> split_in_two(const FaceGraph& graph,
                                                           const std::vector<int>& faces);

//! A blocked edge with both faces in the chart: {face, other face}, or {-1, -1}.
[[nodiscard]] std::array<int, 2> blocked_edge_inside(const FaceGraph& graph,
                                                     const std::vector<int>& faces);

//! A flattened chart: uv per corner of its faces (faces[i] has corners uv[i]), counter-clockwise,
//! scaled so that its uv area equals its 3D area.
struct FlatChart {
  std::vector<int> faces;
  //! Also kept (unscaled, flip-free) when a check after MIPS failed: the start of the halves.
  std::vector<std::array<Vec2, 3>> uv;
  bool ok = false;
  std::string failure;  //!< why not ok: "disc", "flip", "overlap", "distortion", "shape", "seam"
  double mips_mean = 0.0, mips_max = 0.0;
  double area = 0.0;  //!< 3D area (= uv area)
  int boundary_edges = 0;
};

//! How flatten_chart uses a start map: as MIPS's start, or the shape-preserving map instead when
//! it flips a face (polish); or first judged as it is, refused without MIPS when its hull fill is
//! below 0.99 of the chart's bound (kStartFillSlack), and refused when it flips a face and the
//! chart is large (pretest; merge trials, whose glued start is near the union's minimum: a cold
//! start there costs the collapse hierarchy on the whole union, and most large ones failed after
//! it).
enum class StartUse { polish, pretest };

//! A chart of more than this many faces is judged once its map is whole and flip-free on the input
//! mesh (cold, the hierarchical optimizer: when its hierarchy reaches it, one Newton iteration from
//! the coarse levels' start, or its start for a hierarchy of one level; warm, the global
//! optimizer: after its first Newton iteration from the start) and split at once when it fails
//! clearly there (a boundary overlap, or 1.25 times the area distortion bound): on lion-head loop3
//! the grown charts of 63k-121k faces spent 1.8-3.3 s each in MIPS and five of six then failed, and
//! the six warm halves of 64k-75k faces judged so all failed after the full solve too; no chart of
//! the smaller bench meshes is that large.
constexpr std::size_t kEarlyJudgeFaces = 60000;

//! Shape-preserving map onto a circle, then free-boundary MIPS; checks flips (exact orientation),
//! boundary self-overlap (exact segment tests) and the mean E_2 against max_distortion.
//! start (optional): uv per corner of faces (faces[i] has corners (*start)[i]; a vertex's corners
//! are averaged); when that map flips no face, projected Newton starts from it instead.
[[nodiscard]] FlatChart flatten_chart(const FaceGraph& graph, std::vector<int> faces,
                                      const UnwrapOptions& options,
                                      const std::vector<std::array<Vec2, 3>>* start = nullptr,
                                      StartUse use = StartUse::polish);

//! Merges neighbouring good charts while their union still flattens (every check of
//! flatten_chart): rounds of disjoint pairs across unblocked edges, the pair whose shared edge
//! length is the largest share of the smaller chart's boundary first, flattened in parallel; a
//! pair that fails is not tried again. Returns the number of merges.
int merge_flat_charts(const FaceGraph& graph, std::vector<FlatChart>& charts,
                      const UnwrapOptions& options);

//! True when two boundary segments of the polygon soup cross or overlap (shared endpoints of
//! adjacent segments allowed). segments: pairs of point ids into points.
[[nodiscard]] bool boundary_overlaps(const std::vector<Vec2>& points,
                                     const std::vector<std::array<int, 2>>& segments);

//! Convex hull (counter-clockwise, no collinear points) of a point set.
[[nodiscard]] std::vector<Vec2> convex_hull(std::vector<Vec2> points);

//! Packs the charts (uv area = 3D area) at one scale into [0,1]^2; writes corner_uv and
//! chart_info rotations. Returns the texel density (uv area per 3D area).
struct PackResult {
  double texel_density = 0.0;
  double coverage = 0.0;
  std::vector<double> rotation;  //!< per chart
};
[[nodiscard]] PackResult pack_charts(const std::vector<FlatChart>& charts, int resolution,
                                     double padding_texels,
                                     std::vector<std::array<Vec2, 3>>& corner_uv);

}  // namespace mercator::unwrap_detail
