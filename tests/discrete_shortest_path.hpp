// Test reference, independent of trunkfes' shooting method: the shortest path
// from p1 to p2 outside an ellipsoid as a polyline of M equal-time segments
// whose vertices must stay outside the surface, minimizing the discrete
// energy sum |x_{i+1} - x_i|^2 (its minimizers are constant-speed shortest
// paths, so vertices spread evenly and the straight parts need no special
// treatment). Active-set Newton on the KKT system; the length converges as
// 1/M^2 and is Richardson-extrapolated from M, 2M and 4M segments.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <vector>

namespace trunkfes::test {

struct DiscretePath {
  double length = 0.0;
  bool converged = false;
};

namespace detail {
using V3 = Eigen::Vector3d;

inline double outside(const V3& D, const V3& x) { return x.cwiseProduct(D).dot(x) - 1.0; }

// x: the M - 1 interior vertices (a start on the wanted side), moved to the optimum.
inline DiscretePath solve_energy(const V3& D, const V3& p1, const V3& p2, std::vector<V3>& x) {
  const int N = static_cast<int>(x.size());
  std::vector<char> active(N, 0);
  std::vector<double> mu(N, 0.0);
  for (int i = 0; i < N; ++i) {
    if (outside(D, x[i]) < 0) x[i] /= std::sqrt(outside(D, x[i]) + 1.0);
    active[i] = outside(D, x[i]) < 1e-12;
  }
  auto at = [&](int i) -> const V3& { return i < 0 ? p1 : (i >= N ? p2 : x[i]); };
  DiscretePath out;
  for (int it = 0; it < 100 && !out.converged; ++it) {
    std::vector<int> row(N, -1);
    int n = 3 * N;
    for (int i = 0; i < N; ++i)
      if (active[i]) row[i] = n++;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> T;
    for (int i = 0; i < N; ++i) {
      g.segment<3>(3 * i) = 2.0 * at(i) - at(i - 1) - at(i + 1);  // half the energy gradient
      for (int r = 0; r < 3; ++r) {
        T.emplace_back(3 * i + r, 3 * i + r, 2.0 - (active[i] ? 2.0 * mu[i] * D[r] : 0.0));
        if (i > 0) T.emplace_back(3 * i + r, 3 * (i - 1) + r, -1.0);
        if (i + 1 < N) T.emplace_back(3 * i + r, 3 * (i + 1) + r, -1.0);
      }
      if (!active[i]) continue;
      const V3 gc = 2.0 * D.cwiseProduct(x[i]);
      g.segment<3>(3 * i) -= mu[i] * gc;
      g[row[i]] = outside(D, x[i]);
      for (int r = 0; r < 3; ++r) {
        T.emplace_back(3 * i + r, row[i], -gc[r]);
        T.emplace_back(row[i], 3 * i + r, gc[r]);
      }
    }
    Eigen::SparseMatrix<double> K(n, n);
    K.setFromTriplets(T.begin(), T.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(K);
    const Eigen::VectorXd step = lu.solve(-g);
    for (int i = 0; i < N; ++i) {
      x[i] += step.segment<3>(3 * i);
      if (active[i]) mu[i] += step[row[i]];
    }
    // Active set: release vertices pulled inward (mu < 0), hold those that went inside.
    bool changed = false;
    for (int i = 0; i < N; ++i) {
      if (active[i] && mu[i] < 0) {
        active[i] = 0;
        mu[i] = 0;
        changed = true;
      } else if (!active[i] && outside(D, x[i]) < 0) {
        x[i] /= std::sqrt(outside(D, x[i]) + 1.0);
        active[i] = 1;
        changed = true;
      }
    }
    out.converged = !changed && step.lpNorm<Eigen::Infinity>() < 1e-15;
  }
  for (int i = -1; i < N; ++i) out.length += (at(i + 1) - at(i)).norm();
  return out;
}

// `guess` (p1 ... p2) resampled to m equal parts by arc length: m - 1 interior points.
inline std::vector<V3> resample(const std::vector<V3>& guess, int m) {
  std::vector<double> s(guess.size(), 0.0);
  for (std::size_t i = 1; i < guess.size(); ++i) s[i] = s[i - 1] + (guess[i] - guess[i - 1]).norm();
  std::vector<V3> y(m - 1);
  std::size_t k = 0;
  for (int i = 1; i < m; ++i) {
    const double target = s.back() * i / m;
    while (k + 2 < guess.size() && s[k + 1] < target) ++k;
    y[i - 1] = guess[k] + (target - s[k]) / (s[k + 1] - s[k]) * (guess[k + 1] - guess[k]);
  }
  return y;
}
}  // namespace detail

// `guess`: a polyline from p1 to p2 on the side to converge on.
inline DiscretePath discrete_shortest_path(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                           const std::vector<Eigen::Vector3d>& guess, int M = 256) {
  const Eigen::Vector3d D = semi_axes.cwiseProduct(semi_axes).cwiseInverse();
  double L[3];
  DiscretePath out;
  out.converged = true;
  std::vector<Eigen::Vector3d> x = detail::resample(guess, M);
  for (int level = 0; level < 3; ++level) {
    if (level > 0) {
      std::vector<Eigen::Vector3d> g{p1};
      g.insert(g.end(), x.begin(), x.end());
      g.push_back(p2);
      x = detail::resample(g, M << level);
    }
    const DiscretePath r = detail::solve_energy(D, p1, p2, x);
    L[level] = r.length;
    out.converged = out.converged && r.converged;
  }
  // Error c2 h^2 + c3 h^3 (the segment across each tangent point): two Richardson steps.
  const double r1 = (4 * L[1] - L[0]) / 3, r2 = (4 * L[2] - L[1]) / 3;
  out.length = r2 + (r2 - r1) / 7.0;
  return out;
}

}  // namespace trunkfes::test
