// Hand-force polytopes: support LPs, the exact polygon and polytope.
#include <trunkfes/analysis/hand_force.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <string>

#include <trunkfes/model/buffers.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/parallel_error.hpp>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace trunkfes {

HandForceFrame hand_force_frame(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin) {
  HandForceFrame f;
  const Vec3 g = seat_gravity(model, s, kin);
  f.up = -g / g.norm();
  const Vec3 z = kin.body_in_ground[s.seat_body].R.col(2);
  f.right = (z - z.dot(f.up) * f.up).normalized();
  f.forward = f.up.cross(f.right);
  return f;
}

void seated_hand_force_moments(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin, Eigen::VectorXd& Q,
                               Eigen::MatrixXd& G) {
  const HandForceFrame f = hand_force_frame(model, s, kin);
  const Vec3 axes[3] = {f.forward, f.up, f.right};
  resize_buffer(G, static_cast<Eigen::Index>(s.dofs.size()), 3);
  Eigen::VectorXd column;
  for (int k = 0; k < 3; ++k) {
    seated_hand_force_moment(model, s, kin, axes[k], Q, column);
    G.col(k) = column;
  }
}

namespace {

// [A G] with u in [0, 1] and each force component in +-kHandForceLimit, for the support LPs.
void prepare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b, HandForceWorkspace& ws) {
  const Eigen::Index n = A.cols(), k = G.cols();
  resize_buffer(ws.matrix, A.rows(), n + k);
  ws.matrix.leftCols(n) = A;
  ws.matrix.rightCols(k) = G;
  resize_buffer(ws.lower, n + k);
  resize_buffer(ws.upper, n + k);
  ws.lower.head(n).setZero();
  ws.upper.head(n).setOnes();
  ws.lower.tail(k).setConstant(-kHandForceLimit);
  ws.upper.tail(k).setConstant(kHandForceLimit);
  resize_buffer(ws.cost, n + k).setZero();
  resize_buffer(ws.rhs, b.size()) = b;
  ws.lp_count = 0;
}

// max d'F over P; F its argmax. False when P is empty.
bool support(const double* d, Eigen::Index k, HandForceWorkspace& ws, double* F) {
  const Eigen::Index n = ws.matrix.cols() - k;
  for (Eigen::Index i = 0; i < k; ++i) ws.cost[n + i] = d[i];
  solve_lp(ws.matrix, ws.rhs, ws.cost, ws.lower, ws.upper, ws.lp, ws.result);
  ++ws.lp_count;
  if (ws.result.status != LpStatus::Optimal) return false;  // bounded by the box: never Unbounded
  for (Eigen::Index i = 0; i < k; ++i) F[i] = ws.result.x[n + i];
  return true;
}

bool at_limit(const double* F, int k) {
  for (int i = 0; i < k; ++i)
    if (std::abs(F[i]) >= kHandForceLimit * (1.0 - 1e-9)) return true;
  return false;
}

// A support point beyond the current boundary by more than this is new: the LPs' vertices are
// accurate to about 1e-9 of the forces' scale.
double refinement_tolerance(double scale) { return 1e-7 * std::max(1.0, scale); }

using Point2 = std::array<double, 2>;

// The polygon's vertices strictly between a and b (counter-clockwise), found by support LPs
// normal to the edge a-b: a point beyond it splits the edge; none confirms it (an edge of P).
void refine_edge(const Point2& a, const Point2& b, double tol, HandForceWorkspace& ws, std::vector<Point2>& out) {
  const double ex = b[0] - a[0], ey = b[1] - a[1], len = std::hypot(ex, ey);
  if (len <= tol) return;
  if (out.size() > 10000) throw SolverError("hand-force polygon: more than 10000 vertices (the LPs do not converge)");
  const double normal[2] = {ey / len, -ex / len};  // outward for a counter-clockwise polygon
  Point2 p;
  if (!support(normal, 2, ws, p.data())) throw SolverError("hand-force polygon: a support LP found no force after one did");
  const double beyond = normal[0] * (p[0] - a[0]) + normal[1] * (p[1] - a[1]);
  if (beyond <= tol) return;
  refine_edge(a, p, tol, ws, out);
  out.push_back(p);
  refine_edge(p, b, tol, ws, out);
}

}  // namespace

double HandForcePolygon::area() const {
  double twice = 0.0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Point2& a = vertices[i];
    const Point2& b = vertices[(i + 1) % vertices.size()];
    twice += a[0] * b[1] - a[1] * b[0];
  }
  return 0.5 * twice;
}

HandForcePolygon sagittal_hand_force_polygon(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G2, const Eigen::VectorXd& b,
                                             HandForceWorkspace& ws) {
  HandForcePolygon poly;
  prepare(A, G2.leftCols(2), b, ws);
  // Support points along +forward, +up, -forward, -up: counter-clockwise on the boundary.
  const double axes[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  std::vector<Point2> start;
  double scale = 0.0;
  for (const auto& d : axes) {
    Point2 p;
    if (!support(d, 2, ws, p.data())) {
      poly.lp_count = ws.lp_count;
      return poly;  // empty
    }
    start.push_back(p);
    scale = std::max({scale, std::abs(p[0]), std::abs(p[1])});
  }
  const double tol = refinement_tolerance(scale);
  auto same = [tol](const Point2& p, const Point2& q) { return std::hypot(p[0] - q[0], p[1] - q[1]) <= tol; };
  std::vector<Point2> distinct;
  for (const Point2& p : start)
    if (distinct.empty() || !same(p, distinct.back())) distinct.push_back(p);
  while (distinct.size() > 1 && same(distinct.front(), distinct.back())) distinct.pop_back();
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    poly.vertices.push_back(distinct[i]);
    if (distinct.size() > 1) refine_edge(distinct[i], distinct[(i + 1) % distinct.size()], tol, ws, poly.vertices);
  }
  poly.status = HandForceStatus::Bounded;
  for (const Point2& p : poly.vertices)
    if (at_limit(p.data(), 2)) poly.status = HandForceStatus::Unbounded;
  poly.lp_count = ws.lp_count;
  return poly;
}

double HandForcePolytope::volume() const {
  double six = 0.0;
  for (const auto& t : triangles) six += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  return six / 6.0;
}

namespace {

struct HullFacet {
  Vec3 normal;
  double offset = 0;  // normal' x = offset on the facet
  std::array<int, 3> points;
};

// qhull's state and its message stream, released however the hull is left (an allocation that
// fails while the facets are copied out included).
struct QhullRun {
  char* message = nullptr;
  std::size_t message_size = 0;
  FILE* err = nullptr;
  std::unique_ptr<qhT> qh;
  bool started = false;
  QhullRun() : err(open_memstream(&message, &message_size)) {
    if (err == nullptr) throw std::bad_alloc();  // open_memstream fails only for want of memory
    qh = std::make_unique<qhT>();
    qh_zero(qh.get(), err);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
  ~QhullRun() {
    if (started) {
      qh_freeqhull(qh.get(), !qh_ALL);
      int long_left = 0, total_left = 0;
      qh_memfreeshort(qh.get(), &long_left, &total_left);
    }
    std::fclose(err);
    std::free(message);
  }
  std::string text() {
    std::fflush(err);
    return message ? std::string(message, message_size) : std::string();
  }
};

// The convex hull of `points` (qhull, triangulated): its facets, outward normals. False when the
// points have no interior (qhull: "singular input").
bool convex_hull(const std::vector<Vec3>& points, std::vector<HullFacet>& facets) {
  facets.clear();
  std::vector<coordT> coords;
  for (const Vec3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  QhullRun run;
  char options[] = "qhull Qt";
  run.started = true;
  const int exitcode =
      qh_new_qhull(run.qh.get(), 3, static_cast<int>(points.size()), coords.data(), False, options, nullptr, run.err);
  if (exitcode == qh_ERRsingular) return false;
  if (exitcode == qh_ERRmem) throw std::bad_alloc();  // out of memory, as any allocation tells it
  if (exitcode != 0)
    throw SolverError("hand-force polytope: qhull failed (exit " + std::to_string(exitcode) + "): " + run.text());
  qhT* q = run.qh.get();
  facetT* facet = nullptr;
  for (facet = q->facet_list; facet && facet->next; facet = facet->next) {
    HullFacet f;
    f.normal = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]);
    f.offset = -facet->offset;
    int i = 0;
    vertexT *vertex = nullptr, **vertexp = nullptr;
    FOREACHsetelement_(vertexT, facet->vertices, vertex) {
      if (i < 3) f.points[i++] = qh_pointid(q, vertex->point);
    }
    // Counter-clockwise seen from outside.
    const Vec3& a = points[f.points[0]];
    if ((points[f.points[1]] - a).cross(points[f.points[2]] - a).dot(f.normal) < 0) std::swap(f.points[1], f.points[2]);
    facets.push_back(f);
  }
  return true;
}

}  // namespace

HandForcePolytope hand_force_polytope(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                                      HandForceWorkspace& ws) {
  HandForcePolytope poly;
  prepare(A, G, b, ws);
  // Start from the support points along the axes and the diagonals.
  std::vector<Vec3> points;
  double scale = 0.0;
  auto add = [&](const Vec3& d) {
    Vec3 p;
    if (!support(d.data(), 3, ws, p.data())) return false;
    points.push_back(p);
    scale = std::max(scale, p.cwiseAbs().maxCoeff());
    return true;
  };
  for (int i = 0; i < 3; ++i)
    for (double sign : {1.0, -1.0})
      if (!add(sign * Vec3::Unit(i))) {
        poly.lp_count = ws.lp_count;
        return poly;  // empty
      }
  for (int m = 0; m < 8; ++m) add(Vec3(m & 1 ? -1 : 1, m & 2 ? -1 : 1, m & 4 ? -1 : 1).normalized());
  const double tol = refinement_tolerance(scale);
  auto known = [&](const Vec3& p) {
    return std::any_of(points.begin(), points.end(), [&](const Vec3& q) { return (p - q).norm() <= tol; });
  };
  // Dedupe the start.
  std::vector<Vec3> start = std::move(points);
  points.clear();
  for (const Vec3& p : start)
    if (!known(p)) points.push_back(p);

  // Each facet of the hull of the points found is tested by the LP along its normal: a point
  // beyond it is a new boundary point of P; none confirms it (the facet lies in one of P's).
  std::vector<std::pair<Vec3, double>> confirmed;
  std::vector<HullFacet> facets;
  for (int round = 0;; ++round) {
    if (round > 1000) throw SolverError("hand-force polytope: the support LPs do not converge");
    if (points.size() < 4 || !convex_hull(points, facets)) {
      poly.flat = true;
      break;
    }
    std::vector<Vec3> found;
    for (const HullFacet& f : facets) {
      const bool tested = std::any_of(confirmed.begin(), confirmed.end(), [&](const auto& c) {
        return (c.first - f.normal).norm() <= 1e-9 && std::abs(c.second - f.offset) <= tol;
      });
      if (tested) continue;
      Vec3 p;
      if (!support(f.normal.data(), 3, ws, p.data()))
        throw SolverError("hand-force polytope: a support LP found no force after one did");
      if (f.normal.dot(p) - f.offset > tol && !known(p) &&
          std::none_of(found.begin(), found.end(), [&](const Vec3& q) { return (p - q).norm() <= tol; }))
        found.push_back(p);
      else
        confirmed.emplace_back(f.normal, f.offset);
    }
    if (found.empty()) break;
    points.insert(points.end(), found.begin(), found.end());
  }
  // The hull's vertices, renumbered in the order found.
  std::vector<int> index(points.size(), -1);
  if (poly.flat) {
    poly.vertices = points;
  } else {
    for (const HullFacet& f : facets)
      for (int p : f.points) index[p] = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (index[i] == 0) {
        index[i] = static_cast<int>(poly.vertices.size());
        poly.vertices.push_back(points[i]);
      }
    for (const HullFacet& f : facets) poly.triangles.push_back({index[f.points[0]], index[f.points[1]], index[f.points[2]]});
  }
  poly.status = HandForceStatus::Bounded;
  for (const Vec3& p : poly.vertices)
    if (at_limit(p.data(), 3)) poly.status = HandForceStatus::Unbounded;
  poly.lp_count = ws.lp_count;
  return poly;
}

DirectionalHandForce directional_hand_force(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                                            HandLoadLp& lp) {
  DirectionalHandForce out;
  // The external force on the hands for each (forward, up, right components).
  const double directions[5][3] = {{0, -1, 0}, {-1, 0, 0}, {1, 0, 0}, {0, 0, -1}, {0, 0, 1}};
  double* value[5] = {&out.lift, &out.push, &out.pull, &out.push_right, &out.push_left};
  Eigen::VectorXd g;
  for (int k = 0; k < 5; ++k) {
    g = G * Eigen::Vector3d(directions[k][0], directions[k][1], directions[k][2]);
    const double L = max_hand_load(A, g, b, lp);
    if (L < 0.0) return DirectionalHandForce{};  // not held unloaded
    *value[k] = L;
  }
  return out;
}

namespace {

// The case's channel moments at the posture evaluated into ws (with sol's required moments):
// its hand-force answers there.
void hand_force_at_evaluated(const Model& model, const SeatedSetup& setup, const Case& c, const PostureSolution& sol,
                             SeatedWorkspace& ws, HandForceWorkspace& hw, Eigen::MatrixXd& G, HandForceAtPosture& at,
                             HandForcePolytope* polytope) {
  // The verdict builds the case's channel QP into ws.channel_qp: its A serves the LPs too.
  at.held_unloaded = holds_evaluated_posture(c, sol, ws);
  const Eigen::MatrixXd& A = ws.channel_qp.A;
  seated_hand_force_moments(model, setup, ws.pose.kin, ws.hand_load.generalized_force, G);
  at.directional = at.held_unloaded ? directional_hand_force(A, G, sol.required_moment, ws.hand_load) : DirectionalHandForce{};
  at.sagittal = sagittal_hand_force_polygon(A, G, sol.required_moment, hw);
  if (polytope) *polytope = hand_force_polytope(A, G, sol.required_moment, hw);
}

}  // namespace

HandForcePolytope hand_force_polytope_at(const Model& model, const SeatedSetup& setup, const Case& c, double pitch, double roll,
                                         HandForceAtPosture* at) {
  SeatedWorkspace ws(model);
  HandForceWorkspace hw;
  PostureSolution sol;
  evaluate_seated_posture(model, setup, pitch, roll, ws, sol);
  Eigen::MatrixXd G;
  HandForceAtPosture here;
  HandForcePolytope polytope;
  hand_force_at_evaluated(model, setup, c, sol, ws, hw, G, here, &polytope);
  if (at) *at = std::move(here);
  return polytope;
}

void check_hand_force_postures(const Model& model, const StudyPlan& plan) {
  const StudySettings& study = plan.header.study;
  for (const auto& [pitch, roll] : study.hand_force_postures_deg) {
    const std::string why = posture_range_error(model, plan.setup.configuration, pitch * kDeg, roll * kDeg);
    if (!why.empty()) throw InputError(study.file + ": outputs.hand_force_postures: " + why);
  }
}

HandForceStudy run_hand_force(const Model& model, const StudyPlan& study_plan, const std::vector<int>& case_ids, int threads) {
  const StudyPlan plan = plan_subset(study_plan, case_ids);
  const StudySettings& study = plan.header.study;
  check_grid_inside_model(model, plan);
  check_hand_force_postures(model, plan);
  HandForceStudy out;
  out.pitch_deg = plan.header.pitch_deg;
  out.roll_deg = plan.header.roll_deg;
  out.polytope_postures_deg = study.hand_force_postures_deg;
  const long nr = static_cast<long>(out.roll_deg.size());
  const long total = static_cast<long>(out.pitch_deg.size()) * nr;
  for (const CaseResult& cr : plan.header.cases) {
    HandForceCase hc;
    hc.c = cr.c;
    hc.grid.resize(static_cast<std::size_t>(total));
    hc.polytopes.resize(out.polytope_postures_deg.size());
    out.cases.push_back(std::move(hc));
  }
  const std::size_t nc = out.cases.size();
  if (threads <= 0) threads = omp_get_max_threads();
  ParallelError error;
  std::vector<long> lps(static_cast<std::size_t>(total), 0);
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(threads, model);
  std::vector<HandForceWorkspace> hand_workspaces(workspaces.size());
  std::vector<PostureSolution> solutions(workspaces.size());
  std::vector<Eigen::MatrixXd> maps(workspaces.size());
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    SeatedWorkspace& ws = workspaces[t];
    HandForceWorkspace& hw = hand_workspaces[t];
    PostureSolution& sol = solutions[t];
    Eigen::MatrixXd& G = maps[t];
#pragma omp for schedule(dynamic, 16)
    for (long g = 0; g < total; ++g) {
      try {
        const double d = kDeg;
        evaluate_seated_posture(model, plan.setup, out.pitch_deg[static_cast<std::size_t>(g / nr)] * d,
                                out.roll_deg[static_cast<std::size_t>(g % nr)] * d, ws, sol);
        for (std::size_t k = 0; k < nc; ++k) {
          HandForceAtPosture& at = out.cases[k].grid[static_cast<std::size_t>(g)];
          hand_force_at_evaluated(model, plan.setup, out.cases[k].c, sol, ws, hw, G, at, nullptr);
          lps[static_cast<std::size_t>(g)] += at.sagittal.lp_count;
        }
      } catch (...) {
        error.record(g);
      }
    }
  }
  error.rethrow();
  for (long v : lps) out.support_lps += v;
  for (HandForceCase& hc : out.cases)
    for (std::size_t p = 0; p < out.polytope_postures_deg.size(); ++p) {
      const auto& [pitch, roll] = out.polytope_postures_deg[p];
      hc.polytopes[p] = hand_force_polytope_at(model, plan.setup, hc.c, pitch * kDeg, roll * kDeg);
      out.support_lps += hc.polytopes[p].lp_count;
    }
  return out;
}

}  // namespace trunkfes
