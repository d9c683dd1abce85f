#include <trunkfes/report/select_outputs.hpp>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>

namespace trunkfes {
namespace {

std::string num(double v) { return std::isnan(v) ? "" : format_number(v); }
nlohmann::json jnum(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

nlohmann::json set_json(const ChannelSet& s, long rank) {
  return {{"rank", rank},
          {"channels", s.label},
          {"candidates", s.candidates},
          {"channels_per_side", s.channels_per_side},
          {"feasible_postures", s.feasible_count},
          {"feasible_percent_of_case1", s.feasible_percent_of_case1},
          {"nominal_feasible", s.extent.nominal_feasible},
          {"max_flexion_deg", jnum(s.extent.max_flexion_deg)},
          {"max_extension_deg", jnum(s.extent.max_extension_deg)},
          {"max_lateral_bend_deg", jnum(s.extent.max_lateral_bend_deg)},
          {"load_at_nominal_N", s.load_at_nominal},
          {"objective", s.objective},
          {"reference_case", s.reference_case == 0 ? nlohmann::json() : nlohmann::json(s.reference_case)}};
}

std::string objective_text(const SelectDefinition& d) {
  std::string t;
  if (!d.lexicographic.empty()) {
    for (SelectScore s : d.lexicographic)
      t += (t.empty() ? "lexicographic: " : ", then ") + std::string(kSelectScoreNames[static_cast<int>(s)]);
    return t;
  }
  for (const auto& [s, w] : d.weights)
    t += (t.empty() ? "" : " + ") + format_number(w) + " x " + kSelectScoreNames[static_cast<int>(s)];
  return t;
}

}  // namespace

void write_select_outputs(const SelectResult& r, const Model& model, const std::filesystem::path& dir,
                          const std::string& study_file_text) {
  const SelectDefinition& d = r.header.definition.select;
  std::ostringstream csv;
  csv << "rank,channels,channels_per_side,feasible_postures,feasible_percent_of_case1,nominal_feasible,max_flexion_deg,"
         "max_extension_deg,max_lateral_bend_deg,load_at_nominal_N,objective,reference_case\n";
  nlohmann::json j;
  j["study"] = r.header.definition.name;
  j["program"] = std::string("trunkfes ") + TRUNKFES_VERSION;
  j["model"] = model.name;
  j["grid"] = {{"pitch_deg", r.header.pitch_deg}, {"roll_deg", r.header.roll_deg}};
  j["candidates"] = r.candidates;
  j["settings"] = {{"channels_per_side", {d.min_per_side, d.max_per_side}},
                   {"symmetric", d.symmetric},
                   {"required", d.required},
                   {"excluded", d.excluded},
                   {"objective", objective_text(d)}};
  j["case1_feasible_postures"] = r.case1_feasible_count;
  const SelectProof& p = r.proof;
  j["proof"] = {{"admissible_sets", p.sets},
                {"sets_evaluated", p.sets},
                {"sets_pruned", 0},
                {"postures", p.postures},
                {"verdicts", p.verdicts},
                {"verdicts_solved", p.solved},
                {"verdicts_by_feasible_subset", p.by_subset},
                {"verdicts_by_infeasible_relaxation", p.by_relaxation},
                {"qps_solved", p.own_qps + p.relaxation_qps},
                {"qps_of_relaxations", p.relaxation_qps}};
  j["top"] = nlohmann::json::array();
  j["reference_cases"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    const ChannelSet& s = r.ranking[i];
    const long rank = static_cast<long>(i) + 1;
    std::string objective;
    for (double v : s.objective) objective += (objective.empty() ? "" : " ") + num(v);
    csv << rank << ",\"" << s.label << "\"," << s.channels_per_side << "," << s.feasible_count << ","
        << num(s.feasible_percent_of_case1) << "," << (s.extent.nominal_feasible ? "yes" : "no") << ","
        << num(s.extent.max_flexion_deg) << "," << num(s.extent.max_extension_deg) << "," << num(s.extent.max_lateral_bend_deg)
        << "," << num(s.load_at_nominal) << "," << objective << "," << (s.reference_case ? std::to_string(s.reference_case) : "")
        << "\n";
    if (rank <= d.top) j["top"].push_back(set_json(s, rank));
    if (s.reference_case) j["reference_cases"].push_back({{"case", s.reference_case}, {"rank", rank}, {"channels", s.label}});
  }
  write_file_atomically(dir / "ranking.csv", csv.str());
  write_file_atomically(dir / "ranking.json", j.dump(2) + "\n");
  write_file_atomically(dir / "study.toml", "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " +
                                                r.header.definition.file + "\n" + study_file_text);
}

}  // namespace trunkfes
