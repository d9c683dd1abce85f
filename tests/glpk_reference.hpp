// GLPK's simplex as the independent LP solver the tests compare against.
#pragma once
#include <glpk.h>

#include <Eigen/Dense>
#include <limits>
#include <vector>

namespace trunkfes::test {

struct GlpkLp {
  int status = GLP_UNDEF;         // glp_get_status: GLP_OPT, GLP_NOFEAS, GLP_UNBND, ...
  int primal_status = GLP_UNDEF;  // glp_get_prim_stat: GLP_FEAS if a feasible point was found
  double objective = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd x;
};

// maximise c'x subject to M x = b, lower <= x <= upper (upper may be +inf), primal simplex
// without presolve.
inline GlpkLp glpk_solve_lp(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c,
                            const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  const int m = static_cast<int>(M.rows()), n = static_cast<int>(M.cols());
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  if (m > 0) glp_add_rows(lp, m);
  glp_add_cols(lp, n);
  for (int i = 0; i < m; ++i) glp_set_row_bnds(lp, i + 1, GLP_FX, b[i], b[i]);
  for (int j = 0; j < n; ++j) {
    if (upper[j] == std::numeric_limits<double>::infinity())
      glp_set_col_bnds(lp, j + 1, GLP_LO, lower[j], 0.0);
    else if (upper[j] == lower[j])
      glp_set_col_bnds(lp, j + 1, GLP_FX, lower[j], upper[j]);
    else
      glp_set_col_bnds(lp, j + 1, GLP_DB, lower[j], upper[j]);
    glp_set_obj_coef(lp, j + 1, c[j]);
  }
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if (M(i, j) != 0.0) {
        ia.push_back(i + 1);
        ja.push_back(j + 1);
        ar.push_back(M(i, j));
      }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  GlpkLp r;
  if (glp_simplex(lp, &parm) == 0) {
    r.status = glp_get_status(lp);
    r.primal_status = glp_get_prim_stat(lp);
    r.objective = glp_get_obj_val(lp);
    r.x.resize(n);
    for (int j = 0; j < n; ++j) r.x[j] = glp_get_col_prim(lp, j + 1);
  }
  glp_delete_prob(lp);
  return r;
}

}  // namespace trunkfes::test
