// Indirect approximation (thesis 4.4): interpolation of a quad grid at the knots of a uniform
// bicubic B-spline with natural end conditions, one tridiagonal curve problem per grid line.
#include <mercator/error.hpp>
#include <mercator/spline/indirect.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace mercator {
namespace {

//! The forward-elimination factors of the tridiagonal A' = MA of thesis 4.4 restricted to the
//! unknowns c_1..c_{m+1}: the rows of MA for the end conditions are (0, 1, 0) (they say
//! c_1 = P_0 and c_{m+1} = P_m, since (c_0 + 4c_1 + c_2)/6 = c_1 when c_0 - 2c_1 + c_2 = 0), the
//! interpolation rows F(r) = (c_r + 4c_{r+1} + c_{r+2})/6 = P_r in between. The matrix is
//! strictly diagonally dominant, so the Thomas algorithm without pivoting is stable.
class NaturalSplineSolver {
 public:
  explicit NaturalSplineSolver(int m) : upper_(m + 1, 0.0), pivot_(m + 1, 1.0) {
    // row 0 is (1 | 0): nothing to eliminate; rows 1..m-1 are (1/6, 4/6, 1/6); row m is (0 | 1).
    for (int r = 1; r < m; ++r) {
      pivot_[r] = 4.0 / 6.0 - upper_[r - 1] / 6.0;
      upper_[r] = (1.0 / 6.0) / pivot_[r];
    }
  }

  //! Control points c_0..c_{m+2} (stride `out_stride` in `out`) of the natural cubic spline over
  //! the knots (-3, ..., m+3) through values[0], values[stride], ..., values[m*stride] at the
  //! knots 0..m (thesis eq. 4.11 with the natural end conditions).
  void solve(const Vec3* values, int stride, Vec3* out, int out_stride) const {
    const int m = static_cast<int>(pivot_.size()) - 1;
    auto x = [&](int r) -> Vec3& { return out[(r + 1) * out_stride]; };  // x_r = c_{r+1}
    x(0) = values[0];
    for (int r = 1; r < m; ++r) x(r) = (values[r * stride] - x(r - 1) / 6.0) / pivot_[r];
    x(m) = values[m * stride];
    for (int r = m - 1; r >= 1; --r) x(r) -= upper_[r] * x(r + 1);
    // the end conditions c_0 - 2c_1 + c_2 = 0 and c_m - 2c_{m+1} + c_{m+2} = 0 (first and last
    // rows of A)
    out[0] = 2.0 * x(0) - x(1);
    out[(m + 2) * out_stride] = 2.0 * x(m) - x(m - 1);
  }

 private:
  std::vector<double> upper_;  //!< the super-diagonal after elimination
  std::vector<double> pivot_;  //!< the diagonal after elimination
};

void check_grid(int m, int n, std::span<const Vec3> points) {
  if (m < 1 || n < 1)
    throw InputError("interpolate_grid: the grid must have at least 2 x 2 points, got " +
                     std::to_string(m + 1) + " x " + std::to_string(n + 1));
  const auto expected = static_cast<std::size_t>(m + 1) * static_cast<std::size_t>(n + 1);
  if (points.size() != expected)
    throw InputError("interpolate_grid: " + std::to_string(points.size()) + " points for a " +
                     std::to_string(m + 1) + " x " + std::to_string(n + 1) +
                     " grid; pass (m+1)(n+1) points, row r = 0..m outer");
  for (std::size_t k = 0; k < points.size(); ++k)
    if (!points[k].allFinite())
      throw InputError("interpolate_grid: grid point " + std::to_string(k) +
                       " is not finite; remove NaN/inf from the grid");
}

std::vector<double> integer_knots(int last) {
  std::vector<double> knots;
  knots.reserve(static_cast<std::size_t>(last + 7));
  for (int k = -3; k <= last + 3; ++k) knots.push_back(k);
  return knots;
}

}  // namespace

BSplineSurface interpolate_grid(int m, int n, std::span<const Vec3> points) {
  check_grid(m, n, points);
  BSplineSurface surface;
  surface.size_u = m + 3;
  surface.size_v = n + 3;
  surface.knots_u = integer_knots(m);  // thesis 4.4: T = (-3, ..., m+3), S = (-3, ..., n+3)
  surface.knots_v = integer_knots(n);
  surface.control_points.assign(static_cast<std::size_t>(m + 3) * (n + 3), Vec3::Zero());

  // A D = P column by column (eq. 4.11): D is (m+3) x (n+1), stored u outer.
  std::vector<Vec3> d(static_cast<std::size_t>(m + 3) * (n + 1));
  const NaturalSplineSolver along_u(m);
  for (int s = 0; s <= n; ++s) along_u.solve(points.data() + s, n + 1, d.data() + s, n + 1);

  // B c_i = d_i row by row (eq. 4.12); the zero columns of the padded P give the F_vv end rows
  // and with them F_uuvv = 0 at the corners.
  const NaturalSplineSolver along_v(n);
  for (int i = 0; i < m + 3; ++i)
    along_v.solve(d.data() + static_cast<std::size_t>(i) * (n + 1), 1,
                  surface.control_points.data() + static_cast<std::size_t>(i) * (n + 3), 1);
  return surface;
}

}  // namespace mercator
