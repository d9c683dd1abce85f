#include "output/study_outputs.hpp"

#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "output/atomic_file.hpp"

namespace trunkfes {
namespace {

std::string num(double v) { return std::isnan(v) ? "nan" : format_number(v); }

std::string case_stem(int id) {
  std::ostringstream s;
  s << "case_" << std::setw(2) << std::setfill('0') << id;
  return s.str();
}

std::string channel_list(const Case& c) {
  std::string s;
  for (std::size_t k = 0; k < c.channels.size(); ++k) s += (k ? " " : "") + c.channels[k].name;
  return s;
}

}  // namespace

std::string storage_text(const std::string& name, const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, bool in_degrees) {
  std::ostringstream s;
  s << name << "\nversion=1\nnRows=" << rows.size() << "\nnColumns=" << columns.size()
    << "\ninDegrees=" << (in_degrees ? "yes" : "no") << "\nendheader\n";
  for (std::size_t i = 0; i < columns.size(); ++i) s << (i ? "\t" : "") << columns[i];
  s << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) s << (i ? "\t" : "") << num(r[i]);
    s << "\n";
  }
  return s.str();
}

void write_study_results(const StudyResult& res, const Model& model, const std::filesystem::path& dir,
                         const std::string& study_text) {
  const int nr = static_cast<int>(res.roll_deg.size());
  std::ostringstream csv;
  csv << "case,name,channels_per_side,channels,feasible_postures,feasible_percent_of_case1,nominal_feasible,"
         "max_flexion_deg,max_extension_deg,max_lateral_bend_deg,load_at_nominal_N,load_at_nominal_floor_N,"
         "max_load_N,max_load_floor_N,max_load_pitch_deg,max_load_roll_deg\n";
  nlohmann::json summary;
  summary["study"] = res.definition.name;
  summary["program"] = std::string("trunkfes ") + TRUNKFES_VERSION;
  summary["model"] = model.name;
  summary["grid"] = {{"pitch_deg", res.pitch_deg}, {"roll_deg", res.roll_deg}};
  auto jnum = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
  for (const CaseResult& c : res.cases) {
    const auto per_side = c.c.channels.size() / res.definition.sides.size();
    csv << c.c.id << ",\"" << c.c.name << "\"," << per_side << ",\"" << channel_list(c.c) << "\"," << c.feasible_count
        << "," << num(c.feasible_percent_of_case1) << "," << (c.nominal_feasible ? "yes" : "no") << ","
        << num(c.max_flexion_deg) << "," << num(c.max_extension_deg) << "," << num(c.max_lateral_bend_deg) << ","
        << num(c.load_at_nominal) << "," << num(std::floor(c.load_at_nominal + 1e-9)) << "," << num(c.max_load) << ","
        << num(std::floor(c.max_load + 1e-9)) << "," << num(c.max_load_pitch_deg) << "," << num(c.max_load_roll_deg) << "\n";
    nlohmann::json j = {{"case", c.c.id}, {"name", c.c.name}, {"channels_per_side", per_side},
                        {"feasible_postures", c.feasible_count}, {"feasible_percent_of_case1", c.feasible_percent_of_case1},
                        {"nominal_feasible", c.nominal_feasible}, {"max_flexion_deg", jnum(c.max_flexion_deg)},
                        {"max_extension_deg", jnum(c.max_extension_deg)}, {"max_lateral_bend_deg", jnum(c.max_lateral_bend_deg)},
                        {"load_at_nominal_N", c.load_at_nominal}, {"max_load_N", c.max_load},
                        {"max_load_at", {{"pitch_deg", c.max_load_pitch_deg}, {"roll_deg", c.max_load_roll_deg}}}};
    for (const auto& ch : c.c.channels) j["channels"].push_back(ch.name);
    summary["cases"].push_back(j);

    // Every posture.
    std::ostringstream pc;
    pc << "pitch_deg,roll_deg,feasible,objective,max_load_N,max_load_floor_N";
    for (const char* m : {"pelvic_pitch", "L5S1_flexion", "L5S1_lateral_bend", "L5S1_axial_twist"}) pc << ",required_moment_Nm:" << m;
    for (const auto& ch : c.c.channels) pc << ",excitation:" << ch.name;
    std::vector<int> muscles;
    for (const auto& ch : c.c.channels)
      for (int m : ch.muscles) muscles.push_back(m);
    for (int m : muscles) pc << ",force_N:" << model.muscles[m].name;
    static const char* kAxes[3] = {"flexion", "lateral_bend", "axial_twist"};
    std::vector<std::string> levels;
    for (const auto& p : c.grid)
      if (p.feasible) {
        for (Eigen::Index l = 0; l < p.constraint_moment.rows(); ++l) levels.push_back("level" + std::to_string(l));
        break;
      }
    const Eigen::Index nlev = static_cast<Eigen::Index>(levels.size());
    for (Eigen::Index l = 0; l < nlev; ++l)
      for (const char* a : kAxes) pc << ",constraint_moment_Nm:" << levels[static_cast<std::size_t>(l)] << "_" << a;
    pc << "\n";
    std::vector<std::vector<double>> sto_rows;
    for (std::size_t g = 0; g < c.grid.size(); ++g) {
      const PostureSolution& p = c.grid[g];
      const double pitch = res.pitch_deg[g / static_cast<std::size_t>(nr)], roll = res.roll_deg[g % static_cast<std::size_t>(nr)];
      pc << num(pitch) << "," << num(roll) << "," << (p.feasible ? 1 : 0) << "," << num(p.feasible ? p.objective : NAN)
         << "," << num(p.max_load) << "," << num(std::floor(p.max_load + 1e-9));
      for (int j = 0; j < 4; ++j) pc << "," << num(p.required_moment[j]);
      for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(c.c.channels.size()); ++k) pc << "," << num(p.feasible ? p.excitation[k] : NAN);
      for (int m : muscles) pc << "," << num(p.feasible ? p.force[m] : NAN);
      for (Eigen::Index l = 0; l < nlev; ++l)
        for (int a = 0; a < 3; ++a) pc << "," << num(p.feasible ? p.constraint_moment(l, a) : NAN);
      pc << "\n";
      if (p.feasible) {
        std::vector<double> row = {static_cast<double>(sto_rows.size()), pitch, roll};
        for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(c.c.channels.size()); ++k) row.push_back(p.excitation[k]);
        sto_rows.push_back(row);
      }
    }
    write_file_atomically(dir / (case_stem(c.c.id) + ".csv"), pc.str());
    std::vector<std::string> cols = {"time", "trunk_pitch", "trunk_roll"};
    for (const auto& ch : c.c.channels) cols.push_back(ch.name);
    write_file_atomically(dir / (case_stem(c.c.id) + "_excitations.sto"),
                          storage_text(case_stem(c.c.id) + "_excitations", cols, sto_rows, true));
  }
  write_file_atomically(dir / "summary.csv", csv.str());
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(dir / "study.toml", "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " +
                                                res.definition.file + "\n" + study_text);
}

}  // namespace trunkfes
