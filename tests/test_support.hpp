// Helpers shared by the tests.
#pragma once
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>

#include <trunkfes/io/osim_reader.hpp>

namespace trunkfes::test {

inline std::filesystem::path reference_models_dir() {
  return std::filesystem::path(TRUNKFES_SHARED_DIR) / "reference" / "models";
}

// The whole file as text (empty if it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An edit of a good input file (replace `from` by `to`) that must make it fail with `message`.
struct BadEdit {
  const char* from;
  const char* to;
  const char* message;
};
inline void PrintTo(const BadEdit& b, std::ostream* os) { *os << b.message; }

inline std::filesystem::path test_data(const std::string& name) { return std::filesystem::path(TRUNKFES_TEST_DATA) / name; }

// Skips the calling test (saying why) when the reference model is absent.
#define TRUNKFES_REQUIRE_REFERENCE(file)                                                                           \
  do {                                                                                                             \
    if (!std::filesystem::exists(::trunkfes::test::reference_models_dir() / (file)))                               \
      GTEST_SKIP() << "reference model " << (file) << " not found in " << ::trunkfes::test::reference_models_dir() \
                   << " (../shared is absent): skipped";                                                           \
  } while (0)

// The toy's pelvis is its root (ground -> pelvis -> thigh): seated on the thigh.
inline std::string toy_study() {
  return std::string("[study]\nmodel = \"") + test_data("toy_leg.osim").string() + R"("
sides = ["r"]
[subject]
[seated]
seat_body = "thigh"
femur_angle = { hip_flexion = 1 }
hand_load_points = ["chest"]
pelvic_pitch = { sum = { pelvis_tilt = -1 }, move = { pelvis_tilt = -1, hip_flexion = 1 } }
lumbar_pitch = { sum = { lumbar_flexion = 1 } }
trunk_roll = { sum = { lumbar_bending = 1 } }
[[seated.equilibrium]]
name = "pelvic_pitch"
direction = { pelvis_tilt = -1, hip_flexion = 1 }
passive = "hip"
hip_flexion = { hip_flexion = 1 }
knee_flexion = { knee_angle = -1 }
[[seated.equilibrium]]
name = "lumbar_flexion"
direction = { lumbar_flexion = 1 }
passive = "lumbosacral_flexion"
[grid]
pitch_deg = { from = -10, to = 30, step = 10 }
roll_deg = { from = 0, to = 10, step = 10 }
[segments]
back = ["back_extensor"]
flexor = ["hip_flexor"]
[[case]]
id = 1
channels = [["back"], ["flexor"]]
)";
}

}  // namespace trunkfes::test
