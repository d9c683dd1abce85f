// The report layer's writers on small hand-made inputs: HTML escaping, the plain page, file stems,
// and the calibration folder's table and summary, value by value.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include <trunkfes/report/calibration_outputs.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/setup/study_file.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

TEST(ReportHtml, EscapesMarkupAndNamesCaseFiles) {
  EXPECT_EQ(html_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
  EXPECT_EQ(html_escape("ES, EO+IO"), "ES, EO+IO");
  const std::string page = standalone_page("select <x>", "<p>body</p>");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<title>select &lt;x&gt;</title>"), std::string::npos);
  EXPECT_NE(page.find("<p>body</p></body></html>\n"), std::string::npos);
  EXPECT_EQ(case_file_stem(8), "case_08");
  EXPECT_EQ(case_file_stem(29), "case_29");
  EXPECT_EQ(case_file_stem(123), "case_123");
}

TEST(CalibrationWriter, WritesTheScanAndTheSummaryAsGiven) {
  StudyDefinition study;
  study.name = "toy";
  study.calibration.present = true;
  study.calibration.unknowns = {{"seated_pelvic_tilt_deg", 0, 2, 1, 1}};
  study.calibration.targets = {{8, CalibrationQuantity::Flexion, 49, 5}, {8, CalibrationQuantity::LoadAtNominal, 144, 28.8}};
  CalibrationResult r;
  r.cases = {8};
  for (double t : {0.0, 1.0, 2.0}) {
    CalibrationPoint p;
    p.unknowns = {t};
    p.values = {44.0 + 2 * t, 136.0 + 7 * t};
    p.feasible_percent = {60.0 + t};
    p.met = t >= 0.5 ? 2 : 1;
    p.all_within = p.met == 2;
    r.scan.push_back(p);
  }
  r.chosen = 2;
  r.sensitivity = {{"seated_pelvic_tilt_deg", true, 1, {2.0, 7.0}}};
  r.admitted = {{{1, 2, 2}, {0, 2, 3}}};
  r.all_admitted = {{1, 2, 2}};
  r.most_admitted = {{1, 2, 2}};
  r.at_grid_edge = {false, false};
  const auto dir = std::filesystem::temp_directory_path() / ("trunkfes_calibration_writer_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_calibration_outputs(study, r, dir, "# the study\n", false);
  const std::string csv = test::read_text(dir / "scan.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "seated_pelvic_tilt_deg,case_8_flexion_deg,case_8_flexion_deg_residual,case_8_load_at_nominal_n,"
            "case_8_load_at_nominal_n_residual,score,targets_met,score_of_targets_met,all_targets_met,case_8_feasible_percent");
  EXPECT_NE(csv.find("\n2,48,-0.2,150,0.20833333333333331,0,2,0,yes,62\n"), std::string::npos) << csv;
  const auto j = nlohmann::json::parse(test::read_text(dir / "calibration.json"));
  EXPECT_EQ(j["study"], "toy");
  EXPECT_EQ(j["unknowns"][0]["chosen"], 2.0);
  EXPECT_EQ(j["targets"][0]["model"], 48.0);
  EXPECT_EQ(j["targets"][0]["residual"], -1.0);
  EXPECT_EQ(j["targets"][1]["met"], true);
  EXPECT_EQ(j["unknowns"][0]["admitted_by_target"][1]["values"], 3);
  EXPECT_EQ(j["sensitivity"][0]["effect_per_unit"][1], 7.0);
  EXPECT_EQ(test::read_text(dir / "study.toml"), "# the study\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "calibration_scan.png"));  // no figures asked
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trunkfes
