#include <trunkfes/posture/posture.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

int coordinate(const Model& m, const std::string& name, const std::string& role) {
  const int c = m.find_coordinate(name);
  if (c < 0) throw InputError(m.source_file + ": " + role + ": the model has no coordinate '" + name + "'");
  return c;
}

// Gain of `sum` along the free-coordinate direction `move`, through the couplers' Jacobian C.
double gain_of(const Eigen::MatrixXd& C, const CoordinateCombination& sum, const std::vector<std::pair<int, double>>& move) {
  double g = 0.0;
  for (const auto& [k, s] : sum.terms)
    for (const auto& [j, d] : move) g += s * C(k, j) * d;
  return g;
}

SeatedConfiguration::Angle resolve_angle(const Model& m, const SeatedConfigurationSettings::Angle& a, const std::string& role,
                                         const Eigen::MatrixXd& C) {
  SeatedConfiguration::Angle out;
  if (a.sum.empty()) {
    if (!a.move.empty()) throw InputError(m.source_file + ": " + role + ": 'move' given without 'sum'");
    return out;
  }
  out.set = true;
  out.sum = resolve_coordinates(m, a.sum, role + ".sum");
  if (a.move.empty()) {
    // The one free coordinate the sum depends on (a coupled term stands for its independent coordinate).
    int driver = -1;
    for (const auto& [k, w] : out.sum.terms) {
      const Coordinate& c = m.coordinates[static_cast<std::size_t>(k)];
      const int d = c.coupler >= 0 || c.is_free() ? driving_coordinate(m, k) : -1;
      if (d < 0) continue;
      if (driver >= 0 && d != driver)
        throw InputError(m.source_file + ": " + role + ": the sum depends on more than one free coordinate ('" +
                         m.coordinates[driver].name + "', '" + m.coordinates[d].name + "'): say which to move with 'move'");
      driver = d;
    }
    if (driver < 0) throw InputError(m.source_file + ": " + role + ": no free coordinate moves this sum: give 'move'");
    out.move.push_back({driver, 1.0});
  } else {
    for (const auto& [name, w] : a.move) {
      const int k = coordinate(m, name, role + ".move");
      if (!m.coordinates[k].is_free())
        throw InputError(m.source_file + ": " + role + ".move: coordinate '" + name +
                         "' is not free (locked or coupled): move the coordinate that drives it");
      out.move.push_back({k, w});
    }
  }
  out.gain = gain_of(C, out.sum, out.move);
  if (!(std::abs(out.gain) > 1e-9))
    throw InputError(m.source_file + ": " + role + ": moving the 'move' coordinates does not change the sum");
  return out;
}

constexpr int kMaxCorrections = 20;  // exact in one step when the couplers are linear

}  // namespace

CoordinateCombination resolve_coordinates(const Model& m, const CoordinateWeights& w, const std::string& role) {
  CoordinateCombination c;
  for (const auto& [name, weight] : w) c.terms.push_back({coordinate(m, name, role), weight});
  return c;
}

SeatedConfiguration make_seated_configuration(const Model& model, const SeatedConfigurationSettings& s, double femur,
                                              double knee) {
  if (!(s.lumbar_to_pelvic_ratio >= 0.0)) throw InputError("lumbar-to-pelvic ratio must be >= 0");
  SeatedConfiguration c;
  c.lumbar_to_pelvic_ratio = s.lumbar_to_pelvic_ratio;
  c.base = model.default_coordinates();
  if (!s.others_at_default)
    for (std::size_t k = 0; k < c.base.size(); ++k)
      if (!model.coordinates[k].locked) c.base[k] = 0.0;  // a locked coordinate keeps the value it is locked at
  auto set_fixed = [&](const CoordinateWeights& w, double scale, const std::string& role, int rotational = -1) {
    for (const auto& [name, v] : w) {
      const int k = coordinate(model, name, role);
      const bool is_rotational = model.coordinates[k].motion_type != MotionType::Translational;
      if (rotational >= 0 && is_rotational != (rotational == 1))
        throw InputError(model.source_file + ": " + role + ": coordinate '" + name + "' is " +
                         (is_rotational ? "rotational: give it in fixed_deg" : "translational: give it in fixed_m"));
      if (model.coordinates[k].coupler >= 0)
        throw InputError(model.source_file + ": " + role + ": coordinate '" + name +
                         "' is coupled: it follows its independent coordinate and cannot be fixed");
      c.base[k] = v * scale;
    }
  };
  set_fixed(s.femur_angle, femur, "femur_angle");
  set_fixed(s.knee_flexion, knee, "knee_flexion");
  set_fixed(s.fixed_deg, kDeg, "fixed_deg", 1);
  set_fixed(s.fixed_m, 1.0, "fixed_m", 0);
  apply_couplers(model, c.base);

  const Eigen::MatrixXd C = coupler_jacobian(model, c.base);
  c.pelvic_pitch = resolve_angle(model, s.pelvic_pitch, "pelvic_pitch", C);
  c.lumbar_pitch = resolve_angle(model, s.lumbar_pitch, "lumbar_pitch", C);
  c.trunk_roll = resolve_angle(model, s.trunk_roll, "trunk_roll", C);
  c.axial_twist = resolve_angle(model, s.axial_twist, "axial_twist", C);
  c.pelvic_tilt = c.nominal_lumbar_pitch = s.pelvic_tilt;
  if (!c.pelvic_pitch.set || !c.lumbar_pitch.set || !c.trunk_roll.set)
    throw InputError(model.source_file + ": the seated configuration needs pelvic_pitch, lumbar_pitch and trunk_roll");
  // Each angle must be set independently of the others.
  const std::pair<const char*, const SeatedConfiguration::Angle*> angles[] = {{"pelvic_pitch", &c.pelvic_pitch},
                                                                              {"lumbar_pitch", &c.lumbar_pitch},
                                                                              {"trunk_roll", &c.trunk_roll},
                                                                              {"axial_twist", &c.axial_twist}};
  for (const auto& [na, a] : angles)
    for (const auto& [nb, b] : angles)
      if (a != b && a->set && b->set && std::abs(gain_of(C, a->sum, b->move)) > 1e-9 * std::abs(b->gain))
        throw InputError(model.source_file + ": setting " + std::string(nb) + " also changes " + na +
                         ": their coordinates must be independent");
  // The nominal posture has the lumbar spine flexed by the seated pelvic tilt.
  set_posture_angle(model, c.lumbar_pitch, c.lumbar_pitch.sum.of(c.base) + c.nominal_lumbar_pitch, c.base);
  return c;
}

void set_posture_angle(const Model& model, const SeatedConfiguration::Angle& a, double value, std::vector<double>& q) {
  if (!a.set) return;
  // Secant steps along `move`, starting from the gain at the nominal configuration: one step
  // when the couplers are linear, superlinear convergence when they are not.
  double gain = a.gain;
  double residual = value - a.sum.of(q);
  for (int it = 0; it < kMaxCorrections && std::abs(residual) > 1e-14 * std::max(1.0, std::abs(value)); ++it) {
    const double t = residual / gain;
    for (const auto& [k, d] : a.move) q[static_cast<std::size_t>(k)] += t * d;
    apply_couplers(model, q);
    const double next = value - a.sum.of(q);
    const double observed = (residual - next) / t;
    if (std::abs(observed) > 1e-9 * std::abs(a.gain)) gain = observed;
    residual = next;
  }
}

double pelvic_pitch_of(const SeatedConfiguration& c, double pitch) { return pitch / (1.0 + c.lumbar_to_pelvic_ratio); }

void apply_posture(const Model& model, const SeatedConfiguration& c, double pitch, double roll, std::vector<double>& q) {
  q = c.base;
  const double pelvic = pelvic_pitch_of(c, pitch);
  set_posture_angle(model, c.pelvic_pitch, pelvic, q);
  set_posture_angle(model, c.lumbar_pitch, c.nominal_lumbar_pitch + pitch - pelvic, q);
  set_posture_angle(model, c.trunk_roll, roll, q);
  set_posture_angle(model, c.axial_twist, 0.0, q);
}

int coordinate_out_of_range(const Model& model, const std::vector<double>& q) {
  constexpr double kSlack = 1e-9;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Coordinate& co = model.coordinates[i];
    if (!(q[i] >= co.range_min - kSlack && q[i] <= co.range_max + kSlack)) return static_cast<int>(i);
  }
  return -1;
}

std::string coordinate_range_error(const Model& model, const std::vector<double>& q) {
  const int i = coordinate_out_of_range(model, q);
  if (i < 0) return "";
  const Coordinate& co = model.coordinates[static_cast<std::size_t>(i)];
  const bool rotational = co.motion_type != MotionType::Translational;
  const double u = rotational ? kDegPerRad : 1.0;
  const char* unit = rotational ? " deg" : " m";
  std::ostringstream os;
  os << "coordinate '" << co.name << "' at " << q[static_cast<std::size_t>(i)] * u << unit << ", outside its range "
     << co.range_min * u << " to " << co.range_max * u << unit;
  return os.str();
}

std::string posture_range_error(const Model& model, const SeatedConfiguration& c, double pitch, double roll) {
  auto posture = [&] {
    std::ostringstream os;
    os << "trunk pitch " << pitch * kDegPerRad << " deg, roll " << roll * kDegPerRad << " deg";
    return os.str();
  };
  if (!std::isfinite(pitch) || !std::isfinite(roll)) return posture() + ": posture angles must be finite";
  std::vector<double> q;
  apply_posture(model, c, pitch, roll, q);
  const std::string why = coordinate_range_error(model, q);
  return why.empty() ? why : posture() + " puts " + why;
}

TrunkPosture posture_of(const SeatedConfiguration& c, const std::vector<double>& q) {
  TrunkPosture p;
  p.pelvic_pitch = c.pelvic_pitch.sum.of(q);
  p.lumbar_pitch = c.lumbar_pitch.sum.of(q) - c.nominal_lumbar_pitch;
  p.pitch = p.pelvic_pitch + p.lumbar_pitch;
  p.roll = c.trunk_roll.sum.of(q);
  p.axial_twist = c.axial_twist.set ? c.axial_twist.sum.of(q) : 0.0;
  return p;
}

TrunkPosture posture_of_recorded(const Model& model, const SeatedConfiguration& config,
                                 const std::vector<std::pair<int, double>>& recorded) {
  std::vector<double> q = config.base;
  auto set = [&] {
    for (const auto& [c, v] : recorded) q[static_cast<std::size_t>(c)] = v;
  };
  set();
  apply_couplers(model, q);
  set();  // a recorded coupled coordinate keeps its recorded value
  return posture_of(config, q);
}

bool measures_posture(const Model& model, const SeatedConfiguration& config, int coordinate) {
  for (const auto* a : {&config.pelvic_pitch, &config.lumbar_pitch, &config.trunk_roll})
    for (const auto& [c, w] : a->sum.terms)
      if (c == coordinate || driving_coordinate(model, c) == coordinate) return true;
  return false;
}

}  // namespace trunkfes
