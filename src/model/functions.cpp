#include <trunkfes/model/functions.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

// Knot spacing floor used by SIMM/OpenSim so repeated abscissae do not divide by zero.
constexpr double kMinKnotSpacing = 1e-7;

void check_knots(const std::vector<double>& x, const std::vector<double>& y, const char* what) {
  if (x.size() != y.size()) throw InputError(std::string(what) + ": x and y have different lengths");
  if (x.size() < 2) throw InputError(std::string(what) + ": needs at least 2 points");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) throw InputError(std::string(what) + ": non-finite knot value");
    if (i > 0 && x[i] < x[i - 1]) throw InputError(std::string(what) + ": x values must be non-decreasing");
  }
}

// Index k of the cubic piece [x_k, x_{k+1}] holding x (x inside the knot range).
std::size_t find_interval(const std::vector<double>& xs, double x) {
  auto it = std::upper_bound(xs.begin(), xs.end(), x);
  std::size_t k = (it == xs.begin()) ? 0 : static_cast<std::size_t>(it - xs.begin()) - 1;
  return std::min(k, xs.size() - 2);
}

}  // namespace

// --------------------------------------------------------------- CubicSpline
CubicSpline::CubicSpline(std::vector<double> x, std::vector<double> y, const char* what) : x_(std::move(x)), y_(std::move(y)) {
  check_knots(x_, y_, what);
  b_.assign(x_.size(), 0.0);
  c_.assign(x_.size(), 0.0);
  d_.assign(x_.size(), 0.0);
}

double CubicSpline::value(double x) const {
  const std::size_t n = x_.size();
  if (x < x_[0]) return y_[0] + (x - x_[0]) * b_[0];
  if (x > x_[n - 1]) return y_[n - 1] + (x - x_[n - 1]) * b_[n - 1];
  const std::size_t k = find_interval(x_, x);
  const double dx = x - x_[k];
  return y_[k] + dx * (b_[k] + dx * (c_[k] + dx * d_[k]));
}

double CubicSpline::derivative(double x) const {
  const std::size_t n = x_.size();
  if (x < x_[0]) return b_[0];
  if (x > x_[n - 1]) return b_[n - 1];
  const std::size_t k = find_interval(x_, x);
  const double dx = x - x_[k];
  return b_[k] + dx * (2.0 * c_[k] + 3.0 * dx * d_[k]);
}

// ---------------------------------------------------------------- SimmSpline
SimmSpline::SimmSpline(std::vector<double> x, std::vector<double> y) : CubicSpline(std::move(x), std::move(y), "SimmSpline") {
  const std::size_t n = x_.size();
  if (n == 2) {
    const double slope = (y_[1] - y_[0]) / std::max(kMinKnotSpacing, x_[1] - x_[0]);
    b_[0] = b_[1] = slope;
    return;
  }
  // Forsythe, Malcolm & Moler (1977) "spline": tridiagonal system for the
  // second-derivative coefficients. diag = b_, off-diagonal = d_, rhs = c_.
  std::vector<double>& diag = b_;
  std::vector<double>& off = d_;
  std::vector<double>& rhs = c_;
  const std::size_t last = n - 1;
  off[0] = std::max(kMinKnotSpacing, x_[1] - x_[0]);
  rhs[1] = (y_[1] - y_[0]) / off[0];
  for (std::size_t i = 1; i < last; ++i) {
    off[i] = std::max(kMinKnotSpacing, x_[i + 1] - x_[i]);
    diag[i] = 2.0 * (off[i - 1] + off[i]);
    rhs[i + 1] = (y_[i + 1] - y_[i]) / off[i];
    rhs[i] = rhs[i + 1] - rhs[i];
  }
  // End conditions from third divided differences over the end four points.
  diag[0] = -off[0];
  diag[last] = -off[last - 1];
  rhs[0] = 0.0;
  rhs[last] = 0.0;
  if (n > 3) {
    const double span31 = std::max(kMinKnotSpacing, x_[3] - x_[1]);
    const double span20 = std::max(kMinKnotSpacing, x_[2] - x_[0]);
    const double spanE1 = std::max(kMinKnotSpacing, x_[last] - x_[n - 3]);
    const double spanE2 = std::max(kMinKnotSpacing, x_[last - 1] - x_[n - 4]);
    const double span30 = std::max(kMinKnotSpacing, x_[3] - x_[0]);
    const double spanE3 = std::max(kMinKnotSpacing, x_[last] - x_[n - 4]);
    rhs[0] = (rhs[2] / span31 - rhs[1] / span20) * off[0] * off[0] / span30;
    rhs[last] = -(rhs[last - 1] / spanE1 - rhs[n - 3] / spanE2) * off[last - 1] * off[last - 1] / spanE3;
  }
  for (std::size_t i = 1; i < n; ++i) {  // forward elimination
    const double t = off[i - 1] / diag[i - 1];
    diag[i] -= t * off[i - 1];
    rhs[i] -= t * rhs[i - 1];
  }
  rhs[last] /= diag[last];  // back substitution
  for (std::size_t j = 0; j < last; ++j) {
    const std::size_t i = last - 1 - j;
    rhs[i] = (rhs[i] - off[i] * rhs[i + 1]) / diag[i];
  }
  // Polynomial coefficients: y_k + dx (b_k + dx (c_k + dx d_k)).
  b_[last] = (y_[last] - y_[last - 1]) / off[last - 1] + off[last - 1] * (c_[last - 1] + 2.0 * c_[last]);
  for (std::size_t i = 0; i < last; ++i) {
    b_[i] = (y_[i + 1] - y_[i]) / off[i] - off[i] * (c_[i + 1] + 2.0 * c_[i]);
    d_[i] = (c_[i + 1] - c_[i]) / off[i];
    c_[i] *= 3.0;
  }
  c_[last] *= 3.0;
  d_[last] = d_[last - 1];
}

// ------------------------------------------------------- NaturalCubicSpline
NaturalCubicSpline::NaturalCubicSpline(std::vector<double> x, std::vector<double> y)
    : CubicSpline(std::move(x), std::move(y), "NaturalCubicSpline") {
  const std::size_t n = x_.size();
  std::vector<double> h(n - 1), alpha(n, 0.0), l(n, 1.0), mu(n, 0.0), z(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = std::max(kMinKnotSpacing, x_[i + 1] - x_[i]);
  for (std::size_t i = 1; i + 1 < n; ++i) alpha[i] = 3.0 * ((y_[i + 1] - y_[i]) / h[i] - (y_[i] - y_[i - 1]) / h[i - 1]);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    l[i] = 2.0 * (x_[i + 1] - x_[i - 1]) - h[i - 1] * mu[i - 1];
    mu[i] = h[i] / l[i];
    z[i] = (alpha[i] - h[i - 1] * z[i - 1]) / l[i];
  }
  for (std::size_t j = n - 1; j-- > 0;) {
    c_[j] = z[j] - mu[j] * c_[j + 1];
    b_[j] = (y_[j + 1] - y_[j]) / h[j] - h[j] * (c_[j + 1] + 2.0 * c_[j]) / 3.0;
    d_[j] = (c_[j + 1] - c_[j]) / (3.0 * h[j]);
  }
  // Slope at the last knot, for extrapolation.
  const double hl = h[n - 2];
  b_[n - 1] = b_[n - 2] + 2.0 * c_[n - 2] * hl + 3.0 * d_[n - 2] * hl * hl;
}

// -------------------------------------------------- PiecewiseLinearFunction
PiecewiseLinearFunction::PiecewiseLinearFunction(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  check_knots(x_, y_, "PiecewiseLinearFunction");
}

std::size_t PiecewiseLinearFunction::segment(double x) const {
  if (x <= x_.front()) return 0;
  if (x >= x_.back()) return x_.size() - 2;
  return find_interval(x_, x);
}

double PiecewiseLinearFunction::value(double x) const {
  const std::size_t k = segment(x);
  return y_[k] + (x - x_[k]) * derivative(x);
}

double PiecewiseLinearFunction::derivative(double x) const {
  const std::size_t k = segment(x);
  return (y_[k + 1] - y_[k]) / std::max(kMinKnotSpacing, x_[k + 1] - x_[k]);
}

// ------------------------------------------------------- PolynomialFunction
double PolynomialFunction::value(double x) const {
  double v = 0.0;
  for (double c : c_) v = v * x + c;
  return v;
}

double PolynomialFunction::derivative(double x) const {
  double v = 0.0;
  const std::size_t n = c_.size();
  for (std::size_t i = 0; i + 1 < n; ++i) v = v * x + c_[i] * static_cast<double>(n - 1 - i);
  return v;
}

// -------------------------------------------------------------------- Sine
double SineFunction::value(double x) const { return A_ * std::sin(w_ * x + phi_) + off_; }
double SineFunction::derivative(double x) const { return A_ * w_ * std::cos(w_ * x + phi_); }

}  // namespace trunkfes
