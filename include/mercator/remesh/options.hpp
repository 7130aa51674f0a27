//! \file options.hpp
//! Choices shared by the subdivision-connectivity and the quad remeshers (thesis ch. 3).
#pragma once

#include <mercator/param/boundary.hpp>
#include <mercator/param/weights.hpp>

#include <string>

namespace mercator {

//! Weights of the system (3.1) that places the interior remesh vertices.
enum class RemeshWeights {
  uniform,  //!< lambda_vw = 1 / |N_v| (thesis 3.2.1; 1/4 for quads)
  area,     //!< eq. 3.2: lambda_vw proportional to rho_w times the fan area of w, iterated
};

//! Where the base boundary spacing, the halfway rule and the area weights are measured.
enum class RemeshSpace {
  planar,   //!< in the parameter domain S (thesis 3.2.1)
  spatial,  //!< on the surface T through phi (thesis 3.2.2)
};

[[nodiscard]] std::string to_string(RemeshWeights w);
[[nodiscard]] std::string to_string(RemeshSpace s);
//! \throw InputError listing the valid names.
[[nodiscard]] RemeshWeights remesh_weights_from_string(const std::string& name);
[[nodiscard]] RemeshSpace remesh_space_from_string(const std::string& name);

//! The parameterization phi of a disc that the remesh is lifted with (thesis 1.2 / 1.3).
struct RemeshParamOptions {
  Weights weights = Weights::shape_preserving;  //!< the linear map (thesis 1.2.4)
  //! Continue with free-boundary MIPS (thesis 1.3) from the linear map; the boundary is then no
  //! circle, so the subdivision base mesh is built by corners + Delaunay refinement (Fig. 3.8).
  bool mips = false;
};

//! Iteration of the area weights (3.2): alternate weights and solves until no interior vertex
//! moves by more than tolerance times the parameter domain's diameter. Each step moves the
//! vertices by `relaxation` times the way to the solve's positions: the plain alternation
//! (relaxation 1) amplifies smooth errors by up to 2 per step (linearized on a uniform grid, the
//! mode of frequency k is multiplied by -(1 + cos k)) and diverges; with relaxation w the factor
//! is 1 - w (2 + cos k), in [0.1, 0.7] for w = 0.3 (0.5 still oscillated on lion-head). The fixed
//! point, (3.1) with the weights (3.2), is the same. Both remeshers iterate level by level
//! (nested iteration): relaxed exact solves while a level has at most exact_vertices vertices,
//! then Gauss-Seidel sweeps started from the coarser level; max_iterations bounds each level. A
//! level stops when no vertex moves more than the tolerance, or when the largest move has not
//! shrunk for 10 steps (the floor that curvature_adaptation's density leaves).
struct AreaIterationOptions {
  double tolerance = 1e-4;
  int max_iterations = 100;
  double relaxation = 0.3;  //!< in (0, 1]
  //! Levels with at most this many vertices are iterated by relaxed exact solves, finer levels
  //! by sweeps (a level larger than every level: exact solves on the finest level too).
  int exact_vertices = 4000;
};

}  // namespace mercator
