#include <trunkfes/verification/verification.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <trunkfes/model/error.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/lambrecht_table1.hpp>
#include <trunkfes/study/seated_statics.hpp>

namespace trunkfes {
namespace {

std::string fmt(double v, int digits = 1) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

struct Workspace {
  const Model& model;
  PoseWorkspace ws;
  explicit Workspace(const Model& m) : model(m), ws(make_pose_workspace(m)) {}

  int coordinate(const std::string& n) const {
    const int c = model.find_coordinate(n);
    if (c < 0) throw InputError(model.source_file + ": verification needs coordinate '" + n + "'");
    return c;
  }
  int muscle(const std::string& n) const {
    const int m = model.find_muscle(n);
    if (m < 0) throw InputError(model.source_file + ": verification needs muscle '" + n + "'");
    return m;
  }
  void evaluate(const std::vector<double>& q) {
    ws.kin.q = q;
    apply_couplers(model, ws.kin.q);
    evaluate_pose(model, ws);
  }
  // Joint-level moment arm (each coordinate alone): what a joint's own axis sees.
  double moment_arm(int muscle, int coordinate) const { return ws.geometry.moment_arm(muscle, coordinate); }
  double max_force(int m) const { return musculotendon_state(model.muscles[m], ws.geometry.length[m]).max_active_force; }
  // Largest moment all muscles together can produce about a coordinate in one direction (+1 / -1).
  double max_moment(int coordinate, int direction) const {
    double M = 0.0;
    for (std::size_t m = 0; m < model.muscles.size(); ++m) {
      const double r = direction * moment_arm(static_cast<int>(m), coordinate);
      if (r > 0) M += r * max_force(static_cast<int>(m));
    }
    return M;
  }
};

double argmax_x(const std::vector<double>& x, const std::vector<double>& y) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < y.size(); ++i)
    if (y[i] > y[k]) k = i;
  return x[k];
}

double linear_r2(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    syy += y[i] * y[i];
  }
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  return vx > 0 && vy > 0 ? cov * cov / (vx * vy) : 0.0;
}

// Keller & Roy 2002 as asserted, on curves from -20 to 50 deg of trunk flexion:
// flexion peak at 20-30 deg, extension peak at 40-50 deg ("near 50"), extension/flexion ratio more
// than doubling, about linearly (R^2 of a line >= 0.9).
bool meets_flexion_peak(double deg) { return deg >= 20 && deg <= 30; }
bool meets_extension_peak(double deg) { return deg >= 40 && deg <= 50; }
bool meets_ratio(double gain, double r2) { return gain > 2.0 && r2 >= 0.9; }

std::vector<double> range(double from, double to, double step) {
  std::vector<double> v;
  for (int i = 0;; ++i) {
    const double x = from + step * i;
    if (x > to + 1e-9) break;
    v.push_back(x);
  }
  return v;
}

// Lambrecht et al. 2009's Table 1 PCSA (cm^2) of a segment.
double table1_pcsa_cm2(std::string_view segment) {
  for (const SegmentParameters& p : kLambrechtTable1)
    if (p.name == segment) return p.pcsa_cm2;
  throw Error("Lambrecht et al. 2009's Table 1 has no segment " + std::string(segment));
}

// The hip joints, both sides, for the strength and moment-arm sweeps: hip flexion = femur angle
// with the pelvis at zero pitch.
struct HipCoordinates {
  int femur_r, femur_l, knee_r, knee_l;
  std::vector<double> pose(const std::vector<double>& q0, double hip_deg, double knee_deg) const {
    std::vector<double> q = q0;
    q[femur_r] = q[femur_l] = hip_deg * kDeg;
    q[knee_r] = q[knee_l] = knee_deg * kDeg;
    return q;
  }
};

// What every family of checks works from.
struct Context {
  const Model& model;
  const SeatedSetup& setup;
  const VerificationSettings& settings;
  // Curves against trunk angle (ES moment arms, Keller & Roy, Chaffin) start from the spine's
  // neutral, as the imaging and dynamometer studies measured them (upright standing): `config`;
  // "neutral sitting" (Kocjan & Sarabon, lateral bend and twist, gravity, the holdable region) is
  // the seated posture, with its pelvic tilt: `setup.configuration`.
  SeatedConfiguration config;
  HipCoordinates hip;
  int pelvic_pitch;  // the pelvic pitch DOF's coordinate
  std::vector<double> q0;
  double seated_femur_deg, seated_knee_deg;
  // Magnitudes against current young adults (Anderson 2007, Chaffin 1999, Kocjan & Sarabon 2014,
  // Rajagopal's iliopsoas) are what the literature strength profile was fitted to: asserted for it,
  // reported for the reference study's own strengths (Table 1), which were tuned to other data.
  bool literature_strength() const { return setup.subject.strength_profile == StrengthProfile::Literature; }
  std::string magnitude_criterion(const std::string& criterion) const {
    return literature_strength() ? criterion : "reported for the seed strengths (asserted for literature: " + criterion + ")";
  }
};

// Whether a muscle is one of a segment's two sides (the seated model names them SEGMENT_r/_l).
bool of_segment(const std::string& muscle, const std::string& segment) {
  return muscle == segment + "_r" || muscle == segment + "_l";
}
bool of_any_segment(const std::string& muscle, const std::vector<std::string>& segments) {
  return std::any_of(segments.begin(), segments.end(), [&](const std::string& s) { return of_segment(muscle, s); });
}

// Model against published strength curve: the tolerance at each angle is `sd_multiple` published
// standard deviations (or, with no SD, `relative` of the mean); asserted over [from, to] deg.
void compare_strength(StrengthComparison& c, double from_deg, double to_deg, double relative) {
  c.ratio_min = 1e300;
  c.ratio_max = -1e300;
  c.within_spread = true;
  for (std::size_t i = 0; i < c.angle_deg.size(); ++i) {
    if (c.angle_deg[i] < from_deg - 1e-9 || c.angle_deg[i] > to_deg + 1e-9) continue;
    const double r = c.model[i] / c.published[i];
    c.ratio_min = std::min(c.ratio_min, r);
    c.ratio_max = std::max(c.ratio_max, r);
    const double tol = c.published_sd.empty() ? relative * c.published[i] : c.published_sd[i];
    c.within_spread = c.within_spread && std::abs(c.model[i] - c.published[i]) <= tol;
  }
}

std::string strength_text(const StrengthComparison& c, const std::vector<double>& at_deg) {
  std::string model, published;
  for (double a : at_deg)
    for (std::size_t i = 0; i < c.angle_deg.size(); ++i)
      if (std::abs(c.angle_deg[i] - a) < 1e-9) {
        model += (model.empty() ? "" : " / ") + fmt(c.model[i], 0);
        published += (published.empty() ? "" : " / ") + fmt(c.published[i], 0);
      }
  return model + " N m (published " + published + "; model/published " + fmt(c.ratio_min, 2) + "-" + fmt(c.ratio_max, 2) + ")";
}

// the gluteus maximus over its wraps against Rajagopal et al. 2016's wrapped
// gluteus maximus (Nemeth & Ohlsen 1985's in vivo values are not reachable here), with the
// conditions for a usable seated path: no wrap switching in the seated range, no length jump, no
// part turning flexor below 100 deg. Also checks the iliopsoas paths for jumps.
// The paths of G1-G3, IL and PM (`muscles`, right side) at 1 deg steps of hip flexion 0-100: the
// G1-G3 moment arms every 5 deg, which wraps are on in the seated range, the worst length jump.
GluteusMaximusPaths sweep_hip_paths(const Context& c, Workspace& w, const int (&muscles)[5]) {
  const HipCoordinates& hip = c.hip;
  const double knee_deg = c.seated_knee_deg;
  const VerificationSettings& settings = c.settings;
  const std::vector<double>& q0 = c.q0;
  GluteusMaximusPaths g;
  std::vector<double> prev_length(5), prev_arm(5);
  std::vector<std::vector<unsigned char>> seated_wraps(5);
  g.min_moment_arm_to_100 = 1e300;
  g.wraps_constant_in_seated_range = true;
  for (int h = 0; h <= 100; ++h) {
    w.evaluate(hip.pose(q0, h, knee_deg));
    for (int i = 0; i < 5; ++i) {
      const int m = muscles[i];
      const double L = w.ws.geometry.length[m], r = -w.moment_arm(m, hip.femur_r);  // extension positive
      if (h > 0)
        g.worst_length_mismatch =
            std::max(g.worst_length_mismatch, std::abs(L - prev_length[i] - 0.5 * (r + prev_arm[i]) * kDeg));
      prev_length[i] = L;
      prev_arm[i] = r;
      if (i < 3) {
        g.min_moment_arm_to_100 = std::min(g.min_moment_arm_to_100, r);
        if (h % 5 == 0) g.moment_arm[i].push_back(r);
      }
      if (h >= settings.hip_check_from_deg && h <= settings.hip_check_to_deg) {
        const auto& active = w.ws.geometry.paths[m].wrap_active;
        if (seated_wraps[i].empty()) seated_wraps[i] = active;
        g.wraps_constant_in_seated_range = g.wraps_constant_in_seated_range && active == seated_wraps[i];
      }
    }
    if (h % 5 == 0) g.hip_deg.push_back(h);
  }
  return g;
}

GluteusMaximusPaths check_gluteus_maximus(const Context& c, Workspace& w, VerificationFindings& out) {
  const double knee_deg = c.seated_knee_deg;
  const VerificationSettings& settings = c.settings;
  static const char* kNames[] = {"G1_r", "G2_r", "G3_r", "IL_r", "PM_r"};
  int muscles[5];
  for (int i = 0; i < 5; ++i) muscles[i] = w.muscle(kNames[i]);
  GluteusMaximusPaths g = sweep_hip_paths(c, w, muscles);
  LinePlot p{"Gluteus maximus hip extension moment arms (right side, knee " + fmt(knee_deg, 0) + " deg)",
             "hip flexion (deg)",
             "extension moment arm (cm)",
             {},
             {},
             0.0,
             100.0,
             0.0,
             {},
             false};
  std::string text;
  bool within = true;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> model_cm, raj_cm;
    for (std::size_t k = 0; k < g.hip_deg.size(); ++k) {
      model_cm.push_back(100.0 * g.moment_arm[i][k]);
      raj_cm.push_back(0.1 * kRajagopalGluteusMomentArmMm[i][k]);
      if (g.hip_deg[k] >= settings.hip_check_from_deg - 1 && g.hip_deg[k] <= settings.hip_check_to_deg)
        g.worst_difference[i] =
            std::max(g.worst_difference[i], std::abs(g.moment_arm[i][k] - 1e-3 * kRajagopalGluteusMomentArmMm[i][k]));
    }
    within = within && g.worst_difference[i] <= 0.01;
    p.series.push_back({std::string("G") + char('1' + i) + ", this model", g.hip_deg, model_cm});
    p.series.push_back({std::string("glmax") + char('1' + i) + ", Rajagopal 2016", g.hip_deg, raj_cm, PlotStyle::Dashed});
    p.series.back().color = p.series[p.series.size() - 2].color = i;
    text += std::string(i ? "; " : "") + "G" + char('1' + i) + " off by at most " + fmt(100 * g.worst_difference[i], 2) + " cm";
  }
  // The Fmax-weighted moment arm of the whole muscle at the seated 65 deg (each model its own Fmax).
  double ours = 0, ours_w = 0, raj = 0, raj_w = 0;
  for (int i = 0; i < 3; ++i) {
    const double f = w.model.muscles[muscles[i]].max_isometric_force;
    ours += f * g.moment_arm[i][13];
    ours_w += f;
    raj += kRajagopalGluteusMaxForce[i] * 1e-3 * kRajagopalGluteusMomentArmMm[i][13];
    raj_w += kRajagopalGluteusMaxForce[i];
  }
  text += "; Fmax-weighted at 65 deg " + fmt(100 * ours / ours_w, 2) + " cm (Rajagopal " + fmt(100 * raj / raj_w, 2) + ")";
  out.figures.push_back({"gluteus_maximus_moment_arms", p});
  out.checks.push_back(
      {"gluteus maximus hip extension moment arms (G1-G3), hip flexion 55-85 deg",
       "Rajagopal et al. 2016's wrapped glmax1-3 (computed on the public model; Nemeth & Ohlsen 1985 not reachable here)", text,
       "each part within 1 cm at every 5 deg", within});
  out.checks.push_back({"gluteus maximus and iliopsoas paths over 0-100 deg hip flexion",
                        "the reference study: wraps keep usable paths in sitting",
                        "wraps " + std::string(g.wraps_constant_in_seated_range ? "do not switch" : "switch") +
                            " at 56-85 deg; length jump at most " + fmt(1000 * g.worst_length_mismatch, 2) +
                            " mm per deg; smallest G1-G3 moment arm " + fmt(100 * g.min_moment_arm_to_100, 1) + " cm",
                        "no switch 56-85 deg, no jump (< 0.1 mm per deg beyond the moment arm), G1-G3 extensors to 100 deg",
                        g.wraps_constant_in_seated_range && g.worst_length_mismatch < 1e-4 && g.min_moment_arm_to_100 > 0});
  return g;
}

// Where on its force-length curve the iliopsoas works in
// sitting, against Rajagopal et al. 2016's iliacus and psoas (architecture from Ward et al. 2009's
// cadavers). Asserted for the two together, each weighted by its model's own Fmax: the hip flexion
// strength fit moves both tendons by one shift, and the two models split the fibres differently
// (Lambrecht et al. 2009's Table 1: IL 10.0, PM 13.7 cm optimal; Rajagopal 10.7, 11.7 cm).
// Rajagopal's iliacus (part 0), psoas (1) or the two Fmax-weighted (2) at table step k.
double rajagopal_iliopsoas(int part, int k) {
  const double a = kRajagopalIliopsoasFiberLength[0][k], b = kRajagopalIliopsoasFiberLength[1][k];
  const double* f = kRajagopalIliopsoasMaxForce;
  return part == 0 ? a : part == 1 ? b : (f[0] * a + f[1] * b) / (f[0] + f[1]);
}

IliopsoasOperatingLength check_iliopsoas_operating_length(const Context& c, Workspace& w, VerificationFindings& out) {
  const HipCoordinates& hip = c.hip;
  const double knee_deg = c.seated_knee_deg;
  const VerificationSettings& settings = c.settings;
  const std::vector<double>& q0 = c.q0;
  IliopsoasOperatingLength g;
  const int muscles[2] = {w.muscle("IL_r"), w.muscle("PM_r")};
  const double fmax[2] = {w.model.muscles[muscles[0]].max_isometric_force, w.model.muscles[muscles[1]].max_isometric_force};
  g.shortest_seated = 1e300;
  g.longest_seated = -1e300;
  for (int k = 0; k < kRajagopalGluteusSteps; ++k) {
    const double h = 5.0 * k;
    w.evaluate(hip.pose(q0, h, knee_deg));
    double part[2];
    for (int i = 0; i < 2; ++i)
      part[i] = musculotendon_state(w.model.muscles[muscles[i]], w.ws.geometry.length[muscles[i]]).normalized_fiber_length;
    const double model[3] = {part[0], part[1], (fmax[0] * part[0] + fmax[1] * part[1]) / (fmax[0] + fmax[1])};
    const double published[3] = {rajagopal_iliopsoas(0, k), rajagopal_iliopsoas(1, k), rajagopal_iliopsoas(2, k)};
    g.hip_deg.push_back(h);
    for (int i = 0; i < 3; ++i) g.fiber_length[i].push_back(model[i]);
    if (h < settings.hip_check_from_deg - 1 || h > settings.hip_check_to_deg) continue;
    for (int i = 0; i < 3; ++i)
      if (std::abs(model[i] - published[i]) > std::abs(g.worst_difference[i])) g.worst_difference[i] = model[i] - published[i];
    g.shortest_seated = std::min({g.shortest_seated, part[0], part[1]});
    g.longest_seated = std::max({g.longest_seated, part[0], part[1]});
  }
  LinePlot p{"Iliopsoas operating length (IL+PM: Fmax-weighted; right side, knee " + fmt(knee_deg, 0) + " deg)",
             "hip flexion (deg)",
             "normalized fibre length (of optimal)",
             {},
             {},
             0.0,
             100.0,
             0.4,
             1.3,
             false};
  static const char* kLabels[3] = {"IL", "PM", "IL+PM"};
  static const char* kRajLabels[3] = {"iliacus", "psoas", "iliacus+psoas"};
  for (int i = 0; i < 3; ++i) {
    std::vector<double> raj;
    raj.reserve(kRajagopalGluteusSteps);
    for (int k = 0; k < kRajagopalGluteusSteps; ++k) raj.push_back(rajagopal_iliopsoas(i, k));
    p.series.push_back({std::string(kLabels[i]) + ", this model", g.hip_deg, g.fiber_length[i]});
    p.series.push_back({std::string(kRajLabels[i]) + ", Rajagopal 2016", g.hip_deg, raj, PlotStyle::Dashed});
    p.series.back().color = p.series[p.series.size() - 2].color = i;
  }
  out.figures.push_back({"iliopsoas_fiber_length", p});
  const bool together = std::abs(g.worst_difference[2]) <= 0.05;
  const bool ascending = g.shortest_seated >= 0.5 && g.longest_seated <= 1.05;
  out.checks.push_back(
      {"iliopsoas operating length, hip flexion 55-85 deg",
       "Rajagopal et al. 2016's iliacus and psoas (computed on the public model; fibres from Ward et al. 2009)",
       "IL+PM off by at most " + fmt(g.worst_difference[2], 3) + " of optimal (IL " + fmt(g.worst_difference[0], 2) + ", PM " +
           fmt(g.worst_difference[1], 2) + " on their own); IL and PM at " + fmt(g.shortest_seated, 2) + "-" +
           fmt(g.longest_seated, 2) + " of optimal",
       c.magnitude_criterion(
           "IL+PM (Fmax-weighted) within 0.05 of optimal at every 5 deg; IL and PM each on the ascending limb (0.5-1.05)"),
       together && ascending, !c.literature_strength()});
  return g;
}

// Both hips' maximum moment in one direction at 1 deg steps over [from, to], split into the part
// of `scaled` segments and the rest (N m).
void hip_moment_parts(Workspace& w, const HipCoordinates& hip, double knee_deg, HipMoment which, double from, double to,
                      const std::vector<std::string>& scaled, std::vector<double>& part, std::vector<double>& rest) {
  const std::vector<double> q0 = w.model.default_coordinates();
  std::vector<char> in(w.model.muscles.size(), 0);
  for (std::size_t m = 0; m < w.model.muscles.size(); ++m) in[m] = of_any_segment(w.model.muscles[m].name, scaled);
  part.clear();
  rest.clear();
  for (double h = from; h <= to + 1e-9; h += 1.0) {
    w.evaluate(hip.pose(q0, h, knee_deg));
    double a = 0, b = 0;
    for (std::size_t m = 0; m < w.model.muscles.size(); ++m)
      for (int c : {hip.femur_r, hip.femur_l}) {
        const double r = (which == HipMoment::Extension ? -1.0 : 1.0) * w.moment_arm(static_cast<int>(m), c);
        if (r > 0) (in[m] ? a : b) += r * w.max_force(static_cast<int>(m));
      }
    part.push_back(a);
    rest.push_back(b);
  }
}

HipStrengthFit fit_hip_group(const Model& model, const HipCoordinates& hip, double knee_deg, HipMoment which,
                             std::vector<std::string> tendon_segments, std::vector<std::string> force_segments,
                             const VerificationSettings& settings) {
  HipStrengthFit fit;
  fit.tendon_segments = std::move(tendon_segments);
  fit.force_segments = std::move(force_segments);
  const double from = settings.hip_check_from_deg, to = settings.hip_check_to_deg;
  std::vector<double> mean, sd;
  for (double h = from; h <= to + 1e-9; h += 1.0) {
    mean.push_back(2.0 * anderson2007_hip_moment(which, h * kDeg, model.total_mass(), settings.subject_height_m));
    sd.push_back(2.0 * anderson2007_hip_moment(which, h * kDeg, model.total_mass(), settings.subject_height_m, 1.0) -
                 mean.back());
  }
  double best = 1e300;
  for (int step = -24; step <= 24; ++step) {
    const double change = 0.0025 * step;
    Model changed = model;
    for (Muscle& m : changed.muscles)
      if (of_any_segment(m.name, fit.tendon_segments)) m.tendon_slack_length += change;
    Workspace on(changed);
    std::vector<double> part, rest;
    hip_moment_parts(on, hip, knee_deg, which, from, to, fit.force_segments, part, rest);
    double num = 0, den = 0;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      num += part[i] * (mean[i] - rest[i]) / (sd[i] * sd[i]);
      den += part[i] * part[i] / (sd[i] * sd[i]);
    }
    const double k = den > 0 ? num / den : 1.0;
    // Misfit in published SDs with the group's force scaled by `scale`: rms and worst.
    auto misfit = [&](double scale) {
      double sum = 0, worst = 0;
      for (std::size_t i = 0; i < mean.size(); ++i) {
        const double z = (scale * part[i] + rest[i] - mean[i]) / sd[i];
        sum += z * z;
        worst = std::max(worst, std::abs(z));
      }
      return std::pair{std::sqrt(sum / static_cast<double>(mean.size())), worst};
    };
    const auto [rms, worst] = misfit(k);
    if (step == 0) fit.rms_sd_unchanged = misfit(1.0).first;
    if (rms < best - 1e-12) {
      best = rms;
      fit.tendon_change_m = change;
      fit.force_scale = k;
      fit.rms_sd = rms;
      fit.worst_sd = worst;
    }
  }
  return fit;
}

std::string segment_list(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The reference study's tuning step, recomputed on the model (reported): where the hip groups' tendon
// slack lengths and specific tensions fit Anderson et al. 2007 best over the seated range.
// Extensors first, then flexors.
std::pair<HipStrengthFit, HipStrengthFit> report_hip_strength_fits(const Context& c, VerificationFindings& out) {
  const VerificationSettings& settings = c.settings;
  std::pair<HipStrengthFit, HipStrengthFit> fits = {
      fit_hip_group(c.model, c.hip, c.seated_knee_deg, HipMoment::Extension, {"G1", "G2", "G3"},
                    {"G1", "G2", "G3", "AM", "SM", "ST", "BF"}, settings),
      fit_hip_group(c.model, c.hip, c.seated_knee_deg, HipMoment::Flexion, {"IL", "PM"}, {"IL", "PM"}, settings)};
  for (const HipStrengthFit* f : {&fits.first, &fits.second}) {
    const bool ext = f == &fits.first;
    out.checks.push_back(
        {std::string("hip ") + (ext ? "extensors" : "flexors") + ": best fit of tendon slack length and specific tension",
         "Anderson et al. 2007 mean, hip flexion " + fmt(settings.hip_check_from_deg, 0) + "-" +
             fmt(settings.hip_check_to_deg, 0) + " deg, weighted by 1/SD^2",
         "tendon slack length of " + segment_list(f->tendon_segments) + " " + fmt(100 * f->tendon_change_m, 2) +
             " cm, specific tension of " + segment_list(f->force_segments) + " x" + fmt(f->force_scale, 3) + " (misfit " +
             fmt(f->rms_sd, 2) + " SD rms, worst " + fmt(f->worst_sd, 2) + " SD; as is " + fmt(f->rms_sd_unchanged, 2) +
             " SD rms)",
         "reported: a tuned model sits at 0 cm, x1", true, true});
  }
  return fits;
}

// Maximum moment about a coordinate in one direction (+1 flexing / -1 extending), split into the
// part of `segments` (both sides) and the rest, at the pose already evaluated.
std::pair<double, double> moment_parts(const Workspace& w, int coordinate, int direction,
                                       const std::vector<std::string>& segments) {
  double a = 0, b = 0;
  for (std::size_t m = 0; m < w.model.muscles.size(); ++m) {
    const double r = direction * w.moment_arm(static_cast<int>(m), coordinate);
    if (r <= 0) continue;
    (of_any_segment(w.model.muscles[m].name, segments) ? a : b) += r * w.max_force(static_cast<int>(m));
  }
  return {a, b};
}

// `config`: trunk angles from the spine's neutral (Chaffin's protocol); `seated`: the seated posture.
// `chaffin`: the lumbar extension strengths compared (check_strength_magnitudes).
TrunkStrengthFit report_trunk_strength_fit(const Context& c, Workspace& w, const StrengthComparison& chaffin,
                                           VerificationFindings& out) {
  const SeatedConfiguration& config = c.config;
  const SeatedConfiguration& seated = c.setup.configuration;
  TrunkStrengthFit fit;
  const int l5 = w.coordinate("L5_S1_flexion");
  double num = 0, den = 0;
  for (std::size_t i = 0; i < chaffin.angle_deg.size(); ++i) {
    std::vector<double> q;
    apply_posture(w.model, config, chaffin.angle_deg[i] * kDeg, 0.0, q);
    w.evaluate(q);
    const auto [e, rest] = moment_parts(w, l5, -1, fit.extensor_segments);
    const double t = chaffin.published[i];
    num += e * (t - rest) / (t * t);
    den += e * e / (t * t);
  }
  fit.extensor_scale = num / den;
  std::vector<double> q;
  apply_posture(w.model, seated, 0.0, 0.0, q);
  w.evaluate(q);
  const auto [e, e_rest] = moment_parts(w, l5, -1, fit.extensor_segments);
  const auto [f, f_rest] = moment_parts(w, l5, +1, fit.flexor_segments);
  fit.flexor_scale = ((fit.extensor_scale * e + e_rest) / 2.1 - f_rest) / f;
  out.checks.push_back({"trunk: best fit of specific tensions about L5-S1",
                        "Chaffin et al. 1999 extension at 20/40/60 deg; Kocjan & Sarabon 2014 ratio 2.1 at neutral",
                        "specific tension of " + segment_list(fit.extensor_segments) + " x" + fmt(fit.extensor_scale, 3) +
                            ", of " + segment_list(fit.flexor_segments) + " x" + fmt(fit.flexor_scale, 3),
                        "reported: a tuned model sits at x1", true, true});
  return fit;
}

// Segment mass fractions of an average adult male, de Leva 1996 (J Biomech 29:1223, adjusting
// Zatsiorsky-Seluyanov; males), % of body mass, and the bodies of this model they correspond to.
struct MassFraction {
  const char* segment;
  double percent;
  std::vector<const char*> bodies;
};
const MassFraction kDeLeva1996Male[] = {
    {"head and neck", 6.94, {"head_neck"}},
    {"trunk (pelvis to C7)", 43.46, {"pelvis", "lumbar5", "lumbar4", "lumbar3", "lumbar2", "lumbar1", "thorax"}},
    {"arm (upper arm, forearm, hand), each", 4.94, {"arm_r"}},
    {"thigh, each", 14.16, {"femur_r"}},
    {"shank, each", 4.33, {"tibia_r", "patella_r"}},
    {"foot, each", 1.37, {}},
};

// What gravity asks of the muscles at the nominal posture, and whether the
// segments, their mass centres and the seated pelvis agree with published anthropometry. Reported,
// except the seated pelvic tilt, which published radiographs contradict or not.
NominalGravity check_nominal_gravity(const Context& c, Workspace& w, VerificationFindings& out) {
  const Model& model = c.model;
  const SeatedSetup& setup = c.setup;
  NominalGravity g;
  std::vector<double> q;
  apply_posture(model, setup.configuration, 0.0, 0.0, q);
  w.evaluate(q);
  const auto& X = w.ws.kin.body_in_ground;
  // Gravity's frame: "down" is the seat's gravity at nominal (a tilted seat rotates it).
  const Vec3 up = -nominal_seat_gravity(model, setup).normalized();
  const Vec3 forward = up.cross(Vec3::UnitZ()).normalized();  // anterior, in the sagittal plane
  auto in_gravity_frame = [&](const Vec3& v) { return Vec3(v.dot(forward), v.dot(up), v.z()); };
  const Joint& l5 = model.joints[model.find_joint("L5_S1")];
  const Vec3 l5s1 = X[l5.parent_body].apply(l5.parent_offset.p);
  const Joint& hip = model.joints[model.find_joint("seat_femur_r")];
  const Joint& hip_l = model.joints[model.find_joint("seat_femur_l")];
  const Vec3 hip_axis = 0.5 * (X[hip.parent_body].apply(hip.parent_offset.p) + X[hip_l.parent_body].apply(hip_l.parent_offset.p));
  double total = 0, hat = 0, above = 0;
  Vec3 hat_sum = Vec3::Zero(), above_sum = Vec3::Zero();
  std::string fractions;
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    total += body.mass;
    const bool leg = body.name.rfind("femur", 0) == 0 || body.name.rfind("tibia", 0) == 0 || body.name.rfind("patella", 0) == 0;
    const Vec3 c = X[b].apply(body.mass_center);
    if (!leg) {
      hat += body.mass;
      hat_sum += body.mass * c;
      if (body.name != "pelvis") {
        above += body.mass;
        above_sum += body.mass * c;
      }
    }
  }
  for (const MassFraction& f : kDeLeva1996Male) {
    double m = 0;
    for (const char* b : f.bodies) m += model.bodies[model.find_body(b)].mass;
    fractions +=
        std::string(fractions.empty() ? "" : "; ") + f.segment + " " + fmt(100 * m / total) + " (" + fmt(f.percent, 2) + ")";
  }
  g.hat_mass_fraction = hat / total;
  g.above_l5s1_mass = above;
  g.hat_com_from_hip = in_gravity_frame(hat_sum / hat - hip_axis);
  g.above_l5s1_com_from_l5s1 = in_gravity_frame(above_sum / above - l5s1);
  g.l5s1_from_hip = in_gravity_frame(l5s1 - hip_axis);
  g.pelvic_tilt_deg = std::atan2(-g.l5s1_from_hip.x(), g.l5s1_from_hip.y()) / kDeg;
  SeatedWorkspace sw(model);
  PostureSolution sol;
  evaluate_seated_posture(model, setup, 0.0, 0.0, sw, sol);
  g.hip_moment = sol.gravity_moment[equilibrium_dof_index(model, setup, PassiveModel::Hip)];
  g.l5s1_moment = sol.gravity_moment[equilibrium_dof_index(model, setup, PassiveModel::LumbosacralFlexion)];
  out.checks.push_back({"segment masses, % of body mass (" + fmt(total, 1) + " kg; the model has no feet)",
                        "de Leva 1996, adult males; HAT (head, arms, trunk) 67.8 % (Dempster via Winter 2009)",
                        fractions + "; HAT " + fmt(100 * g.hat_mass_fraction) + " %; above L5-S1 " + fmt(above, 1) + " kg",
                        "reported (gravity moments depend on HAT; it agrees with Dempster's)", true, true});
  out.checks.push_back(
      {"mass centres and gravity at the nominal posture", "no published seated values found here",
       "HAT mass centre " + fmt(100 * g.hat_com_from_hip.x(), 1) + " cm ahead of and " + fmt(100 * g.hat_com_from_hip.y(), 1) +
           " cm above the hip axis; mass above L5-S1 " + fmt(100 * g.above_l5s1_com_from_l5s1.x(), 1) + " cm ahead of and " +
           fmt(100 * g.above_l5s1_com_from_l5s1.y(), 1) + " cm above L5-S1; gravity's moment " + fmt(g.hip_moment, 1) +
           " N m about the hips, " + fmt(g.l5s1_moment, 1) + " N m about L5-S1 (flexing +)",
       "reported", true, true});
  out.checks.push_back({"hip axis relative to L5-S1 at the nominal posture",
                        "pelvic tilt standing 6.4 (J Orthop Sci 2012;17:682, n 50), 12.1 +- 6.3 (Orthop Traumatol Surg Res "
                        "2018;104:565), 15.7 deg (Moon et al., Clin Orthop Surg 2018;10:322)",
                        "L5-S1 " + fmt(100 * g.l5s1_from_hip.y(), 1) + " cm above and " + fmt(-100 * g.l5s1_from_hip.x(), 1) +
                            " cm behind the hip axis (" + fmt(100 * g.l5s1_from_hip.norm(), 1) + " cm)",
                        "reported", true, true});
  out.checks.push_back({"pelvic tilt of the nominal seated posture",
                        "sitting: 24.7 (J Orthop Sci 2012;17:682, n 50: +18.3 deg from standing), 28.2 (Moon et al. 2018, "
                        "chair), 37.7 +- 10.4 deg (Orthop Traumatol Surg Res 2018)",
                        fmt(g.pelvic_tilt_deg, 1) + " deg (the study's seated_pelvic_tilt_deg " +
                            fmt(setup.configuration.pelvic_tilt / kDeg, 1) + " deg from the model's standing pelvis)",
                        "reported: the reference study does not publish it; the study file's value is calibrated against "
                        "its headline results (trunkfes calibrate)",
                        g.pelvic_tilt_deg >= 24.7 && g.pelvic_tilt_deg <= 37.7, true});
  return g;
}

// Both hips against Anderson et al. 2007 (into s.hip_extension, s.hip_flexion).
void check_hip_strength_magnitudes(const Context& ctx, Workspace& w, StrengthMagnitudes& s, VerificationFindings& out) {
  const Model& model = ctx.model;
  const HipCoordinates& hip = ctx.hip;
  const VerificationSettings& settings = ctx.settings;
  const std::vector<double>& q0 = ctx.q0;
  const double seated_knee = ctx.seated_knee_deg;
  const double mass = model.total_mass(), height = settings.subject_height_m;
  // Both hips at the seated knee angle (Anderson's protocol knee angle is not known here).
  StrengthComparison& ext = s.hip_extension;
  StrengthComparison& flx = s.hip_flexion;
  for (double h : range(0.0, 100.0, 1.0)) {
    w.evaluate(hip.pose(q0, h, seated_knee));
    for (StrengthComparison* c : {&ext, &flx}) {
      const HipMoment which = c == &ext ? HipMoment::Extension : HipMoment::Flexion;
      const int direction = which == HipMoment::Extension ? -1 : +1;
      c->angle_deg.push_back(h);
      c->model.push_back(w.max_moment(hip.femur_r, direction) + w.max_moment(hip.femur_l, direction));
      const double mean = 2.0 * anderson2007_hip_moment(which, h * kDeg, mass, height);
      c->published.push_back(mean);
      c->published_sd.push_back(2.0 * anderson2007_hip_moment(which, h * kDeg, mass, height, 1.0) - mean);
    }
  }
  const std::vector<double> shown = {56, 64, 81, 85};
  const std::string source = "Anderson et al. 2007, young men, " + fmt(mass, 1) + " kg x " + fmt(height, 2) + " m";
  for (StrengthComparison* c : {&ext, &flx}) {
    compare_strength(*c, settings.hip_check_from_deg, settings.hip_check_to_deg, 0.0);
    const bool extension = c == &ext;
    out.checks.push_back({std::string("maximum hip ") + (extension ? "extension" : "flexion") + " moment, both hips, knee " +
                              fmt(seated_knee, 0) + " deg, hip flexion 56/64/81/85 deg",
                          source + " (mean +- 1 SD)", strength_text(*c, shown),
                          ctx.magnitude_criterion("within 1 SD at every hip angle " + fmt(settings.hip_check_from_deg, 0) + "-" +
                                                  fmt(settings.hip_check_to_deg, 0) + " deg"),
                          c->within_spread, !ctx.literature_strength()});
  }
  // Waters et al. (1974) measured hip extension moments at 90 deg of hip flexion that the reference
  // model could not reach (Lambrecht et al. 2009). Waters' own values are not available here;
  // Anderson 2007's young men at 90 deg stand in for a measured moment there.
  const auto at90 = std::find(ext.angle_deg.begin(), ext.angle_deg.end(), 90.0) - ext.angle_deg.begin();
  const double model90 = ext.model[static_cast<std::size_t>(at90)], published90 = ext.published[static_cast<std::size_t>(at90)];
  out.checks.push_back({"maximum hip extension moment at 90 deg hip flexion, both hips, knee " + fmt(seated_knee, 0) + " deg",
                        "beyond the reference model (Waters et al. 1974, as the reference study reports); measured: " +
                            fmt(published90, 0) + " N m (" + source + ", standing in for Waters' values)",
                        fmt(model90, 0) + " N m",
                        ctx.literature_strength() ? "reported for the literature strengths (fitted to that measurement)"
                                                  : "below the measured moment, as in the reference model",
                        model90 < published90, ctx.literature_strength()});
  LinePlot p{"Maximum hip moments, both hips, knee " + fmt(seated_knee, 0) + " deg (non-disabled)",
             "hip flexion (deg)",
             "moment (N m)",
             {},
             {},
             0.0,
             100.0,
             0.0,
             {},
             false};
  for (StrengthComparison* c : {&ext, &flx}) {
    const std::string what = c == &ext ? "extension" : "flexion";
    const int color = c == &ext ? 0 : 1;
    std::vector<double> lo, hi;
    for (std::size_t i = 0; i < c->published.size(); ++i) {
      lo.push_back(c->published[i] - c->published_sd[i]);
      hi.push_back(c->published[i] + c->published_sd[i]);
    }
    p.series.push_back({what + ", this model", c->angle_deg, c->model});
    p.series.push_back({what + ", Anderson 2007 +- 1 SD", c->angle_deg, c->published, PlotStyle::Dashed});
    p.series.push_back({"", c->angle_deg, lo, PlotStyle::Dashed});
    p.series.push_back({"", c->angle_deg, hi, PlotStyle::Dashed});
    for (std::size_t k = p.series.size() - 4; k < p.series.size(); ++k) p.series[k].color = color;
  }
  out.figures.push_back({"hip_strength_magnitude", p});
}

// About L5-S1: against Chaffin et al. 1999, and at neutral sitting (into s.lumbar_extension and
// the neutral moments).
void check_lumbar_strength_magnitudes(const Context& ctx, Workspace& w, StrengthMagnitudes& s, VerificationFindings& out) {
  const Model& model = ctx.model;
  const SeatedConfiguration& config = ctx.config;
  const SeatedConfiguration& seated = ctx.setup.configuration;
  // Lumbar extension about L5-S1 at 20, 40, 60 deg trunk flexion: Chaffin et al. 1999 Table 4.5,
  // men, 288, 232, 171 N m (as tabulated by J Electromyogr Kinesiol 2012;22:814, Table 2). No spread
  // is given there; the tolerance is 30 %, the between-subject SD of sitting trunk extension
  // strength relative to its mean in Kocjan & Sarabon 2014 (910.5 +- 271.5 N).
  const int l5 = w.coordinate("L5_S1_flexion");
  StrengthComparison& lum = s.lumbar_extension;
  lum.angle_deg = {20.0, 40.0, 60.0};
  lum.published = {288.0, 232.0, 171.0};
  for (double t : lum.angle_deg) {
    std::vector<double> q;
    apply_posture(model, config, t * kDeg, 0.0, q);
    w.evaluate(q);
    lum.model.push_back(w.max_moment(l5, -1));
  }
  compare_strength(lum, 20.0, 60.0, 0.30);
  for (VerificationFigure& f : out.figures)
    if (f.name == "lumbar_strength") {  // Chaffin's points, +-30 %, on the Keller & Roy curves' figure
      PlotSeries pts("Chaffin 1999 +- 30 %", lum.angle_deg, lum.published, PlotStyle::MarkersWithErrorBars);
      for (double v : lum.published) pts.y_error.push_back(0.3 * v);
      pts.color = 0;
      f.plot.series.push_back(pts);
      f.plot.x_max = 65.0;
    }
  out.checks.push_back({"maximum lumbar extension moment about L5-S1, trunk flexion 20/40/60 deg",
                        "288 / 232 / 171 N m (Chaffin et al. 1999, men)", strength_text(lum, lum.angle_deg),
                        ctx.magnitude_criterion("within 30 % at each angle"), lum.within_spread, !ctx.literature_strength()});
  // At neutral sitting: the extension/flexion ratio (Kocjan & Sarabon 2014, sitting, 2.1 +- 0.4),
  // and the lateral bend and axial twist strengths (one direction).
  std::vector<double> q;
  apply_posture(model, seated, 0.0, 0.0, q);
  w.evaluate(q);
  s.neutral_extension_moment = w.max_moment(l5, -1);
  s.neutral_flexion_moment = w.max_moment(l5, +1);
  s.neutral_ratio = s.neutral_extension_moment / s.neutral_flexion_moment;
  s.neutral_lateral_bend_moment = w.max_moment(w.coordinate("L5_S1_lateral_bending"), +1);
  s.neutral_axial_twist_moment = w.max_moment(w.coordinate("L5_S1_axial_rotation"), +1);
  out.checks.push_back(
      {"lumbar extension/flexion strength ratio at neutral sitting", "2.1 +- 0.4 (Kocjan & Sarabon 2014, sitting)",
       "x" + fmt(s.neutral_ratio, 2) + " (" + fmt(s.neutral_extension_moment, 0) + " / " + fmt(s.neutral_flexion_moment, 0) +
           " N m)",
       ctx.magnitude_criterion("within 1 SD: 1.7-2.5"), std::abs(s.neutral_ratio - 2.1) <= 0.4, !ctx.literature_strength()});
  out.checks.push_back({"lumbar lateral bend and axial twist strength about L5-S1 at neutral sitting",
                        "no published moment in sitting found here (Kocjan & Sarabon 2014 report forces only)",
                        "lateral bend " + fmt(s.neutral_lateral_bend_moment, 0) + " N m, axial twist " +
                            fmt(s.neutral_axial_twist_moment, 0) + " N m (one direction)",
                        "reported, not asserted", true, true});
}

// Magnitudes against current data: maximum hip and lumbar moments, non-disabled.
StrengthMagnitudes check_strength_magnitudes(const Context& ctx, Workspace& w, VerificationFindings& out) {
  StrengthMagnitudes s;
  check_hip_strength_magnitudes(ctx, w, s, out);
  check_lumbar_strength_magnitudes(ctx, w, s, out);
  return s;
}

// Arnold et al. 2000, Nemeth & Ohlsen 1985: the hip extensors' and iliopsoas' moment arms against
// hip flexion (the femur swept with the pelvis at zero pitch: hip flexion = femur angle).
HipMomentArms check_hip_moment_arms(const Context& c, Workspace& w, VerificationFindings& out) {
  HipMomentArms h;
  const auto hip = range(0.0, 120.0, 2.0);
  LinePlot ext{"Hip extensor moment arms (right side, knee at the seated 64 deg)",
               "hip flexion (deg)",
               "extension moment arm (cm)",
               {},
               {},
               0.0,
               120.0,
               {},
               {},
               true};
  ext.bands.push_back({"ST max 7.1 +- 0.2 cm (Arnold)", 6.9, 7.3, 8});
  ext.bands.push_back({"SM max 5.7 +- 0.6 cm (Arnold)", 5.1, 6.3, 10});
  LinePlot ilio{"Iliopsoas hip flexion moment arms (right side)",
                "hip flexion (deg)",
                "flexion moment arm (cm)",
                {},
                {},
                0.0,
                120.0,
                {},
                {},
                false};
  std::vector<std::pair<std::string, std::vector<double>>> curves;
  for (const char* n : {"G1", "G2", "G3", "AM", "SM", "ST", "BF", "IL", "PM"}) curves.push_back({n, {}});
  for (double angle : hip) {
    w.evaluate(c.hip.pose(c.q0, angle, 64.0));
    for (auto& [n, v] : curves) v.push_back(-w.moment_arm(w.muscle(n + std::string("_r")), c.hip.femur_r));
  }
  h.iliopsoas_min = 1e9;
  h.iliopsoas_max = -1e9;
  for (auto& [n, v] : curves) {
    const bool flexor = n == "IL" || n == "PM";
    std::vector<double> cm;
    for (double r : v) cm.push_back((flexor ? -r : r) * 100.0);
    const double peak = *std::max_element(v.begin(), v.end());
    if (n == "SM") h.semimembranosus_max = peak;
    if (n == "ST") h.semitendinosus_max = peak;
    if (n == "SM" || n == "ST" || n == "BF") h.hamstring_max = std::max(h.hamstring_max, peak);
    if (flexor) {
      for (std::size_t i = 0; i < hip.size(); ++i)
        if (hip[i] <= 90.0) {
          h.iliopsoas_min = std::min(h.iliopsoas_min, -v[i]);
          h.iliopsoas_max = std::max(h.iliopsoas_max, -v[i]);
        }
      ilio.series.push_back({n, hip, cm});
    } else {
      ext.series.push_back({n, hip, cm});
    }
  }
  out.figures.push_back({"hip_extensor_moment_arms", ext});
  out.figures.push_back({"iliopsoas_moment_arms", ilio});
  out.checks.push_back({"semimembranosus maximum hip extension moment arm", "5.7 +- 0.6 cm (Arnold et al. 2000)",
                        fmt(h.semimembranosus_max * 100) + " cm", "within 2 SD: 4.5-6.9 cm",
                        std::abs(h.semimembranosus_max - 0.057) <= 0.012});
  out.checks.push_back({"semitendinosus maximum hip extension moment arm", "7.1 +- 0.2 cm (Arnold et al. 2000)",
                        fmt(h.semitendinosus_max * 100) + " cm", "within 2 SD: 6.7-7.5 cm",
                        std::abs(h.semitendinosus_max - 0.071) <= 0.004});
  out.checks.push_back({"hamstring hip extension moment arms", "up to about 8 cm (Nemeth & Ohlsen 1985)",
                        "max " + fmt(h.hamstring_max * 100) + " cm", "largest 6-9 cm",
                        h.hamstring_max >= 0.06 && h.hamstring_max <= 0.09});
  out.checks.push_back({"iliopsoas hip flexion moment arms, 0-90 deg", "flexor over the range (Arnold et al. 2000)",
                        fmt(h.iliopsoas_min * 100) + " to " + fmt(h.iliopsoas_max * 100) + " cm", "positive, below 5 cm",
                        h.iliopsoas_min > 0.0 && h.iliopsoas_max < 0.05});
  return h;
}

// The erector spinae's extension moment arm per lumbar level against trunk flexion
// (the reference study's shape), and its magnitudes at neutral.
ErectorSpinaeMomentArms check_es_moment_arms(const Context& c, Workspace& w, VerificationFindings& out) {
  ErectorSpinaeMomentArms es;
  static const char* kLevels[] = {"L5_S1", "L4_L5", "L3_L4", "L2_L3", "L1_L2", "T12_L1"};
  constexpr int kLevelCount = 6;
  const int muscle = w.muscle("ES_r");
  const auto flex = range(0.0, 45.0, 1.0);
  std::vector<std::vector<double>> r(kLevelCount);
  for (double f : flex) {
    std::vector<double> q;
    apply_posture(c.model, c.config, f * kDeg, 0.0, q);
    w.evaluate(q);
    for (int l = 0; l < kLevelCount; ++l)
      r[l].push_back(-w.moment_arm(muscle, w.coordinate(std::string(kLevels[l]) + "_flexion")));
  }
  LinePlot p{"Erector spinae extension moment arm at each lumbar level (right side)",
             "trunk flexion (deg)",
             "change from neutral (%)",
             {},
             {},
             0.0,
             45.0,
             -20.0,
             10.0,
             true};
  p.bands.push_back({"the reference study: L5-S1 falls 5-15 % by 45 deg", -15.0, -5.0, 10});
  bool others_constant = true;
  std::string l5s1_text, others_text;
  for (int l = 0; l < kLevelCount; ++l) {
    std::vector<double> pct;
    for (double v : r[l]) pct.push_back(100.0 * (v / r[l][0] - 1.0));
    const double change = r[l].back() / r[l][0] - 1.0;
    es.change_at_45.push_back(change);
    es.levels.push_back(kLevels[l]);
    p.series.push_back({std::string(kLevels[l]) + " (" + fmt(r[l][0] * 100) + " cm at neutral)", flex, pct});
    if (l == 0)
      l5s1_text = fmt(change * 100) + " %";
    else {
      others_text += (others_text.empty() ? "" : ", ") + fmt(change * 100) + " %";
      others_constant = others_constant && std::abs(change) <= 0.05;
    }
  }
  out.figures.push_back({"es_moment_arms", p});
  out.checks.push_back({"ES moment arm at L5-S1, neutral to 45 deg trunk flexion", "falls about 10 % (reference study)",
                        l5s1_text, "falls 5-15 %", es.change_at_45[0] <= -0.05 && es.change_at_45[0] >= -0.15});
  out.checks.push_back({"ES moment arm at L4-L5 ... T12-L1, neutral to 45 deg", "about constant (reference study)", others_text,
                        "within +-5 %", others_constant});
  // Magnitudes at neutral: imaging puts the erector spinae mass 5-7 cm behind the lumbosacral
  // joint in men (Nemeth & Ohlsen 1986, about 7 cm at L5-S1, as imaging reviews quote it; 5 cm is the
  // value biomechanical models commonly assume, Gungor 2013); lateral: reported.
  std::vector<double> q;
  apply_posture(c.model, c.config, 0.0, 0.0, q);
  w.evaluate(q);
  std::string ext_text, lat_text;
  for (int l = 0; l < kLevelCount; ++l) {
    es.extension_at_neutral.push_back(-w.moment_arm(muscle, w.coordinate(std::string(kLevels[l]) + "_flexion")));
    es.lateral_at_neutral.push_back(w.moment_arm(muscle, w.coordinate(std::string(kLevels[l]) + "_lateral_bending")));
    ext_text += (l ? ", " : "") + fmt(100 * es.extension_at_neutral[l]);
    lat_text += (l ? ", " : "") + fmt(100 * es.lateral_at_neutral[l]);
  }
  out.checks.push_back({"ES extension moment arm at L5-S1, neutral sitting",
                        "5-7 cm (imaging: Nemeth & Ohlsen 1986 about 7 cm; models commonly 5 cm, Gungor 2013)",
                        fmt(100 * es.extension_at_neutral[0], 2) + " cm (L5-S1 ... T12-L1: " + ext_text + " cm)", "5-7 cm",
                        es.extension_at_neutral[0] >= 0.05 && es.extension_at_neutral[0] <= 0.07});
  out.checks.push_back({"ES lateral bend moment arm per level, neutral sitting",
                        "its source fascicles (Pose2Sim LTpT, IL_R): about 2.2 cm at L5-S1, 2.3-3.0 cm above",
                        "L5-S1 ... T12-L1: " + lat_text + " cm",
                        "reported, not asserted: the single line keeps the sagittal shape (see the model notes)", true, true});
  return es;
}

// Bogduk et al. 1992: the psoas major's moment about L5-S1 in three lumbar postures, standing hip.
std::array<double, 3> check_psoas_l5s1_moments(const Context& c, Workspace& w, VerificationFindings& out) {
  std::array<double, 3> moment{};
  const double published[3] = {13.6, 17.9, 30.5}, reference[3] = {11.3, 16.1, 30.1};
  const double lumbar[3] = {c.settings.psoas_extended_deg, c.settings.psoas_erect_deg, c.settings.psoas_flexed_deg};
  const char* names[3] = {"extended", "erect", "flexed"};
  const int l5 = w.coordinate("L5_S1_flexion");
  for (int k = 0; k < 3; ++k) {
    std::vector<double> q = c.q0;
    q[c.hip.femur_r] = q[c.hip.femur_l] = 0.0;  // standing hip, as in Bogduk's lumbar postures
    q[c.hip.knee_r] = q[c.hip.knee_l] = 0.0;
    apply_couplers(c.model, q);
    set_posture_angle(c.model, c.config.lumbar_pitch, lumbar[k] * kDeg, q);
    w.evaluate(q);
    const int pm = w.muscle("PM_r");
    moment[k] = w.moment_arm(pm, l5) * w.max_force(pm);
    const double rel = moment[k] / published[k] - 1.0;
    out.checks.push_back(
        {std::string("psoas major moment about L5-S1, ") + names[k] + " (" + fmt(lumbar[k], 0) + " deg lumbar flexion, one side)",
         fmt(published[k]) + " N m (Bogduk et al. 1992; reference model " + fmt(reference[k]) + ")", fmt(moment[k]) + " N m",
         "within 25 %", std::abs(rel) <= 0.25});
  }
  LinePlot p{"Psoas major flexion moment about L5-S1 (one side, full activation)",
             "posture (1 extended, 2 erect, 3 flexed)",
             "moment (N m)",
             {},
             {},
             0.5,
             3.5,
             0.0,
             {},
             true};
  p.series.push_back({"Bogduk et al. 1992", {1, 2, 3}, {published[0], published[1], published[2]}, PlotStyle::Markers});
  p.series.push_back({"Lambrecht et al. 2009 model", {1, 2, 3}, {reference[0], reference[1], reference[2]}, PlotStyle::Markers});
  p.series.push_back({"this model", {1, 2, 3}, {moment[0], moment[1], moment[2]}, PlotStyle::Markers});
  out.figures.push_back({"psoas_l5s1_moment", p});
  return moment;
}

// Strength curves against trunk angle -20..50 deg (the posture mapping from the spine's neutral)
// about one coordinate, with the femur and knee at the given angles (deg).
struct StrengthCurves {
  std::vector<double> trunk, flex, ext, ratio;
  TrunkStrengthShape shape;
  // From trunk, flex and ext: the ratio curve, the peak angles, ratio(50)/ratio(-20) and the R^2
  // of a line through the ratio.
  void summarise() {
    ratio.resize(trunk.size());
    for (std::size_t i = 0; i < trunk.size(); ++i) ratio[i] = ext[i] / flex[i];
    shape.flexion_peak_deg = argmax_x(trunk, flex);
    shape.extension_peak_deg = argmax_x(trunk, ext);
    shape.ratio_gain = ratio.back() / ratio.front();
    shape.ratio_r2 = linear_r2(trunk, ratio);
  }
  LinePlot moment_plot(const std::string& title) const {
    LinePlot p{title, "trunk flexion (deg)", "moment (N m)", {}, {}, -20.0, 50.0, 0.0, {}, true};
    p.series.push_back({"extension", trunk, ext});
    p.series.push_back({"flexion", trunk, flex});
    return p;
  }
};

bool meets_all(const TrunkStrengthShape& s) {
  return meets_ratio(s.ratio_gain, s.ratio_r2) && meets_flexion_peak(s.flexion_peak_deg) &&
         meets_extension_peak(s.extension_peak_deg);
}

// `on` is a workspace of this model or of a copy with other muscle parameters (same coordinates).
StrengthCurves strength_curves(const Context& c, Workspace& on, int coordinate, double femur_deg, double knee_deg) {
  StrengthCurves curves;
  curves.trunk = range(-20.0, 50.0, 1.0);
  for (double t : curves.trunk) {
    std::vector<double> q;
    apply_posture(c.model, c.config, t * kDeg, 0.0, q);
    q[c.hip.femur_r] = q[c.hip.femur_l] = femur_deg * kDeg;
    q[c.hip.knee_r] = q[c.hip.knee_l] = knee_deg * kDeg;
    on.evaluate(q);
    curves.flex.push_back(on.max_moment(coordinate, +1));
    curves.ext.push_back(on.max_moment(coordinate, -1));
  }
  curves.summarise();
  return curves;
}

// Keller & Roy 2002: the shapes of the maximum lumbar moments about L5-S1, seated hips.
TrunkStrengthShape check_lumbar_strength_shape(const Context& c, Workspace& w, VerificationFindings& out) {
  const StrengthCurves curves = strength_curves(c, w, w.coordinate("L5_S1_flexion"), c.seated_femur_deg, c.seated_knee_deg);
  const TrunkStrengthShape& s = curves.shape;
  out.figures.push_back({"lumbar_strength", curves.moment_plot("Maximum isometric moments about L5-S1 (non-disabled strength)")});
  LinePlot pr{
      "Extension / flexion strength ratio about L5-S1", "trunk flexion (deg)", "ratio", {}, {}, -20.0, 50.0, 0.0, {}, true};
  pr.series.push_back({"this model", curves.trunk, curves.ratio});
  out.figures.push_back({"lumbar_strength_ratio", pr});
  out.checks.push_back({"maximum lumbar flexion moment: angle of the peak", "20-30 deg flexion (Keller & Roy 2002)",
                        fmt(s.flexion_peak_deg, 0) + " deg", "peak at 20-30 deg", meets_flexion_peak(s.flexion_peak_deg)});
  // Decided: this miss is accepted, not tuned for on its own
  // (it needs a psoas about 2 cm longer in sitting than Lambrecht et al. 2009's Table 1 gives; see the sensitivity
  // line and models/seated_trunk_hip.md).
  out.checks.back().accepted_miss =
      "accepted: the flexors' peak is shaped by the psoas and abdominal operating lengths, not tuned for on its own; the "
      "sensitivity note says what it would take";
  out.checks.push_back({"maximum lumbar extension moment: angle of the peak", "near 50 deg flexion (Keller & Roy 2002)",
                        fmt(s.extension_peak_deg, 0) + " deg", "peak at 40-50 deg", meets_extension_peak(s.extension_peak_deg)});
  out.checks.push_back({"extension/flexion ratio, -20 to +50 deg", "rises about linearly, more than doubles (Keller & Roy 2002)",
                        "x" + fmt(s.ratio_gain, 2) + ", R^2 " + fmt(s.ratio_r2, 2),
                        "ratio(50)/ratio(-20) > 2 and linear fit R^2 >= 0.9", meets_ratio(s.ratio_gain, s.ratio_r2)});
  return s;
}

// The same curves about the hip axis (pelvic pitch) with standing hips: a protocol alternative, in
// case the dynamometer measured the trunk about the hips; reported, not asserted.
TrunkStrengthShape report_hip_axis_strength_shape(const Context& c, Workspace& w, VerificationFindings& out) {
  const StrengthCurves curves = strength_curves(c, w, c.pelvic_pitch, 0.0, 0.0);
  const TrunkStrengthShape& s = curves.shape;
  out.figures.push_back({"trunk_strength_hip_axis",
                         curves.moment_plot("Maximum isometric trunk moments about the hip axis, standing hips (non-disabled)")});
  out.checks.push_back({"trunk strength about the hip axis, standing hips (protocol alternative)",
                        "Keller & Roy 2002 criteria as above",
                        "flexion peak " + fmt(s.flexion_peak_deg, 0) + " deg, extension peak " + fmt(s.extension_peak_deg, 0) +
                            " deg, ratio x" + fmt(s.ratio_gain, 2) + " (R^2 " + fmt(s.ratio_r2, 2) + ")",
                        "reported, not asserted (the reference study: lumbar moments)", true, true});
  return s;
}

// The lumbar strength curves about L5-S1, seated, with the ES and psoas tendon slack lengths
// changed by the given lengths (m; + = fibres shorter at every posture, the paths unchanged).
struct TendonShift {
  const Context& c;
  Workspace& w;
  std::vector<double> upright;  // the posture at which the fibre length is shown

  StrengthCurves curves(double es_tendon_m, double pm_tendon_m, StrengthSensitivity* into, const char* segment) const {
    Model changed = c.model;
    for (const char* side : {"_r", "_l"}) {
      changed.muscles[w.muscle(std::string("ES") + side)].tendon_slack_length += es_tendon_m;
      changed.muscles[w.muscle(std::string("PM") + side)].tendon_slack_length += pm_tendon_m;
    }
    Workspace on(changed);
    StrengthCurves sc = strength_curves(c, on, w.coordinate("L5_S1_flexion"), c.seated_femur_deg, c.seated_knee_deg);
    if (into) {
      on.evaluate(upright);
      const int m = on.muscle(std::string(segment) + "_r");
      into->tendon_change_m.push_back(segment[0] == 'E' ? es_tendon_m : pm_tendon_m);
      into->upright_fiber_length.push_back(
          musculotendon_state(changed.muscles[m], on.ws.geometry.length[m]).normalized_fiber_length);
      into->flexion_peak_deg.push_back(sc.shape.flexion_peak_deg);
      into->extension_peak_deg.push_back(sc.shape.extension_peak_deg);
      into->ratio_gain.push_back(sc.shape.ratio_gain);
      into->ratio_r2.push_back(sc.shape.ratio_r2);
    }
    return sc;
  }
};

// The tendon changes (cm) over which a criterion holds.
template <class Holds>
std::string where_criterion_holds(const StrengthSensitivity& v, Holds holds) {
  int lo = -1, hi = -1, count = 0;
  for (std::size_t i = 0; i < v.tendon_change_m.size(); ++i)
    if (holds(i)) {
      if (lo < 0) lo = static_cast<int>(i);
      hi = static_cast<int>(i);
      ++count;
    }
  if (lo < 0) return "nowhere";
  return fmt(100 * v.tendon_change_m[lo], 2) + " to " + fmt(100 * v.tendon_change_m[hi], 2) + " cm" +
         (count == hi - lo + 1 ? "" : " (with gaps)");
}

std::string sensitivity_text(const char* name, const StrengthSensitivity& v) {
  return std::string(name) + " (upright " + fmt(v.upright_fiber_length[v.upright_fiber_length.size() / 2], 2) +
         " of optimal): ratio " +
         where_criterion_holds(v, [&](std::size_t i) { return meets_ratio(v.ratio_gain[i], v.ratio_r2[i]); }) +
         ", extension peak " +
         where_criterion_holds(v, [&](std::size_t i) { return meets_extension_peak(v.extension_peak_deg[i]); }) +
         ", flexion peak " + where_criterion_holds(v, [&](std::size_t i) { return meets_flexion_peak(v.flexion_peak_deg[i]); });
}

// Both tendons changed together: the psoas change nearest zero for which some ES change meets all
// three criteria (each searched from zero outwards); sets the pair in `k` and says what it found.
std::string find_tendon_pair(const TendonShift& shift, const std::vector<double>& steps, KellerRoySensitivity& k) {
  std::vector<std::size_t> by_size(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) by_size[i] = i;
  std::stable_sort(by_size.begin(), by_size.end(),
                   [&](std::size_t a, std::size_t b) { return std::abs(steps[a]) < std::abs(steps[b]); });
  for (std::size_t ip : by_size) {
    if (!meets_flexion_peak(k.psoas.flexion_peak_deg[ip]) && steps[ip] != 0.0) continue;
    int found = -1;
    TrunkStrengthShape s;
    for (std::size_t ie : by_size)
      if (meets_all(s = shift.curves(steps[ie], steps[ip], nullptr, "").shape)) {
        found = static_cast<int>(ie);
        break;
      }
    if (found < 0) continue;
    k.es_tendon_change_m = steps[found];
    k.psoas_tendon_change_m = steps[ip];
    return "all three together first with psoas " + fmt(100 * steps[ip], 2) + " cm and ES " + fmt(100 * steps[found], 2) +
           " cm (flexion peak " + fmt(s.flexion_peak_deg, 0) + ", extension peak " + fmt(s.extension_peak_deg, 0) +
           " deg, ratio x" + fmt(s.ratio_gain, 2) + ")";
  }
  return "all three together: no pair of changes within 4 cm";
}

// Specific tension (the reference study: 22-100 N/cm^2) of the segments that shape the curves, each on 11 levels:
// moments are linear in each segment's Fmax, so every combination is a weighted sum of per-segment
// curves (flexing and extending parts kept apart, both sides together).
std::string search_specific_tensions(const Context& c, Workspace& w, KellerRoySensitivity& k) {
  static const char* kShaping[] = {"ES", "RA", "EO", "IO", "PM"};
  constexpr int kGroups = 5, kLevels = 11;
  const int l5 = w.coordinate("L5_S1_flexion");
  const auto trunk = range(-20.0, 50.0, 1.0);
  const std::size_t nt = trunk.size();
  std::vector<double> flex((kGroups + 1) * nt, 0.0), ext((kGroups + 1) * nt, 0.0);  // last: the rest
  for (std::size_t i = 0; i < nt; ++i) {
    std::vector<double> q;
    apply_posture(c.model, c.config, trunk[i] * kDeg, 0.0, q);
    w.evaluate(q);
    for (std::size_t m = 0; m < c.model.muscles.size(); ++m) {
      const std::string& n = c.model.muscles[m].name;
      int g = kGroups;
      for (int s = 0; s < kGroups; ++s)
        if (of_segment(n, kShaping[s])) g = s;
      const double M = w.moment_arm(static_cast<int>(m), l5) * w.max_force(static_cast<int>(m));
      (M > 0 ? flex : ext)[g * nt + i] += std::abs(M);
    }
  }
  double lo[kGroups], step[kGroups];
  for (int s = 0; s < kGroups; ++s) {
    const double pcsa = table1_pcsa_cm2(kShaping[s]);
    const double fmax = c.model.muscles[w.muscle(std::string(kShaping[s]) + "_r")].max_isometric_force;
    lo[s] = 22.0 * pcsa / fmax;  // Fmax scale at 22 N/cm^2
    step[s] = (100.0 - 22.0) * pcsa / fmax / (kLevels - 1);
  }
  int best_gain_index = -1;
  StrengthCurves combined;
  combined.trunk = trunk;
  combined.flex.resize(nt);
  combined.ext.resize(nt);
  int combinations = 1;
  for (int s = 0; s < kGroups; ++s) combinations *= kLevels;
  k.specific_tension_combinations = combinations;
  for (int code = 0; code < combinations; ++code) {
    double scale[kGroups + 1];
    for (int s = 0, digits = code; s < kGroups; ++s, digits /= kLevels) scale[s] = lo[s] + step[s] * (digits % kLevels);
    scale[kGroups] = 1.0;
    for (std::size_t i = 0; i < nt; ++i) {
      combined.flex[i] = combined.ext[i] = 0.0;
      for (int g = 0; g <= kGroups; ++g) {
        combined.flex[i] += scale[g] * flex[g * nt + i];
        combined.ext[i] += scale[g] * ext[g * nt + i];
      }
    }
    combined.summarise();
    const TrunkStrengthShape& s = combined.shape;
    const bool peaks = meets_flexion_peak(s.flexion_peak_deg) && meets_extension_peak(s.extension_peak_deg);
    k.specific_tension_both_peaks += peaks;
    k.specific_tension_all_three += peaks && meets_ratio(s.ratio_gain, s.ratio_r2);
    if (s.ratio_gain > k.specific_tension_best_gain) {
      k.specific_tension_best_gain = s.ratio_gain;
      best_gain_index = code;
    }
  }
  std::string best;
  for (int s = 0, digits = best_gain_index; s < kGroups && digits >= 0; ++s, digits /= kLevels)
    best += std::string(s ? ", " : "") + kShaping[s] + " " + fmt(22.0 + (100.0 - 22.0) * (digits % kLevels) / (kLevels - 1), 0);
  return "specific tensions of ES, RA, EO, IO, PM over 22-100 N/cm^2 (" + std::to_string(k.specific_tension_combinations) +
         " combinations): ratio at most x" + fmt(k.specific_tension_best_gain, 2) + " (" + best + "), both peaks in range in " +
         std::to_string(k.specific_tension_both_peaks) + ", all three in " + std::to_string(k.specific_tension_all_three);
}

void add_sensitivity_figures(const KellerRoySensitivity& k, VerificationFindings& out) {
  auto cm = [](const std::vector<double>& v) {
    std::vector<double> o;
    o.reserve(v.size());
    for (double x : v) o.push_back(100.0 * x);
    return o;
  };
  const std::string x_label = "tendon slack length change (cm): + fibres shorter, - longer";
  LinePlot g{"Extension/flexion ratio gain (-20 to 50 deg) against the ES and psoas operating lengths",
             x_label,
             "ratio(50) / ratio(-20)",
             {},
             {},
             -4.0,
             4.0,
             0.0,
             {},
             true};
  g.bands.push_back({"Keller & Roy: more than doubles", 2.0, 8.0, 10});
  g.series.push_back({"ES changed", cm(k.es.tendon_change_m), k.es.ratio_gain});
  g.series.push_back({"psoas changed", cm(k.psoas.tendon_change_m), k.psoas.ratio_gain});
  out.figures.push_back({"keller_roy_sensitivity_ratio", g});
  LinePlot a{"Angles of the strength peaks against the ES and psoas operating lengths",
             x_label,
             "peak angle (deg)",
             {},
             {},
             -4.0,
             4.0,
             -20.0,
             50.0,
             true};
  a.bands.push_back({"flexion peak 20-30 deg", 20.0, 30.0, 8});
  a.bands.push_back({"extension peak 40-50 deg", 40.0, 50.0, 10});
  a.series.push_back({"extension peak, ES changed", cm(k.es.tendon_change_m), k.es.extension_peak_deg});
  a.series.push_back({"flexion peak, psoas changed", cm(k.psoas.tendon_change_m), k.psoas.flexion_peak_deg});
  out.figures.push_back({"keller_roy_sensitivity_peaks", a});
}

// What the Keller & Roy shapes would take (reported, not a check). The force-length operating
// ranges of ES and of the psoas decide the shapes of the lumbar strength curves; they are the least
// certain numbers of the model. Each is moved here by changing the tendon slack length and the
// three criteria recomputed about L5-S1, seated; then the specific tensions that shape them.
KellerRoySensitivity report_keller_roy_sensitivity(const Context& c, Workspace& w, VerificationFindings& out) {
  KellerRoySensitivity k;
  TendonShift shift{c, w, {}};
  apply_posture(c.model, c.config, 0.0, 0.0, shift.upright);
  std::vector<double> steps;  // tendon slack length change (m): + fibres shorter; exactly 0 in the middle
  for (int i = -16; i <= 16; ++i) steps.push_back(0.0025 * i);
  for (double d : steps) shift.curves(d, 0.0, &k.es, "ES");
  for (double d : steps) shift.curves(0.0, d, &k.psoas, "PM");
  const std::string es_text = "criteria met for tendon changes (+ = fibres shorter) of " + sensitivity_text("ES", k.es);
  const std::string pm_text = sensitivity_text("psoas", k.psoas);
  const std::string both_text = find_tendon_pair(shift, steps, k);
  const std::string tension_text = search_specific_tensions(c, w, k);
  out.checks.push_back({"Keller & Roy shapes against the ES and psoas operating lengths (sensitivity)",
                        "Keller & Roy 2002 criteria as above", es_text + "; " + pm_text + "; " + both_text + "; " + tension_text,
                        "reported, not asserted", true, true});
  add_sensitivity_figures(k, out);
  return k;
}

// Inman et al. 1981: where the maximum hip extension moment peaks, knee flexed and extended.
HipStrengthPeaks check_hip_strength_peaks(const Context& c, Workspace& w, VerificationFindings& out) {
  HipStrengthPeaks h;
  const auto hip = range(0.0, 120.0, 2.0);
  LinePlot pe{"Maximum hip extension moment (right side, non-disabled)",
              "hip flexion (deg)",
              "moment (N m)",
              {},
              {},
              0.0,
              120.0,
              0.0,
              {},
              true};
  LinePlot pf{"Maximum hip flexion moment (right side, non-disabled)",
              "hip flexion (deg)",
              "moment (N m)",
              {},
              {},
              0.0,
              120.0,
              0.0,
              {},
              false};
  for (double knee : {0.0, 60.0, 90.0, 120.0}) {
    std::vector<double> e, f;
    for (double angle : hip) {
      w.evaluate(c.hip.pose(c.q0, angle, knee));
      e.push_back(w.max_moment(c.hip.femur_r, -1));
      f.push_back(w.max_moment(c.hip.femur_r, +1));
    }
    if (knee == 120.0) h.extension_peak_deg_knee120 = argmax_x(hip, e);
    if (knee == 0.0) h.extension_peak_deg_knee0 = argmax_x(hip, e);
    pe.series.push_back({"knee " + fmt(knee, 0) + " deg", hip, e});
    pf.series.push_back({"knee " + fmt(knee, 0) + " deg", hip, f});
  }
  out.figures.push_back({"hip_extension_strength", pe});
  out.figures.push_back({"hip_flexion_strength", pf});
  out.checks.push_back({"maximum hip extension moment, knee 120 deg: angle of the peak",
                        "near 70 deg hip flexion (Inman et al. 1981)", fmt(h.extension_peak_deg_knee120, 0) + " deg",
                        "peak at 55-85 deg", h.extension_peak_deg_knee120 >= 55 && h.extension_peak_deg_knee120 <= 85});
  out.checks.push_back({"maximum hip extension moment, knee extended: angle of the peak",
                        "around 40-45 deg in other data (Jensen et al.)", fmt(h.extension_peak_deg_knee0, 0) + " deg",
                        "reported, not asserted", true, true});
  return h;
}

// The reference study: specific tension Fmax / PCSA (Table 1's PCSA) of every segment within 22-100 N/cm^2.
std::pair<double, double> check_specific_tension(const Context& c, Workspace& w, VerificationFindings& out) {
  double lo = 1e9, hi = 0;
  for (const SegmentParameters& p : kLambrechtTable1) {
    const double f = c.model.muscles[w.muscle(std::string(p.name) + "_r")].max_isometric_force / p.pcsa_cm2;
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  out.checks.push_back({"specific tension Fmax / PCSA, every segment", "22-100 N/cm^2", fmt(lo) + " - " + fmt(hi) + " N/cm^2",
                        "inside 22-100", lo >= 22.0 && hi <= 100.0});
  return {lo, hi};
}

// The extent (deg) of the feasible postures 4-connected to the nominal one on a pitch x roll grid
// (`ok` pitch-major).
void connected_extent(const std::vector<double>& pitch, const std::vector<double>& roll, const std::vector<char>& ok,
                      std::size_t nominal, NonDisabledRegion& r) {
  std::vector<char> seen(ok.size(), 0);
  std::vector<std::size_t> todo;
  if (ok[nominal]) {
    todo.push_back(nominal);
    seen[nominal] = 1;
  }
  while (!todo.empty()) {
    const std::size_t k = todo.back();
    todo.pop_back();
    const std::size_t ip = k / roll.size(), ir = k % roll.size();
    r.max_flexion_deg = std::max(r.max_flexion_deg, pitch[ip]);
    r.max_extension_deg = std::max(r.max_extension_deg, -pitch[ip]);
    r.max_lateral_deg = std::max(r.max_lateral_deg, roll[ir]);
    const long nb[4][2] = {
        {long(ip) + 1, long(ir)}, {long(ip) - 1, long(ir)}, {long(ip), long(ir) + 1}, {long(ip), long(ir) - 1}};
    for (const auto& b : nb) {
      if (b[0] < 0 || b[1] < 0 || b[0] >= long(pitch.size()) || b[1] >= long(roll.size())) continue;
      const std::size_t j = std::size_t(b[0]) * roll.size() + std::size_t(b[1]);
      if (seen[j] || !ok[j]) continue;
      seen[j] = 1;
      todo.push_back(j);
    }
  }
}

// The reference study: with non-disabled strength, ample flexed and laterally bent postures are holdable.
NonDisabledRegion check_non_disabled_region(const Context& c, VerificationFindings& out) {
  NonDisabledRegion r;
  SeatedSetup nd = c.setup;
  nd.subject.stimulated_force_factor = 1.0;
  nd.subject.hip = hip_passive_non_disabled();
  Case all;
  for (std::size_t i = 0; i < c.model.muscles.size(); ++i)
    all.channels.push_back({c.model.muscles[i].name, {static_cast<int>(i)}});
  SeatedWorkspace ws(c.model);
  const auto pitch = range(-25.0, 55.0, 1.0), roll = range(0.0, 20.0, 1.0);
  std::vector<char> ok(pitch.size() * roll.size());
  int count = 0;
  for (std::size_t ip = 0; ip < pitch.size(); ++ip)
    for (std::size_t ir = 0; ir < roll.size(); ++ir) {
      ok[ip * roll.size() + ir] = solve_posture(c.model, nd, all, pitch[ip] * kDeg, roll[ir] * kDeg, ws, HandLoad::Skip).feasible;
      count += ok[ip * roll.size() + ir];
    }
  r.feasible_fraction = static_cast<double>(count) / static_cast<double>(ok.size());
  const std::size_t nominal = 25 * roll.size();  // pitch 0, roll 0
  connected_extent(pitch, roll, ok, nominal, r);
  out.checks.push_back(
      {"non-disabled strength, every segment its own channel: holdable postures", "ample flexed and laterally bent postures",
       fmt(100 * r.feasible_fraction) + " % of the grid; flexion " + fmt(r.max_flexion_deg, 0) + ", extension " +
           fmt(r.max_extension_deg, 0) + ", lateral " + fmt(r.max_lateral_deg, 0) + " deg",
       "flexion >= 45 and lateral bend >= 15 deg connected to nominal", r.max_flexion_deg >= 45.0 && r.max_lateral_deg >= 15.0});
  return r;
}

}  // namespace

const double kRajagopalGluteusMomentArmMm[3][kRajagopalGluteusSteps] = {
    {49.13, 48.01, 46.67, 45.15, 45.21, 45.13, 44.81, 44.28, 43.56, 42.68, 41.66,
     40.52, 39.29, 37.99, 36.64, 35.26, 33.87, 32.50, 31.17, 29.90, 28.73},
    {62.58, 61.03, 59.30, 57.41, 55.38, 54.02, 52.74, 51.27, 49.65, 47.89, 45.99,
     43.99, 41.88, 39.70, 37.45, 35.14, 32.79, 30.42, 28.04, 25.67, 23.33},
    {74.83, 76.13, 76.66, 76.57, 75.95, 74.91, 73.49, 71.75, 69.72, 67.44, 64.94,
     62.23, 59.34, 56.27, 53.06, 50.61, 48.85, 47.04, 45.19, 43.29, 41.37}};

const double kRajagopalIliopsoasFiberLength[2][kRajagopalGluteusSteps] = {
    {1.0826, 1.0551, 1.0273, 0.9992, 0.9708, 0.9421, 0.9130, 0.8835, 0.8537, 0.8233, 0.7921,
     0.7603, 0.7279, 0.6953, 0.6625, 0.6298, 0.5974, 0.5657, 0.5351, 0.5062, 0.4797},
    {1.1264, 1.1086, 1.0905, 1.0720, 1.0531, 1.0337, 1.0138, 0.9932, 0.9719, 0.9497, 0.9269,
     0.9035, 0.8796, 0.8552, 0.8306, 0.8059, 0.7812, 0.7567, 0.7327, 0.7096, 0.6878}};

double anderson2007_hip_moment(HipMoment which, double hip_flexion_rad, double mass_kg, double height_m, double sd) {
  const bool extension = which == HipMoment::Extension;
  // Table 3, men 18-25: C1 (with its SD), C2, C3 (rad).
  const double c1 = extension ? 0.161 + sd * 0.049 : 0.113 + sd * 0.025;
  const double c2 = extension ? 0.958 : 0.738, c3 = extension ? 0.932 : -0.214;
  constexpr double g = 9.80665;
  return c1 * mass_kg * height_m * g * std::max(0.0, std::cos(c2 * (hip_flexion_rad - c3)));
}

VerificationReport verify_seated_model(const Model& model, const SeatedSetup& setup, const VerificationSettings& settings) {
  VerificationReport rep;
  Workspace w(model);
  // The pelvic pitch coordinate: the hip DOF's (the built-in model pitches its pelvis with one).
  const EquilibriumDof& hip_dof = setup.dofs[static_cast<std::size_t>(equilibrium_dof_index(model, setup, PassiveModel::Hip))];
  if (hip_dof.direction.terms.size() != 1)
    throw InputError(model.source_file + ": verification needs the hip (pelvic pitch) DOF to be one coordinate");
  const HipCoordinates hip{w.coordinate("femur_angle_r"), w.coordinate("femur_angle_l"), w.coordinate("knee_flexion_r"),
                           w.coordinate("knee_flexion_l")};
  Context c{model, setup, settings, setup.configuration, hip, hip_dof.direction.terms[0].first, model.default_coordinates(),
            0.0,   0.0};
  c.config.nominal_lumbar_pitch = 0.0;
  c.seated_femur_deg = c.config.base[hip.femur_r] / kDeg;
  c.seated_knee_deg = c.config.base[hip.knee_r] / kDeg;

  rep.hip_moment_arms = check_hip_moment_arms(c, w, rep);
  rep.es_moment_arms = check_es_moment_arms(c, w, rep);
  rep.psoas_l5s1_moment = check_psoas_l5s1_moments(c, w, rep);
  rep.lumbar_strength_shape = check_lumbar_strength_shape(c, w, rep);
  rep.hip_axis_strength_shape = report_hip_axis_strength_shape(c, w, rep);
  rep.keller_roy_sensitivity = report_keller_roy_sensitivity(c, w, rep);
  rep.gluteus_maximus = check_gluteus_maximus(c, w, rep);
  rep.iliopsoas_length = check_iliopsoas_operating_length(c, w, rep);
  rep.strength = check_strength_magnitudes(c, w, rep);
  std::tie(rep.hip_extensor_fit, rep.hip_flexor_fit) = report_hip_strength_fits(c, rep);
  rep.trunk_fit = report_trunk_strength_fit(c, w, rep.strength.lumbar_extension, rep);
  rep.nominal_gravity = check_nominal_gravity(c, w, rep);
  rep.hip_strength_peaks = check_hip_strength_peaks(c, w, rep);
  std::tie(rep.specific_tension_min, rep.specific_tension_max) = check_specific_tension(c, w, rep);
  rep.non_disabled = check_non_disabled_region(c, rep);
  return rep;
}

}  // namespace trunkfes
