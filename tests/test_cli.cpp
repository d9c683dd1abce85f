// The command line: outputs, determinism, and clear failures on bad input.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <sstream>
#include <tuple>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct CliResult {
  int status;
  std::string out;  // stdout and stderr together
};

CliResult run(const std::string& args) {
  const std::string cmd = std::string(TRUNKFES_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int rc = pclose(p);
  return {WEXITSTATUS(rc), out};
}

std::string slurp(const std::filesystem::path& p) { return test::read_text(p); }

const std::string kToy = test::test_data("toy_leg.osim").string();

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("trunkfes_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

TEST(Cli, InspectJson) {
  const CliResult r = run("inspect --json " + kToy);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "toy_leg");
  EXPECT_DOUBLE_EQ(j["total_mass_kg"].get<double>(), 63.5);
  EXPECT_EQ(j["coordinate_counts"]["free"], 5);
  EXPECT_EQ(j["coordinate_counts"]["coupled"], 2);
  EXPECT_EQ(j["coordinate_counts"]["locked"], 1);
  EXPECT_EQ(j["muscles_by_class"]["Thelen2003Muscle"], 1);
  EXPECT_EQ(j["wrap_objects"].size(), 2u);
  EXPECT_EQ(j["warnings"].size(), 1u);
}

// inspect lists every muscle by name (the names a study's [segments] give), with its parameters
// as the reader has them, in the text and in --json.
TEST(Cli, InspectListsTheMuscles) {
  const std::string file = std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim";
  const Model model = read_osim_file(file);
  const CliResult text = run("inspect " + file);
  const CliResult json = run("inspect --json " + file);
  ASSERT_EQ(text.status, 0) << text.out;
  ASSERT_EQ(json.status, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  ASSERT_EQ(j["muscles"].size(), model.muscles.size());
  ASSERT_EQ(model.muscles.size(), 36u);
  for (std::size_t k = 0; k < model.muscles.size(); ++k) {
    const Muscle& mu = model.muscles[k];
    const auto& e = j["muscles"][k];
    EXPECT_EQ(e["name"], mu.name);
    EXPECT_EQ(e["class"], mu.type);
    EXPECT_EQ(e["max_isometric_force_N"].get<double>(), mu.max_isometric_force) << mu.name;
    EXPECT_EQ(e["tendon_slack_length_m"].get<double>(), mu.tendon_slack_length) << mu.name;
    EXPECT_NEAR(e["pennation_angle_at_optimal_deg"].get<double>() * std::numbers::pi / 180.0, mu.pennation_angle_at_optimal,
                1e-15);
    EXPECT_EQ(e["wraps"].get<std::size_t>(), mu.wraps.size());
    EXPECT_NE(text.out.find("\n  " + mu.name + " "), std::string::npos) << mu.name;
  }
  EXPECT_EQ(j["muscles"][0]["origin_body"], "pelvis");
  EXPECT_EQ(j["muscles"][0]["insertion_body"], "thorax");
}

TEST(Cli, MuscleAnalysisSweepIsCompleteAndDeterministic) {
  const auto dir = fresh_dir("sweep");
  const CliResult r = run("muscle-analysis " + kToy + " --set hip_flexion=30 --sweep knee_angle:-110:0:10 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string muscles = slurp(dir / "muscles.csv");
  std::istringstream in(muscles);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("pose,hip_flexion_deg,knee_angle_deg,muscle,musculotendon_length_m,fiber_length_m,", 0), 0u) << header;
  EXPECT_NE(header.find("moment_arm_m:lumbar_flexion"), std::string::npos);
  EXPECT_NE(header.find("joint_moment_arm_m:thoracic_flexion"), std::string::npos);
  const auto rows = std::count(muscles.begin(), muscles.end(), '\n');
  EXPECT_EQ(rows, 1 + 12 * 4);  // 12 poses x 4 muscles
  EXPECT_NE(muscles.find("\n11,30,0,quad,"), std::string::npos);
  const std::string gravity = slurp(dir / "gravity.csv");
  EXPECT_EQ(std::count(gravity.begin(), gravity.end(), '\n'), 1 + 12);
  EXPECT_NE(slurp(dir / "wrapping_events.csv").find("hamstring,knee_roller,"), std::string::npos);
  // The toy's coupled thoracic flexion has OpenSim's moment arm column.
  EXPECT_NE(header.find("opensim_moment_arm_m:thoracic_flexion"), std::string::npos) << header;
  // No artefacts: no -0, no rounding dust below 1e-12 written as a number.
  for (const std::string* table : {&muscles, &gravity}) {
    EXPECT_EQ(table->find(",-0,"), std::string::npos);
    EXPECT_EQ(table->find(",-0\n"), std::string::npos);
    for (const char* dust : {"e-13", "e-14", "e-15", "e-16", "e-17", "e-18", "e-19", "e-2"})
      EXPECT_EQ(table->find(dust), std::string::npos) << dust;
  }
  // Same inputs, same bytes.
  const auto dir2 = fresh_dir("sweep2");
  ASSERT_EQ(run("muscle-analysis " + kToy + " --set hip_flexion=30 --sweep knee_angle:-110:0:10 -o " + dir2.string()).status, 0);
  EXPECT_EQ(slurp(dir2 / "muscles.csv"), muscles);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir2);
}

TEST(Cli, VerifyWritesTableAndFiguresDeterministically) {
  const auto a = fresh_dir("verify_a"), b = fresh_dir("verify_b");
  const CliResult r = run("verify -o " + a.string());
  // Exit status 0 when every asserted check passes, 3 when one misses (outputs written either way);
  // an accepted miss ("miss") does not count.
  const std::string table = slurp(a / "verification.csv");
  const bool missed = table.find(",MISS,") != std::string::npos;
  ASSERT_EQ(r.status, missed ? 3 : 0) << r.out;
  EXPECT_NE(r.out.find("checks pass"), std::string::npos);
  EXPECT_EQ(missed, r.out.find("missed: exit status 3") != std::string::npos);
  ASSERT_EQ(run("verify -o " + b.string()).status, r.status);
  for (const char* f : {"verification.csv", "hip_extensor_moment_arms.png", "hip_extensor_moment_arms.svg", "es_moment_arms.png",
                        "lumbar_strength.svg", "psoas_l5s1_moment.png"}) {
    ASSERT_TRUE(std::filesystem::exists(a / f)) << f;
    EXPECT_GT(std::filesystem::file_size(a / f), 1000u) << f;
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f << " differs between runs";
  }
  EXPECT_NE(slurp(a / "verification.csv").find("semimembranosus maximum hip extension moment arm"), std::string::npos);
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

struct BadRun {
  const char* args;
  const char* message;
  int status = 1;  // 1 a run error, 2 a command-line error (see trunkfes --help)
};
void PrintTo(const BadRun& c, std::ostream* os) { *os << c.args; }

class CliBadInput : public ::testing::TestWithParam<BadRun> {};

TEST_P(CliBadInput, FailsWithAClearMessage) {
  const auto dir = fresh_dir("bad");
  std::string args = GetParam().args;
  for (auto pos = args.find("TOY"); pos != std::string::npos; pos = args.find("TOY")) args.replace(pos, 3, kToy);
  for (auto pos = args.find("OUT"); pos != std::string::npos; pos = args.find("OUT")) args.replace(pos, 3, dir.string());
  const std::string ref = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  for (auto pos = args.find("REF"); pos != std::string::npos; pos = args.find("REF")) args.replace(pos, 3, ref);
  const std::string mot = std::string(TRUNKFES_SOURCE_DIR) + "/studies/forward_reach.mot";
  for (auto pos = args.find("MOT"); pos != std::string::npos; pos = args.find("MOT")) args.replace(pos, 3, mot);
  const CliResult r = run(args);
  EXPECT_EQ(r.status, GetParam().status) << r.out;
  EXPECT_NE(r.out.find(GetParam().message), std::string::npos) << r.out;
  EXPECT_EQ(r.out.rfind("trunkfes: error: ", 0), 0u) << r.out;  // every error says whose it is
  EXPECT_FALSE(std::filesystem::exists(dir / "muscles.csv"));
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    ::testing::Values(BadRun{"inspect /nonexistent.osim", "/nonexistent.osim"},
                      BadRun{"muscle-analysis TOY --set hip=10 -o OUT", "no coordinate 'hip'"},
                      BadRun{"muscle-analysis TOY --set hip_flexion=nan -o OUT", "'nan' is not a finite number"},
                      BadRun{"muscle-analysis TOY --set hip_flexion=1e300 -o OUT",
                             "--set: coordinate 'hip_flexion' at 1e+300 deg, outside its range -28.6479 to 114.592 deg"},
                      BadRun{"muscle-analysis TOY --set hip_flexion -o OUT", "expected COORD=VALUE"},
                      BadRun{"muscle-analysis TOY --set thoracic_flexion=3 -o OUT", "driven by a coupler"},
                      BadRun{"muscle-analysis TOY --sweep knee_angle:0:-10:1 -o OUT", "empty sweep"},
                      BadRun{"muscle-analysis TOY --sweep knee_angle:0:10:0 -o OUT", "the step must be positive"},
                      BadRun{"muscle-analysis TOY --sweep knee_angle:0:1e300:1e-300 -o OUT", "more than 10^6 poses"},
                      BadRun{"muscle-analysis TOY --sweep knee_angle:0:10 -o OUT", "COORD:FROM:TO:STEP"},
                      BadRun{"muscle-analysis TOY -o /proc/trunkfes_cannot_write", "/proc/trunkfes_cannot_write"},
                      BadRun{"posture REF --case 99 --pitch 0 --roll 0", "--case 99: ", 2},
                      BadRun{"posture REF --case 1 --pitch nan --roll 0", "must be finite", 2},
                      BadRun{"posture REF --case 8 --pitch 1e10 --roll 0",
                             "'pelvic_pitch' at 3.10559e+09 deg, outside its range -45 to 45 deg"},
                      BadRun{"posture /nonexistent.toml --case 1 --pitch 0 --roll 0", "/nonexistent.toml"},
                      BadRun{"study REF --cases 8 -o /proc/trunkfes_cannot_write", "/proc/trunkfes_cannot_write"},
                      BadRun{"study REF --cases 8,x -o OUT", "--cases '8,x': expected case ids like", 2},
                      BadRun{"study REF --cases 8,8 -o OUT", "--cases '8,8': case 8 is listed twice", 2},
                      BadRun{"study REF --cases 99 -o OUT", "has no case 99", 2},
                      BadRun{"study REF --excitation-maps abc -o OUT", "--excitation-maps 'abc': expected case ids", 2},
                      BadRun{"study REF --excitation-maps 99 -o OUT", "--excitation-maps '99':", 2},
                      BadRun{"study REF --cases 8 --excitation-maps 12 -o OUT", "case 12 is not run", 2},
                      BadRun{"study REF --threads -1 -o OUT", "--threads: Value -1 not in range 0 to 256", 2},
                      BadRun{"study REF --threads 1000 -o OUT", "not in range 0 to 256", 2},
                      BadRun{"study REF -o ''", "the output folder is empty"},
                      BadRun{"", "A subcommand is required (commands: inspect, muscle-analysis", 2},
                      BadRun{"track --case 8", "FILES is required", 2},
                      BadRun{"track REF MOT --case 8 --pitch-column flexion", "no column 'flexion'"},
                      BadRun{"track REF /nonexistent.mot --case 8", "/nonexistent.mot: cannot open"},
                      BadRun{"track REF MOT --case 99", "--case 99: ", 2},
                      BadRun{"track REF MOT --case 8 -o /proc/trunkfes_cannot_write/t.sto", "/proc/trunkfes_cannot_write"},
                      BadRun{"export-model TOY -o /proc/trunkfes_cannot_write/m.osim", "/proc/trunkfes_cannot_write"},
                      BadRun{"export-model TOY --pitch 10 -o OUT", "--pitch and --roll need --study", 2},
                      BadRun{"export-model --study REF --pitch nan -o OUT", "must be finite", 2},
                      BadRun{"export-model /nonexistent.osim -o OUT", "/nonexistent.osim"},
                      BadRun{"frobnicate", "unknown command 'frobnicate'", 2},
                      // The list of commands is the registered one: every command, none missing.
                      BadRun{"frobnicate",
                             "(commands: inspect, muscle-analysis, bench, verify, posture, study, select, robustness, "
                             "calibrate, track, export-model, export-controller, simulate; see --help)",
                             2}));

// The file conventions of docs/commands.md in every CSV and JSON of a results folder: yes/no
// columns are 1/0 (true/false in JSON), a posture is pitch_deg, roll_deg.
void expect_file_conventions(const std::filesystem::path& dir) {
  int checked = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".csv" && ext != ".json")) continue;
    const std::string text = slurp(e.path());
    EXPECT_EQ(text.find("trunk_pitch_deg"), std::string::npos) << e.path();
    EXPECT_EQ(text.find("trunk_roll_deg"), std::string::npos) << e.path();
    for (const char* word : {",yes,", ",no,", ",yes\n", ",no\n", "\"yes\"", "\"no\""})
      EXPECT_EQ(text.find(word), std::string::npos) << e.path() << " has " << word;
    ++checked;
  }
  EXPECT_GT(checked, 3) << dir;
}

TEST(Cli, FilesFollowOneConvention) {
  const auto dir = fresh_dir("conventions");
  const CliResult r =
      run("study " + std::string(TRUNKFES_TEST_DATA) + "/select_coarse.toml --select --robustness --quiet -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  expect_file_conventions(dir);
  EXPECT_NE(slurp(dir / "select/ranking.csv").find(",nominal_feasible,"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The texts of a PLplot SVG figure, as drawn (its character references decoded).
std::vector<std::string> svg_texts(const std::filesystem::path& svg) {
  const std::string s = slurp(svg);
  std::vector<std::string> out;
  for (std::size_t at = s.find("<text"); at != std::string::npos; at = s.find("<text", at + 1)) {
    const std::size_t open = s.find('>', at), close = s.find("</text>", at);
    std::string text, raw = s.substr(open + 1, close - open - 1);
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] == '<') {  // a tspan: its tags dropped, its text kept
        i = raw.find('>', i);
        continue;
      }
      if (raw.compare(i, 3, "&#x") == 0) {
        const std::size_t end = raw.find(';', i);
        text += static_cast<char>(std::stoi(raw.substr(i + 3, end - i - 3), nullptr, 16));
        i = end;
      } else if (raw[i] != '\n' && raw[i] != ' ') {
        text += raw[i];
      }
    }
    out.push_back(text);
  }
  return out;
}

long count_of(const std::vector<std::string>& texts, const std::string& t) { return std::ranges::count(texts, t); }

// A PNG's width and height (px), from its IHDR chunk.
std::pair<int, int> png_size(const std::filesystem::path& png) {
  const std::string s = slurp(png);
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(s[at]) << 24) | (static_cast<unsigned char>(s[at + 1]) << 16) |
           (static_cast<unsigned char>(s[at + 2]) << 8) | static_cast<unsigned char>(s[at + 3]);
  };
  return {be32(16), be32(20)};
}

// The figures a user reads: every map panel has its axis titles, the tornado is page-wide with its
// key, and the sign sketch's words stay inside it (the hand directions and the criteria's
// differences: Cli.StudyWritesTheResultsFolder).
TEST(Cli, FiguresAreReadable) {
  const auto dir = fresh_dir("figures");
  const CliResult r =
      run("study " + std::string(TRUNKFES_TEST_DATA) + "/select_coarse.toml --select --robustness --quiet -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto top = svg_texts(dir / "select/top_sets.svg");
  EXPECT_EQ(count_of(top, "trunk roll (deg)"), 6);
  EXPECT_EQ(count_of(top, "trunk pitch (deg)"), 6);
  const auto [tw, th] = png_size(dir / "robustness/case_08_tornado.png");
  EXPECT_LE(tw, 1024);
  EXPECT_GE(th, 500);
  const auto tornado = svg_texts(dir / "robustness/case_08_tornado.svg");
  for (const char* key : {"low end", "high end", "| nominal"}) EXPECT_EQ(count_of(tornado, key), 3) << key;
  // The sketch of the angles' signs: each word ends inside the drawing (12 px DejaVu Sans, at most
  // 7.2 px a character).
  const std::string signs = slurp(dir / "report/posture_signs.svg");
  const double width = std::stod(signs.substr(signs.find("width=\"") + 7));
  for (std::size_t at = signs.find("<text x=\""); at != std::string::npos; at = signs.find("<text x=\"", at + 1)) {
    const std::size_t open = signs.find('>', at), close = signs.find("</text>", at);
    if (signs.substr(at, open - at).find("text-anchor") != std::string::npos) continue;
    const double x = std::stod(signs.substr(at + 9));
    EXPECT_LE(x + 7.2 * static_cast<double>(close - open - 1), width) << signs.substr(open + 1, close - open - 1);
  }
  std::filesystem::remove_all(dir);
}

// The page's words: the headline says it is the best case and what robustness makes of it, case
// names' group abbreviations are in the glossary, values have 4 significant digits (no 17-digit
// numbers, no "-0"), and one case is "1 case".
TEST(Cli, ReportSaysWhatItsNumbersAre) {
  const auto dir = fresh_dir("report_words");
  const std::string ref = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  const CliResult r = run("study " + ref + " --cases 8 --robustness --quiet -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string page = slurp(dir / "index.html");
  const std::size_t note = page.find("<p class=\"note\" id=\"headline-note\">");
  ASSERT_NE(note, std::string::npos);
  const std::string headline = page.substr(note, page.find("</p>", note) - note);
  for (const char* said : {"stimulated strength, 0.5&middot;Fmax", "top of the range robustness draws it from (0.26&ndash;0.5",
                           "best-case values", "case 8's load at nominal has median"})
    EXPECT_NE(headline.find(said), std::string::npos) << said << "\n" << headline;
  for (const char* group : {"<td class=\"l\">G</td>", "<td class=\"l\">IP</td>"})  // LD: in case 6, not run
    EXPECT_NE(page.find(group), std::string::npos) << group;
  // The text between tags, scripts left out (attributes and the scripts' data keep every digit):
  // 4 significant digits.
  const std::string shown = std::regex_replace(page, std::regex("<script[\\s\\S]*?</script>"), "");
  std::string text;
  for (std::size_t i = 0, depth = 0; i < shown.size(); ++i) {
    if (shown[i] == '<' && depth++ == 0) text += ' ';  // cells apart
    if (depth == 0) text += shown[i];
    if (shown[i] == '>' && depth > 0) --depth;
  }
  const std::string case8 = text.substr(text.find(" 8  ES, EO+IO, G, IP"), 80);
  EXPECT_NE(case8.find("149.9"), std::string::npos) << case8;  // the load at nominal, not floored to 149
  const std::regex decimal("[0-9]+\\.[0-9]+");
  int decimals = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), decimal); it != std::sregex_iterator(); ++it, ++decimals) {
    std::string digits = it->str();
    std::erase(digits, '.');
    digits.erase(0, digits.find_first_not_of('0'));  // leading zeros are not significant
    EXPECT_LE(digits.size(), 4u) << it->str() << " in: " << text.substr(std::max<long>(0, it->position() - 40), 60);
  }
  EXPECT_GT(decimals, 20);
  EXPECT_FALSE(std::regex_search(text, std::regex("(^|[^0-9.])-0(\\.0+)?($|[^0-9.])"))) << "a -0";
  const CliResult one = run("study " + ref + " --cases 1 --quiet -o " + (dir / "one").string());
  EXPECT_NE(one.out.find(": 1 case x 1701 postures"), std::string::npos) << one.out;
  std::filesystem::remove_all(dir);
}

TEST(Cli, StudyWritesTheResultsFolder) {
  const auto dir = fresh_dir("study"), dir1 = fresh_dir("study1");
  const CliResult r =
      run("study " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --cases 8,12 --threads 2 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  // Same bytes with one thread, figures included.
  ASSERT_EQ(
      run("study " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --cases 8,12 --threads 1 -o " + dir1.string())
          .status,
      0);
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), dir);
    EXPECT_EQ(slurp(e.path()), slurp(dir1 / rel)) << rel << " differs with 1 and 2 threads";
    ++files;
  }
  EXPECT_GT(files, 40);
  std::filesystem::remove_all(dir1);
  expect_file_conventions(dir);  // with the hand-force files of case 8
  // Each hand direction on its own scale: a colour bar (labelled N) and axis titles in every panel.
  const auto directions = svg_texts(dir / "hand_force/case_08_directions.svg");
  EXPECT_EQ(count_of(directions, "N"), 5);
  EXPECT_EQ(count_of(directions, "trunk roll (deg)"), 5);
  // Small differences between criteria: one bar a panel, the power of ten in its label.
  int difference_figures = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "criteria")) {
    if (!e.path().string().ends_with("_difference.svg")) continue;
    const auto texts = svg_texts(e.path());
    EXPECT_EQ(std::ranges::count_if(texts, [](const std::string& t) { return t.starts_with("difference (x10"); }), 2) << e.path();
    ++difference_figures;
  }
  EXPECT_GT(difference_figures, 4);
  // The interactive report: its scripts, and each case table as a script holding the CSV's own text.
  for (const char* f : {"report/report.js", "report/report.css", "report/posture_signs.svg", "report/plotly-cartesian.min.js",
                        "report/plotly-LICENSE.txt", "report/study.js", "report/case_08.js"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_EQ(slurp(dir / "report/case_08.js"),
            "trunkfesCaseTable(8, " + nlohmann::json(slurp(dir / "case_08.csv")).dump() + ");\n");
  const std::string study_js = slurp(dir / "report/study.js");
  ASSERT_EQ(study_js.rfind("trunkfesStudy(", 0), 0u);
  const auto data = nlohmann::json::parse(study_js.substr(14, study_js.size() - 14 - 3));
  EXPECT_TRUE(data["mirror"]["symmetric"].get<bool>()) << data["mirror"]["reason"];
  ASSERT_EQ(data["cases"].size(), 3u);
  EXPECT_EQ(data["cases"][1]["files"]["table"], "case_08.csv");
  EXPECT_EQ(data["cases"][1]["files"]["excitation_figures"].size(), 8u);
  EXPECT_EQ(data["cases"][1]["channel_mirror"], nlohmann::json({4, 5, 6, 7, 0, 1, 2, 3}));
  EXPECT_EQ(slurp(dir / "report/plotly-cartesian.min.js").rfind("/**\n* plotly.js (cartesian - minified) v3.7.0", 0), 0u);
  for (const char* f :
       {"summary.csv", "summary.json", "study.toml", "case_01.csv", "case_08.csv", "case_12.csv", "case_08_excitations.sto",
        "index.html", "feasible_case_08.png", "feasible_case_08.svg", "load_case_12.png", "excitation_case_08_ES_r.png",
        "summary_goals.svg", "feasible_eight_channel_cases.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_NE(slurp(dir / "index.html").find("<img src=\"feasible_case_12.png\""), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(j["cases"].size(), 3u);  // case 1 always runs
  EXPECT_EQ(j["cases"][0]["case"], 1);
  const std::string sto = slurp(dir / "case_08_excitations.sto");
  EXPECT_EQ(sto.rfind("case_08_excitations\nversion=1\nnRows=", 0), 0u);
  EXPECT_NE(sto.find("endheader\ntime\ttrunk_pitch\ttrunk_roll\tES_r"), std::string::npos);
  const std::string csv = slurp(dir / "case_08.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 81 * 21);
  // Forces along the feasible postures, as OpenSim Storage: the same rows as the excitations, and
  // each force the channel's excitation times the muscle's stimulated strength (> 0 when on).
  const StorageTable forces = read_storage_file((dir / "case_08_forces.sto").string());
  const StorageTable exc = read_storage_file((dir / "case_08_excitations.sto").string());
  EXPECT_TRUE(forces.in_degrees);
  ASSERT_EQ(forces.rows.size(), exc.rows.size());
  ASSERT_GE(forces.find_column("ES_r"), 0);
  for (std::size_t i = 0; i < forces.rows.size(); ++i) {
    EXPECT_EQ(forces.rows[i][1], exc.rows[i][1]);
    EXPECT_EQ(forces.rows[i][forces.find_column("ES_r")] > 0, exc.rows[i][exc.find_column("ES_r")] > 0) << i;
  }
  // CSV cells without artefacts: a missing value is an empty cell, never "nan" or "-0".
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find(",-0,"), std::string::npos);
  EXPECT_EQ(csv.find(",-0\n"), std::string::npos);
  EXPECT_NE(csv.find(",,"), std::string::npos);  // the unheld postures' excitations
  EXPECT_EQ(slurp(dir / "summary.csv").find("nan"), std::string::npos);
  // The OpenSim controls: every muscle, along the 0-roll pitch sweep through the held postures
  // connected to nominal, 1 deg/s; each muscle at its channel's excitation (0 outside the case).
  const StorageTable controls = read_storage_file((dir / "case_08_controls.sto").string());
  const Model model = read_osim_file(std::string(TRUNKFES_SOURCE_DIR) + "/models/seated_trunk_hip.osim");
  ASSERT_EQ(controls.columns.size(), 1 + model.muscles.size());
  EXPECT_EQ(controls.columns[0], "time");
  for (std::size_t m = 0; m < model.muscles.size(); ++m) EXPECT_EQ(controls.columns[m + 1], model.muscles[m].name);
  ASSERT_GT(controls.rows.size(), 10u);
  std::map<double, const std::vector<double>*> at_zero_roll;  // excitations.sto rows at roll 0, by pitch
  for (const auto& row : exc.rows)
    if (row[2] == 0.0) at_zero_roll[row[1]] = &row;
  const double start = at_zero_roll.begin()->first;
  EXPECT_EQ(controls.rows[0][0], 0.0);
  const int es_r = exc.find_column("ES_r"), eo_io_r = exc.find_column("EO+IO_r");
  for (std::size_t i = 0; i < controls.rows.size(); ++i) {
    const auto& c = controls.rows[i];
    if (i > 0) {
      EXPECT_EQ(c[0], controls.rows[i - 1][0] + 1.0);  // one grid degree a second, no gap
    }
    const auto found = at_zero_roll.find(start + c[0]);
    ASSERT_NE(found, at_zero_roll.end()) << "controls at t = " << c[0] << " s: no held posture there";
    const std::vector<double>& e = *found->second;
    EXPECT_EQ(c[1 + static_cast<std::size_t>(model.find_muscle("ES_r"))], e[static_cast<std::size_t>(es_r)]);
    EXPECT_EQ(c[1 + static_cast<std::size_t>(model.find_muscle("EO_r"))], e[static_cast<std::size_t>(eo_io_r)]);
    EXPECT_EQ(c[1 + static_cast<std::size_t>(model.find_muscle("IO_r"))], e[static_cast<std::size_t>(eo_io_r)]);
    EXPECT_EQ(c[1 + static_cast<std::size_t>(model.find_muscle("RA_r"))], 0.0);  // not in case 8
  }
  EXPECT_NE(run("study " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --cases 77 -o " + dir.string()).status, 0);
  std::filesystem::remove_all(dir);
}

// The reference study on a 5-degree grid (85 postures), its model path made absolute: the text of
// a study file to write anywhere.
std::string coarse_reference_text() {
  std::string text = slurp(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  text.replace(text.find("pitch_deg = { from = -25, to = 55, step = 1 }"), 45, "pitch_deg = { from = -25, to = 55, step = 5 }");
  text.replace(text.find("roll_deg = { from = 0, to = 20, step = 1 }"), 42, "roll_deg = { from = 0, to = 20, step = 5 }");
  text.replace(text.find("../models/"), 10, std::string(TRUNKFES_SOURCE_DIR) + "/models/");
  return text;
}

// `select` writes its ranking, with the proof and where the study's cases rank; `study --select`
// writes the same search into its select/ and a section of its report on it; a study file
// without [select] is refused by both.
TEST(Cli, SelectWritesTheRanking) {
  const auto dir = fresh_dir("select");
  std::string text = coarse_reference_text();
  const auto study = fresh_dir("select_study").string() + ".toml";
  std::ofstream(study) << text;
  const CliResult r = run("select " + study + " --threads 2 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("8139 sets of 25 candidates x 85 postures"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(dir / "ranking.json"));
  EXPECT_EQ(j["proof"]["admissible_sets"], 8139);
  EXPECT_EQ(j["proof"]["verdicts"], 8139 * 85);
  EXPECT_EQ(j["proof"]["verdicts_solved"].get<long>() + j["proof"]["verdicts_by_feasible_subset"].get<long>() +
                j["proof"]["verdicts_by_infeasible_relaxation"].get<long>(),
            8139 * 85);
  EXPECT_EQ(j["top"].size(), 20u);
  EXPECT_EQ(j["reference_cases"].size(), 29u);  // every case: 17 in the search, 12 placed from outside it
  EXPECT_EQ(std::count_if(j["reference_cases"].begin(), j["reference_cases"].end(),
                          [](const nlohmann::json& c) { return c.contains("in_search"); }),
            12);
  const std::string csv = slurp(dir / "ranking.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8139);
  EXPECT_EQ(csv.rfind("rank,channels,channels_per_side,feasible_postures,", 0), 0u);
  EXPECT_GE(j["pareto_front"].size(), 1u);
  for (const char* f : {"top_sets.png", "top_sets.svg", "pareto_front.png", "pareto_front.svg", "study.toml", "index.html"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The same search from `study --select` (whatever cases the study runs): the same bytes.
  const auto with_study = fresh_dir("select_with_study");
  const CliResult s = run("study " + study + " --select --cases 1,8 --threads 1 -o " + with_study.string());
  ASSERT_EQ(s.status, 0) << s.out;
  for (const char* f : {"ranking.csv", "ranking.json", "index.html", "top_sets.svg", "pareto_front.svg"})
    EXPECT_EQ(slurp(with_study / "select" / f), slurp(dir / f)) << f;
  const std::string report = slurp(with_study / "index.html");
  const std::string best = j["top"][0]["channels"].get<std::string>();
  EXPECT_NE(report.find("<section id=\"select\">"), std::string::npos);
  EXPECT_NE(report.find("<td class=\"l\">" + best + "</td>"), std::string::npos) << best;
  EXPECT_NE(report.find("src=\"select/top_sets.png\""), std::string::npos);
  EXPECT_NE(s.out.find("select: 8139 sets x 85 postures"), std::string::npos) << s.out;
  // Without [select]: an error naming the file, nothing written.
  std::string plain = text.substr(0, text.find("[select]"));
  std::ofstream(study) << plain;
  const auto other = fresh_dir("select_none");
  const CliResult e = run("select " + study + " -o " + other.string());
  EXPECT_EQ(e.status, 1);
  EXPECT_NE(e.out.find(study + ": no [select] section"), std::string::npos) << e.out;
  const CliResult es = run("study " + study + " --select -o " + other.string());
  EXPECT_EQ(es.status, 2);
  EXPECT_NE(es.out.find("--select: " + study + " has no [select] section"), std::string::npos) << es.out;
  EXPECT_FALSE(std::filesystem::exists(other));
  std::filesystem::remove(study);
  std::filesystem::remove_all(with_study);
}

// `robustness` writes its folder: summary.json with every case's nominal, worst case and
// bands (the nominal the study's own), the probability and sample tables (probabilities in [0, 1],
// one row per posture and sample), figures and index.html; the same bytes for 1 and 3 threads;
// `study --robustness` writes the same folder inside the study's with a report section; without
// [robustness] an error naming the file and nothing written.
TEST(Cli, RobustnessWritesItsFolder) {
  const auto dir = fresh_dir("robustness");
  const std::string text = coarse_reference_text();
  const auto study = fresh_dir("robustness_study").string() + ".toml";
  std::ofstream(study) << text;
  const CliResult r = run("robustness " + study + " --samples 60 --threads 1 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 case x 60 samples x 85 postures"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  ASSERT_EQ(j["cases"].size(), 1u);
  const auto& c = j["cases"][0];
  EXPECT_EQ(c["case"], 8);
  EXPECT_EQ(j["samples"], 60);
  EXPECT_EQ(j["parameters"].size(), 6u);
  EXPECT_FALSE(c["worst_case_exact"].get<bool>());  // strength per muscle, tied channels
  EXPECT_EQ(c["tornado"].size(), 6u);
  const auto& band = c["samples"]["feasible_percent_of_grid"];
  EXPECT_LE(band["p5"].get<double>(), band["median"].get<double>());
  EXPECT_LE(band["median"].get<double>(), band["p95"].get<double>());
  // The report says where the nominal strength (0.5 Fmax) sits: the top of the 0.26-0.5 range.
  EXPECT_NE(slurp(dir / "index.html")
                .find("The nominal stimulated strength, 0.5&middot;Fmax, is the top of the range of "
                      "&lsquo;stimulated strength&rsquo; (0.26&ndash;0.5)"),
            std::string::npos);
  // The nominal model is the study's case 8 (the case table's feasible rows).
  const auto plain_dir = fresh_dir("robustness_plain");
  ASSERT_EQ(run("study " + study + " --cases 1,8 --threads 2 -o " + plain_dir.string()).status, 0);
  const auto summary = nlohmann::json::parse(slurp(plain_dir / "summary.json"));
  int found = 0;
  for (const auto& s : summary["cases"])
    if (s["case"] == 8) {
      EXPECT_EQ(s["feasible_postures"], c["nominal"]["feasible_count"]) << s.dump();
      EXPECT_EQ(s["load_at_nominal_N"], c["nominal"]["load_at_nominal_N"]) << s.dump();
      ++found;
    }
  EXPECT_EQ(found, 1);
  std::istringstream prob(slurp(dir / "case_08_probability.csv"));
  std::string line;
  std::getline(prob, line);
  EXPECT_EQ(line, "pitch_deg,roll_deg,probability_held,nominal_held,worst_case_held");
  int rows = 0;
  while (std::getline(prob, line)) {
    ++rows;
    std::istringstream in(line);
    std::string pitch, roll, p;
    std::getline(in, pitch, ',');
    std::getline(in, roll, ',');
    std::getline(in, p, ',');
    EXPECT_GE(std::stod(p), 0.0);
    EXPECT_LE(std::stod(p), 1.0);
  }
  EXPECT_EQ(rows, 85);
  const std::string samples = slurp(dir / "case_08_samples.csv");
  EXPECT_EQ(std::count(samples.begin(), samples.end(), '\n'), 61);
  for (const char* f :
       {"case_08_probability.png", "case_08_tornado.svg", "case_08_load_distribution.png", "index.html", "study.toml"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // Any thread count, the same bytes; and inside the study's folder.
  const auto three = fresh_dir("robustness_three");
  ASSERT_EQ(run("robustness " + study + " --samples 60 --threads 3 -o " + three.string()).status, 0);
  for (const char* f :
       {"summary.json", "case_08_probability.csv", "case_08_samples.csv", "case_08_probability.svg", "index.html"})
    EXPECT_EQ(slurp(three / f), slurp(dir / f)) << f;
  std::string sixty = text;
  sixty.replace(sixty.find("samples = 1000"), 14, "samples = 60");
  std::ofstream(study) << sixty;
  const auto with_study = fresh_dir("robustness_with_study");
  const CliResult s = run("study " + study + " --robustness --cases 1,8 --threads 2 -o " + with_study.string());
  ASSERT_EQ(s.status, 0) << s.out;
  for (const char* f : {"summary.json", "case_08_samples.csv", "case_08_tornado.svg"})
    EXPECT_EQ(slurp(with_study / "robustness" / f), slurp(dir / f)) << f;
  const std::string report = slurp(with_study / "index.html");
  EXPECT_NE(report.find("<section id=\"robustness\">"), std::string::npos);
  EXPECT_NE(report.find("src=\"robustness/case_08_probability.png\""), std::string::npos);
  // Without [robustness].
  std::string none = text;
  none.erase(none.find("[robustness]"), none.find("[segments]") - none.find("[robustness]"));
  std::ofstream(study) << none;
  const auto other = fresh_dir("robustness_none");
  const CliResult e = run("robustness " + study + " -o " + other.string());
  EXPECT_EQ(e.status, 1);
  EXPECT_NE(e.out.find(study + ": no [robustness] section"), std::string::npos) << e.out;
  const CliResult es = run("study " + study + " --robustness -o " + other.string());
  EXPECT_EQ(es.status, 2);
  EXPECT_FALSE(std::filesystem::exists(other));
  std::filesystem::remove(study);
  for (const auto& d : {dir, plain_dir, three, with_study}) std::filesystem::remove_all(d);
}

// [outputs] hand_force maps the hand-force polytopes: hand_force.csv has every case and
// posture, its lift the case table's maximum load to the last digit; the polygons' vertices, the
// 3D polytopes (JSON), the figures and a report section. A polytope posture outside the model is
// refused before the study runs, naming the key.
TEST(Cli, StudyMapsHandForceInEveryDirection) {
  const auto dir = fresh_dir("hand_force");
  const auto study = fresh_dir("hand_force_study").string() + ".toml";
  std::ofstream(study) << coarse_reference_text();
  const CliResult r = run("study " + study + " --cases 1,8 --threads 2 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream csv(slurp(dir / "hand_force" / "hand_force.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "case,pitch_deg,roll_deg,held_unloaded,lift_N,push_N,pull_N,push_right_N,push_left_N,"
            "sagittal_status,sagittal_vertices,sagittal_area_N2");
  std::map<std::tuple<int, std::string, std::string>, std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    if (line.back() == ',') cells.emplace_back();
    ASSERT_EQ(cells.size(), 12u) << line;
    rows[{std::stoi(cells[0]), cells[1], cells[2]}] = cells;
  }
  // The case tables: max_load_N per posture.
  int compared = 0;
  for (int id : {1, 8}) {
    std::istringstream table(slurp(dir / (id == 1 ? "case_01.csv" : "case_08.csv")));
    std::getline(table, line);
    std::vector<std::string> head;
    std::istringstream h(line);
    for (std::string cell; std::getline(h, cell, ',');) head.push_back(cell);
    const auto col = [&](const std::string& n) { return std::find(head.begin(), head.end(), n) - head.begin(); };
    const auto pitch = col("pitch_deg"), roll = col("roll_deg"), feasible = col("feasible"), load = col("max_load_N");
    ASSERT_LT(load, static_cast<long>(head.size()));
    while (std::getline(table, line)) {
      std::vector<std::string> cells;
      std::istringstream in(line);
      for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
      const auto& hf = rows.at({id, cells[pitch], cells[roll]});
      EXPECT_EQ(hf[3], cells[feasible] == "1" ? "1" : "0");
      if (cells[feasible] == "1") {
        EXPECT_EQ(hf[4], cells[load]) << line;
        EXPECT_EQ(hf[9], "bounded");
        EXPECT_GE(std::stoi(hf[10]), 3);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 20);
  const auto polytopes = nlohmann::json::parse(slurp(dir / "hand_force" / "case_08_polytopes.json"));
  ASSERT_EQ(polytopes["postures"].size(), 3u);
  EXPECT_EQ(polytopes["postures"][0]["status"], "bounded");
  EXPECT_GT(polytopes["postures"][0]["vertices"].size(), 8u);
  EXPECT_GT(polytopes["postures"][0]["volume_N3"].get<double>(), 0.0);
  EXPECT_NE(slurp(dir / "hand_force" / "case_08_sagittal.csv").find("8,0,0,0,"), std::string::npos);
  for (const char* f :
       {"case_01_directions.png", "case_08_sagittal.svg", "case_08_polytope_1_sagittal.png", "case_08_polytope_3_transverse.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir / "hand_force" / f)) << f;
  const std::string report = slurp(dir / "index.html");
  EXPECT_NE(report.find("<section id=\"hand-force\">"), std::string::npos);
  EXPECT_NE(report.find("src=\"hand_force/case_08_polytope_2_frontal.png\""), std::string::npos);

  std::string outside = coarse_reference_text();
  const std::string listed = "hand_force_postures = [[0, 0], [30, 0], [0, 15]]";
  outside.replace(outside.find(listed), listed.size(), "hand_force_postures = [[0, 0], [170, 0]]");
  std::ofstream(study) << outside;
  const auto refused = fresh_dir("hand_force_refused");
  const CliResult bad = run("study " + study + " --cases 8 -o " + refused.string());
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find(study + ": outputs.hand_force_postures: "), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(refused));
  std::filesystem::remove(study);
  std::filesystem::remove_all(dir);
}

// [outputs] compare_criteria solves the excitation-map cases under the other criteria:
// criteria.csv holds every case and criterion, each criterion's excitations measured by all three
// (each lowest by its own measure), the same postures held; the figures and a report section.
TEST(Cli, StudyComparesRecruitmentCriteria) {
  const auto dir = fresh_dir("criteria");
  std::string text = coarse_reference_text();
  const std::string listed = "compare_criteria = [\"sum_of_cubes\", \"min_max\"]";  // the reference's own, reordered
  text.replace(text.find(listed), listed.size(), "compare_criteria = [\"min_max\", \"sum_of_cubes\"]");
  const auto study = fresh_dir("criteria_study").string() + ".toml";
  std::ofstream(study) << text;
  const CliResult r = run("study " + study + " --cases 1,8,12 --threads 2 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream csv(slurp(dir / "criteria" / "criteria.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("case,criterion,held_postures,mean_sum_squared_stress,mean_sum_cubed_stress,mean_max_excitation,", 0), 0u);
  std::map<std::pair<int, std::string>, std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::istringstream in(line);
    std::string id, criterion, cell;
    std::getline(in, id, ',');
    std::getline(in, criterion, ',');
    std::vector<double> v;
    while (std::getline(in, cell, ',')) v.push_back(std::stod(cell));
    rows[{std::stoi(id), criterion}] = v;
  }
  ASSERT_EQ(rows.size(), 6u);  // cases 8 and 12 (case 1 is not an excitation case), three criteria
  for (int id : {8, 12}) {
    const auto& sq = rows.at({id, "sum_of_squares"});
    const auto& cu = rows.at({id, "sum_of_cubes"});
    const auto& mm = rows.at({id, "min_max"});
    EXPECT_EQ(sq[0], cu[0]);  // held postures
    EXPECT_EQ(sq[0], mm[0]);
    EXPECT_GT(sq[0], 0);
    EXPECT_LE(sq[1], cu[1] * (1 + 1e-9));  // each criterion lowest by its own measure
    EXPECT_LE(sq[1], mm[1] * (1 + 1e-9));
    EXPECT_LE(cu[2], sq[2] * (1 + 1e-9));
    EXPECT_LE(cu[2], mm[2] * (1 + 1e-9));
    EXPECT_LE(mm[3], sq[3] * (1 + 1e-7));
    EXPECT_LE(mm[3], cu[3] * (1 + 1e-7));
    EXPECT_EQ(sq[5], 0.0);  // the study's own criterion against itself
    EXPECT_GT(cu[5], 0.0);
  }
  for (const char* f : {"case_08_ES_r.png", "case_08_ES_r.svg", "case_08_ES_r_difference.png", "case_12_QL_l.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir / "criteria" / f)) << f;
  const std::string report = slurp(dir / "index.html");
  EXPECT_NE(report.find("<section id=\"criteria\">"), std::string::npos);
  EXPECT_NE(report.find("src=\"criteria/case_08_ES_r_difference.png\""), std::string::npos);
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(summary["criterion"], "sum_of_squares");
  std::filesystem::remove(study);
  std::filesystem::remove_all(dir);
}

// A case that does not hold the nominal posture has no range from it: the printed
// table says "-" and why, not "nan".
TEST(Cli, StudyTableMarksRangesFromAnUnheldNominal) {
  const auto dir = fresh_dir("study14");
  // Case 6 (LD in place of ES) cannot hold the upright posture in the reference study.
  const CliResult r = run("study " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --cases 6 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(-: the case does not hold the nominal posture"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

// A study says its size before it starts, and one that would need more memory than the
// machine has is refused (exit 1, nothing written) unless --force.
TEST(Cli, StudySaysItsSizeAndRefusesWhatCannotFit) {
  const auto dir = fresh_dir("study_size");
  const CliResult r = run("study " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --cases 8 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("study reference: 2 cases x 1701 postures; estimated "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" of memory, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" on disk"), std::string::npos) << r.out;
  // 8e9 postures: the figures' maps alone would take terabytes.
  std::string text = slurp(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  text.replace(text.find("model = \"../models/"), 19, "model = \"" + std::string(TRUNKFES_MODELS_DIR) + "/");
  text.replace(text.find("pitch_deg = { from = -25, to = 55, step = 1 }"), 45,
               "pitch_deg = { from = -25, to = 55, step = 0.001 }");
  text.replace(text.find("roll_deg = { from = 0, to = 20, step = 1 }"), 42, "roll_deg = { from = 0, to = 20, step = 0.0002 }");
  const auto study = std::filesystem::temp_directory_path() / ("trunkfes_huge_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(study) << text;
  const auto huge = fresh_dir("study_huge");
  const CliResult refused = run("study " + study.string() + " --cases 8 -o " + huge.string());
  EXPECT_EQ(refused.status, 1) << refused.out;
  EXPECT_NE(refused.out.find("x 8000180001 postures"), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("trunkfes: error: study reference needs an estimated "), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("of memory"), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("--force"), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(huge));
  for (const auto& e : std::filesystem::directory_iterator(huge.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("." + huge.filename().string() + ".staging"), std::string::npos) << e.path();
  std::filesystem::remove(study);
  std::filesystem::remove_all(dir);
}

// The built-in model and study are compiled in, byte for byte the committed files, and the binary
// needs no source tree: export-model and verify run from an empty folder elsewhere, and the model
// written from the built-in one equals the one written from the file (its credits line aside).
TEST(Cli, BuiltinModelIsCompiledInAndNeedsNoSourceTree) {
  EXPECT_EQ(std::string(builtin_seated_model_osim()), slurp(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim"));
  EXPECT_EQ(std::string(builtin_reference_study_toml()), slurp(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml"));
  const auto dir = fresh_dir("builtin");
  std::filesystem::create_directories(dir);
  const std::string in_dir = "cd " + dir.string() + " && " + TRUNKFES_CLI + " ";
  auto shell = [](const std::string& cmd) { return WEXITSTATUS(std::system((cmd + " > /dev/null 2>&1").c_str())); };
  ASSERT_EQ(shell(in_dir + "export-model -o builtin.osim"), 0);
  ASSERT_EQ(run("export-model " + std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim -o " + (dir / "file.osim").string())
                .status,
            0);
  auto without_credits = [](std::string text) {
    const auto a = text.find("<credits>"), b = text.find("</credits>");
    return a == std::string::npos || b == std::string::npos ? text : text.erase(a, b - a);
  };
  const std::string builtin = slurp(dir / "builtin.osim");
  EXPECT_NE(builtin.find("<credits>Written by trunkfes export-model from the built-in seated trunk-hip model"),
            std::string::npos);
  EXPECT_EQ(without_credits(builtin), without_credits(slurp(dir / "file.osim")));
  EXPECT_EQ(shell(in_dir + "verify -o v"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "v" / "verification.csv"));
  std::filesystem::remove_all(dir);
}

// export-model with a study: the study's posture becomes the default pose of the written model.
TEST(Cli, ExportModelWritesTheStudyPosture) {
  const auto dir = fresh_dir("export");
  const std::string ref = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  const CliResult r = run("export-model --study " + ref + " --pitch 30 --roll 10 -o " + (dir / "seated.osim").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("36 muscles"), std::string::npos) << r.out;
  const Model m = read_osim_file((dir / "seated.osim").string());
  const StudyDefinition study = read_study_file(ref);
  std::vector<double> q;
  apply_posture(m, make_study_setup(m, study).configuration, 30 * M_PI / 180, 10 * M_PI / 180, q);
  const std::vector<double> d = m.default_coordinates();
  for (std::size_t k = 0; k < q.size(); ++k) EXPECT_NEAR(d[k], q[k], 1e-15) << m.coordinates[k].name;
  EXPECT_NEAR(m.coordinates[m.find_coordinate("pelvic_pitch")].default_value, 30.0 / 3.22 * M_PI / 180, 1e-15);
  // Gravity is the seat's: turned by the study's seated pelvic tilt.
  const Model built_in = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  EXPECT_NEAR((m.gravity - make_study_setup(built_in, study).gravity_nominal).norm(), 0.0, 1e-14);
  const double tilt_deg = study.seated.configuration.pelvic_tilt * 180 / M_PI;
  EXPECT_GT(tilt_deg, 0.5);  // a tilt there is, so the turn is seen
  EXPECT_NEAR(std::acos(m.gravity.normalized().dot(built_in.gravity.normalized())) * 180 / M_PI, tilt_deg, 1e-9);
  std::filesystem::remove_all(dir);
}

// calibrate: the scan, the chosen value and its findings printed; scan.csv, calibration.json and the
// figure written; the same bytes whatever the thread count; a study without [calibration] refused.
TEST(Cli, CalibrateScansThePelvicTiltAgainstTheHeadlineResults) {
  const auto dir = fresh_dir("calibrate"), dir1 = fresh_dir("calibrate1");
  std::string text = coarse_reference_text();
  const std::string scan = "from = -10\nto = 30\nstep = 0.5";
  ASSERT_NE(text.find(scan), std::string::npos);
  text.replace(text.find(scan), scan.size(), "from = 0\nto = 10\nstep = 2");
  const auto study = std::filesystem::temp_directory_path() / ("trunkfes_calibrate_" + std::to_string(::getpid()) + ".toml");
  { std::ofstream(study) << text; }
  const CliResult r = run("calibrate " + study.string() + " --threads 2 -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* s : {"6 values x 2 cases", "sensitivity at the chosen values",
                        "chosen: seated_pelvic_tilt_deg = ", "case 8 load_at_nominal_n", "hand load at the nominal posture"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  for (const char* f : {"scan.csv", "calibration.json", "study.toml", "calibration_scan.png", "calibration_scan.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  const auto j = nlohmann::json::parse(slurp(dir / "calibration.json"));
  EXPECT_EQ(j["targets"].size(), 7u);
  EXPECT_EQ(j["unknowns"][0]["setting"], "seated_pelvic_tilt_deg");
  EXPECT_EQ(j["sensitivity"].size(), 4u);
  ASSERT_EQ(run("calibrate " + study.string() + " --threads 1 --no-figures -o " + dir1.string()).status, 0);
  EXPECT_EQ(slurp(dir / "scan.csv"), slurp(dir1 / "scan.csv"));
  EXPECT_EQ(slurp(dir / "calibration.json"), slurp(dir1 / "calibration.json"));
  const CliResult none =
      run("calibrate " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/literature_strength.toml -o " + (dir / "x").string());
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.out.find("no [calibration] section: nothing to calibrate"), std::string::npos) << none.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
  std::filesystem::remove(study);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir1);
}

// Left out, the study is the reference study (here the checkout's, the binary being in its build
// tree), said on stderr; the answer is the one the file gives when named. The same for track, whose
// one file is then the motion.
TEST(Cli, NoStudyGivenIsTheReferenceStudy) {
  const std::string ref = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  const CliResult named = run("posture " + ref + " --case 8 --pitch 10 --roll 0");
  const CliResult left_out = run("posture --case 8 --pitch 10 --roll 0");
  ASSERT_EQ(named.status, 0) << named.out;
  ASSERT_EQ(left_out.status, 0) << left_out.out;
  const std::string said = "trunkfes: no study file given: the reference study, " + ref + "\n";
  ASSERT_EQ(left_out.out.substr(0, said.size()), said);
  EXPECT_EQ(left_out.out.substr(said.size()), named.out);
  const std::string motion = std::string(TRUNKFES_SOURCE_DIR) + "/studies/forward_reach.mot";
  const CliResult track_named = run("track " + ref + " " + motion + " --case 8");
  const CliResult track_left_out = run("track " + motion + " --case 8");
  ASSERT_EQ(track_named.status, 0) << track_named.out;
  EXPECT_EQ(track_left_out.out, said + track_named.out);
}

TEST(Cli, PostureReportsTheSolution) {
  const CliResult r = run("posture " + std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml --case 8 --pitch 10 --roll 0");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* s : {"required active", "excitation", "ES_r", "lumbar constraint moments", "maximum hand load"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

// The tracked frames' .sto reads back (our reader) with a row per frame, the
// same bytes for 1 and 2 threads, and holdable frames have excitations in [0, 1].
TEST(Cli, TrackWritesFramesAsStorage) {
  const auto dir = fresh_dir("track");
  const std::string src = TRUNKFES_SOURCE_DIR;
  const std::string args = "track " + src + "/studies/reference.toml " + src + "/studies/forward_reach.mot --case 8 ";
  const CliResult r = run(args + "--threads 2 -o " + (dir / "t2.sto").string());
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_EQ(run(args + "--threads 1 -o " + (dir / "t1.sto").string()).status, 0);
  EXPECT_EQ(slurp(dir / "t1.sto"), slurp(dir / "t2.sto"));
  const StorageTable t = read_storage_file((dir / "t2.sto").string());
  const StorageTable m = read_storage_file(src + "/studies/forward_reach.mot");
  ASSERT_EQ(t.rows.size(), m.rows.size());
  EXPECT_TRUE(t.in_degrees);
  const int held = t.find_column("holdable"), es = t.find_column("ES_r");
  ASSERT_GE(held, 0);
  ASSERT_GE(es, 0);
  int n_held = 0;
  for (std::size_t f = 0; f < t.rows.size(); ++f) {
    EXPECT_EQ(t.rows[f][1], m.rows[f][1]);  // pitch carried through as read (no 7.608499999999999)
    EXPECT_EQ(t.rows[f][2], m.rows[f][2]);
    n_held += t.rows[f][static_cast<std::size_t>(held)] == 1.0;
    for (std::size_t k = static_cast<std::size_t>(es); k < t.columns.size(); ++k) {
      EXPECT_GE(t.rows[f][k], 0.0);
      EXPECT_LE(t.rows[f][k], 1.0);
    }
  }
  EXPECT_NE(r.out.find(std::to_string(n_held) + " of " + std::to_string(t.rows.size()) + " frames holdable"), std::string::npos)
      << r.out;
  // Beside the frames, OpenSim's controls: the held frames at the motion's times, every muscle.
  const StorageTable controls = read_storage_file((dir / "t2_controls.sto").string());
  ASSERT_EQ(controls.rows.size(), static_cast<std::size_t>(n_held));
  EXPECT_FALSE(controls.in_degrees);
  std::size_t c = 0;
  for (std::size_t f = 0; f < t.rows.size(); ++f) {
    if (t.rows[f][static_cast<std::size_t>(held)] != 1.0) continue;
    EXPECT_EQ(controls.rows[c][0], m.rows[f][0]);  // the motion's own time
    EXPECT_EQ(controls.rows[c][static_cast<std::size_t>(controls.find_column("ES_l"))],
              t.rows[f][static_cast<std::size_t>(t.find_column("ES_l"))]);
    ++c;
  }
  // Units never guessed: the same motion without its inDegrees line is refused unless
  // --degrees or --radians says which; a contradiction, or radians beyond 2 pi, are errors.
  std::string text = slurp(src + "/studies/forward_reach.mot");
  const auto at = text.find("inDegrees=yes\n");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir / "bare.mot") << text.substr(0, at) + text.substr(at + 14);
  const std::string bare = "track " + src + "/studies/reference.toml " + (dir / "bare.mot").string() + " --case 8 ";
  const CliResult unknown = run(bare);
  EXPECT_EQ(unknown.status, 1);
  EXPECT_NE(unknown.out.find("bare.mot: no 'inDegrees' line in the header"), std::string::npos) << unknown.out;
  EXPECT_EQ(run(bare + "--degrees -o " + (dir / "t3.sto").string()).status, 0);
  EXPECT_EQ(slurp(dir / "t3.sto"), slurp(dir / "t2.sto"));
  const CliResult as_radians = run(bare + "--radians");
  EXPECT_EQ(as_radians.status, 1);
  EXPECT_NE(as_radians.out.find("is beyond 2 pi, impossible in radians"), std::string::npos) << as_radians.out;
  const CliResult contradiction = run(args + "--radians");
  EXPECT_EQ(contradiction.status, 2);
  EXPECT_NE(contradiction.out.find("its header says inDegrees=yes, but --radians was given"), std::string::npos)
      << contradiction.out;
  std::filesystem::remove_all(dir);
}

// bench at one repetition reports the run's own time (it printed "0.00 us ... met" and "infx faster").
TEST(Cli, BenchReportsTimesAtOneRepetition) {
  const CliResult r = run("bench --repetitions 1 --min-time 0.01 --skip-select");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find(" 0.00 us"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("infx"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seated trunk-hip model"), std::string::npos) << r.out;
  // No noise: IPOPT's lines for options it lacks, the library's build warning.
  for (const char* noise : {"Tried to set Option", "not a valid option", "***WARNING***"})
    EXPECT_EQ(r.out.find(noise), std::string::npos) << noise << "\n" << r.out;
}

// A results folder is complete or absent: a run killed at any
// point (SIGINT or SIGTERM, during the solves or the figures) leaves the
// previous results byte for byte and no staging folder; a finished rerun
// replaces the folder whole; targets that are not results folders are refused.
std::map<std::string, std::string> folder_bytes(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[std::filesystem::relative(e.path(), dir).string()] = slurp(e.path());
  return files;
}

std::vector<std::string> strays(const std::filesystem::path& parent) {
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::directory_iterator(parent))
    if (e.path().filename().string().find(".staging-") != std::string::npos ||
        e.path().filename().string().find(".old-") != std::string::npos)
      found.push_back(e.path().filename().string());
  return found;
}

// A study with one side ([study] sides = ["r"]): each channel is one per side, in the printed
// table, summary.csv and summary.json (the table once divided by two whatever the sides).
TEST(Cli, ChannelsPerSideFollowTheStudysSides) {
  const auto dir = fresh_dir("one_side");
  std::filesystem::create_directories(dir);
  const auto study = dir / "toy.toml";
  std::ofstream(study) << test::toy_study();
  const CliResult r = run("study " + study.string() + " --threads 1 -o " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  // case 1 has two channels (back, flexor) on its one side
  EXPECT_NE(r.out.find("\n   1              2 "), std::string::npos) << r.out;
  const std::string csv = slurp(dir / "out" / "summary.csv");
  EXPECT_NE(csv.find("\n1,\"\",2,\"back_r flexor_r\","), std::string::npos) << csv;
  EXPECT_NE(slurp(dir / "out" / "summary.json").find("\"channels_per_side\": 2"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Cli, ResultsFolderIsCompleteOrAbsent) {
  const auto parent = fresh_dir("killed");
  std::filesystem::create_directories(parent);
  const auto out = parent / "out";
  const std::string study = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  auto launch = [&] {
    const pid_t pid = fork();
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      dup2(devnull, 1);
      dup2(devnull, 2);
      execl(TRUNKFES_CLI, TRUNKFES_CLI, "study", study.c_str(), "-o", out.c_str(), "--cases", "8", "--threads", "2",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  // A killed first run leaves nothing.
  {
    const pid_t pid = launch();
    usleep(200000);
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_TRUE(strays(parent).empty());
  }
  int status = 0;
  waitpid(launch(), &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto complete = folder_bytes(out);
  ASSERT_GT(complete.size(), 20u);
  EXPECT_EQ(complete.count(".trunkfes-results"), 1u);
  // Reruns into it, killed in each phase: solving (a case table begun), the summaries written
  // (figures being drawn), the report being written (report/ begun). Each kill waits for its
  // phase's file in the staging folder, so a busy machine cannot move it past the end.
  int killed = 0;
  for (const char* phase : {"case_08.csv", "summary.json", "report"}) {
    for (const int sig : {SIGINT, SIGTERM}) {
      const pid_t pid = launch();
      const auto staged = parent / (".out.staging-" + std::to_string(pid)) / phase;
      while (!std::filesystem::exists(staged) && waitpid(pid, &status, WNOHANG) == 0) usleep(200);
      if (kill(pid, sig) == 0) waitpid(pid, &status, 0);
      killed += WIFSIGNALED(status);
      EXPECT_TRUE(folder_bytes(out) == complete) << "killed at " << phase << " by signal " << sig;
      EXPECT_TRUE(strays(parent).empty()) << "killed at " << phase << " by signal " << sig;
    }
  }
  EXPECT_GE(killed, 5);  // (one may finish first; its folder is then the same complete one)
  // SIGKILL cannot be caught: the staging folder stays until the next run into the same target
  // removes it; results moved aside by a commit() killed between its renames are put back.
  {
    const pid_t pid = launch();
    const auto staged = parent / (".out.staging-" + std::to_string(pid)) / "summary.json";
    while (!std::filesystem::exists(staged) && waitpid(pid, &status, WNOHANG) == 0) usleep(200);
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    EXPECT_TRUE(folder_bytes(out) == complete);
    EXPECT_EQ(strays(parent), std::vector<std::string>{".out.staging-" + std::to_string(pid)});
    const pid_t gone = fork();  // a PID that has surely ended
    if (gone == 0) _exit(0);
    waitpid(gone, &status, 0);
    const auto aside = parent / (".out.old-" + std::to_string(gone));
    std::filesystem::rename(out, aside);  // as if killed between commit()'s two renames
    EXPECT_EQ(run("study " + study + " -o " + (parent / "other").string() + " --cases 12").status, 0);
    EXPECT_FALSE(std::filesystem::exists(out));  // another target's run leaves these alone
    EXPECT_EQ(strays(parent).size(), 2u);
    const auto v = run("study " + study + " -o " + out.string() + " --cases 8 --threads 2");
    EXPECT_EQ(v.status, 0) << v.out;
    EXPECT_TRUE(folder_bytes(out) == complete);  // put back, then replaced by the same results
    EXPECT_TRUE(strays(parent).empty()) << strays(parent).size();
    std::filesystem::remove_all(parent / "other");
  }
  // A finished rerun with other cases replaces the folder whole: no case 8 files stay.
  EXPECT_EQ(run("study " + study + " -o " + out.string() + " --cases 12").status, 0);
  EXPECT_FALSE(std::filesystem::exists(out / "case_08.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "case_12.csv"));
  // Targets that are not results folders, checked before any work.
  std::ofstream(parent / "afile") << "x";
  const auto a = run("study " + study + " -o " + (parent / "afile").string());
  EXPECT_EQ(a.status, 1);
  EXPECT_NE(a.out.find("afile: exists and is not a folder"), std::string::npos) << a.out;
  std::filesystem::create_directories(parent / "mine");
  std::ofstream(parent / "mine" / "notes.txt") << "keep";
  const auto m = run("study " + study + " -o " + (parent / "mine").string());
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.out.find("is not a trunkfes results folder"), std::string::npos) << m.out;
  EXPECT_EQ(slurp(parent / "mine" / "notes.txt"), "keep");
  const auto e = run("study " + study + " -o ''");
  EXPECT_NE(e.out.find("the output folder is empty"), std::string::npos) << e.out;
  const auto self = run("study " + study + " -o " + std::string(TRUNKFES_SOURCE_DIR) + "/studies");
  EXPECT_NE(self.out.find("holds the input"), std::string::npos) << self.out;
  EXPECT_TRUE(strays(parent).empty());
  std::filesystem::remove_all(parent);
}

// `export-controller`: the table as JSON and a C header, the runtime beside them, the
// interpolation error; the same bytes for any thread count; an unknown case refused.
// A grid of a single roll (or pitch) has no cell to interpolate a table in: refused before the
// work (exit 1, the file and why), no folder left; it used to crash printing the empty table.
TEST(Cli, ExportControllerRefusesAGridOfOneRoll) {
  std::string text = coarse_reference_text();
  text.replace(text.find("roll_deg = { from = 0, to = 20, step = 5 }"), 42, "roll_deg = { from = 0, to = 0, step = 5 }");
  const auto study = fresh_dir("controller_one_roll").string() + ".toml";
  std::ofstream(study) << text;
  const auto dir = fresh_dir("controller_one_roll_out");
  const CliResult r = run("export-controller " + study + " --case 8 -o " + dir.string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(study + ": [grid]: a controller's lookup table interpolates between grid nodes and needs at least two "
                               "pitches and two rolls; the grid has 17 pitch and 1 roll value"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir));
  std::filesystem::remove(study);
}

TEST(Cli, ExportControllerWritesTheTableAndTheRuntime) {
  const std::string text =
      coarse_reference_text() + "\n[[controller.channel]]\nname = \"ES_r\"\nshape = \"smooth\"\nthreshold_us = 30\n";
  const auto study = fresh_dir("controller_study").string() + ".toml";
  std::ofstream(study) << text;
  const auto one = fresh_dir("controller_1"), three = fresh_dir("controller_3");
  const CliResult r = run("export-controller " + study + " --case 8 --threads 1 -o " + one.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("8 channels x 85 nodes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("roll mirrored"), std::string::npos) << r.out;
  ASSERT_EQ(run("export-controller " + study + " --case 8 --threads 3 -o " + three.string()).status, 0);
  for (const char* f : {"controller.json", "controller_case_08.h", "trunkfes_controller.h", "trunkfes_controller.c",
                        "interpolation_error.csv", "interpolation_error.svg", "moment_residual.svg"})
    EXPECT_EQ(slurp(one / f), slurp(three / f)) << f;
  EXPECT_EQ(slurp(one / "trunkfes_controller.c"), slurp(std::string(TRUNKFES_SOURCE_DIR) + "/runtime/trunkfes_controller.c"));
  const auto j = nlohmann::json::parse(slurp(one / "controller.json"));
  EXPECT_EQ(j["format"], "trunkfes-controller");
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["case"]["id"], 8);
  EXPECT_EQ(j["grid"]["pitch"]["count"], 17);
  EXPECT_EQ(j["grid"]["roll"]["step_deg"], 5.0);
  EXPECT_EQ(j["study"]["fnv1a64"].get<std::string>().size(), 16u);
  EXPECT_TRUE(j["mirror_roll"].get<bool>());
  ASSERT_EQ(j["channels"].size(), 8u);
  EXPECT_EQ(j["channels"][0]["name"], "ES_r");
  EXPECT_EQ(j["channels"][0]["mirror"], "ES_l");
  EXPECT_EQ(j["channels"][0]["muscles"][0], "ES_r");
  EXPECT_EQ(j["channels"][0]["recruitment"]["shape"], "smooth");
  EXPECT_EQ(j["channels"][1]["recruitment"]["threshold_us"], 20.0);
  ASSERT_EQ(j["excitation"].size(), 85u);
  // Pulse widths are the excitations through the curves: linear for EO+IO_r, the smooth S for ES_r.
  int on = 0;
  for (std::size_t k = 0; k < 85; ++k) {
    const double es = j["excitation"][k][0], eo = j["excitation"][k][1];
    const double w_es = j["pulse_width_us"][k][0], w_eo = j["pulse_width_us"][k][1];
    EXPECT_NEAR(w_eo, eo > 0 ? 20 + 180 * eo : 0.0, 1e-9);
    EXPECT_NEAR(w_es, es > 0 ? 30 + 170 * std::acos(1 - 2 * es) / M_PI : 0.0, 1e-9);
    on += j["in_region"][k].get<int>() && es > 0;
  }
  EXPECT_GT(on, 10);
  std::istringstream csv(slurp(one / "interpolation_error.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("pitch_deg,roll_deg,exact_held,moment_residual_Nm,max_error,error_ES_r,", 0), 0u) << line;
  long rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, j["interpolation_error"]["cells_checked"].get<long>());
  const CliResult bad = run("export-controller " + study + " --case 99 -o " + fresh_dir("controller_bad").string());
  EXPECT_EQ(bad.status, 2);  // a command line naming a case the study has not
  EXPECT_NE(bad.out.find("--case 99: "), std::string::npos) << bad.out;
  for (const auto& d : {one, three}) std::filesystem::remove_all(d);
  std::filesystem::remove(study);
}

// `simulate` writes the motion (an OpenSim motion of every coordinate), the excitations, forces
// and posture, the verdict and its figures; the same bytes whatever the thread count; a push
// beyond the case's capacity is a verdict (fell), not an error; a bad scenario file is refused
// naming its line.
TEST(Cli, SimulateWritesTheMotionAndTheVerdict) {
  std::string text = coarse_reference_text();
  text.replace(text.find("pitch_damping_ratio = 1.0"), 25, "pitch_damping_ratio = 0.9");
  const auto study = fresh_dir("simulate_study").string() + ".toml";
  std::ofstream(study) << text;
  const std::string push = std::string(TRUNKFES_SOURCE_DIR) + "/studies/scenarios/push.toml";
  const auto one = fresh_dir("simulate_1"), two = fresh_dir("simulate_2");
  const CliResult r = run("simulate " + study + " --case 8 --scenario " + push + " --threads 1 -o " + one.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("scenario 'push': held"), std::string::npos) << r.out;
  ASSERT_EQ(run("simulate " + study + " --case 8 --scenario " + push + " --threads 2 -o " + two.string()).status, 0);
  for (const char* f :
       {"motion.mot", "excitations.sto", "forces.sto", "posture.sto", "simulation.json", "tracking_error.svg", "posture.svg"})
    EXPECT_EQ(slurp(one / f), slurp(two / f)) << f;
  const Model model = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  const StorageTable motion = read_storage_file((one / "motion.mot").string());
  EXPECT_TRUE(motion.in_degrees);
  ASSERT_EQ(motion.columns.size(), model.coordinates.size() + 1);
  EXPECT_EQ(motion.columns[1], model.coordinates[0].name);
  ASSERT_EQ(motion.rows.size(), 151u);  // 3 s at 50 Hz, and the end
  EXPECT_EQ(motion.rows.back()[0], 3.0);
  // The knees, Rotational in OpenSim (a slope-1 rotation axis): degrees, as OpenSim reads them.
  const int knee = motion.find_column("knee_flexion_r");
  ASSERT_GE(knee, 0);
  EXPECT_NEAR(motion.rows[0][static_cast<std::size_t>(knee)], 64.0, 1e-9);
  const StorageTable posture = read_storage_file((one / "posture.sto").string());
  const int pitch = posture.find_column("trunk_pitch"), push_forward = posture.find_column("shoulder_push_forward");
  ASSERT_GE(pitch, 0);
  double most = 0;
  for (const auto& row : posture.rows) most = std::max(most, std::abs(row[static_cast<std::size_t>(pitch)]));
  EXPECT_GT(most, 0.2);                                                       // degrees: the push moved the trunk
  EXPECT_EQ(posture.rows[30][static_cast<std::size_t>(push_forward)], 20.0);  // at 0.6 s
  EXPECT_EQ(posture.rows[40][static_cast<std::size_t>(push_forward)], 0.0);
  const StorageTable excitations = read_storage_file((one / "excitations.sto").string());
  EXPECT_EQ(excitations.columns.size(), 1u + 2 * 8);
  EXPECT_GE(excitations.find_column("ES_r_activation"), 0);
  const auto j = nlohmann::json::parse(slurp(one / "simulation.json"));
  EXPECT_EQ(j["verdict"], "held");
  EXPECT_TRUE(j["fell_at_s"].is_null());
  EXPECT_EQ(j["settings"]["pitch_damping_ratio"], 0.9);
  EXPECT_EQ(j["settings"]["controller_rate_hz"], 50.0);
  EXPECT_EQ(j["settings"]["fall_limit_deg"].get<double>(), 30.0);  // the file's 30, not its radians turned back
  EXPECT_EQ(j["scenario"]["name"], "push");
  EXPECT_NEAR(j["tracking_error_deg"]["max_pitch"].get<double>(), most, 1e-9);
  // 400 N: the verdict is a fall, and the run still succeeds.
  const auto hard = fresh_dir("simulate_hard").string() + ".toml";
  std::string hard_text = slurp(push);
  hard_text.replace(hard_text.find("forward_n = 20.0"), 16, "forward_n = 400.0");
  std::ofstream(hard) << hard_text;
  const auto fell = fresh_dir("simulate_fell");
  const CliResult f = run("simulate " + study + " --case 8 --scenario " + hard + " -o " + fell.string());
  ASSERT_EQ(f.status, 0) << f.out;
  EXPECT_NE(f.out.find("scenario 'push': FELL at "), std::string::npos) << f.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(fell / "simulation.json"))["verdict"], "fell");
  EXPECT_EQ(j["desired_outside_region"]["frames"], 0);
  EXPECT_TRUE(j["desired_outside_region"]["first_at_s"].is_null());
  // Upright, then asked for 40 deg of lateral bend, beyond the grid's 20: the answer says the
  // desired posture left the table's region, on stdout and in simulation.json.
  const auto wide = fresh_dir("simulate_wide").string() + ".toml";
  std::ofstream(wide) << "name = \"wide\"\nduration_s = 1.0\n[[desired]]\ntime_s = 0\npitch_deg = 0\nroll_deg = 0\n"
                         "[[desired]]\ntime_s = 0.5\npitch_deg = 0\nroll_deg = 40\n";
  const auto outside = fresh_dir("simulate_outside");
  const CliResult w = run("simulate " + study + " --case 8 --scenario " + wide + " --no-figures -o " + outside.string());
  ASSERT_EQ(w.status, 0) << w.out;
  EXPECT_NE(w.out.find("the desired posture was outside the table's region in "), std::string::npos) << w.out;
  const auto jw = nlohmann::json::parse(slurp(outside / "simulation.json"));
  EXPECT_GT(jw["desired_outside_region"]["frames"].get<long>(), 0);
  EXPECT_GT(jw["desired_outside_region"]["first_at_s"].get<double>(), 0.0);
  EXPECT_LE(jw["desired_outside_region"]["first_at_s"].get<double>(), 0.5);
  std::filesystem::remove_all(outside);
  std::filesystem::remove(wide);
  // A scenario file with an unknown key: refused, naming the file and the line, nothing written.
  const auto bad = fresh_dir("simulate_bad_scenario").string() + ".toml";
  std::ofstream(bad) << "duration_s = 1\n[[desired]]\ntime_s = 0\npitch = 3\n";
  const auto nothing = fresh_dir("simulate_nothing");
  std::filesystem::remove_all(nothing);
  const CliResult b = run("simulate " + study + " --case 8 --scenario " + bad + " -o " + nothing.string());
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.out.find(bad + ":4: desired 1.pitch: unknown key"), std::string::npos) << b.out;
  EXPECT_FALSE(std::filesystem::exists(nothing));
  for (const auto& d : {one, two, fell}) std::filesystem::remove_all(d);
  for (const auto& file : {study, hard, bad}) std::filesystem::remove(file);
}

}  // namespace
}  // namespace trunkfes
