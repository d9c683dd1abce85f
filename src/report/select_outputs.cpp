#include <trunkfes/report/select_outputs.hpp>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {
namespace {

nlohmann::json jnum(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

nlohmann::json set_json(const ChannelSet& s, long rank, const std::vector<std::string>& side_names) {
  nlohmann::json j = {{"rank", rank},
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
  if (s.robust_count >= 0) {  // [select] robust_samples
    j["robust_postures"] = s.robust_count;
    j["robust_feasible_percent_of_case1"] = s.robust_percent_of_case1;
  }
  if (std::any_of(s.sides.begin(), s.sides.end(), [](int side) { return side >= 0; })) {  // an asymmetric search's set
    std::vector<std::string> sides;
    for (int side : s.sides) sides.push_back(side_names[static_cast<std::size_t>(side)]);
    j["candidate_sides"] = sides;
  }
  return j;
}

std::string objective_text(const SelectSettings& d) {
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

// The feasible-posture maps of the top sets side by side, each with case 1's boundary.
void write_top_maps(const SelectResult& r, const std::filesystem::path& dir) {
  const std::size_t np = r.header.pitch_deg.size(), nr = r.header.roll_deg.size();
  auto field = [&](const std::vector<std::uint8_t>& by_grid) { return map_values(np, nr, by_grid); };
  std::vector<MapPlot> maps;
  for (std::size_t i = 0; i < std::min<std::size_t>(6, r.ranking.size()); ++i) {
    const ChannelSet& s = r.ranking[i];
    MapPlot m;
    m.title = wrap_title("#" + std::to_string(i + 1) +
                             (s.reference_case ? " (case " + std::to_string(s.reference_case) + ")" : "") + ": " + s.label,
                         20) +
              "\n" + format_number(std::round(s.feasible_percent_of_case1 * 10) / 10) + " % of case 1";
    m.x_label = "trunk roll (deg)";
    m.y_label = "trunk pitch (deg)";
    m.x = r.header.roll_deg;
    m.y = r.header.pitch_deg;
    std::vector<std::uint8_t> held(np * nr);
    for (std::size_t g = 0; g < held.size(); ++g) held[g] = r.holds(s, g) ? 1 : 0;
    m.values = field(held);
    m.outline = field(r.case1_feasible);
    m.binary = true;
    m.marker = std::pair<double, double>{0.0, 0.0};
    maps.push_back(std::move(m));
  }
  write_map_grid(maps, 3, dir / "top_sets");
}

// Every set's feasible % against its load at nominal, the Pareto front marked.
void write_pareto_figure(const SelectResult& r, const std::filesystem::path& dir) {
  std::vector<double> x, y, fx, fy;
  for (const auto& s : r.ranking) {
    x.push_back(s.feasible_percent_of_case1);
    y.push_back(s.load_at_nominal);
  }
  for (int i : r.pareto_front) {
    fx.push_back(x[static_cast<std::size_t>(i)]);
    fy.push_back(y[static_cast<std::size_t>(i)]);
  }
  LinePlot p;
  p.title = "Every channel set: feasible postures and hand load at nominal";
  p.x_label = "feasible postures (% of case 1)";
  p.y_label = "hand load at nominal (N)";
  p.series.emplace_back("every set", x, y, PlotStyle::Markers);
  p.series.back().color = 4;
  p.series.emplace_back("Pareto front (with flexion held)", fx, fy, PlotStyle::Markers);
  p.series.back().color = 1;
  p.x_min = 0.0;
  p.y_min = 0.0;
  write_line_plot(p, dir / "pareto_front");
}

// index.html: the search's report, select_summary_html in a page of its own.
std::string select_index_html(const SelectResult& r) {
  const std::string& name = r.header.study.name;
  return standalone_page("trunkfes select: " + name,
                         "<h1>Channel sets of study " + html_escape(name) + "</h1>\n" + select_summary_html(r, "", 2));
}

}  // namespace

std::string select_summary_html(const SelectResult& r, const std::string& prefix, int level) {
  const SelectProof& p = r.proof;
  const std::string hn = "h" + std::to_string(level);
  std::ostringstream h;
  h << "<p>trunkfes " << TRUNKFES_VERSION << "; ranked by " << html_escape(objective_text(r.settings))
    << "; every set in <a href=\"" << prefix << "ranking.csv\">ranking.csv</a>, settings, proof and front in <a href=\"" << prefix
    << "ranking.json\">ranking.json</a>.</p>\n<" << hn << ">Every set evaluated</" << hn << ">\n<p>" << p.sets
    << " admissible sets of " << r.candidates.size() << " candidate channels x " << p.postures << " postures = " << p.verdicts
    << " verdicts: " << p.solved << " solved, " << p.by_subset << " proved by a feasible subset, " << p.by_relaxation
    << " proved by an infeasible relaxation (docs/select.md says why both rules are sound).</p>\n";
  const bool robust = r.robust_samples > 0;
  if (robust)
    h << "<p>Robust score: the postures a set holds in at least " << format_number(100 * r.robust_probability) << " % of "
      << r.robust_samples << " samples of [robustness] (each sample searched as the nominal model is: " << r.robust_qps
      << " QPs), as % of case 1's nominal postures.</p>\n";
  auto table = [&](const std::string& title, const std::vector<std::size_t>& rows) {
    h << "<" << hn << ">" << title << "</" << hn
      << ">\n<table><tr><th>rank</th><th class=\"l\">channels (each side)</th><th>feasible % of case "
         "1</th>"
      << (robust ? "<th>robust feasible %</th>" : "")
      << "<th>flexion (deg)</th><th>extension (deg)</th><th>lateral bend (deg)</th><th>load at nominal (N)</th><th>study "
         "case</th></tr>\n";
    for (std::size_t i : rows) {
      const ChannelSet& s = r.ranking[i];
      auto cell = [](double v) { return shown_value(v, "-"); };
      h << "<tr><td>" << i + 1 << "</td><td class=\"l\">" << html_escape(s.label) << "</td><td>"
        << cell(s.feasible_percent_of_case1) << "</td><td>" << (robust ? cell(s.robust_percent_of_case1) + "</td><td>" : "")
        << cell(s.extent.max_flexion_deg) << "</td><td>" << cell(s.extent.max_extension_deg) << "</td><td>"
        << cell(s.extent.max_lateral_bend_deg) << "</td><td>" << cell(s.load_at_nominal) << "</td><td>"
        << (s.reference_case ? std::to_string(s.reference_case) : "") << "</td></tr>\n";
    }
    h << "</table>\n";
  };
  std::vector<std::size_t> top, front, cases;
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    if (static_cast<int>(i) < r.settings.top) top.push_back(i);
    if (r.ranking[i].reference_case) cases.push_back(i);
  }
  for (int i : r.pareto_front) front.push_back(static_cast<std::size_t>(i));
  table("The best sets", top);
  h << "<p><img src=\"" << prefix << "top_sets.png\" alt=\"feasible postures of the best sets\"></p>\n";
  table("The Pareto front (feasible postures, load at nominal, forward flexion)", front);
  h << "<p><img src=\"" << prefix << "pareto_front.png\" alt=\"every set: feasible postures and load at nominal\"></p>\n";
  table("Where the study's cases rank", cases);
  if (!r.outside_cases.empty()) {
    h << "<p>The study's other cases are not in this search (another number of channels a side, or a channel that is "
         "no candidate); solved as <code>study</code> solves them, each would stand at the rank shown.</p>\n<table><tr><th>would "
         "rank</th><th class=\"l\">channels (each side)</th><th>channels a side</th><th>feasible % of case 1</th><th>load at "
         "nominal (N)</th><th>study case</th></tr>\n";
    for (const auto& o : r.outside_cases)
      h << "<tr><td>" << o.rank_if_admitted << "</td><td class=\"l\">" << html_escape(o.scores.label) << "</td><td>"
        << o.scores.channels_per_side << "</td><td>" << format_number(std::round(o.scores.feasible_percent_of_case1 * 10) / 10)
        << "</td><td>" << format_number(std::floor(o.scores.load_at_nominal + 1e-9)) << "</td><td>" << o.id << "</td></tr>\n";
    h << "</table>\n";
  }
  return h.str();
}

void write_select_outputs(const SelectResult& r, const Model& model, const std::filesystem::path& dir,
                          const std::string& study_file_text) {
  const SelectSettings& d = r.settings;
  std::ostringstream csv;
  const bool robust = r.robust_samples > 0;  // the robust columns only then: other searches' bytes stay
  csv << "rank,channels,channels_per_side,feasible_postures,feasible_percent_of_case1,nominal_feasible,max_flexion_deg,"
         "max_extension_deg,max_lateral_bend_deg,load_at_nominal_N,objective,reference_case,pareto"
      << (robust ? ",robust_postures,robust_feasible_percent_of_case1" : "") << "\n";
  nlohmann::json j;
  j["study"] = r.header.study.name;
  j["program"] = std::string("trunkfes ") + TRUNKFES_VERSION;
  j["model"] = model.name;
  j["grid"] = {{"pitch_deg", r.header.pitch_deg}, {"roll_deg", r.header.roll_deg}};
  j["candidates"] = r.candidates;
  j["settings"] = {{"channels_per_side", {d.min_per_side, d.max_per_side}},
                   {"symmetric", d.symmetric},
                   {"required", d.required},
                   {"excluded", d.excluded},
                   {"objective", objective_text(d)}};
  if (robust) {
    j["settings"]["robust_samples"] = r.robust_samples;
    j["settings"]["robust_probability"] = r.robust_probability;
    j["robust_qps"] = r.robust_qps;
  }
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
  std::vector<bool> on_front(r.ranking.size(), false);
  for (int i : r.pareto_front) on_front[static_cast<std::size_t>(i)] = true;
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    const ChannelSet& s = r.ranking[i];
    const long rank = static_cast<long>(i) + 1;
    std::string objective;
    for (double v : s.objective) objective += (objective.empty() ? "" : " ") + format_cell(v);
    csv << rank << ",\"" << s.label << "\"," << s.channels_per_side << "," << s.feasible_count << ","
        << format_cell(s.feasible_percent_of_case1) << "," << (s.extent.nominal_feasible ? 1 : 0) << ","
        << format_cell(s.extent.max_flexion_deg) << "," << format_cell(s.extent.max_extension_deg) << ","
        << format_cell(s.extent.max_lateral_bend_deg) << "," << format_cell(s.load_at_nominal) << "," << objective << ","
        << (s.reference_case ? std::to_string(s.reference_case) : "") << "," << (on_front[i] ? 1 : 0);
    if (robust) csv << "," << s.robust_count << "," << format_cell(s.robust_percent_of_case1);
    csv << "\n";
    if (rank <= d.top) j["top"].push_back(set_json(s, rank, r.header.study.sides));
    if (s.reference_case) j["reference_cases"].push_back({{"case", s.reference_case}, {"rank", rank}, {"channels", s.label}});
  }
  // The cases outside the search, where they would stand (every case of the study has a place).
  for (const auto& o : r.outside_cases) {
    nlohmann::json e = set_json(o.scores, o.rank_if_admitted, r.header.study.sides);
    e.erase("rank");
    e.erase("candidates");
    e["case"] = o.id;
    e["in_search"] = false;
    e["rank_if_admitted"] = o.rank_if_admitted;
    j["reference_cases"].push_back(e);
  }
  j["pareto_front"] = nlohmann::json::array();
  for (int i : r.pareto_front)
    j["pareto_front"].push_back(set_json(r.ranking[static_cast<std::size_t>(i)], i + 1L, r.header.study.sides));
  write_file_atomically(dir / "ranking.csv", csv.str());
  write_file_atomically(dir / "ranking.json", j.dump(2) + "\n");
  if (r.header.study.figures) {
    write_top_maps(r, dir);
    write_pareto_figure(r, dir);
    write_file_atomically(dir / "index.html", select_index_html(r));
  }
  write_file_atomically(dir / "study.toml", "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " +
                                                r.header.study.file + "\n" + study_file_text);
}

}  // namespace trunkfes
