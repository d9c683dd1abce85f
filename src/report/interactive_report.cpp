#include <trunkfes/report/interactive_report.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/criteria_outputs.hpp>
#include <trunkfes/report/hand_force_outputs.hpp>
#include <trunkfes/report/report_assets.hpp>
#include <trunkfes/report/robustness_outputs.hpp>
#include <trunkfes/report/select_outputs.hpp>

namespace trunkfes {

namespace {

std::string read_back(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OutputError(path.string() + ": cannot read back what was written");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The full names of the segment abbreviations the reference study's model's muscle table uses.
const std::map<std::string, std::string>& segment_full_names() {
  static const std::map<std::string, std::string> names = {
      {"ES", "erector spinae"},
      {"LD1", "latissimus dorsi 1, lateral"},
      {"LD2", "latissimus dorsi 2, medial"},
      {"RA", "rectus abdominis"},
      {"EO", "external oblique"},
      {"IO", "internal oblique"},
      {"QL", "quadratus lumborum"},
      {"G1", "gluteus maximus 1, lateral"},
      {"G2", "gluteus maximus 2, central"},
      {"G3", "gluteus maximus 3, medial"},
      {"AM", "adductor magnus, posterior"},
      {"SM", "semimembranosus"},
      {"ST", "semitendinosus"},
      {"BF", "biceps femoris, long head"},
      {"RF", "rectus femoris"},
      {"SA", "sartorius"},
      {"IL", "iliacus"},
      {"PM", "psoas major"},
  };
  return names;
}

// The group names the reference study's case names use (Lambrecht et al. 2009: "ES, EO+IO, G, IP"),
// each for segments stimulated together.
struct GroupName {
  const char* name;
  const char* muscles;
  const char* segments;
};
constexpr GroupName kGroupNames[] = {{"G", "gluteus maximus, all three parts", "G1+G2+G3"},
                                     {"IP", "iliopsoas: iliacus and psoas major", "IL+PM"},
                                     {"LD", "latissimus dorsi, both parts", "LD1+LD2"}};

// Whether `word` is a whole word (between non-letters) of some case's name.
bool in_case_names(const StudyResult& res, const std::string& word) {
  for (const CaseResult& c : res.cases) {
    const std::string& n = c.c.name;
    for (std::size_t at = n.find(word); at != std::string::npos; at = n.find(word, at + 1)) {
      const bool starts = at == 0 || !std::isalnum(static_cast<unsigned char>(n[at - 1]));
      const std::size_t end = at + word.size();
      const bool ends = end == n.size() || !std::isalnum(static_cast<unsigned char>(n[end]));
      if (starts && ends) return true;
    }
  }
  return false;
}

// The files of a case in the results folder (those that exist), relative to it.
nlohmann::json case_files(const CaseResult& c, const std::filesystem::path& dir, bool excitation_maps) {
  const std::string stem = case_file_stem(c.c.id);
  nlohmann::json f = {{"table", stem + ".csv"},
                      {"excitations", stem + "_excitations.sto"},
                      {"forces", stem + "_forces.sto"},
                      {"feasible_figure", "feasible_" + stem + ".png"},
                      {"load_figure", "load_" + stem + ".png"}};
  f["controls"] =
      std::filesystem::exists(dir / (stem + "_controls.sto")) ? nlohmann::json(stem + "_controls.sto") : nlohmann::json();
  f["excitation_figures"] = nlohmann::json::array();
  if (excitation_maps)
    for (const auto& ch : c.c.channels) f["excitation_figures"].push_back("excitation_" + stem + "_" + ch.name + ".png");
  return f;
}

bool has_excitation_maps(const CaseResult& c, const std::vector<int>& excitation_cases) {
  return std::find(excitation_cases.begin(), excitation_cases.end(), c.c.id) != excitation_cases.end();
}

// report/study.js: what the page knows of the study before it loads any case table.
std::string study_data_script(const StudyResult& res, const Model& model, const MirrorSymmetry& mirror,
                              const std::filesystem::path& dir, const std::vector<int>& excitation_cases,
                              const HandForceStudy* hand_force) {
  const nlohmann::json summary = nlohmann::json::parse(read_back(dir / "summary.json"));
  nlohmann::json d = {{"study", res.study.name},    {"program", summary["program"]},
                      {"model", model.name},        {"pitch_deg", res.pitch_deg},
                      {"roll_deg", res.roll_deg},   {"nominal_index", res.nominal_index},
                      {"dof_names", res.dof_names}, {"coupled_levels", res.coupled_levels},
                      {"sides", res.study.sides}};
  d["mirror"] = {{"symmetric", mirror.symmetric},
                 {"reason", mirror.reason},
                 {"dof_sign", mirror.dof_sign},
                 {"constraint_axis_sign", mirror.constraint_axis_sign}};
  d["glossary"] = nlohmann::json::array();
  for (const std::string& seg : res.study.segment_order) {
    const auto known = segment_full_names().find(seg);
    const auto muscles = res.study.segments.find(seg);
    d["glossary"].push_back({{"segment", seg},
                             {"name", known == segment_full_names().end() ? "" : known->second},
                             {"muscles", muscles == res.study.segments.end() ? std::vector<std::string>{} : muscles->second}});
  }
  d["cases"] = nlohmann::json::array();
  for (std::size_t c = 0; c < res.cases.size(); ++c) {
    nlohmann::json j = summary["cases"][c];
    j["files"] = case_files(res.cases[c], dir, has_excitation_maps(res.cases[c], excitation_cases));
    j["data"] = "report/" + case_file_stem(res.cases[c].c.id) + ".js";
    j["channel_set"] = channel_set_label(res.cases[c].c, res.study);
    if (hand_force)  // its sagittal hand-force polygons, shown with a clicked posture
      for (const HandForceCase& hc : hand_force->cases)
        if (hc.c.id == res.cases[c].c.id) j["hand_force_data"] = "report/hand_force_" + case_file_stem(hc.c.id) + ".js";
    if (mirror.symmetric) {
      j["channel_mirror"] = mirror.channel_mirror[c];
      j["muscle_mirror"] = mirror.muscle_mirror[c];
    }
    d["cases"].push_back(j);
  }
  return "trunkfesStudy(" + d.dump() + ");\n";
}

// One row of the case table: each cell's sort value in data-value.
void case_table_row(std::ostringstream& h, const CaseResult& c, const StudySettings& study, const nlohmann::json& files) {
  auto cell = [&](double v, const std::string& shown) {  // "-" for a missing value (nominal not held)
    h << "<td data-value=\"" << format_cell(v) << "\">" << (shown.empty() ? "-" : shown) << "</td>";
  };
  h << "<tr data-case=\"" << c.c.id << "\">";
  cell(c.c.id, std::to_string(c.c.id));
  h << "<td class=\"l\" data-value=\"" << html_escape(c.c.name) << "\">" << html_escape(c.c.name) << "</td>";
  cell(static_cast<double>(channels_per_side(c.c, study)), std::to_string(channels_per_side(c.c, study)));
  cell(c.feasible_percent_of_case1, shown_value(c.feasible_percent_of_case1, ""));
  cell(c.max_flexion_deg, shown_value(c.max_flexion_deg, ""));
  cell(c.max_extension_deg, shown_value(c.max_extension_deg, ""));
  cell(c.max_lateral_bend_deg, shown_value(c.max_lateral_bend_deg, ""));
  cell(c.load_at_nominal, shown_value(c.load_at_nominal, ""));
  cell(c.max_load, shown_value(c.max_load, ""));
  h << "<td class=\"l files\"><a href=\"" << files["table"].get<std::string>() << "\">CSV</a> <a href=\""
    << files["excitations"].get<std::string>() << "\">excitations.sto</a> <a href=\"" << files["forces"].get<std::string>()
    << "\">forces.sto</a>";
  if (!files["controls"].is_null()) h << " <a href=\"" << files["controls"].get<std::string>() << "\">controls.sto</a>";
  h << " <a href=\"" << files["feasible_figure"].get<std::string>() << "\">feasible map</a> <a href=\""
    << files["load_figure"].get<std::string>() << "\">load map</a>";
  if (!files["excitation_figures"].empty()) h << " <a href=\"#excitations-" << c.c.id << "\">excitation maps</a>";
  h << "</td></tr>\n";
}

// The signs of the posture angles and the glossary of the study's segments.
void glossary_section(std::ostringstream& h, const StudyResult& res) {
  h << "<section id=\"glossary\"><h2>Segments and signs</h2>\n<div class=\"side-by-side\"><table><thead><tr><th "
       "class=\"l\">segment</th><th class=\"l\">muscle</th><th class=\"l\">model muscles</th></tr></thead><tbody>\n";
  for (const std::string& seg : res.study.segment_order) {
    const auto known = segment_full_names().find(seg);
    std::string muscles;
    if (const auto m = res.study.segments.find(seg); m != res.study.segments.end())
      for (const auto& name : m->second) muscles += (muscles.empty() ? "" : ", ") + name;
    h << "<tr><td class=\"l\">" << html_escape(seg) << "</td><td class=\"l\">"
      << (known == segment_full_names().end() ? "" : known->second) << "</td><td class=\"l\">" << html_escape(muscles)
      << "</td></tr>\n";
  }
  for (const GroupName& g : kGroupNames)  // the names the cases use that are no segment's
    if (in_case_names(res, g.name) && !res.study.segments.contains(g.name))
      h << "<tr><td class=\"l\">" << g.name << "</td><td class=\"l\">" << g.muscles << " (in case names)</td><td class=\"l\">"
        << g.segments << "</td></tr>\n";
  h << "</tbody></table>\n<figure><img src=\"report/posture_signs.svg\" alt=\"posture angle signs\" width=\"450\"><figcaption>"
       "Trunk pitch: flexion (leaning forward) positive, the pelvis taking 1/(1 + lumbar-to-pelvic ratio) of it. Trunk "
       "roll: lateral bend to the right positive. Channel names end in the side (_"
    << html_escape(res.study.sides.empty() ? std::string("r") : res.study.sides.front())
    << " right). Excitations are 0..1 of the stimulated maximum; forces in N; moments in N m; hand load in N (both "
       "hands, vertical). A tied channel (A+B) drives its segments with one excitation.</figcaption></figure></div>"
       "</section>\n";
}

// The static figures, each captioned with its case's full name.
void figures_section(std::ostringstream& h, const StudyResult& res, const std::vector<int>& excitation_cases) {
  h << "<section id=\"figures\"><h2>Figures</h2>\n<div class=\"figures\">"
    << "<figure class=\"wide\"><img src=\"summary_goals.png\" alt=\"cases ordered per goal\"><figcaption>Which "
       "channel set for which goal: the cases ordered by feasible postures, forward flexion and load at nominal (case id in "
       "brackets)</figcaption></figure>\n<figure class=\"wide\"><img src=\"feasible_eight_channel_cases.png\" "
       "alt=\"eight-channel "
       "cases\"><figcaption>The cases with four channels per side</figcaption></figure></div>\n<h3>Feasible postures</h3><div "
       "class=\"figures\">\n";
  auto figure = [&](const std::string& file, const CaseResult& c, const std::string& what) {
    h << "<figure><img src=\"" << file << "\" alt=\"" << what << ", case " << c.c.id << "\"><figcaption>Case " << c.c.id << ", "
      << html_escape(c.c.name) << ": " << what << "</figcaption></figure>\n";
  };
  for (const auto& c : res.cases) figure("feasible_" + case_file_stem(c.c.id) + ".png", c, "feasible postures");
  h << "</div><h3>Maximum hand load</h3><div class=\"figures\">\n";
  for (const auto& c : res.cases) figure("load_" + case_file_stem(c.c.id) + ".png", c, "maximum hand load");
  h << "</div>\n";
  for (const auto& c : res.cases) {
    if (!has_excitation_maps(c, excitation_cases)) continue;
    h << "<h3 id=\"excitations-" << c.c.id << "\">Excitations, case " << c.c.id << ", " << html_escape(c.c.name)
      << "</h3><div class=\"figures\">\n";
    for (const auto& ch : c.c.channels)
      figure("excitation_" + case_file_stem(c.c.id) + "_" + ch.name + ".png", c, "excitation of " + ch.name);
    h << "</div>\n";
  }
  h << "</section>\n";
}

// The channel-set search's section: its summary when it ran with the study, else how to run it.
void selection_section(std::ostringstream& h, const SelectResult* selection, bool select_section) {
  if (!selection && !select_section) return;
  h << "<section id=\"select\"><h2>The best channel set</h2>\n";
  if (selection)
    h << "<p>Every admissible set of the study's <code>[select]</code> candidates, found exhaustively (<a "
         "href=\"select/index.html\">the search's own page</a>).</p>\n"
      << select_summary_html(*selection, "select/", 3);
  else
    h << "<p class=\"note\">The study file has a <code>[select]</code> section: <code>trunkfes study --select</code> (or "
         "<code>trunkfes select</code>) ranks every admissible channel set of its candidates.</p>\n";
  h << "</section>\n";
}

// What the cases' numbers are: the nominal model's, whose stimulated strength may be the top of the
// range robustness draws from, so that they are the best case; the spread then beside them.
std::string headline_note(const StudyResult& res, const StudyExtras& extras) {
  const double nominal = res.study.subject.stimulated_force_factor;
  std::string note = "Every value in this table is the nominal model's, with the study's stimulated strength, " +
                     shown_value(nominal) + "&middot;Fmax.";
  if (!extras.robustness) return note;
  for (const UncertainParameter& p : extras.robustness->settings.parameters) {
    if (p.kind != UncertainKind::Strength || nominal < p.high) continue;
    note += " That is the top of the range robustness draws it from (" + shown_value(p.low) + "&ndash;" + shown_value(p.high) +
            "&middot;Fmax): these are best-case values.";
    for (const RobustnessCase& rc : extras.robustness->cases) {
      const Band& load = rc.bands[4];  // load_at_nominal_N over the samples
      note += " Over the samples, case " + std::to_string(rc.c.id) + "'s load at nominal has median " + shown_value(load.median) +
              " N (5&ndash;95 %: " + shown_value(load.p5) + "&ndash;" + shown_value(load.p95) + " N) against " +
              shown_value(summary_value(rc.nominal, 4)) + " N here;";
    }
    if (note.back() == ';') note.back() = '.';
    note += " See <a href=\"#robustness\">Robustness</a>.";
    break;
  }
  return note;
}

std::string index_html(const StudyResult& res, const Model& model, const std::filesystem::path& dir,
                       const std::vector<int>& excitation_cases, const StudyExtras& extras) {
  const SelectResult* selection = extras.selection;
  std::ostringstream h;
  const std::string name = html_escape(res.study.name);
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>trunkfes: " << name
    << "</title>\n<link rel=\"stylesheet\" href=\"report/report.css\">\n"
       "<script src=\"report/plotly-cartesian.min.js\"></script>\n</head><body>\n";
  h << "<h1>Study " << name << "</h1>\n<p>trunkfes " << TRUNKFES_VERSION << "; model " << html_escape(model.name)
    << "; study file <a href=\"study.toml\">study.toml</a>; tables <a href=\"summary.csv\">summary.csv</a>, <a "
       "href=\"summary.json\">summary.json</a>. Plots drawn with Plotly.js (MIT, <a "
       "href=\"report/plotly-LICENSE.txt\">licence</a>).</p>\n"
       "<nav><a href=\"#cases-section\">Cases</a> · <a href=\"#explore\">Explore the maps</a> · <a href=\"#goals\">Which "
       "set for which goal</a> · "
    << (selection || extras.select_section ? "<a href=\"#select\">The best channel set</a> · " : "")
    << (extras.criteria ? "<a href=\"#criteria\">Recruitment criteria</a> · " : "")
    << (extras.hand_force ? "<a href=\"#hand-force\">Hand force</a> · " : "")
    << (extras.robustness ? "<a href=\"#robustness\">Robustness</a> · " : "")
    << "<a href=\"#glossary\">Segments and signs</a> · <a href=\"#figures\">Figures</a></nav>\n"
       "<noscript><p class=\"note\">The interactive maps need JavaScript; the table and the figures below do not.</p>"
       "</noscript>\n";
  h << "<section id=\"cases-section\"><h2>Cases</h2>\n<p class=\"note\">Click a column heading to sort. Ranges (deg) are "
       "within the feasible region connected to the nominal posture (empty when nominal is not held). Values on this page "
       "have 4 significant digits; the CSV and JSON files keep every digit (summary.csv also gives each load floored to "
       "1 N, as the reference study tabulates loads).</p>\n<p class=\"note\" id=\"headline-note\">"
    << headline_note(res, extras)
    << "</p>\n<table id=\"cases\"><thead><tr><th data-type=\"number\">case</th><th class=\"l\" "
       "data-type=\"text\">name</th><th data-type=\"number\">channels per side</th><th data-type=\"number\">feasible % of "
       "case 1</th><th data-type=\"number\">max flexion (deg)</th><th data-type=\"number\">max extension (deg)</th><th "
       "data-type=\"number\">max lateral bend (deg)</th><th data-type=\"number\">load at nominal (N)</th><th "
       "data-type=\"number\">max load (N)</th><th class=\"l\">files</th></tr></thead><tbody>\n";
  for (const auto& c : res.cases) case_table_row(h, c, res.study, case_files(c, dir, has_excitation_maps(c, excitation_cases)));
  h << "</tbody></table></section>\n";
  h << "<section id=\"explore\"><h2>Explore the maps</h2>\n<div id=\"map-controls\"></div>\n<p id=\"mirror-note\" "
       "class=\"note\"></p>\n<div id=\"map\"></div>\n<div id=\"posture\"></div></section>\n";
  h << "<section id=\"goals\"><h2>Which set for which goal</h2>\n<div id=\"goal-controls\"></div>\n<div "
       "id=\"goal-chart\"></div></section>\n";
  selection_section(h, selection, extras.select_section);
  if (extras.criteria) h << criteria_section_html(*extras.criteria, model);
  if (extras.hand_force) h << hand_force_section_html(*extras.hand_force, true);
  if (extras.robustness)
    h << "<section id=\"robustness\"><h2>Robustness</h2>\n"
      << robustness_summary_html(*extras.robustness, "robustness/", 2) << "</section>\n";
  glossary_section(h, res);
  figures_section(h, res, excitation_cases);
  h << "<script src=\"report/report.js\"></script>\n<script src=\"report/study.js\"></script>\n</body></html>\n";
  return h.str();
}

}  // namespace

void write_interactive_report(const StudyResult& res, const Model& model, const MirrorSymmetry& mirror,
                              const std::filesystem::path& dir, const std::vector<int>& excitation_cases,
                              const StudyExtras& extras) {
  const std::filesystem::path report = dir / "report";
  std::error_code ec;
  std::filesystem::create_directories(report, ec);
  if (ec) throw OutputError(report.string() + ": cannot create the folder (" + ec.message() + ")");
  write_file_atomically(report / "plotly-cartesian.min.js", std::string(plotly_bundle_js()));
  write_file_atomically(report / "plotly-LICENSE.txt", std::string(plotly_license_text()));
  write_file_atomically(report / "report.js", std::string(report_page_js()));
  write_file_atomically(report / "report.css", std::string(report_page_css()));
  write_file_atomically(report / "posture_signs.svg", std::string(report_posture_signs_svg()));
  // Each case table as a script (a page from file:// may not read files, only run scripts).
  for (const auto& c : res.cases) {
    const std::string stem = case_file_stem(c.c.id);
    const std::string table = read_back(dir / (stem + ".csv"));
    write_file_atomically(report / (stem + ".js"),
                          "trunkfesCaseTable(" + std::to_string(c.c.id) + ", " + nlohmann::json(table).dump() + ");\n");
  }
  // Each hand-force case's polygons (hand_force/case_NN_sagittal.csv) as a script, the same way.
  if (extras.hand_force)
    for (const HandForceCase& hc : extras.hand_force->cases) {
      const std::string stem = case_file_stem(hc.c.id);
      const std::string text = read_back(dir / "hand_force" / (stem + "_sagittal.csv"));
      write_file_atomically(report / ("hand_force_" + stem + ".js"),
                            "trunkfesHandForce(" + std::to_string(hc.c.id) + ", " + nlohmann::json(text).dump() + ");\n");
    }
  write_file_atomically(report / "study.js", study_data_script(res, model, mirror, dir, excitation_cases, extras.hand_force));
  write_file_atomically(dir / "index.html", index_html(res, model, dir, excitation_cases, extras));
}

}  // namespace trunkfes
