#include <trunkfes/report/calibration_outputs.hpp>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {

namespace {
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string scan_csv(const StudyDefinition& study, const CalibrationResult& r) {
  const CalibrationSettings& def = study.calibration;
  std::ostringstream csv;
  for (const CalibrationUnknown& u : def.unknowns) csv << u.setting << ",";
  for (const CalibrationTarget& t : def.targets) {
    const std::string label = "case_" + std::to_string(t.case_id) + "_" + kCalibrationQuantityNames[static_cast<int>(t.quantity)];
    csv << label << "," << label << "_residual,";
  }
  csv << "score,targets_met,score_of_targets_met,all_targets_met";
  for (int c : r.cases) csv << ",case_" << c << "_feasible_percent_of_case1";
  csv << "\n";
  for (const CalibrationPoint& p : r.scan) {
    for (double u : p.unknowns) csv << format_number(u) << ",";
    for (std::size_t t = 0; t < def.targets.size(); ++t)
      csv << format_number(p.values[t]) << "," << format_number((p.values[t] - def.targets[t].value) / def.targets[t].tolerance)
          << ",";
    csv << format_number(p.score) << "," << p.met << "," << format_number(p.score_met) << "," << (p.all_within ? 1 : 0);
    for (double f : p.feasible_percent) csv << "," << format_number(f);
    csv << "\n";
  }
  return csv.str();
}

nlohmann::json calibration_json(const StudyDefinition& study, const CalibrationResult& r) {
  const CalibrationSettings& def = study.calibration;
  const CalibrationPoint& best = r.scan[r.chosen];
  nlohmann::json j;
  j["study"] = study.name;
  for (std::size_t t = 0; t < def.targets.size(); ++t) {
    const CalibrationTarget& g = def.targets[t];
    j["targets"].push_back({{"case", g.case_id},
                            {"quantity", kCalibrationQuantityNames[static_cast<int>(g.quantity)]},
                            {"published", g.value},
                            {"tolerance", g.tolerance},
                            {"model", number_or_null(best.values[t])},
                            {"residual", number_or_null(best.values[t] - g.value)},
                            {"met", target_met(g, best.values[t])},
                            {"at_grid_edge", static_cast<bool>(r.at_grid_edge[t])}});
  }
  for (std::size_t u = 0; u < def.unknowns.size(); ++u) {
    nlohmann::json admitted;
    for (std::size_t t = 0; t < def.targets.size(); ++t)
      admitted.push_back({{"target", calibration_target_label(def.targets[t])},
                          {"low", number_or_null(r.admitted[u][t].low)},
                          {"high", number_or_null(r.admitted[u][t].high)},
                          {"values", r.admitted[u][t].admitted}});
    j["unknowns"].push_back({{"setting", def.unknowns[u].setting},
                             {"from", def.unknowns[u].from},
                             {"to", def.unknowns[u].to},
                             {"step", def.unknowns[u].step},
                             {"chosen", best.unknowns[u]},
                             {"all_targets_met",
                              {{"low", number_or_null(r.all_admitted[u].low)},
                               {"high", number_or_null(r.all_admitted[u].high)},
                               {"values", r.all_admitted[u].admitted}}},
                             {"as_many_targets_met_as_chosen",
                              {{"low", number_or_null(r.most_admitted[u].low)},
                               {"high", number_or_null(r.most_admitted[u].high)},
                               {"values", r.most_admitted[u].admitted}}},
                             {"admitted_by_target", admitted}});
  }
  j["rule"] = "the most targets met, then the least sum of (residual / tolerance)^2 over the targets met";
  j["score"] = best.score;
  j["targets_met"] = best.met;
  j["score_of_targets_met"] = best.score_met;
  j["all_targets_met"] = best.all_within;
  for (const CalibrationSensitivity& s : r.sensitivity) {
    nlohmann::json effect = nlohmann::json::array();
    for (double e : s.effect) effect.push_back(number_or_null(e));
    j["sensitivity"].push_back({{"setting", s.setting}, {"fitted", s.fitted}, {"delta", s.delta}, {"effect_per_unit", effect}});
  }
  return j;
}

// Residual / tolerance of every target along the first unknown (the others at their chosen values).
LinePlot scan_plot(const StudyDefinition& study, const CalibrationResult& r) {
  const CalibrationSettings& def = study.calibration;
  const CalibrationPoint& best = r.scan[r.chosen];
  LinePlot plot;
  plot.title = "Calibration: each target's residual against " + def.unknowns.front().setting;
  plot.x_label = def.unknowns.front().setting;
  plot.y_label = "(model - published) / tolerance";
  plot.bands.push_back({"target met", -1.0, 1.0, -1});
  for (std::size_t t = 0; t < def.targets.size(); ++t) {
    std::vector<double> x, y;
    for (std::size_t i : scan_line(r, 0)) {
      const CalibrationPoint& p = r.scan[i];
      if (!std::isfinite(p.values[t])) continue;
      x.push_back(p.unknowns.front());
      y.push_back((p.values[t] - def.targets[t].value) / def.targets[t].tolerance);
    }
    plot.series.emplace_back(calibration_target_label(def.targets[t]), x, y);
  }
  plot.series.emplace_back("chosen", std::vector<double>{best.unknowns.front(), best.unknowns.front()},
                           std::vector<double>{-3.0, 3.0}, PlotStyle::Dashed);
  plot.y_min = -3.0;
  plot.y_max = 3.0;
  return plot;
}
}  // namespace

std::string calibration_target_label(const CalibrationTarget& t) {
  return "case " + std::to_string(t.case_id) + " " + kCalibrationQuantityNames[static_cast<int>(t.quantity)];
}

void write_calibration_outputs(const StudyDefinition& study, const CalibrationResult& r, const std::filesystem::path& dir,
                               const std::string& study_text, bool figures) {
  write_file_atomically(dir / "scan.csv", scan_csv(study, r));
  write_file_atomically(dir / "calibration.json", calibration_json(study, r).dump(2) + "\n");
  write_file_atomically(dir / "study.toml", study_text);
  if (figures) write_line_plot(scan_plot(study, r), dir / "calibration_scan");
}

}  // namespace trunkfes
