#include "output/study_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "output/atomic_file.hpp"
#include "output/plot.hpp"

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

namespace {

// Map layout: values[ix * n_pitch + ip] with x = roll, y = pitch.
std::vector<double> grid_field(const StudyResult& res, const CaseResult& c, const std::function<double(const PostureSolution&)>& f) {
  const std::size_t np = res.pitch_deg.size(), nr = res.roll_deg.size();
  std::vector<double> v(np * nr);
  for (std::size_t ip = 0; ip < np; ++ip)
    for (std::size_t ir = 0; ir < nr; ++ir) v[ir * np + ip] = f(c.grid[ip * nr + ir]);
  return v;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char ch : s) o += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
  return o;
}

}  // namespace

void write_study_figures(const StudyResult& res, const std::filesystem::path& dir, const std::vector<int>& excitation_cases) {
  const CaseResult* case1 = nullptr;
  for (const auto& c : res.cases)
    if (c.c.id == 1) case1 = &c;
  const auto feasible = [](const PostureSolution& p) { return p.feasible ? 1.0 : 0.0; };
  const std::vector<double> outline = grid_field(res, *case1, feasible);
  const std::pair<double, double> nominal{0.0, 0.0};
  double load_max = 0.0;
  for (const auto& c : res.cases) load_max = std::max(load_max, c.max_load);
  std::vector<MapPlot> eight_channel;  // 4 channels per side: the cases that choose the implant's muscles
  for (const CaseResult& c : res.cases) {
    const std::string stem = case_stem(c.c.id);
    MapPlot f;
    f.title = "Case " + std::to_string(c.c.id) + ": feasible " + format_number(std::round(c.feasible_percent_of_case1 * 10) / 10) +
              " % of case 1 (line: case 1)";
    f.x_label = "trunk roll (deg)";
    f.y_label = "trunk pitch (deg, flexion +)";
    f.x = res.roll_deg;
    f.y = res.pitch_deg;
    f.values = grid_field(res, c, feasible);
    f.outline = outline;
    f.binary = true;
    f.marker = nominal;
    write_map_plot(f, dir / ("feasible_" + stem));
    if (c.c.channels.size() == 4 * res.definition.sides.size()) {
      MapPlot small = f;
      small.title = "Case " + std::to_string(c.c.id) + ": " + format_number(std::round(c.feasible_percent_of_case1)) + " %";
      eight_channel.push_back(small);
    }
    MapPlot l = f;
    l.binary = false;
    l.title = "Case " + std::to_string(c.c.id) + ": maximum hand load";
    l.colorbar_label = "N";
    l.values = grid_field(res, c, [](const PostureSolution& p) { return p.feasible ? p.max_load : NAN; });
    l.value_min = 0.0;
    l.value_max = std::max(1.0, load_max);
    write_map_plot(l, dir / ("load_" + stem));
    if (std::find(excitation_cases.begin(), excitation_cases.end(), c.c.id) != excitation_cases.end())
      for (std::size_t k = 0; k < c.c.channels.size(); ++k) {
        MapPlot e = l;
        e.title = "Case " + std::to_string(c.c.id) + ": excitation of " + c.c.channels[k].name;
        e.colorbar_label = "excitation";
        e.value_max = 1.0;
        e.values = grid_field(res, c, [k](const PostureSolution& p) { return p.feasible ? p.excitation[static_cast<Eigen::Index>(k)] : NAN; });
        write_map_plot(e, dir / ("excitation_" + stem + "_" + c.c.channels[k].name));
      }
  }
  if (!eight_channel.empty()) write_map_grid(eight_channel, 6, dir / "feasible_eight_channel_cases");
  LinePlot summary{"Feasible postures per case, relative to case 1", "case", "feasible (% of case 1)", {}, {}, 0.0,
                   static_cast<double>(res.cases.back().c.id) + 1.0, 0.0, 105.0, false};
  std::vector<double> ids, pct;
  for (const auto& c : res.cases) {
    ids.push_back(c.c.id);
    pct.push_back(c.feasible_percent_of_case1);
  }
  summary.series.push_back({"feasible %", ids, pct, PlotStyle::Markers});
  write_line_plot(summary, dir / "summary_feasible");
}

void write_study_index(const StudyResult& res, const std::filesystem::path& dir, const std::vector<int>& excitation_cases) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>trunkfes: " << html_escape(res.definition.name)
    << "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;"
       "padding:3px 8px;text-align:right}td.l{text-align:left}img{max-width:32%;margin:4px}</style></head><body>\n";
  h << "<h1>Study " << html_escape(res.definition.name) << "</h1>\n<p>trunkfes " << TRUNKFES_VERSION << "; study file "
    << "<a href=\"study.toml\">study.toml</a>; tables <a href=\"summary.csv\">summary.csv</a>, "
    << "<a href=\"summary.json\">summary.json</a>.</p>\n";
  h << "<table><tr><th>case</th><th class=l>name</th><th>channels/side</th><th>feasible % of case 1</th><th>max flexion (deg)</th>"
       "<th>max extension (deg)</th><th>max lateral bend (deg)</th><th>load at nominal (N)</th><th>max load (N)</th></tr>\n";
  for (const auto& c : res.cases)
    h << "<tr><td>" << c.c.id << "</td><td class=l>" << html_escape(c.c.name) << "</td><td>"
      << c.c.channels.size() / res.definition.sides.size() << "</td><td>" << num(std::round(c.feasible_percent_of_case1 * 10) / 10)
      << "</td><td>" << num(c.max_flexion_deg) << "</td><td>" << num(c.max_extension_deg) << "</td><td>"
      << num(c.max_lateral_bend_deg) << "</td><td>" << num(std::floor(c.load_at_nominal + 1e-9)) << "</td><td>"
      << num(std::floor(c.max_load + 1e-9)) << "</td></tr>\n";
  h << "</table>\n<h2>Summary</h2>\n<img src=\"summary_feasible.png\" alt=\"feasible per case\">\n";
  h << "<h2>Eight-channel cases</h2>\n<img style=\"max-width:100%\" src=\"feasible_eight_channel_cases.png\" alt=\"eight-channel cases\">\n";
  h << "<h2>Feasible postures</h2>\n";
  for (const auto& c : res.cases) h << "<img src=\"feasible_" << case_stem(c.c.id) << ".png\" alt=\"case " << c.c.id << "\">\n";
  h << "<h2>Maximum hand load</h2>\n";
  for (const auto& c : res.cases) h << "<img src=\"load_" << case_stem(c.c.id) << ".png\" alt=\"case " << c.c.id << "\">\n";
  for (const auto& c : res.cases) {
    if (std::find(excitation_cases.begin(), excitation_cases.end(), c.c.id) == excitation_cases.end()) continue;
    h << "<h2>Excitations, case " << c.c.id << "</h2>\n";
    for (const auto& ch : c.c.channels)
      h << "<img src=\"excitation_" << case_stem(c.c.id) << "_" << ch.name << ".png\" alt=\"" << ch.name << "\">\n";
  }
  h << "</body></html>\n";
  write_file_atomically(dir / "index.html", h.str());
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
    for (const auto& m : res.dof_names) pc << ",required_moment_Nm:" << m;
    for (const auto& ch : c.c.channels) pc << ",excitation:" << ch.name;
    std::vector<int> muscles;
    for (const auto& ch : c.c.channels)
      for (int m : ch.muscles) muscles.push_back(m);
    for (int m : muscles) pc << ",force_N:" << model.muscles[m].name;
    static const char* kAxes[3] = {"flexion", "lateral_bend", "axial_twist"};
    const std::vector<std::string>& levels = res.coupled_levels;
    const Eigen::Index nlev = static_cast<Eigen::Index>(levels.size());
    for (Eigen::Index l = 0; l < nlev; ++l)
      for (const char* a : kAxes) pc << ",constraint_moment_Nm:" << levels[static_cast<std::size_t>(l)] << "_" << a;
    pc << "\n";
    std::vector<std::vector<double>> sto_rows, force_rows;
    for (std::size_t g = 0; g < c.grid.size(); ++g) {
      const PostureSolution& p = c.grid[g];
      const double pitch = res.pitch_deg[g / static_cast<std::size_t>(nr)], roll = res.roll_deg[g % static_cast<std::size_t>(nr)];
      pc << num(pitch) << "," << num(roll) << "," << (p.feasible ? 1 : 0) << "," << num(p.feasible ? p.objective : NAN)
         << "," << num(p.max_load) << "," << num(std::floor(p.max_load + 1e-9));
      for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(res.dof_names.size()); ++j) pc << "," << num(p.required_moment[j]);
      for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(c.c.channels.size()); ++k) pc << "," << num(p.feasible ? p.excitation[k] : NAN);
      for (int m : muscles) pc << "," << num(p.feasible ? p.force[m] : NAN);
      for (Eigen::Index l = 0; l < nlev; ++l)
        for (int a = 0; a < 3; ++a) pc << "," << num(p.feasible ? p.constraint_moment(l, a) : NAN);
      pc << "\n";
      if (p.feasible) {
        std::vector<double> row = {static_cast<double>(sto_rows.size()), pitch, roll};
        std::vector<double> forces = row;
        for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(c.c.channels.size()); ++k) row.push_back(p.excitation[k]);
        sto_rows.push_back(row);
        for (int m : muscles) forces.push_back(p.force[m]);
        force_rows.push_back(forces);
      }
    }
    write_file_atomically(dir / (case_stem(c.c.id) + ".csv"), pc.str());
    std::vector<std::string> cols = {"time", "trunk_pitch", "trunk_roll"};
    for (const auto& ch : c.c.channels) cols.push_back(ch.name);
    write_file_atomically(dir / (case_stem(c.c.id) + "_excitations.sto"),
                          storage_text(case_stem(c.c.id) + "_excitations", cols, sto_rows, true));
    // Muscle forces (N) along the same feasible postures, one column per muscle of the case.
    cols.resize(3);
    for (int m : muscles) cols.push_back(model.muscles[m].name);
    write_file_atomically(dir / (case_stem(c.c.id) + "_forces.sto"), storage_text(case_stem(c.c.id) + "_forces", cols, force_rows, true));
  }
  write_file_atomically(dir / "summary.csv", csv.str());
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(dir / "study.toml", "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " +
                                                res.definition.file + "\n" + study_text);
}

}  // namespace trunkfes
