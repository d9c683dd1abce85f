// Uses every layer of the installed library: io reads the built-in model, seated solves case 8 of
// the built-in reference study over trunk pitch, report draws the maximum hand load. Prints the
// load at 20 deg pitch, 0 deg roll as `trunkfes posture` does, for the test to compare.
#include <filesystem>
#include <iostream>
#include <string>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/report/plot.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/seated_statics.hpp>
#include <trunkfes/study/study_settings.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer OUTPUT_FOLDER\n";
    return 2;
  }
  try {
    using namespace trunkfes;
    const Model model = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
    const StudyDefinition study = read_study_string(std::string(builtin_reference_study_toml()), kBuiltinStudyLabel);
    const SeatedSetup setup = make_study_setup(model, study);
    const Case c = build_case(model, study, find_case(study, 8));
    SeatedWorkspace ws(model);
    std::vector<double> pitch_deg, load_n;
    for (double pitch = 0; pitch <= 40; pitch += 5) {
      const PostureSolution s = solve_posture(model, setup, c, pitch * kDeg, 0.0, ws);
      if (!s.feasible) continue;
      pitch_deg.push_back(pitch);
      load_n.push_back(s.max_load);
      if (pitch == 20) std::cout << "maximum hand load: " << s.max_load << " N\n";
    }
    LinePlot plot;
    plot.title = "Case 8: maximum hand load at 0 deg roll";
    plot.x_label = "trunk pitch (deg)";
    plot.y_label = "load (N)";
    plot.series.emplace_back("case 8", pitch_deg, load_n);
    std::filesystem::create_directories(argv[1]);
    write_line_plot(plot, std::filesystem::path(argv[1]) / "max_load");
  } catch (const std::exception& e) {
    std::cerr << "consumer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
