// The study file (TOML): model, subject settings, how a posture maps to the
// model's coordinates, the posture grid, the hand load, the muscle segments
// and the cases, and the sections of the analyses and stages run on it. Unknown keys, unknown
// segment or muscle names, empty or reversed grids are errors naming the file, the key and the
// line.
#pragma once
#include <string>

#include <trunkfes/analysis/calibration.hpp>
#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/closed_loop.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/study/study_settings.hpp>

namespace trunkfes {

class StudyFileError : public FileError {
 public:
  using FileError::FileError;
};

// What a study file says: the study's own settings (what every stage sees) and each analysis'
// and stage's section, which only the command that runs it reads.
struct StudyDefinition : StudySettings {
  SelectSettings select;
  RobustnessSettings robustness;
  ControllerSettings controller;
  SimulationSettings simulation;
  CalibrationSettings calibration;
};

StudyDefinition read_study_file(const std::string& path);
// The same from text; `path` names it in messages and anchors the model path.
StudyDefinition read_study_string(const std::string& text, const std::string& path);

}  // namespace trunkfes
