// The long commands say their size before they start, and the estimate holds: each one's printed
// memory and disk are compared with the peak resident memory of the process (wait4's ru_maxrss)
// and the bytes of the results folder it wrote; a run that cannot fit is refused, nothing written.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace trunkfes {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

struct Measured {
  int status = -1;
  std::string out;        // stdout and stderr
  double peak_bytes = 0;  // the process's peak resident memory
};

// Runs the command line with `args` (a shell's words), measuring its peak memory; killed after
// `limit_s` seconds when that is given (then the peak is timeout's).
Measured run_measured(const std::string& args, int limit_s = 0) {
  const auto log = std::filesystem::temp_directory_path() / ("trunkfes_sizes_" + std::to_string(::getpid()) + ".log");
  const std::string limit = limit_s > 0 ? "timeout -s KILL " + std::to_string(limit_s) + " " : "";
  const std::string cmd = "exec " + limit + std::string(TRUNKFES_CLI) + " " + args + " > " + log.string() + " 2>&1";
  Measured m;
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (pid > 0 && wait4(pid, &status, 0, &usage) == pid) {
    m.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    m.peak_bytes = static_cast<double>(usage.ru_maxrss) * 1024.0;  // kilobytes on Linux
  }
  m.out = test::read_text(log);
  std::filesystem::remove(log);
  return m;
}

// "..., 46.4 MB of memory, 4.9 MB on disk": the two estimates, in bytes (NaN when absent).
std::pair<double, double> estimates(const std::string& out) {
  const std::regex line(R"(estimated .*?([0-9.]+) (MB|GB) of memory, ([0-9.]+) (MB|GB) on disk)");
  std::smatch m;
  if (!std::regex_search(out, m, line)) return {std::nan(""), std::nan("")};
  auto bytes = [](const std::string& v, const std::string& unit) { return std::stod(v) * (unit == "GB" ? 1e9 : 1e6); };
  return {bytes(m[1], m[2]), bytes(m[3], m[4])};
}

double folder_bytes(const std::filesystem::path& dir) {
  double total = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total += static_cast<double>(e.file_size());
  return total;
}

// The reference study on a coarser grid, with `edit` applied to its text (from -> to), written
// where the test can run it.
std::filesystem::path study_file(const std::string& name, const std::string& from = "", const std::string& to = "") {
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = text.find(a);
    if (at != std::string::npos) text.replace(at, a.size(), b);
  };
  replace("model = \"../models/", "model = \"" + std::string(TRUNKFES_MODELS_DIR) + "/");
  replace("pitch_deg = { from = -25, to = 55, step = 1 }", "pitch_deg = { from = -25, to = 55, step = 5 }");
  replace("roll_deg = { from = 0, to = 20, step = 1 }", "roll_deg = { from = 0, to = 20, step = 5 }");
  if (!from.empty()) replace(from, to);
  const auto path =
      std::filesystem::temp_directory_path() / ("trunkfes_sizes_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << text;
  return path;
}

// The study on a grid of `step_deg` on both axes.
std::filesystem::path fine_grid(const std::string& name, double step_deg) {
  const auto path = study_file(name);
  std::string text = test::read_text(path);
  for (int axis = 0; axis < 2; ++axis) text.replace(text.find("step = 5 }"), 10, "step = " + std::to_string(step_deg) + " }");
  std::ofstream(path) << text;
  return path;
}

// The command's estimate against what it took: memory not under the peak by more than 25 % (what
// the refusal relies on), nor over it by more than 2.5 times; disk the same against the folder.
void expect_estimate_holds(const std::string& what, const std::string& args, const std::filesystem::path& out) {
  std::filesystem::remove_all(out);
  const Measured m = run_measured(args + " -o " + out.string());
  ASSERT_EQ(m.status, 0) << m.out;
  const auto [memory, disk] = estimates(m.out);
  ASSERT_FALSE(std::isnan(memory)) << what << " printed no estimate:\n" << m.out;
  EXPECT_NE(m.out.find(what + ": "), std::string::npos) << m.out;
  if (!kSanitized) {  // AddressSanitizer's shadow memory is no part of the estimate
    EXPECT_GE(memory, 0.75 * m.peak_bytes) << what << ": estimated memory against the peak resident\n" << m.out;
    EXPECT_LE(memory, 2.5 * m.peak_bytes) << what << ": estimated memory against the peak resident\n" << m.out;
  }
  const double written = folder_bytes(out);
  EXPECT_GE(disk, 0.75 * written) << what << ": estimated disk against the folder\n" << m.out;
  EXPECT_LE(disk, 2.5 * written + 1e6) << what << ": estimated disk against the folder\n" << m.out;
  std::filesystem::remove_all(out);
}

// A run that cannot fit is refused (exit 1) with the estimate, the advice and --force, and
// writes nothing.
void expect_refused(const std::string& what, const std::string& args, const std::filesystem::path& out) {
  std::filesystem::remove_all(out);
  const Measured m = run_measured(args + " -o " + out.string(), 300);  // a run not refused is stopped
  EXPECT_EQ(m.status, 1) << m.out;
  EXPECT_NE(m.out.find("trunkfes: error: " + what + " needs an estimated "), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("--force"), std::string::npos) << m.out;
  EXPECT_FALSE(std::filesystem::exists(out)) << out;
}

std::filesystem::path out_dir(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("trunkfes_sizes_out_" + name + "_" + std::to_string(::getpid()));
}

TEST(Cli, SelectSaysItsSizeAndItHolds) {
  // 35,409 sets: the sets' part outweighs what the process holds anyway.
  const auto study = study_file("select", "channels_per_side = 4", "channels_per_side = \"3..5\"");
  expect_estimate_holds("select reference", "select " + study.string() + " --threads 2 --quiet", out_dir("select"));
  // The reference search over a 0.002 deg grid: 400 million postures, 400 GB of verdict bits.
  const auto huge = fine_grid("select_huge", 0.002);
  expect_refused("select reference", "select " + huge.string(), out_dir("select_huge"));
  std::filesystem::remove(study);
  std::filesystem::remove(huge);
}

TEST(Cli, RobustnessSaysItsSizeAndItHolds) {
  const auto study = study_file("robustness");
  expect_estimate_holds("robustness reference", "robustness " + study.string() + " --samples 20000 --threads 2 --quiet",
                        out_dir("robustness"));
  // 10^7 samples over 16 million postures.
  const auto huge = fine_grid("robustness_huge", 0.01);
  expect_refused("robustness reference", "robustness " + huge.string() + " --samples 10000000", out_dir("robustness_huge"));
  std::filesystem::remove(study);
  std::filesystem::remove(huge);
}

TEST(Cli, ExportControllerSaysItsSizeAndItHolds) {
  const auto study = fine_grid("controller", 0.25);
  expect_estimate_holds("export-controller reference", "export-controller " + study.string() + " --case 8 --threads 2 --quiet",
                        out_dir("controller"));
  const auto huge = fine_grid("controller_huge", 0.002);  // 400 million nodes
  expect_refused("export-controller reference", "export-controller " + huge.string() + " --case 8", out_dir("controller_huge"));
  std::filesystem::remove(study);
  std::filesystem::remove(huge);
}

TEST(Cli, SimulateSaysItsSizeAndItHolds) {
  const auto study = study_file("simulate");
  auto scenario = [](const std::string& name, const std::string& duration) {
    std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/scenarios/push.toml");
    text.replace(text.find("duration_s = 3.0"), 16, "duration_s = " + duration);
    const auto path =
        std::filesystem::temp_directory_path() / ("trunkfes_sizes_" + name + "_" + std::to_string(::getpid()) + ".toml");
    std::ofstream(path) << text;
    return path;
  };
  const auto long_run = scenario("scenario", "300.0");
  expect_estimate_holds("simulate reference",
                        "simulate " + study.string() + " --case 8 --scenario " + long_run.string() + " --no-figures --quiet",
                        out_dir("simulate"));
  // An hour at 10 kHz: 36 million frames.
  const auto hour = scenario("hour", "3600.0");
  const auto fast = study_file("simulate_fast", "controller_rate_hz = 50", "controller_rate_hz = 10000");
  expect_refused("simulate reference", "simulate " + fast.string() + " --case 8 --scenario " + hour.string(),
                 out_dir("simulate_hour"));
  for (const auto& p : {study, long_run, hour, fast}) std::filesystem::remove(p);
}

// [outputs] hand_force names case 8; a run of other cases says that it leaves its polytopes out.
TEST(Cli, StudySaysWhichHandForceCasesItLeavesOut) {
  const auto study = study_file("hand_force_left_out");
  const auto out = out_dir("hand_force_left_out");
  std::filesystem::remove_all(out);
  const Measured m = run_measured("study " + study.string() + " --cases 12 --quiet -o " + out.string());
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_NE(m.out.find("trunkfes: warning: [outputs] hand_force lists case 8, which this run leaves out (--cases): no "
                       "hand-force polytopes for it"),
            std::string::npos)
      << m.out;
  std::filesystem::remove_all(out);
  std::filesystem::remove(study);
}

// A case that holds no posture (the sartorius alone) has no largest load: summary.csv leaves its
// cells empty and summary.json gives null, where they said 0 N at (0, 0).
TEST(Cli, StudyLeavesTheLoadOfACaseThatHoldsNothingEmpty) {
  const auto study = study_file("holds_nothing", "[[case]]\nid = 1\n",
                                "[[case]]\nid = 99\nname = \"sartorius alone\"\n"
                                "channels = [[\"SA\"]]\n\n[[case]]\nid = 1\n");
  const auto out = out_dir("holds_nothing");
  std::filesystem::remove_all(out);
  const Measured m = run_measured("study " + study.string() + " --cases 99 --quiet -o " + out.string());
  ASSERT_EQ(m.status, 0) << m.out;
  std::istringstream csv(test::read_text(out / "summary.csv"));
  std::string header, line, row99;
  std::getline(csv, header);
  while (std::getline(csv, line))
    if (line.rfind("99,", 0) == 0) row99 = line;
  ASSERT_FALSE(row99.empty()) << test::read_text(out / "summary.csv");
  EXPECT_NE(row99.find(",0,0,0,"), std::string::npos) << row99;  // no posture held, nominal not held
  EXPECT_EQ(row99.substr(row99.size() - 4), ",,,,") << row99;    // max_load_N, its floor, pitch, roll
  const std::string json = test::read_text(out / "summary.json");
  EXPECT_NE(json.find("\"max_load_N\": null"), std::string::npos) << json;
  std::filesystem::remove_all(out);
  std::filesystem::remove(study);
}

// Without a terminal, a long run says where it is every 10 s (TRUNKFES_PROGRESS_EVERY_S; here
// 0.2 s) on stderr; --quiet silences it.
TEST(Cli, LongRunsReportProgressWithoutATerminal) {
  const auto study = study_file("progress");
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/scenarios/push.toml");
  text.replace(text.find("duration_s = 3.0"), 16, "duration_s = 60.0");
  const auto scenario =
      std::filesystem::temp_directory_path() / ("trunkfes_sizes_progress_scenario_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(scenario) << text;
  const auto out = out_dir("progress");
  setenv("TRUNKFES_PROGRESS_EVERY_S", "0.2", 1);
  const Measured m = run_measured("simulate " + study.string() + " --case 8 --scenario " + scenario.string() +
                                  " --no-figures -o " + out.string());
  ASSERT_EQ(m.status, 0) << m.out;
  const std::regex progress(R"(simulate reference: [0-9]+ % \([0-9]+ of 3000 periods\), [0-9.]+ s elapsed)");
  EXPECT_TRUE(std::regex_search(m.out, progress)) << m.out;
  EXPECT_NE(m.out.find("simulate reference: 100 % (3000 of 3000 periods)"), std::string::npos) << m.out;
  std::filesystem::remove_all(out);
  const Measured quiet = run_measured("simulate " + study.string() + " --case 8 --scenario " + scenario.string() +
                                      " --no-figures --quiet -o " + out.string());
  ASSERT_EQ(quiet.status, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find(" % ("), std::string::npos) << quiet.out;
  unsetenv("TRUNKFES_PROGRESS_EVERY_S");
  std::filesystem::remove_all(out);
  std::filesystem::remove(study);
  std::filesystem::remove(scenario);
}

}  // namespace
}  // namespace trunkfes
