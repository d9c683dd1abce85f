#include <trunkfes/optimization/qp.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <trunkfes/model/buffers.hpp>
#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// ldlt.compute(M), with the factor's storage released first when M's size changed (resize_buffer
// says why): the factor is rebuilt empty, which allocates nothing.
void compute_factor(Eigen::LDLT<Eigen::MatrixXd>& ldlt, const Eigen::MatrixXd& M) {
  if (ldlt.rows() != M.rows()) {
    std::destroy_at(&ldlt);
    std::construct_at(&ldlt);
  }
  ldlt.compute(M);
}

// Constraint ids: -1-k equality k; i lower bound of u_i; n+i upper bound of u_i.
struct Problem {
  const Eigen::VectorXd& D;
  const Eigen::MatrixXd& A;  // independent rows only
  const Eigen::VectorXd& b;
  int n, m;
  // Normal n_c (constraint reads n_c . x >= rhs_c, or == for equalities).
  void normal(int id, Eigen::VectorXd& out) const {
    if (id < 0) {
      out = A.row(-1 - id).transpose();
    } else {
      resize_buffer(out, n).setZero();
      out[id % n] = id < n ? 1.0 : -1.0;
    }
  }
  double rhs(int id) const { return id < 0 ? b[-1 - id] : (id < n ? 0.0 : -1.0); }
  double slack(int id, const Eigen::VectorXd& x) const {  // n.x - rhs (>= 0 satisfied)
    if (id < 0) return A.row(-1 - id).dot(x) - b[-1 - id];
    return id < n ? x[id] : 1.0 - x[id - n];
  }
};

// Givens rotation of two distinct columns of J (contiguous, column-major):
// a <- cc a + ss b, b <- xny (a_old + a_new) - b.
void rotate_columns(double* __restrict a, double* __restrict b, int n, double cc, double ss, double xny) {
  for (int k = 0; k < n; ++k) {
    const double t1 = a[k], t2 = b[k];
    a[k] = t1 * cc + t2 * ss;
    b[k] = xny * (t1 + a[k]) - t2;
  }
}

// J = L^-T Q and upper-triangular R: the factorization the dual method keeps
// of the active constraints' normals (Goldfarb & Idnani). d = J' n_p.
bool add_constraint(Eigen::MatrixXd& R, Eigen::MatrixXd& J, Eigen::VectorXd& d, int& iq, double& R_norm) {
  const int n = static_cast<int>(d.size());
  for (int j = n - 1; j >= iq + 1; --j) {
    double cc = d[j - 1], ss = d[j];
    if (ss == 0.0) continue;  // nothing to rotate away (bound normals give sparse d)
    const double h = std::hypot(cc, ss);
    d[j] = 0.0;
    ss /= h;
    cc /= h;
    if (cc < 0.0) {
      cc = -cc;
      ss = -ss;
      d[j - 1] = -h;
    } else {
      d[j - 1] = h;
    }
    const double xny = ss / (1.0 + cc);
    rotate_columns(J.col(j - 1).data(), J.col(j).data(), n, cc, ss, xny);
  }
  ++iq;
  for (int i = 0; i < iq; ++i) R(i, iq - 1) = d[i];
  if (std::abs(d[iq - 1]) <= kEps * R_norm) return false;  // dependent on the active set
  R_norm = std::max(R_norm, std::abs(d[iq - 1]));
  return true;
}

// Removes active constraint number `pos` (0-based among the first iq) and
// restores R to triangular form with Givens rotations.
void delete_constraint(Eigen::MatrixXd& R, Eigen::MatrixXd& J, std::vector<int>& active, Eigen::VectorXd& mult, int& iq,
                       int pos) {
  const int n = static_cast<int>(J.rows());
  for (int i = pos; i < iq - 1; ++i) {
    active[i] = active[i + 1];
    mult[i] = mult[i + 1];
    for (int k = 0; k < n; ++k) R(k, i) = R(k, i + 1);
  }
  active[iq - 1] = active[iq];
  mult[iq - 1] = mult[iq];
  active[iq] = 0;
  mult[iq] = 0.0;
  for (int k = 0; k < iq; ++k) R(k, iq - 1) = 0.0;
  --iq;
  if (iq == 0) return;
  for (int j = pos; j < iq; ++j) {
    double cc = R(j, j), ss = R(j + 1, j);
    const double h = std::hypot(cc, ss);
    if (h == 0.0) continue;
    cc /= h;
    ss /= h;
    R(j + 1, j) = 0.0;
    if (cc < 0.0) {
      R(j, j) = -h;
      cc = -cc;
      ss = -ss;
    } else {
      R(j, j) = h;
    }
    const double xny = ss / (1.0 + cc);
    for (int k = j + 1; k < iq; ++k) {
      const double t1 = R(j, k), t2 = R(j + 1, k);
      R(j, k) = t1 * cc + t2 * ss;
      R(j + 1, k) = xny * (t1 + R(j, k)) - t2;
    }
    rotate_columns(J.col(j).data(), J.col(j + 1).data(), n, cc, ss, xny);
  }
}

// z = J2 d2 (primal step direction), r = R^-1 d1 (change of the active multipliers).
void directions(const Eigen::MatrixXd& J, const Eigen::MatrixXd& R, const Eigen::VectorXd& d, int iq, Eigen::VectorXd& z,
                Eigen::VectorXd& r) {
  const int n = static_cast<int>(d.size());
  z.noalias() = J.rightCols(n - iq) * d.tail(n - iq);
  for (int i = iq - 1; i >= 0; --i) {
    double sum = d[i];
    for (int j = i + 1; j < iq; ++j) sum -= R(i, j) * r[j];
    r[i] = sum / R(i, i);
  }
}

// Fast path: semismooth Newton on the dual, lambda in R^rank. For diagonal D
// and the box, u(lambda) = clamp(D^-1 A' lambda, 0, 1) satisfies
// stationarity and dual feasibility by construction; if A u(lambda) = b to
// round-off, u is the optimum (a KKT certificate). On an infeasible problem the
// dual is unbounded and the iterates grow along a Farkas direction: when an
// iterate proves that every u in the box misses A u = b by more than the margin
// (far outside the tolerances the active-set method decides within), the
// problem is infeasible. Otherwise (no quick certificate either way) the exact
// dual active-set method decides.
enum class DualNewton { Optimal, Infeasible, Undecided };

// Farkas: for every u in [0, 1]^n, lambda' A u <= sum_i max(0, (A' lambda)_i), so when that is
// below b' lambda by c, |A u - b|_inf >= c / |lambda|_1 for all of them.
bool proves_infeasible(const Eigen::VectorXd& b, const Eigen::VectorXd& lambda, const Eigen::VectorXd& s, double margin) {
  const double gap = b.dot(lambda) - s.cwiseMax(0.0).sum();
  return gap > margin * std::max(1.0, b.cwiseAbs().maxCoeff()) * lambda.lpNorm<1>();
}

DualNewton dual_newton(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double margin,
                       QpWorkspace& ws) {
  const Eigen::Index r = A.rows(), n = A.cols();
  const double tol = 1e-11 * std::max(1.0, b.cwiseAbs().maxCoeff());
  Eigen::VectorXd &lambda = ws.lambda, &u = ws.u, &v = ws.v, &res = ws.residual, &step = ws.step, &s = ws.s;
  resize_buffer(v, n);
  resize_buffer(u, n);
  resize_buffer(s, n);
  resize_buffer(res, r);
  resize_buffer(step, r);
  resize_buffer(ws.trial, r);
  // Start from the multipliers of the problem without bounds: A D^-1 A' lambda = b.
  resize_buffer(ws.AD, r, n) = A * D.cwiseInverse().asDiagonal();
  resize_buffer(ws.M, r, r).noalias() = ws.AD * A.transpose();
  compute_factor(ws.ldlt, ws.M);
  resize_buffer(lambda, r) = ws.ldlt.solve(b);
  if (!lambda.allFinite()) return DualNewton::Undecided;
  auto dual = [&](const Eigen::VectorXd& l) {  // g(l) = b'l - sum phi_i((A'l)_i)
    s.noalias() = A.transpose() * l;
    double g = b.dot(l);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (s[i] <= 0.0) continue;
      g -= s[i] < D[i] ? 0.5 * s[i] * s[i] / D[i] : s[i] - 0.5 * D[i];
    }
    return g;
  };
  double g = dual(lambda);
  for (int it = 0; it < 30; ++it) {
    s.noalias() = A.transpose() * lambda;
    v = s.cwiseQuotient(D);
    u = v.cwiseMax(0.0).cwiseMin(1.0);
    res.noalias() = A * u;
    res -= b;
    if (res.cwiseAbs().maxCoeff() <= tol) return DualNewton::Optimal;
    if (margin > 0.0 && proves_infeasible(b, lambda, s, margin)) return DualNewton::Infeasible;
    ws.M.setZero();
    for (Eigen::Index i = 0; i < n; ++i)
      if (v[i] >= 0.0 && v[i] <= 1.0)  // M += a_i a_i' / D_i, by element (no temporary); LDLT reads the lower half only
        for (Eigen::Index k = 0; k < r; ++k)
          for (Eigen::Index j = k; j < r; ++j) ws.M(j, k) += A(j, i) * A(k, i) / D[i];
    compute_factor(ws.ldlt, ws.M);
    if (ws.ldlt.info() != Eigen::Success || !(ws.ldlt.vectorD().minCoeff() > 1e-12 * std::max(1.0, ws.M.diagonal().maxCoeff())))
      return DualNewton::Undecided;
    step = ws.ldlt.solve(-res);  // ascent direction of the concave dual
    double t = 1.0;
    for (int ls = 0; ls < 30; ++ls, t *= 0.5) {
      ws.trial = lambda + t * step;
      const double gn = dual(ws.trial);
      if (gn >= g + 1e-4 * t * (-res).dot(step)) {
        g = gn;
        break;
      }
      if (ls == 29) return DualNewton::Undecided;
    }
    lambda += t * step;
  }
  return DualNewton::Undecided;
}

// Phase 1. Independent equality rows: modified Gram-Schmidt with pivoting (the row with the
// largest remaining norm next); rows whose remainder vanishes depend on the others and must agree
// with them. Leaves the independent rows in ws.Arows, ws.brows (in pivot order, original rows in
// `rows`) and res.rank; false, with res infeasible, when dependent rows disagree.
bool independent_rows(const Eigen::MatrixXd& A_full, const Eigen::VectorXd& b_full, const QpOptions& opt, QpWorkspace& ws,
                      QpResult& res) {
  const int n = static_cast<int>(A_full.cols()), m_full = static_cast<int>(A_full.rows());
  const double scale = std::max(1.0, A_full.cwiseAbs().maxCoeff());
  Eigen::MatrixXd& O = ws.orthogonal;
  std::vector<int>& rows = ws.rows;
  resize_buffer(O, m_full, n) = A_full;  // orthogonalized in place
  resize_buffer(ws.pivot, n);
  rows.resize(static_cast<std::size_t>(m_full));
  for (int i = 0; i < m_full; ++i) rows[i] = i;
  int rank = 0;
  for (; rank < m_full; ++rank) {
    int best = rank;
    double best_norm = -1.0;
    for (int i = rank; i < m_full; ++i) {
      const double nn = O.row(rows[i]).squaredNorm();
      if (nn > best_norm) {
        best_norm = nn;
        best = i;
      }
    }
    if (!(std::sqrt(best_norm) > opt.rank_tolerance * scale * std::sqrt(static_cast<double>(n)))) break;
    std::swap(rows[rank], rows[best]);
    ws.pivot = O.row(rows[rank]) / std::sqrt(best_norm);
    for (int i = rank + 1; i < m_full; ++i) O.row(rows[i]) -= O.row(rows[i]).dot(ws.pivot) * ws.pivot;
  }
  res.rank = rank;
  resize_buffer(ws.Arows, rank, n);
  resize_buffer(ws.brows, rank);
  for (int k = 0; k < rank; ++k) {
    ws.Arows.row(k) = A_full.row(rows[k]);
    ws.brows[k] = b_full[rows[k]];
  }
  if (rank == m_full) return true;
  // b must lie in the span: least squares through the independent rows, then the residual.
  Eigen::VectorXd& y = ws.min_norm;
  resize_buffer(y, n).setZero();
  if (rank > 0) {
    resize_buffer(ws.M, rank, rank).noalias() = ws.Arows * ws.Arows.transpose();
    compute_factor(ws.ldlt, ws.M);
    resize_buffer(ws.min_norm_rhs, rank) = ws.ldlt.solve(ws.brows);
    y.noalias() = ws.Arows.transpose() * ws.min_norm_rhs;  // minimum-norm solution of the kept rows
  }
  const double bscale = std::max(1.0, b_full.cwiseAbs().maxCoeff());
  for (int k = rank; k < m_full; ++k)
    if (std::abs(A_full.row(rows[k]).dot(y) - b_full[rows[k]]) > 1e-9 * bscale) {
      res.status = QpStatus::Infeasible;
      res.inconsistent_rows = true;
      return false;
    }
  return true;
}

// The fast path: the dual Newton step's certified optimum, with its multipliers, or its proof of
// infeasibility, into res; false when it decided nothing.
bool decided_by_dual_newton(const Eigen::VectorXd& D, const QpOptions& opt, QpWorkspace& ws, int m_full, QpResult& res) {
  const DualNewton verdict = dual_newton(D, ws.Arows, ws.brows, opt.infeasibility_margin, ws);
  if (verdict == DualNewton::Undecided) return false;
  if (verdict == DualNewton::Infeasible) {  // infeasible on the independent rows: on all of them
    res.status = QpStatus::Infeasible;
    res.infeasible_by_farkas = true;
    return true;
  }
  const Eigen::VectorXd &lambda = ws.lambda, &u = ws.u;
  res.status = QpStatus::Optimal;
  resize_buffer(res.u, u.size()) = u;
  resize_buffer(res.lambda, m_full).setZero();
  for (int k = 0; k < res.rank; ++k) res.lambda[ws.rows[k]] = lambda[k];
  ws.s.noalias() = ws.Arows.transpose() * lambda;
  const Eigen::VectorXd& s = ws.s;
  resize_buffer(res.mu_lower, s.size()) = (-s).cwiseMax(0.0).cwiseProduct((u.array() <= 0.0).cast<double>().matrix());
  resize_buffer(res.mu_upper, s.size()) = (s - D).cwiseMax(0.0).cwiseProduct((u.array() >= 1.0).cast<double>().matrix());
  res.objective = 0.5 * u.dot(D.cwiseProduct(u));
  res.iterations = 0;
  return true;
}

// Goldfarb-Idnani's state: G = D, so L = sqrt(D) and J = L^-T; the unconstrained minimum x = 0,
// then the independent equalities added one by one. False (res infeasible) if one turns out
// numerically dependent after all.
bool start_with_equalities(const Problem& P, QpWorkspace& ws, int& iq, double& R_norm, QpResult& res) {
  const int n = P.n;
  Eigen::VectorXd& np = ws.np;
  resize_buffer(ws.J, n, n).setZero();
  for (int i = 0; i < n; ++i) ws.J(i, i) = 1.0 / std::sqrt(P.D[i]);
  resize_buffer(ws.R, n, n + 1).setZero();
  resize_buffer(ws.x, n).setZero();
  resize_buffer(ws.mult, n + 1).setZero();
  resize_buffer(ws.d, n);
  resize_buffer(ws.z, n);
  resize_buffer(ws.r, n + 1).setZero();
  ws.active.assign(n + 1, 0);
  resize_buffer(np, n);
  iq = 0;
  R_norm = 1.0;
  for (int k = 0; k < P.m; ++k) {  // independent, so each one adds
    const int id = -1 - k;
    P.normal(id, np);
    ws.d.noalias() = ws.J.transpose() * np;
    directions(ws.J, ws.R, ws.d, iq, ws.z, ws.r);
    const double zn = ws.z.dot(np);
    const double t2 = std::abs(zn) > kEps ? -P.slack(id, ws.x) / zn : 0.0;
    ws.x += t2 * ws.z;
    ws.mult[iq] = t2;
    for (int i = 0; i < iq; ++i) ws.mult[i] -= t2 * ws.r[i];
    ws.active[iq] = id;
    if (!add_constraint(ws.R, ws.J, ws.d, iq, R_norm)) {
      res.status = QpStatus::Infeasible;
      res.inconsistent_rows = true;
      return false;
    }
  }
  return true;
}

// The optimum the active set reached: x clamped to the box, the multipliers by constraint.
void optimal_result(const Problem& P, const QpWorkspace& ws, int m_full, int iq, QpResult& res) {
  const int n = P.n;
  const std::vector<int>& rows = ws.rows;
  res.status = QpStatus::Optimal;
  resize_buffer(res.u, n) = ws.x.cwiseMax(0.0).cwiseMin(1.0);
  resize_buffer(res.lambda, m_full).setZero();
  resize_buffer(res.mu_lower, n).setZero();
  resize_buffer(res.mu_upper, n).setZero();
  for (int i = 0; i < iq; ++i) {
    const int id = ws.active[i];
    if (id < 0)
      res.lambda[rows[-1 - id]] = ws.mult[i];
    else if (id < n)
      res.mu_lower[id] = ws.mult[i];
    else
      res.mu_upper[id - n] = ws.mult[i];
  }
  res.objective = 0.5 * res.u.dot(P.D.cwiseProduct(res.u));
}

// Step 2 of Goldfarb-Idnani for the violated bound p (normal np): primal and dual steps,
// dropping the active inequalities that block, until p is active (or held within the margin);
// false when no step can satisfy it (the QP is infeasible).
bool satisfy_bound(const Problem& P, const QpOptions& opt, QpWorkspace& ws, int p, int& iq, double& R_norm) {
  const int n = P.n, rank = P.m;
  const Eigen::VectorXd& np = ws.np;
  std::vector<char>& is_active = ws.is_active;
  std::vector<int>& held = ws.held;
  for (;;) {  // step 2: move towards satisfying constraint p
    // d = J' n_p; n_p = +-e_i for a bound, so d is a row of J.
    if (p < n)
      ws.d = ws.J.row(p).transpose();
    else
      ws.d = -ws.J.row(p - n).transpose();
    directions(ws.J, ws.R, ws.d, iq, ws.z, ws.r);
    // Partial step: the largest dual step keeping the active inequalities' multipliers >= 0.
    double t1 = kInf;
    int drop = -1;
    for (int i = rank; i < iq; ++i)
      if (ws.r[i] > 0.0) {
        const double ratio = ws.mult[i] / ws.r[i];
        if (ratio < t1) {
          t1 = ratio;
          drop = i;
        }
      }
    // Full step: the primal step that makes constraint p active.
    const double zn = ws.z.dot(np);
    const double t2 = std::abs(zn) > kEps * std::max(1.0, np.squaredNorm()) ? -P.slack(p, ws.x) / zn : kInf;
    const double t = std::min(t1, t2);
    if (t == kInf) {                                     // no primal and no dual step: the constraints cannot all hold ...
      if (-P.slack(p, ws.x) <= opt.held_bound_margin) {  // ... unless p misses only by rounding
        is_active[p] = 1;  // held out of the factorization; checked again before the optimum is accepted
        held.push_back(p);
        return true;
      }
      return false;
    }
    if (t2 == kInf) {  // dual step only, then drop the blocking constraint
      for (int i = 0; i < iq; ++i) ws.mult[i] -= t * ws.r[i];
      ws.mult[iq] += t;
      is_active[ws.active[drop]] = 0;
      delete_constraint(ws.R, ws.J, ws.active, ws.mult, iq, drop);
      continue;
    }
    ws.x += t * ws.z;
    for (int i = 0; i < iq; ++i) ws.mult[i] -= t * ws.r[i];
    ws.mult[iq] += t;
    if (t == t2) {  // full step: p becomes active
      if (add_constraint(ws.R, ws.J, ws.d, iq, R_norm)) {
        is_active[p] = 1;
      } else {
        // p depends on the active set (a degenerate vertex): it now holds with equality, so
        // leave it out of the factorization; it is checked again like any other bound.
        --iq;
        for (int k = 0; k <= iq; ++k) ws.R(k, iq) = 0.0;
        ws.mult[iq] = 0.0;
      }
      return true;
    }
    is_active[ws.active[drop]] = 0;  // partial step: drop, and try p again
    delete_constraint(ws.R, ws.J, ws.active, ws.mult, iq, drop);
  }
}

// Phase 2. Goldfarb-Idnani's dual active-set iterations on the bounds: add the most violated
// bound, stepping in the primal and the dual, dropping blocking constraints, until none is
// violated (the optimum) or one can be met by no step (infeasible).
void active_set(const Problem& P, const QpOptions& opt, QpWorkspace& ws, int m_full, int iq, double R_norm, QpResult& res) {
  const int n = P.n, rank = P.m;
  std::vector<char>& is_active = ws.is_active;
  std::vector<int>& held = ws.held;  // bounds held within held_bound_margin, outside the factorization
  is_active.assign(2 * static_cast<std::size_t>(n), 0);
  held.clear();
  const int max_iterations = 50 * (2 * n + rank) + 100;
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    // Most violated bound.
    int p = -1;
    double worst = -opt.feasibility_tolerance;
    for (int c = 0; c < 2 * n; ++c) {
      if (is_active[c]) continue;
      const double sl = P.slack(c, ws.x);
      if (sl < worst) {
        worst = sl;
        p = c;
      }
    }
    if (p < 0) {
      // Bounds held by rounding must still hold after the later steps; one that moved past its
      // margin is considered again.
      bool moved = false;
      for (const int h : held)
        if (-P.slack(h, ws.x) > opt.held_bound_margin) is_active[h] = 0, moved = true;
      if (moved) {
        std::erase_if(held, [&](int h) { return !is_active[h]; });
        continue;
      }
    }
    if (p < 0) {  // optimal
      optimal_result(P, ws, m_full, iq, res);
      return;
    }
    P.normal(p, ws.np);
    ws.mult[iq] = 0.0;
    ws.active[iq] = p;
    if (!satisfy_bound(P, opt, ws, p, iq, R_norm)) {
      res.status = QpStatus::Infeasible;
      return;
    }
  }
  res.status = QpStatus::Infeasible;  // unreachable in exact arithmetic; cycling guard
  res.iterations = -res.iterations;
}

void solve_in_phases(const Eigen::VectorXd& D, const Eigen::MatrixXd& A_full, const Eigen::VectorXd& b_full, const QpOptions& opt,
                     QpWorkspace& ws, QpResult& res) {
  const int n = static_cast<int>(D.size()), m_full = static_cast<int>(A_full.rows());
  if (!independent_rows(A_full, b_full, opt, ws, res)) return;
  if (res.rank > 0 && opt.fast_path && decided_by_dual_newton(D, opt, ws, m_full, res)) return;
  const Problem P{D, ws.Arows, ws.brows, n, res.rank};
  int iq = 0;
  double R_norm = 1.0;
  if (!start_with_equalities(P, ws, iq, R_norm, res)) return;
  active_set(P, opt, ws, m_full, iq, R_norm, res);
}

}  // namespace

void solve_qp(const Eigen::VectorXd& D, const Eigen::MatrixXd& A_full, const Eigen::VectorXd& b_full, QpWorkspace& ws,
              QpResult& res, const QpOptions& opt) {
  const int n = static_cast<int>(D.size());
  const int m_full = static_cast<int>(A_full.rows());
  if (A_full.cols() != n || b_full.size() != m_full) throw InputError("solve_qp: inconsistent sizes");
  for (int i = 0; i < n; ++i)
    if (!(D[i] > 0.0)) throw InputError("solve_qp: the weights D must be positive");
  res.status = QpStatus::Infeasible;
  res.objective = 0.0;
  res.iterations = 0;
  res.rank = 0;
  res.inconsistent_rows = false;
  res.infeasible_by_farkas = false;
  solve_in_phases(D, A_full, b_full, opt, ws, res);
  if (res.status != QpStatus::Optimal) {  // no solution: nothing of an earlier one may remain
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    resize_buffer(res.u, n).setConstant(nan);
    resize_buffer(res.lambda, m_full).setConstant(nan);
    resize_buffer(res.mu_lower, n).setConstant(nan);
    resize_buffer(res.mu_upper, n).setConstant(nan);
    res.objective = nan;
  }
}

QpResult solve_qp(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, QpWorkspace& ws,
                  const QpOptions& opt) {
  QpResult res;
  solve_qp(D, A, b, ws, res, opt);
  return res;
}

double qp_kkt_residual(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const QpResult& r) {
  if (r.status != QpStatus::Optimal) return 0.0;
  const Eigen::VectorXd grad = D.cwiseProduct(r.u) - A.transpose() * r.lambda - r.mu_lower + r.mu_upper;
  double worst = grad.cwiseAbs().maxCoeff();
  worst = std::max(worst, (A * r.u - b).cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < r.u.size(); ++i) {
    worst = std::max({worst, -r.u[i], r.u[i] - 1.0, -r.mu_lower[i], -r.mu_upper[i]});
    worst = std::max({worst, std::abs(r.mu_lower[i] * r.u[i]), std::abs(r.mu_upper[i] * (1.0 - r.u[i]))});
  }
  return worst;
}

}  // namespace trunkfes
