// The report layer's writers on small hand-made inputs: HTML escaping, the plain page, file stems,
// the calibration folder's table and summary, the hand-force folder's cells and links, and an
// OpenSim controls file's header, value by value.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include <trunkfes/io/storage.hpp>
#include <trunkfes/report/calibration_outputs.hpp>
#include <trunkfes/report/hand_force_outputs.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/study_outputs.hpp>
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
            "case_8_load_at_nominal_n_residual,score,targets_met,score_of_targets_met,all_targets_met,case_8_feasible_percent_of_"
            "case1");
  EXPECT_NE(csv.find("\n2,48,-0.2,150,0.20833333333333331,0,2,0,1,62\n"), std::string::npos) << csv;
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

// Two postures of one case: a missing force (NaN: the posture is not held) is an empty CSV cell
// and a dash in the page, an unlimited one "inf"; the page links the table it summarises.
TEST(HandForceWriter, EmptyCellsForMissingValuesAndLinksToItsTables) {
  HandForceStudy hf;
  hf.pitch_deg = {0.0, 10.0};
  hf.roll_deg = {0.0};
  HandForceCase hc;
  hc.c.id = 3;
  hc.c.name = "ES <alone>";
  hc.grid.resize(2);
  hc.grid[0].held_unloaded = true;
  hc.grid[0].directional.lift = 12.5;
  hc.grid[0].directional.push = std::numeric_limits<double>::infinity();
  hc.grid[0].sagittal.status = HandForceStatus::Bounded;
  hc.grid[0].sagittal.vertices = {{0.0, 0.0}, {2.0, 0.0}, {0.0, 3.0}};
  hf.cases.push_back(hc);
  const auto dir = std::filesystem::temp_directory_path() / ("trunkfes_hand_force_writer_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_hand_force_outputs(hf, false, dir);
  const std::string csv = test::read_text((dir / "hand_force" / "hand_force.csv").string());
  EXPECT_NE(csv.find("case,pitch_deg,roll_deg,held_unloaded,lift_N,push_N,pull_N,push_right_N,push_left_N,"
                     "sagittal_status,sagittal_vertices,sagittal_area_N2\n"),
            std::string::npos);
  EXPECT_NE(csv.find("\n3,0,0,1,12.5,inf,,,,bounded,3,3\n"), std::string::npos) << csv;  // area 2 x 3 / 2
  EXPECT_NE(csv.find("\n3,10,0,0,,,,,,empty,0,0\n"), std::string::npos) << csv;
  const std::string vertices = test::read_text((dir / "hand_force" / "case_03_sagittal.csv").string());
  EXPECT_EQ(vertices, "case,pitch_deg,roll_deg,vertex,forward_N,up_N\n3,0,0,0,0,0\n3,0,0,1,2,0\n3,0,0,2,0,3\n");
  const std::string html = hand_force_section_html(hf, false);
  EXPECT_NE(html.find("<a href=\"hand_force/hand_force.csv\">"), std::string::npos);
  EXPECT_EQ(html.find("ES <alone>"), std::string::npos);  // names are escaped where they appear
}

// An OpenSim controls file: the Storage header OpenSim's reader expects, then time and every
// model muscle, excitations unitless (inDegrees=no).
TEST(StorageWriter, ControlsFileHasOpenSimsHeaderAndEveryMuscle) {
  Model model;
  model.muscles.resize(2);
  model.muscles[0].name = "ES_r";
  model.muscles[1].name = "ES_l";
  const std::string text = controls_storage_text("case_08_controls", model, {{0.0, 0.25, 0.5}, {0.5, 1.0, 0.0}});
  EXPECT_EQ(text,
            "case_08_controls\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\tES_r\tES_l\n"
            "0\t0.25\t0.5\n0.5\t1\t0\n");
  const StorageTable back = read_storage_string(text, "controls");
  EXPECT_TRUE(back.units_declared);
  EXPECT_FALSE(back.in_degrees);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[0][2], 0.5);
  EXPECT_THROW(controls_storage_text("two\nlines", model, {}), OutputError);
}

}  // namespace
}  // namespace trunkfes
