#include <trunkfes/optimization/ipopt_reference.hpp>

#include <IpStdCInterface.h>

#include <vector>

namespace trunkfes {
namespace {
// The objective sum_i D_i x_i^2 / 2 (cubic false) or sum_i D_i x_i^3 (cubic true).
struct IpoptData {
  const Eigen::VectorXd* D;
  const Eigen::MatrixXd* A;
  bool cubic = false;
};

Bool f_cb(Index n, Number* x, Bool, Number* obj, UserDataPtr u) {
  const auto* d = static_cast<IpoptData*>(u);
  *obj = 0;
  for (Index i = 0; i < n; ++i) *obj += d->cubic ? (*d->D)[i] * x[i] * x[i] * x[i] : 0.5 * (*d->D)[i] * x[i] * x[i];
  return true;
}
Bool grad_cb(Index n, Number* x, Bool, Number* g, UserDataPtr u) {
  const auto* d = static_cast<IpoptData*>(u);
  for (Index i = 0; i < n; ++i) g[i] = d->cubic ? 3.0 * (*d->D)[i] * x[i] * x[i] : (*d->D)[i] * x[i];
  return true;
}
Bool g_cb(Index n, Number* x, Bool, Index m, Number* g, UserDataPtr u) {
  const auto* d = static_cast<IpoptData*>(u);
  for (Index i = 0; i < m; ++i) {
    g[i] = 0;
    for (Index j = 0; j < n; ++j) g[i] += (*d->A)(i, j) * x[j];
  }
  return true;
}
Bool jac_cb(Index n, Number*, Bool, Index m, Index, Index* rows, Index* cols, Number* values, UserDataPtr u) {
  const auto* d = static_cast<IpoptData*>(u);
  Index k = 0;
  for (Index i = 0; i < m; ++i)
    for (Index j = 0; j < n; ++j, ++k) {
      if (values)
        values[k] = (*d->A)(i, j);
      else {
        rows[k] = i;
        cols[k] = j;
      }
    }
  return true;
}
Bool h_cb(Index n, Number* x, Bool, Number sigma, Index, Number*, Bool, Index, Index* rows, Index* cols, Number* values,
          UserDataPtr u) {
  const auto* d = static_cast<IpoptData*>(u);
  for (Index i = 0; i < n; ++i) {
    if (values)
      values[i] = sigma * (d->cubic ? 6.0 * (*d->D)[i] * x[i] : (*d->D)[i]);
    else
      rows[i] = cols[i] = i;
  }
  return true;
}

}  // namespace

namespace {

IpoptQpResult solve_with_ipopt(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, bool cubic) {
  const Index n = static_cast<Index>(D.size()), m = static_cast<Index>(A.rows());
  std::vector<Number> xl(n, 0.0), xu(n, 1.0), gl(b.data(), b.data() + m), gu(b.data(), b.data() + m);
  IpoptProblem p =
      CreateIpoptProblem(n, xl.data(), xu.data(), m, gl.data(), gu.data(), n * m, n, 0, f_cb, g_cb, grad_cb, jac_cb, h_cb);
  AddIpoptIntOption(p, const_cast<char*>("print_level"), 0);
  AddIpoptNumOption(p, const_cast<char*>("tol"), 1e-12);
  AddIpoptIntOption(p, const_cast<char*>("max_iter"), 3000);
  // Only options Debian 12's IPOPT (3.11) has: it prints a line for each unknown one (such as the
  // newer "sb" and "hessian_constant").
  AddIpoptNumOption(p, const_cast<char*>("constr_viol_tol"), 1e-10);
  AddIpoptNumOption(p, const_cast<char*>("bound_relax_factor"), 0.0);  // exact bounds
  IpoptQpResult r;
  r.u = Eigen::VectorXd::Constant(n, 0.5);
  IpoptData data{&D, &A, cubic};
  r.status = IpoptSolve(p, r.u.data(), nullptr, &r.objective, nullptr, nullptr, nullptr, &data);
  r.solved = r.status == Solve_Succeeded || r.status == Solved_To_Acceptable_Level;
  FreeIpoptProblem(p);
  return r;
}

}  // namespace

IpoptQpResult solve_qp_ipopt(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  return solve_with_ipopt(D, A, b, false);
}

IpoptQpResult solve_sum_of_cubes_ipopt(const Eigen::VectorXd& w, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  return solve_with_ipopt(w, A, b, true);
}

}  // namespace trunkfes
