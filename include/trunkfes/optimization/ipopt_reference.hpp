// The static-optimization QP solved by IPOPT (interior point; what OpenSim's
// static optimization uses through Simbody): the independent reference the
// tests and `trunkfes bench` compare the Goldfarb-Idnani solver against.
#pragma once
#include <Eigen/Dense>

namespace trunkfes {

struct IpoptQpResult {
  bool solved = false;  // IPOPT reported success (or an acceptable level)
  int status = 0;       // IPOPT's ApplicationReturnStatus
  Eigen::VectorXd u;
  double objective = 0.0;
};

// min 1/2 u' D u s.t. A u = b, 0 <= u <= 1; tol 1e-12, exact bounds.
IpoptQpResult solve_qp_ipopt(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

// min sum_i w_i u_i^3 s.t. A u = b, 0 <= u <= 1 (the sum-of-cubes criterion, recruitment.hpp): the
// same options; objective in IpoptQpResult::objective.
IpoptQpResult solve_sum_of_cubes_ipopt(const Eigen::VectorXd& w, const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

}  // namespace trunkfes
