// Most isometric parameterizations (thesis 1.3): the optimizers' driver (MipsSolver), E_M of a
// map, and the harmonic re-solve of the interior (Fig. 1.32).
#include "param/mips_detail.hpp"

#include <mercator/core/flat_mesh.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <mercator/metrics/distortion.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/weights.hpp>

#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <string>

namespace mercator {

std::string to_string(MipsOptimizer optimizer) {
  switch (optimizer) {
    case MipsOptimizer::local:
      return "local";
    case MipsOptimizer::hierarchical:
      return "hierarchical";
    case MipsOptimizer::global:
      return "global";
  }
  return "unknown";
}

MipsOptimizer mips_optimizer_from_string(const std::string& name) {
  if (name == "local") return MipsOptimizer::local;
  if (name == "hierarchical") return MipsOptimizer::hierarchical;
  if (name == "global") return MipsOptimizer::global;
  throw InputError("unknown MIPS optimizer '" + name +
                   "'; valid names: local, hierarchical, global");
}

namespace detail {

using Clock = std::chrono::steady_clock;
using namespace mips_detail;

//! Default tolerances of the coarse levels (MipsOptions::coarse_tolerance < 0).
constexpr double kCoarseTolerance = 1e-6;
constexpr double kNewtonCoarseTolerance = 1e-3;
//! From this many faces on, the finest level's Newton optimizer is prepared on another thread
//! while the coarse levels run; below, starting a thread costs about as much as the work it would
//! overlap (unwrap's charts of a few hundred faces), and it is built when the finest level is
//! entered.
constexpr int kAsyncNewtonFaces = 10000;
//! Levels with at least this many vertices are swept in parallel, colour by colour.
constexpr std::size_t kColoredSweepVertices = 20000;

class MipsState {
 public:
  MipsState(const SurfaceMesh& mesh, const std::vector<Vec2>& initial_uv,
            const MipsOptions& options)
      : options_(options), rng_(options.seed) {
    const auto t0 = Clock::now();
    if (!(options.tolerance >= 0.0) || options.max_sweeps < 0 || options.newton_iterations < 1 ||
        options.anderson_depth < 0 || options.max_levels < 1 ||
        std::isnan(options.coarse_tolerance))
      throw InputError(
          "optimize_mips: invalid options (need tolerance >= 0, max_sweeps >= 0, "
          "newton_iterations >= 1, anderson_depth >= 0, max_levels >= 1, coarse_tolerance a "
          "number)");
    if (options_.coarse_tolerance < 0.0)
      options_.coarse_tolerance = options.finest_newton ? kNewtonCoarseTolerance : kCoarseTolerance;
    if (mesh.has_garbage())
      throw TopologyError("optimize_mips: the mesh has removed elements; call collect_garbage()");
    flat_ = flatten(mesh);
    if (initial_uv.size() != static_cast<std::size_t>(flat_.num_vertices))
      throw InputError("optimize_mips: initial_uv has " + std::to_string(initial_uv.size()) +
                       " points but the mesh has " + std::to_string(flat_.num_vertices) +
                       " vertices");
    for (int v = 0; v < flat_.num_vertices; ++v)
      if (!initial_uv[v].allFinite())
        throw InputError("optimize_mips: initial_uv of vertex " + std::to_string(v) +
                         " is not finite");
    uv_ = initial_uv;
    // The map must be flip-free; a map whose every triangle is clockwise is mirrored.
    std::size_t negative = 0, first_bad = flat_.num_faces;
    for (int f = 0; f < flat_.num_faces; ++f) {
      const int* t = &flat_.triangles[3 * f];
      if (!(cross2(uv_[t[1]] - uv_[t[0]], uv_[t[2]] - uv_[t[0]]) > 0.0)) {
        ++negative;
        if (first_bad == static_cast<std::size_t>(flat_.num_faces)) first_bad = f;
      }
    }
    if (negative == static_cast<std::size_t>(flat_.num_faces) && negative > 0) {
      bool all_clockwise = true;
      for (int f = 0; f < flat_.num_faces && all_clockwise; ++f) {
        const int* t = &flat_.triangles[3 * f];
        all_clockwise = cross2(uv_[t[1]] - uv_[t[0]], uv_[t[2]] - uv_[t[0]]) < 0.0;
      }
      if (all_clockwise) {
        for (Vec2& p : uv_) p.x() = -p.x();
        add_warning(
            "every parameter triangle of the initial map was clockwise; the map was mirrored "
            "(u -> -u) first");
        negative = 0;
      }
    }
    if (negative > 0)
      throw InputError("optimize_mips: the initial map flips or degenerates " +
                       std::to_string(negative) + " triangle(s), the first is face " +
                       std::to_string(first_bad) +
                       "; start from a bijective map (e.g. parameterize_linear with "
                       "shape-preserving weights and a convex boundary)");
    result_.initial_energy = level_energy(make_fine_level(), uv_);

    if (options.optimizer == MipsOptimizer::hierarchical) {
      const auto th = Clock::now();
      Hierarchy h =
          build_hierarchy(flat_.num_vertices, flat_.triangles, flat_.positions, flat_.on_boundary,
                          uv_, options.coarsest_faces, options.max_levels, rng_);
      result_.rejected_collapses = h.rejected;
      level_tris_ = std::move(h.level_tris);
      records_ = std::move(h.records);
      result_.seconds_hierarchy = std::chrono::duration<double>(Clock::now() - th).count();
    } else {
      level_tris_.push_back(flat_.triangles);
      records_.emplace_back();
    }
    result_.levels = static_cast<int>(level_tris_.size());
    result_.level_stats.resize(level_tris_.size());
    result_.seconds_per_level.assign(level_tris_.size(), 0.0);
    enter_level(0);
    if (options.optimizer == MipsOptimizer::hierarchical && options.finest_newton &&
        result_.levels > 1 && flat_.num_faces >= kAsyncNewtonFaces)
      prepare_finest_newton();
    result_.energy_trace.clear();
    if (finest()) result_.energy_trace.push_back(energy_);
    seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  bool step() {
    if (finished_) return false;
    const auto t0 = Clock::now();
    const int cap = options_.max_sweeps;
    if (sweep_ >= cap) {
      finish_level(false);
    } else {
      const double before = energy_;
      if (global_) {
        energy_ = global_->iterate(uv_);
      } else {
        // Plain sweeps draw a new order each time (thesis 1.3.2); accelerated ones keep the
        // order drawn on entering the level, so that the sweep is one fixed-point map.
        // Large levels sweep colour by colour, each colour on all cores (the same sweep as a
        // serial one in the coloured order).
        const bool colored = level_.vertices.size() >= kColoredSweepVertices;
        if (!anderson_ || sweep_ == 0) {
          order_ = level_.vertices;
          rng_.shuffle(order_);
          if (colored) colored_order_ = color_order(level_, order_);
        }
        if (anderson_) start_ = uv_;
        if (colored)
          colored_sweep(level_, colored_order_, uv_, options_.newton_iterations);
        else
          local_sweep(level_, order_, uv_, options_.newton_iterations);
        energy_ = level_energy(level_, uv_);
        if (anderson_) energy_ = anderson_->accelerate(start_, uv_, energy_);
      }
      ++sweep_;
      ++result_.sweeps;
      const double decrease = (before - energy_) / energy_;
      if (finest()) result_.energy_trace.push_back(energy_);
      const double tol = finest() ? options_.tolerance : options_.coarse_tolerance;
      const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
      result_.seconds_per_level[level_index_] += dt;
      seconds_ += dt;
      if (options_.progress) {
        MipsProgress p;
        p.level = level_index_;
        p.levels = result_.levels;
        p.sweep = sweep_;
        p.total_sweeps = result_.sweeps;
        p.faces = level_.num_faces();
        p.energy = energy_;
        p.relative_decrease = decrease;
        p.finest = finest();
        options_.progress(p);
      }
      const auto t1 = Clock::now();
      if (decrease < tol) {
        finish_level(true);
      } else if (sweep_ >= cap) {
        finish_level(false);
      }
      seconds_ += std::chrono::duration<double>(Clock::now() - t1).count();
      return !finished_;
    }
    seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    return !finished_;
  }

  [[nodiscard]] bool finished() const { return finished_; }
  [[nodiscard]] const std::vector<Vec2>& uv() const { return uv_; }
  [[nodiscard]] const std::vector<int>& level_triangles() const { return level_.tris; }
  [[nodiscard]] int level() const { return level_index_; }
  [[nodiscard]] int levels() const { return result_.levels; }
  [[nodiscard]] double energy() const { return energy_; }

  MipsResult finish(const SurfaceMesh& mesh) {
    while (step()) {
    }
    result_.final_energy = energy_;
    result_.seconds_total = seconds_;  // the set-up (hierarchy included) and every step
    if (flat_.on_boundary.size() > 0 && options_.free_boundary) {
      const UvBoundaryCheck check = check_uv_boundary(mesh, uv_);
      if (!check.simple || !check.winding_ok)
        add_warning(
            "the free boundary of the result overlaps itself (no triangle is flipped); use "
            "free_boundary = false or a different start");
    }
    result_.warnings = warnings_;
    result_.uv = std::move(uv_);
    return std::move(result_);
  }

 private:
  // Out of line: GCC 12 reports a false -Warray-bounds when long literals are inlined here.
  [[gnu::noinline]] void add_warning(const char* text) { warnings_.emplace_back(text); }
  [[nodiscard]] bool finest() const { return level_index_ + 1 == result_.levels; }

  LevelMesh make_fine_level() const {
    return make_level(flat_.num_vertices, flat_.triangles, flat_.positions, flat_.on_boundary,
                      options_.free_boundary);
  }

  void enter_level(int index) {
    const auto t0 = Clock::now();
    level_index_ = index;
    level_ = make_level(flat_.num_vertices, level_tris_[index], flat_.positions, flat_.on_boundary,
                        options_.free_boundary);
    if (index > 0) result_.fallback_insertions += reinsert(level_, records_[index], uv_);
    global_.reset();
    if (pending_newton_.valid() && finest()) {
      global_ = pending_newton_.get();
    } else if (options_.optimizer == MipsOptimizer::global ||
               (options_.optimizer == MipsOptimizer::hierarchical && options_.finest_newton &&
                finest())) {
      global_ = std::make_unique<GlobalNewton>(level_, flat_.positions);
    }
    if (anderson_) result_.accelerated_sweeps += anderson_->accepted();
    anderson_.reset();
    if (!global_ && options_.anderson_depth > 0)
      anderson_ = std::make_unique<AndersonAcceleration>(level_, options_.anderson_depth);
    sweep_ = 0;
    energy_ = level_energy(level_, uv_);
    MipsLevelStats& s = result_.level_stats[index];
    s.vertices = level_.vertices.size();
    s.faces = level_.num_faces();
    s.initial_energy = energy_;
    result_.seconds_per_level[index] += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // The finest level's Newton optimizer (its Hessian pattern, ordering and symbolic analysis; on
  // lion-head-loop2 the ordering takes 0.37 s and the analysis 0.17 s) built on another thread
  // while the coarse levels run, whose Gauss-Seidel sweeps leave a core idle most of the time.
  void prepare_finest_newton() {
    pending_newton_ = std::async(std::launch::async, [this] {
      newton_level_ = std::make_unique<LevelMesh>(make_level(flat_.num_vertices, level_tris_.back(),
                                                             flat_.positions, flat_.on_boundary,
                                                             options_.free_boundary));
      auto newton = std::make_unique<GlobalNewton>(*newton_level_, flat_.positions);
      newton->analyze();
      return newton;
    });
  }

  void finish_level(bool converged) {
    MipsLevelStats& s = result_.level_stats[level_index_];
    s.sweeps = sweep_;
    s.final_energy = energy_;
    s.seconds = result_.seconds_per_level[level_index_];
    if (finest()) {
      if (anderson_) result_.accelerated_sweeps += anderson_->accepted();
      result_.converged = converged;
      finished_ = true;
      return;
    }
    enter_level(level_index_ + 1);
    if (finest()) result_.energy_trace.push_back(energy_);
  }

  MipsOptions options_;
  Rng rng_;
  FlatMesh flat_;
  std::vector<Vec2> uv_;
  std::vector<std::vector<int>> level_tris_;
  std::vector<std::vector<CollapseRecord>> records_;
  LevelMesh level_;
  std::unique_ptr<GlobalNewton> global_;
  std::unique_ptr<AndersonAcceleration> anderson_;
  std::vector<Vec2> start_;  // the map before an accelerated sweep
  std::vector<int> order_;
  ColoredOrder colored_order_;  // order_ by colour, on levels swept in parallel
  int level_index_ = 0;
  int sweep_ = 0;
  double energy_ = 0.0;
  bool finished_ = false;
  double seconds_ = 0.0;
  std::vector<std::string> warnings_;
  MipsResult result_;
  // Last: the task building the finest level's optimizer reads the members above, and the
  // future's destructor waits for it.
  std::unique_ptr<LevelMesh> newton_level_;  // the finest level that task's optimizer reads
  std::future<std::unique_ptr<GlobalNewton>> pending_newton_;
};

}  // namespace detail

MipsSolver::MipsSolver(const SurfaceMesh& mesh, const std::vector<Vec2>& initial_uv,
                       const MipsOptions& options)
    : mesh_(&mesh), state_(std::make_unique<detail::MipsState>(mesh, initial_uv, options)) {}
MipsSolver::~MipsSolver() = default;
MipsSolver::MipsSolver(MipsSolver&&) noexcept = default;
MipsSolver& MipsSolver::operator=(MipsSolver&&) noexcept = default;
bool MipsSolver::step() {
  return state_->step();
}
bool MipsSolver::finished() const {
  return state_->finished();
}
const std::vector<Vec2>& MipsSolver::uv() const {
  return state_->uv();
}
const std::vector<int>& MipsSolver::level_triangles() const {
  return state_->level_triangles();
}
int MipsSolver::level() const {
  return state_->level();
}
int MipsSolver::levels() const {
  return state_->levels();
}
double MipsSolver::energy() const {
  return state_->energy();
}
MipsResult MipsSolver::finish() {
  return state_->finish(*mesh_);
}

MipsResult optimize_mips(const SurfaceMesh& mesh, const std::vector<Vec2>& initial_uv,
                         const MipsOptions& options) {
  MipsSolver solver(mesh, initial_uv, options);
  return solver.finish();
}

double mips_energy(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  const FlatMesh flat = flatten(mesh);
  if (uv.size() != static_cast<std::size_t>(flat.num_vertices))
    throw InputError("mips_energy: uv has " + std::to_string(uv.size()) +
                     " points but the mesh has " + std::to_string(flat.num_vertices) + " vertices");
  const mips_detail::LevelMesh level = mips_detail::make_level(
      flat.num_vertices, flat.triangles, flat.positions, flat.on_boundary, true);
  return mips_detail::level_energy(level, uv);
}

std::vector<Vec2> harmonic_interior(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  if (!is_disc(mesh))
    throw TopologyError(
        "harmonic_interior: the mesh is not a disc (one boundary loop, genus 0, "
        "one component); cut it into a disc first");
  const FlatMesh flat = flatten(mesh);
  if (uv.size() != static_cast<std::size_t>(flat.num_vertices))
    throw InputError("harmonic_interior: uv has " + std::to_string(uv.size()) +
                     " points but the mesh has " + std::to_string(flat.num_vertices) + " vertices");
  const WeightRows weights = compute_weights(flat, Weights::harmonic);
  std::vector<int> fixed;
  std::vector<Vec2> fixed_uv;
  for (int v = 0; v < flat.num_vertices; ++v)
    if (flat.on_boundary[v]) {
      fixed.push_back(v);
      fixed_uv.push_back(uv[v]);
    }
  SolverOptions solver;
  solver.symmetric = weights.symmetric;
  Parameterization p = solve_linear_map(flat, weights, fixed, fixed_uv, solver);
  return std::move(p.uv);
}

}  // namespace mercator
