// `trunkfes posture`: the full solution at one posture for one case.
#include <cmath>
#include <iomanip>
#include <iostream>

#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {

namespace {
// Printed to 3 decimals: what rounds to zero is shown as 0.000, never -0.000.
double shown(double v) { return std::abs(v) < 5e-4 ? 0.0 : v; }

// Where the posture puts the pelvis and spine, and the moments about each equilibrium DOF.
void print_posture_and_moments(const SeatedSetup& setup, const SeatedWorkspace& ws, const PostureSolution& s) {
  const double d = kDeg;
  const TrunkPosture tp = posture_of(setup.configuration, ws.pose.kin.q);
  std::cout << "posture: pelvic pitch " << tp.pelvic_pitch / d << " deg, lumbar pitch " << tp.lumbar_pitch / d
            << " deg, lumbar lateral bend " << tp.roll / d << " deg";
  if (setup.configuration.pelvic_tilt != 0.0)  // angles are from nominal; say where nominal sits
    std::cout << " (from nominal: pelvis leaning back " << setup.configuration.pelvic_tilt / d
              << " deg, lumbar spine flexed as much)";
  std::cout << "\n";
  std::cout << "moments (N m)            gravity    passive   required active\n";
  for (std::size_t j = 0; j < setup.dofs.size(); ++j)
    std::cout << "  " << std::left << std::setw(20) << setup.dofs[j].name << std::right << std::setw(10)
              << shown(s.gravity_moment[j]) << std::setw(11) << shown(s.passive_moment[j]) << std::setw(14)
              << shown(s.required_moment[j]) << "\n";
}

// A held posture: excitations with their bounds, muscle forces, lumbar constraint moments, load.
void print_held_posture(const Model& model, const SeatedSetup& setup, const Case& c, const PostureSolution& s) {
  std::cout << "feasible; objective sum (F/Fmax)^2 = " << s.objective << "\n";
  std::cout << "channel                       excitation   bound\n";
  for (std::size_t k = 0; k < c.channels.size(); ++k) {
    const bool up = std::find(s.at_upper_bound.begin(), s.at_upper_bound.end(), int(k)) != s.at_upper_bound.end();
    const bool lo = std::find(s.at_lower_bound.begin(), s.at_lower_bound.end(), int(k)) != s.at_lower_bound.end();
    std::cout << "  " << std::left << std::setw(28) << c.channels[k].name << std::right << std::setw(10)
              << s.excitation[static_cast<Eigen::Index>(k)] << "   "
              << (up   ? "saturated (1)"
                  : lo ? "off (0)"
                       : "")
              << "\n";
  }
  std::cout << "muscle forces (N):";
  for (std::size_t i = 0; i < model.muscles.size(); ++i)
    if (s.force[static_cast<Eigen::Index>(i)] > 0)
      std::cout << " " << model.muscles[i].name << " " << s.force[static_cast<Eigen::Index>(i)];
  std::cout << "\nlumbar constraint moments (N m, carried by passive tissue) vs the L5-S1 stiffness model at that angle:\n";
  for (std::size_t l = 0; l < setup.coupled_levels.size(); ++l) {
    std::cout << "  " << std::left << std::setw(8) << setup.coupled_levels[l].name << std::right;
    for (int a = 0; a < 3; ++a)
      std::cout << std::setw(10) << shown(s.constraint_moment(static_cast<Eigen::Index>(l), a)) << " (" << std::setw(7)
                << shown(s.constraint_passive(static_cast<Eigen::Index>(l), a)) << ")";
    std::cout << "\n";
  }
  if (s.max_load_unbounded)
    std::cout << "maximum hand load: unbounded (the load has no moment the channels cannot balance)\n";
  else
    std::cout << "maximum hand load: " << s.max_load << " N (floored: " << std::floor(s.max_load + 1e-9) << " N)\n";
}

// The hand forces held in every direction at the posture.
void print_hand_forces(const Model& model, const SeatedSetup& setup, const Case& c, double pitch_rad, double roll_rad) {
  HandForceAtPosture at;
  const HandForcePolytope polytope = hand_force_polytope_at(model, setup, c, pitch_rad, roll_rad, &at);
  const DirectionalHandForce& f = at.directional;
  std::cout << "largest hand force along one direction (N): lift " << f.lift << ", push forward " << f.push << ", pull back "
            << f.pull << ", push right " << f.push_right << ", push left " << f.push_left << "\n";
  std::cout << "hand forces held with no lateral force (forward, up; N), polygon of " << at.sagittal.vertices.size()
            << " vertices:";
  for (const auto& v : at.sagittal.vertices) std::cout << " (" << shown(v[0]) << ", " << shown(v[1]) << ")";
  std::cout << "\nhand forces held in 3D: polytope of " << polytope.vertices.size() << " vertices, " << polytope.triangles.size()
            << " triangles, volume " << polytope.volume() << " N^3"
            << (polytope.status == HandForceStatus::Unbounded ? " (unbounded: clipped at 1e5 N)" : "") << "\n";
}
}  // namespace

void add_posture(CLI::App& app) {
  auto* cmd = app.add_subcommand("posture",
                                 "Solve one posture of one case: excitations, forces, moments, binding bounds, "
                                 "constraint moments, maximum hand load");
  struct Options {
    std::string study;
    int case_id = 1;
    double pitch = 0, roll = 0;
  };
  auto o = std::make_shared<Options>();
  add_study_argument(cmd, o->study, "Study file (TOML)");
  cmd->add_option("--case", o->case_id, "Case id")->required();
  cmd->add_option("--pitch", o->pitch, "Trunk pitch (deg, flexion positive)")->required();
  cmd->add_option("--roll", o->roll, "Trunk roll (deg, right lateral bend positive)")->required();
  cmd->callback([o] {
    resolve_study_argument(o->study);
    if (!std::isfinite(o->pitch) || !std::isfinite(o->roll)) throw UsageError("--pitch and --roll must be finite numbers");
    const StudyDefinition study = read_study_file(o->study);
    check_case_option(o->case_id, study);  // before the model is loaded
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    const Case c = build_case(model, study, find_case(study, o->case_id));
    const SeatedSetup setup = make_study_setup(model, study);
    SeatedWorkspace ws(model);
    const PostureSolution s = solve_posture(model, setup, c, o->pitch * kDeg, o->roll * kDeg, ws);
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "case " << c.id << " (" << c.name << "), trunk pitch " << o->pitch << " deg, roll " << o->roll << " deg\n";
    print_posture_and_moments(setup, ws, s);
    if (!s.feasible) {
      std::cout << "NOT FEASIBLE: the case's channels cannot produce these moments"
                << (s.inconsistent_rows ? " (a DOF no channel of the case moves needs a moment)" : "") << "\n";
      return;
    }
    print_held_posture(model, setup, c, s);
    print_hand_forces(model, setup, c, o->pitch * kDeg, o->roll * kDeg);
  });
}

}  // namespace trunkfes::cli
