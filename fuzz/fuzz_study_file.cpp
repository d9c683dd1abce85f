// libFuzzer target for the study-file (TOML) reader: any input either reads
// or raises StudyFileError (an InputError); a read study's cases are then built against the
// built-in model (unknown segments and muscles must be reported, not crash),
// and its seated configuration resolved and one posture evaluated.
#include <cstddef>
#include <cstdint>
#include <string>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study_settings.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const trunkfes::Model model =
      trunkfes::read_osim_string(std::string(trunkfes::builtin_seated_model_osim()), trunkfes::kBuiltinModelLabel);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trunkfes::StudyDefinition s = trunkfes::read_study_string(text, "fuzz.toml");
    for (const auto& c : s.cases) {
      try {
        trunkfes::build_case(model, s, c);
      } catch (const trunkfes::InputError&) {
      }
    }
    (void)s.pitch.values_deg();
    // The seated configuration against the model: an error, or a posture that evaluates.
    try {
      const trunkfes::SeatedSetup setup = trunkfes::make_study_setup(model, s);
      trunkfes::SeatedWorkspace ws(model);
      trunkfes::PostureSolution sol;
      trunkfes::evaluate_seated_posture(model, setup, 0.3, 0.1, ws, sol);
      if (sol.required_moment.size() != static_cast<Eigen::Index>(setup.dofs.size())) __builtin_trap();
    } catch (const trunkfes::InputError&) {
    }
  } catch (const trunkfes::StudyFileError&) {
  }
  return 0;
}
