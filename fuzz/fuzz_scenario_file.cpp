// libFuzzer target for the scenario-file (TOML) reader: any input either reads or raises
// StudyFileError; a read scenario's desired posture and disturbances are then finite at every
// time, and the desired posture stays within its waypoints' range.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <trunkfes/setup/scenario_file.hpp>
#include <trunkfes/setup/study_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trunkfes::Scenario s = trunkfes::read_scenario_string(text, "fuzz.toml");
    double low = s.desired.front().pitch, high = low;
    for (const auto& w : s.desired) {
      low = std::min(low, w.pitch);
      high = std::max(high, w.pitch);
    }
    for (int k = 0; k <= 100; ++k) {
      const double t = s.duration * k / 100.0;
      double pitch, roll, pitch_rate, roll_rate;
      s.desired_at(t, pitch, roll, pitch_rate, roll_rate);
      if (!std::isfinite(pitch) || !std::isfinite(roll) || !std::isfinite(pitch_rate) || !std::isfinite(roll_rate))
        __builtin_trap();
      if (pitch < low - 1e-12 || pitch > high + 1e-12) __builtin_trap();
      if (!s.seat_acceleration_at(t).allFinite() || !s.shoulder_push_at(t).allFinite()) __builtin_trap();
    }
  } catch (const trunkfes::StudyFileError&) {
  }
  return 0;
}
