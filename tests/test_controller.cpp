// The posture controller: the C99 runtime reading an exported table against
// the study (exact at the nodes), against the exact solve between them (the error it reports),
// its nearest-node answer and flag outside the region, and the recruitment curves' inverse.
#include <gtest/gtest.h>

#include <cfenv>
#include <cmath>
#include <limits>
#include <random>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/setup/study_file.hpp>

#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

StudyDefinition reference_study() { return read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml"); }

const Model& reference_model() {
  static const Model m = read_osim_file(reference_study().model_path);
  return m;
}

// Case `id` of `study` as the export builds it, with the study run it came from.
struct Exported {
  StudyResult study;
  std::size_t index = 0;
  ControllerExport x;
};
Exported exported(const StudyDefinition& study, int id, int threads = 2) {
  Exported e;
  e.study = run_study(reference_model(), study, {id}, threads);
  while (e.study.cases[e.index].c.id != id) ++e.index;
  e.x = export_controller(reference_model(), study, id, threads);
  return e;
}

std::vector<double> lookup(const trunkfes_controller_table& t, double pitch, double roll, trunkfes_controller_lookup* where) {
  std::vector<double> u(static_cast<std::size_t>(t.channel_count), -1.0);
  trunkfes_controller_excitation(&t, pitch, roll, u.data(), where);
  return u;
}

TEST(Controller, RecruitmentCurvesInvertExactlyAndMonotonically) {
  for (const int shape : {TRUNKFES_RECRUITMENT_LINEAR, TRUNKFES_RECRUITMENT_SMOOTH})
    for (const auto& [th, sat] : {std::pair{20.0, 200.0}, std::pair{0.0, 1.0}, std::pair{45.5, 250.0}}) {
      const trunkfes_recruitment_curve c{shape, th, sat};
      EXPECT_EQ(trunkfes_recruitment_pulse_width(&c, 0.0), 0.0);  // off: no pulse
      EXPECT_EQ(trunkfes_recruitment_pulse_width(&c, -0.5), 0.0);
      EXPECT_EQ(trunkfes_recruitment_pulse_width(&c, std::nan("")), 0.0);
      EXPECT_EQ(trunkfes_recruitment_pulse_width(&c, 1.0), sat);
      EXPECT_EQ(trunkfes_recruitment_pulse_width(&c, 7.0), sat);
      EXPECT_EQ(trunkfes_recruitment_activation(&c, th), 0.0);
      EXPECT_EQ(trunkfes_recruitment_activation(&c, sat), 1.0);
      EXPECT_EQ(trunkfes_recruitment_activation(&c, 1e9), 1.0);
      EXPECT_EQ(trunkfes_recruitment_activation(&c, std::nan("")), 0.0);
      // Half-way in pulse width: half recruited by both shapes (the cosine S is point symmetric).
      EXPECT_NEAR(trunkfes_recruitment_activation(&c, 0.5 * (th + sat)), 0.5, 1e-15);
      // A quarter of the way: a quarter (linear), (1 - cos(pi/4)) / 2 (the smooth S).
      const double quarter = shape == TRUNKFES_RECRUITMENT_LINEAR ? 0.25 : 0.5 * (1 - std::sqrt(0.5));
      EXPECT_NEAR(trunkfes_recruitment_activation(&c, th + 0.25 * (sat - th)), quarter, 1e-15);
      double previous = 0.0;
      for (int k = 1; k <= 4000; ++k) {
        const double a = k / 4000.0, w = trunkfes_recruitment_pulse_width(&c, a);
        EXPECT_GT(w, previous) << a;  // strictly increasing
        EXPECT_GE(w, th);
        EXPECT_LE(w, sat);
        EXPECT_NEAR(trunkfes_recruitment_activation(&c, w), a, 1e-12) << "shape " << shape << " a " << a;
        previous = w;
      }
      double last = 0.0;
      for (double w = -10; w < sat + 10; w += 0.37) {
        const double a = trunkfes_recruitment_activation(&c, w);
        EXPECT_GE(a, last);  // non-decreasing in pulse width
        last = a;
      }
    }
}

// At every node the runtime gives the study's excitations, bit for bit, and says whether the node
// is in the region (a 1 deg and a 2.5 deg grid: the node has to be found from a division). Each
// node mirrored to -roll gives the study solved there, channels swapped.
TEST(Controller, TableAtNodesIsTheStudyAndMirrorsTheOtherSide) {
  for (const double step : {1.0, 2.5}) {
    StudyDefinition study = reference_study();
    study.pitch = {-25, 55, step};
    study.roll = {0, 20, step};
    const Exported e = exported(study, 8);
    const ControllerTable& t = e.x.table;
    ASSERT_TRUE(t.mirror_roll) << t.mirror_reason;
    const RuntimeTable runtime(t);
    const CaseResult& cr = e.study.cases[e.index];
    const std::size_t nr = t.roll_deg.size(), nc = t.channels();
    long in_region = 0;
    SeatedWorkspace ws(reference_model());
    const SeatedSetup setup = make_study_setup(reference_model(), study);
    for (std::size_t k = 0; k < t.region.size(); ++k) {
      const double pitch = t.pitch_deg[k / nr], roll = t.roll_deg[k % nr];
      trunkfes_controller_lookup where{};
      const std::vector<double> u = lookup(runtime.get(), pitch, roll, &where);
      EXPECT_EQ(where.status, t.region[k] ? TRUNKFES_CONTROLLER_INSIDE : TRUNKFES_CONTROLLER_OUTSIDE) << pitch << " " << roll;
      if (!t.region[k]) continue;
      ++in_region;
      EXPECT_TRUE(cr.grid[k].feasible);
      for (std::size_t ch = 0; ch < nc; ++ch)
        ASSERT_EQ(u[ch], cr.grid[k].excitation[static_cast<Eigen::Index>(ch)]) << pitch << " " << roll;
      if (roll == 0.0) continue;
      const std::vector<double> m = lookup(runtime.get(), pitch, -roll, &where);
      EXPECT_EQ(where.status, TRUNKFES_CONTROLLER_INSIDE);
      EXPECT_EQ(where.roll_deg, -roll);
      const PostureSolution s = solve_posture(reference_model(), setup, t.c, pitch * kDeg, -roll * kDeg, ws, HandLoad::Skip);
      ASSERT_TRUE(s.feasible) << pitch << " " << -roll;
      for (std::size_t ch = 0; ch < nc; ++ch)
        EXPECT_NEAR(m[ch], s.excitation[static_cast<Eigen::Index>(ch)], 1e-6) << t.c.channels[ch].name;
    }
    EXPECT_GT(in_region, 0);
    EXPECT_LE(in_region, cr.feasible_count);
  }
}

// Between nodes: bilinear in the four corners, and the error the export reports is the runtime's
// against the exact solve (recomputed here at sampled cells), summarised consistently; the same
// for any thread count.
TEST(Controller, BetweenNodesInterpolatesAndItsErrorIsTheExactSolves) {
  StudyDefinition study = reference_study();
  const Exported e = exported(study, 8);
  const ControllerTable& t = e.x.table;
  const InterpolationError& err = e.x.error;
  const RuntimeTable runtime(t);
  const std::size_t nr = t.roll_deg.size(), nc = t.channels(), cr = nr - 1;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const SeatedSetup setup = make_study_setup(reference_model(), study);
  SeatedWorkspace ws(reference_model());
  long checked = 0, sampled = 0;
  for (std::size_t cell = 0; cell < err.checked.size(); ++cell) {
    if (!err.checked[cell]) continue;
    ++checked;
    const std::size_t i = cell / cr, j = cell % cr, k = i * nr + j;
    const double s = unit(rng), r = unit(rng);
    const std::vector<double> u = lookup(runtime.get(), t.pitch_deg[i] + s, t.roll_deg[j] + r, nullptr);
    for (std::size_t ch = 0; ch < nc; ++ch) {
      const auto v = [&](std::size_t node) { return t.excitation[node * nc + ch]; };
      const double bilinear = (1 - s) * (1 - r) * v(k) + (1 - s) * r * v(k + 1) + s * (1 - r) * v(k + nr) + s * r * v(k + nr + 1);
      ASSERT_NEAR(u[ch], bilinear, 1e-14);
    }
    if (cell % 17 != 0) continue;  // the exact solve at some of the centres
    ++sampled;
    const std::vector<double> c = lookup(runtime.get(), err.pitch_deg[i], err.roll_deg[j], nullptr);
    const PostureSolution exact =
        solve_posture(reference_model(), setup, t.c, err.pitch_deg[i] * kDeg, err.roll_deg[j] * kDeg, ws, HandLoad::Skip);
    ASSERT_EQ(bool(err.exact_feasible[cell]), exact.feasible);
    double worst = 0;
    for (std::size_t ch = 0; ch < nc && exact.feasible; ++ch) {
      const double d = std::abs(c[ch] - exact.excitation[static_cast<Eigen::Index>(ch)]);
      EXPECT_EQ(err.error[cell * nc + ch], d);
      worst = std::max(worst, d);
    }
    if (exact.feasible) {
      EXPECT_EQ(err.max_error[cell], worst);
    }
  }
  EXPECT_EQ(err.cells_checked, checked);
  EXPECT_GT(sampled, 40);
  // The summary: per channel the max and RMS over the cells held exactly.
  double all_max = 0;
  for (std::size_t ch = 0; ch < nc; ++ch) {
    double top = 0, sum2 = 0;
    long n = 0;
    for (std::size_t cell = 0; cell < err.checked.size(); ++cell)
      if (err.checked[cell] && err.exact_feasible[cell]) {
        top = std::max(top, err.error[cell * nc + ch]);
        sum2 += err.error[cell * nc + ch] * err.error[cell * nc + ch];
        ++n;
      }
    EXPECT_EQ(err.channel_max[ch], top);
    EXPECT_NEAR(err.channel_rms[ch], std::sqrt(sum2 / static_cast<double>(n)), 1e-15);
    EXPECT_LE(err.channel_rms[ch], err.channel_max[ch]);
    all_max = std::max(all_max, top);
  }
  EXPECT_EQ(err.max, all_max);
  EXPECT_GT(err.max, 0.0);  // the exact map is not bilinear
  const ControllerExport one = export_controller(reference_model(), study, 8, 1);
  EXPECT_EQ(one.error.channel_max, err.channel_max);
  EXPECT_EQ(one.error.channel_rms, err.channel_rms);
  EXPECT_EQ(one.table.excitation, t.excitation);
}

// Outside the region (and off the grid) the nearest region node's values, flagged; NaN, infinite
// and absurd angles are refused with zeros; no input raises an invalid-operation, division or
// overflow exception.
TEST(Controller, OutsideTheRegionGivesTheNearestNodeAndTheFlag) {
  StudyDefinition study = reference_study();
  study.pitch = {-24, 54, 2};
  study.roll = {0, 20, 2};
  const Exported e = exported(study, 8);
  const ControllerTable& t = e.x.table;
  const RuntimeTable runtime(t);
  const std::size_t nr = t.roll_deg.size(), nc = t.channels();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pitch_of(-45, 75), roll_of(-35, 35);
  int outside = 0, inside = 0;
  for (int n = 0; n < 3000; ++n) {
    const double pitch = pitch_of(rng), roll = roll_of(rng);
    trunkfes_controller_lookup where{};
    const std::vector<double> u = lookup(runtime.get(), pitch, roll, &where);
    // Brute force, on the mirrored side: the region node nearest (pitch, |roll|).
    const double r = std::abs(roll);
    long best = -1;
    double best_d2 = 0;
    for (std::size_t k = 0; k < t.region.size(); ++k) {
      const double dp = pitch - t.pitch_deg[k / nr], dr = r - t.roll_deg[k % nr], d2 = dp * dp + dr * dr;
      if (t.region[k] && (best < 0 || d2 < best_d2)) {
        best = static_cast<long>(k);
        best_d2 = d2;
      }
    }
    // Inside exactly when every corner with a weight is in the region.
    const double ip = (pitch - t.pitch_deg[0]) / 2, ir = r / 2;
    bool all_in = ip >= 0 && ip <= static_cast<double>(t.pitch_deg.size() - 1) && ir <= static_cast<double>(nr - 1);
    if (all_in) {
      const std::size_t i = static_cast<std::size_t>(ip), j = static_cast<std::size_t>(ir);
      for (std::size_t di = 0; di < 2; ++di)
        for (std::size_t dj = 0; dj < 2; ++dj) {
          const double w = (di ? ip - i : 1 - (ip - i)) * (dj ? ir - j : 1 - (ir - j));
          if (w > 1e-9 && !t.region[(i + di) * nr + j + dj]) all_in = false;
        }
    }
    if (all_in) {
      EXPECT_EQ(where.status, TRUNKFES_CONTROLLER_INSIDE) << pitch << " " << roll;
      ++inside;
      continue;
    }
    ++outside;
    ASSERT_EQ(where.status, TRUNKFES_CONTROLLER_OUTSIDE) << pitch << " " << roll;
    EXPECT_EQ(where.pitch_deg, t.pitch_deg[static_cast<std::size_t>(best) / nr]);
    EXPECT_EQ(where.roll_deg, (roll < 0 ? -1 : 1) * t.roll_deg[static_cast<std::size_t>(best) % nr]);
    for (std::size_t ch = 0; ch < nc; ++ch) {
      const std::size_t from = roll < 0 ? static_cast<std::size_t>(t.channel_mirror[ch]) : ch;
      EXPECT_EQ(u[ch], t.excitation[static_cast<std::size_t>(best) * nc + from]);
    }
  }
  EXPECT_GT(outside, 500);
  EXPECT_GT(inside, 500);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::feclearexcept(FE_ALL_EXCEPT);
  for (const auto& [p, r] : {std::pair{nan, 0.0}, std::pair{0.0, nan}, std::pair{inf, 0.0}, std::pair{-inf, 5.0},
                             std::pair{0.0, -inf}, std::pair{2e6, 0.0}, std::pair{0.0, -1e300}, std::pair{1e300, 1e300}}) {
    trunkfes_controller_lookup where{};
    const std::vector<double> u = lookup(runtime.get(), p, r, &where);
    EXPECT_EQ(where.status, TRUNKFES_CONTROLLER_INVALID);
    for (double v : u) EXPECT_EQ(v, 0.0);
  }
  for (const auto& [p, r] :
       {std::pair{9e5, 9e5}, std::pair{-9e5, -9e5}, std::pair{4.9e-324, -4.9e-324}, std::pair{54.999999, 19.999}})
    lookup(runtime.get(), p, r, nullptr);
  for (double a : {nan, inf, -inf, 1e300, 4.9e-324, 0.5}) {
    const trunkfes_recruitment_curve c{TRUNKFES_RECRUITMENT_SMOOTH, 20, 200};
    trunkfes_recruitment_pulse_width(&c, a);
    trunkfes_recruitment_activation(&c, a);
  }
  EXPECT_EQ(std::fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW), 0);
  // An empty region, or a table of another format: refused with zeros.
  ControllerTable empty = t;
  std::fill(empty.region.begin(), empty.region.end(), 0);
  const RuntimeTable none(empty);
  trunkfes_controller_lookup where{};
  for (double v : lookup(none.get(), 0, 0, &where)) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(where.status, TRUNKFES_CONTROLLER_INVALID);
  trunkfes_controller_table other = runtime.get();
  other.format = TRUNKFES_CONTROLLER_FORMAT + 1;
  lookup(other, 0, 0, &where);
  EXPECT_EQ(where.status, TRUNKFES_CONTROLLER_INVALID);
}

// [controller]: the default curve and each listed channel's; a case that does not hold the
// nominal posture has no region and is refused.
TEST(Controller, CurvesFromTheStudyFileAndNoRegionRefused) {
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  text.replace(text.find("shape = \"linear\""), 16, "shape = \"smooth\"");
  text.replace(text.find("threshold_us = 20"), 17, "threshold_us = 15");
  text += "[[controller.channel]]\nname = \"ES_l\"\nthreshold_us = 40\nsaturation_us = 180\n";
  StudyDefinition study = read_study_string(text, std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  study.pitch = {-25, 55, 5};
  study.roll = {0, 20, 5};
  const ControllerExport x = export_controller(reference_model(), study, 8, 2);
  for (std::size_t ch = 0; ch < x.table.channels(); ++ch) {
    const RecruitmentCurve& c = x.table.recruitment[ch];
    EXPECT_EQ(c.shape, RecruitmentShape::Smooth);
    const bool es_l = x.table.c.channels[ch].name == "ES_l";
    EXPECT_EQ(c.threshold_us, es_l ? 40.0 : 15.0);
    EXPECT_EQ(c.saturation_us, es_l ? 180.0 : 200.0);
  }
  // A grid of one pitch or one roll has no cell to interpolate in: refused, saying so, before any solve.
  for (const auto& [pitch, roll] : {std::pair<GridAxis, GridAxis>{{-25, 55, 5}, {0, 0, 1}}, {{0, 0, 1}, {0, 20, 5}}}) {
    StudyDefinition flat = study;
    flat.pitch = pitch;
    flat.roll = roll;
    try {
      export_controller(reference_model(), flat, 8, 2);
      FAIL() << "expected the grid to be refused";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("needs at least two pitches and two rolls"), std::string::npos) << e.what();
    }
  }
  study.subject.stimulated_force_factor = 0.02;
  try {
    export_controller(reference_model(), study, 8, 2);
    FAIL() << "expected the case to be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("case 8 does not hold the nominal posture"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trunkfes
