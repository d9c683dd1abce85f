#include <trunkfes/report/study_outputs.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/criteria_outputs.hpp>
#include <trunkfes/report/hand_force_outputs.hpp>
#include <trunkfes/report/interactive_report.hpp>
#include <trunkfes/report/plot.hpp>
#include <trunkfes/report/report_assets.hpp>
#include <trunkfes/report/robustness_outputs.hpp>
#include <trunkfes/report/select_outputs.hpp>

namespace trunkfes {
namespace {

std::string channel_list(const Case& c) {
  std::string s;
  for (std::size_t k = 0; k < c.channels.size(); ++k) s += (k ? " " : "") + c.channels[k].name;
  return s;
}

}  // namespace

namespace {

// What the figures need of one case, per grid index (pitch_index * n_roll + roll_index): 1/0 for
// feasible, and the maximum load and each mapped channel's excitation (NaN where infeasible).
struct CaseMaps {
  std::vector<double> feasible, load;
  std::vector<std::vector<double>> excitation;  // per channel, for the excitation-map cases only
};

// Map layout: values[ix * n_pitch + ip] with x = roll, y = pitch.
std::vector<double> grid_field(const StudyResult& res, const std::vector<double>& by_grid_index) {
  return map_values(res.pitch_deg.size(), res.roll_deg.size(), by_grid_index);
}

// The summary figure: which channel set for which goal. The cases ordered, best first, by
// feasible postures, forward flexion held and hand load at nominal, each labelled by its channel set.
void write_goal_summary(const StudyResult& res, const std::filesystem::path& dir) {
  const std::vector<std::tuple<std::string, std::string, double CaseResult::*>> goals = {
      {"Feasible postures", "% of case 1", &CaseResult::feasible_percent_of_case1},
      {"Forward flexion held", "deg", &CaseResult::max_flexion_deg},
      {"Hand load at nominal", "N", &CaseResult::load_at_nominal}};
  std::vector<BarPanel> panels;
  for (const auto& [title, unit, member] : goals) {
    std::vector<const CaseResult*> order;
    for (const auto& c : res.cases) order.push_back(&c);
    auto value = [&, m = member](const CaseResult* c) {
      return c->nominal_feasible || m == &CaseResult::feasible_percent_of_case1 ? c->*m : NAN;
    };
    std::stable_sort(order.begin(), order.end(), [&](const CaseResult* a, const CaseResult* b) {
      const double x = value(a), y = value(b);
      if (std::isnan(x) || std::isnan(y)) return !std::isnan(x) && std::isnan(y);
      return x > y;
    });
    BarPanel p;
    p.title = title + ", best first";
    p.value_label = unit;
    for (const CaseResult* c : order) {
      p.labels.push_back(channel_set_label(c->c, res.study) + " (" + std::to_string(c->c.id) + ")");
      p.values.push_back(value(c));
    }
    panels.push_back(std::move(p));
  }
  write_bar_panels(panels, dir / "summary_goals");
}

// Figures of every case, its maps read one case at a time by `maps_of(case index)`.
void write_study_figures(const StudyResult& res, const std::filesystem::path& dir, const std::vector<int>& excitation_cases,
                         const std::function<CaseMaps(std::size_t)>& maps_of) {
  std::size_t case1 = 0;
  for (std::size_t c = 0; c < res.cases.size(); ++c)
    if (res.cases[c].c.id == 1) case1 = c;
  const std::vector<double> outline = grid_field(res, maps_of(case1).feasible);
  const std::pair<double, double> nominal{0.0, 0.0};
  double load_max = 0.0;
  for (const auto& c : res.cases) load_max = std::max(load_max, c.max_load);
  std::vector<MapPlot> eight_channel;  // 4 channels per side: the cases that choose the implant's muscles
  for (std::size_t ci = 0; ci < res.cases.size(); ++ci) {
    const CaseResult& c = res.cases[ci];
    const CaseMaps maps = maps_of(ci);
    const std::string stem = case_file_stem(c.c.id);
    MapPlot f;
    // Every title names the case in full: its name first, wrapped to the figure's width.
    const std::string named = wrap_title("Case " + std::to_string(c.c.id) + ": " + c.c.name, 52) + "\n";
    f.title =
        named + "feasible " + format_number(std::round(c.feasible_percent_of_case1 * 10) / 10) + " % of case 1 (line: case 1)";
    f.x_label = "trunk roll (deg)";
    f.y_label = "trunk pitch (deg, flexion +)";
    f.x = res.roll_deg;
    f.y = res.pitch_deg;
    f.values = grid_field(res, maps.feasible);
    f.outline = outline;
    f.binary = true;
    f.marker = nominal;
    write_map_plot(f, dir / ("feasible_" + stem));
    if (c.c.channels.size() == 4 * res.study.sides.size()) {
      MapPlot small = f;
      small.title = wrap_title("Case " + std::to_string(c.c.id) + ": " + c.c.name, 30) + "\n" +
                    format_number(std::round(c.feasible_percent_of_case1)) + " % of case 1";
      eight_channel.push_back(small);
    }
    MapPlot l = f;
    l.binary = false;
    l.title = named + "maximum hand load";
    l.colorbar_label = "N";
    l.values = grid_field(res, maps.load);
    l.value_min = 0.0;
    l.value_max = std::max(1.0, load_max);
    write_map_plot(l, dir / ("load_" + stem));
    if (std::find(excitation_cases.begin(), excitation_cases.end(), c.c.id) != excitation_cases.end())
      for (std::size_t k = 0; k < c.c.channels.size(); ++k) {
        MapPlot e = l;
        e.title = named + "excitation of " + c.c.channels[k].name;
        e.colorbar_label = "excitation";
        e.value_max = 1.0;
        e.values = grid_field(res, maps.excitation[k]);
        write_map_plot(e, dir / ("excitation_" + stem + "_" + c.c.channels[k].name));
      }
  }
  if (!eight_channel.empty()) write_map_grid(eight_channel, 6, dir / "feasible_eight_channel_cases");
  write_goal_summary(res, dir);
}

// summary.csv, summary.json (one row per case) and study.toml.
void write_study_summaries(const StudyResult& res, const Model& model, const std::filesystem::path& dir,
                           const std::string& study_text) {
  std::ostringstream csv;
  csv << "case,name,channels_per_side,channels,feasible_postures,feasible_percent_of_case1,nominal_feasible,"
         "max_flexion_deg,max_extension_deg,max_lateral_bend_deg,load_at_nominal_N,load_at_nominal_floor_N,"
         "max_load_N,max_load_floor_N,max_load_pitch_deg,max_load_roll_deg\n";
  nlohmann::json summary;
  summary["study"] = res.study.name;
  summary["program"] = std::string("trunkfes ") + TRUNKFES_VERSION;
  summary["model"] = model.name;
  summary["criterion"] = kRecruitmentCriterionNames[static_cast<int>(res.study.criterion)];
  summary["grid"] = {{"pitch_deg", res.pitch_deg}, {"roll_deg", res.roll_deg}};
  auto jnum = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
  for (const CaseResult& c : res.cases) {
    const auto per_side = channels_per_side(c.c, res.study);
    // A case that holds no posture has no largest load and no posture of it: empty, not 0 N at (0, 0).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool holds = c.feasible_count > 0;
    const double max_load = holds ? c.max_load : nan, load_pitch = holds ? c.max_load_pitch_deg : nan;
    const double load_roll = holds ? c.max_load_roll_deg : nan;
    csv << c.c.id << ",\"" << c.c.name << "\"," << per_side << ",\"" << channel_list(c.c) << "\"," << c.feasible_count << ","
        << format_cell(c.feasible_percent_of_case1) << "," << (c.nominal_feasible ? 1 : 0) << ","
        << format_cell(c.max_flexion_deg) << "," << format_cell(c.max_extension_deg) << "," << format_cell(c.max_lateral_bend_deg)
        << "," << format_cell(c.load_at_nominal) << "," << format_cell(std::floor(c.load_at_nominal + 1e-9)) << ","
        << format_cell(max_load) << "," << format_cell(std::floor(max_load + 1e-9)) << "," << format_cell(load_pitch) << ","
        << format_cell(load_roll) << "\n";
    nlohmann::json j = {
        {"case", c.c.id},
        {"name", c.c.name},
        {"channels_per_side", per_side},
        {"feasible_postures", c.feasible_count},
        {"feasible_percent_of_case1", c.feasible_percent_of_case1},
        {"nominal_feasible", c.nominal_feasible},
        {"max_flexion_deg", jnum(c.max_flexion_deg)},
        {"max_extension_deg", jnum(c.max_extension_deg)},
        {"max_lateral_bend_deg", jnum(c.max_lateral_bend_deg)},
        {"load_at_nominal_N", c.load_at_nominal},
        {"max_load_N", jnum(max_load)},
        {"max_load_at", holds ? nlohmann::json{{"pitch_deg", load_pitch}, {"roll_deg", load_roll}} : nlohmann::json()}};
    for (const auto& ch : c.c.channels) j["channels"].push_back(ch.name);
    summary["cases"].push_back(j);
  }
  write_file_atomically(dir / "summary.csv", csv.str());
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(dir / "study.toml",
                        "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " + res.study.file + "\n" + study_text);
}

// The header row of a case table.
std::string case_table_header(const StudyResult& res, const Model& model, const Case& c, const std::vector<int>& muscles) {
  std::ostringstream pc;
  pc << "pitch_deg,roll_deg,feasible,objective,max_load_N,max_load_floor_N";
  for (const auto& m : res.dof_names) pc << ",required_moment_Nm:" << m;
  for (const auto& ch : c.channels) pc << ",excitation:" << ch.name;
  for (int m : muscles) pc << ",force_N:" << model.muscles[static_cast<std::size_t>(m)].name;
  static const char* kAxes[3] = {"flexion", "lateral_bend", "axial_twist"};
  for (const auto& level : res.coupled_levels)
    for (const char* a : kAxes) pc << ",constraint_moment_Nm:" << level << "_" << a;
  pc << "\n";
  return pc.str();
}

// One posture's row of its case table.
void append_case_row(std::string& out, const StudyResult& res, const Case& c, const std::vector<int>& muscles, double pitch,
                     double roll, const PostureSolution& p) {
  std::ostringstream pc;
  pc << format_cell(pitch) << "," << format_cell(roll) << "," << (p.feasible ? 1 : 0) << ","
     << format_cell(p.feasible ? p.objective : NAN) << "," << format_cell(p.max_load) << ","
     << format_cell(std::floor(p.max_load + 1e-9));
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(res.dof_names.size()); ++j)
    pc << "," << format_cell(p.required_moment[j]);
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(c.channels.size()); ++k)
    pc << "," << format_cell(p.feasible ? p.excitation[k] : NAN);
  for (int m : muscles) pc << "," << format_cell(p.feasible ? p.force[m] : NAN);
  const Eigen::Index nlev = static_cast<Eigen::Index>(res.coupled_levels.size());
  for (Eigen::Index l = 0; l < nlev; ++l)
    for (int a = 0; a < 3; ++a) pc << "," << format_cell(p.feasible ? p.constraint_moment(l, a) : NAN);
  pc << "\n";
  out += pc.str();
}

// Doubles per posture in a case's figure scratch file: feasible, load, and each channel's
// excitation when the case's excitation maps are drawn.
std::size_t figure_record_width(const Case& c, bool excitation_maps) { return 2 + (excitation_maps ? c.channels.size() : 0); }

std::ofstream open_output(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError(path.string() + ": cannot write (is the folder writable?)");
  return out;
}

void check_written(std::ostream& out, const std::filesystem::path& path) {
  if (!out) throw OutputError(path.string() + ": write failed (disk full?)");
}

}  // namespace

struct StudyWriter::CaseFiles {
  std::string stem;
  Case c;
  std::vector<int> muscles;  // of the case's channels, in channel order
  bool excitation_maps = false;
  std::filesystem::path table_path, excitations_body_path, forces_body_path, maps_path;
  std::ofstream table, excitations_body, forces_body, maps;
  long feasible_rows = 0;  // the .sto "time" column
  // The controls' sweep: at the nominal roll, per pitch index, feasible or not and each model
  // muscle's excitation.
  std::vector<char> sweep_feasible;
  std::vector<std::vector<double>> sweep_excitations;
};

StudyWriter::StudyWriter(const StudyPlan& plan, const Model& model, std::filesystem::path dir, std::vector<int> excitation_cases,
                         MirrorSymmetry mirror)
    : model_(model),
      dir_(std::move(dir)),
      excitation_cases_(std::move(excitation_cases)),
      header_(plan.header),
      mirror_(std::move(mirror)) {
  const StudyResult& header = plan.header;
  for (CaseResult& cr : header_.cases) cr.grid.clear();
  for (const CaseResult& cr : header.cases) {
    auto f = std::make_unique<CaseFiles>();
    f->stem = case_file_stem(cr.c.id);
    f->c = cr.c;
    for (const auto& ch : cr.c.channels)
      for (int m : ch.muscles) f->muscles.push_back(m);
    f->excitation_maps = std::find(excitation_cases_.begin(), excitation_cases_.end(), cr.c.id) != excitation_cases_.end();
    f->table_path = dir_ / (f->stem + ".csv");
    f->excitations_body_path = dir_ / ("." + f->stem + "_excitations.rows");
    f->forces_body_path = dir_ / ("." + f->stem + "_forces.rows");
    f->maps_path = dir_ / ("." + f->stem + ".maps");
    f->table = open_output(f->table_path);
    f->excitations_body = open_output(f->excitations_body_path);
    f->forces_body = open_output(f->forces_body_path);
    f->maps = open_output(f->maps_path);
    f->sweep_feasible.assign(header.pitch_deg.size(), 0);
    f->sweep_excitations.resize(header.pitch_deg.size());
    f->table << case_table_header(header, model_, cr.c, f->muscles);
    check_written(f->table, f->table_path);
    cases_.push_back(std::move(f));
  }
}

StudyWriter::~StudyWriter() = default;

void StudyWriter::append(long first, const std::vector<std::vector<PostureSolution>>& block) {
  const std::size_t nr = header_.roll_deg.size();
  std::string table, excitations, forces;
  std::vector<double> record, row;
  for (std::size_t ci = 0; ci < cases_.size(); ++ci) {
    CaseFiles& f = *cases_[ci];
    table.clear();
    excitations.clear();
    forces.clear();
    record.clear();
    const auto nc = static_cast<Eigen::Index>(f.c.channels.size());
    for (std::size_t i = 0; i < block[ci].size(); ++i) {
      const std::size_t g = static_cast<std::size_t>(first) + i;
      const PostureSolution& p = block[ci][i];
      const double pitch = header_.pitch_deg[g / nr], roll = header_.roll_deg[g % nr];
      append_case_row(table, header_, f.c, f.muscles, pitch, roll, p);
      if (static_cast<long>(g % nr) == header_.nominal_index % static_cast<long>(nr)) {
        f.sweep_feasible[g / nr] = p.feasible ? 1 : 0;
        f.sweep_excitations[g / nr] = muscle_excitations(f.c, p, model_.muscles.size());
      }
      record.push_back(p.feasible ? 1.0 : 0.0);
      record.push_back(p.feasible ? p.max_load : NAN);
      if (f.excitation_maps)
        for (Eigen::Index k = 0; k < nc; ++k) record.push_back(p.feasible ? p.excitation[k] : NAN);
      if (!p.feasible) continue;
      row = {static_cast<double>(f.feasible_rows++), pitch, roll};
      for (Eigen::Index k = 0; k < nc; ++k) row.push_back(p.excitation[k]);
      append_storage_row(excitations, row);
      row.resize(3);
      for (int m : f.muscles) row.push_back(p.force[m]);
      append_storage_row(forces, row);
    }
    f.table << table;
    f.excitations_body << excitations;
    f.forces_body << forces;
    f.maps.write(reinterpret_cast<const char*>(record.data()), static_cast<std::streamsize>(record.size() * sizeof(double)));
    check_written(f.table, f.table_path);
    check_written(f.excitations_body, f.excitations_body_path);
    check_written(f.forces_body, f.forces_body_path);
    check_written(f.maps, f.maps_path);
  }
}

namespace {

// A .sto file: its header, then the rows written so far to `body` (removed afterwards).
void write_storage_file(const std::filesystem::path& path, const std::string& name, const std::vector<std::string>& columns,
                        long rows, const std::filesystem::path& body) {
  std::ofstream out = open_output(path);
  out << storage_header(name, columns, static_cast<std::size_t>(rows), AngleUnit::Degrees);
  {
    std::ifstream in(body, std::ios::binary);
    if (!in) throw OutputError(body.string() + ": cannot read back the rows written");
    if (rows > 0) out << in.rdbuf();
  }
  out.flush();
  check_written(out, path);
  std::filesystem::remove(body);
}

// The OpenSim controls file of a case: every model muscle's excitation along the
// pitch sweep at the nominal roll through the feasible postures connected to the nominal one,
// from the most extended to the most flexed, at 1 deg/s (time in s = degrees from the start).
// None when the nominal posture is not held.
void write_controls_file(const std::filesystem::path& path, const std::string& name, const StudyResult& res, const Model& model,
                         const std::vector<char>& feasible, const std::vector<std::vector<double>>& excitations) {
  const long nr = static_cast<long>(res.roll_deg.size());
  const long nominal = res.nominal_index / nr;
  if (!feasible[static_cast<std::size_t>(nominal)]) return;
  long first = nominal, last = nominal;
  while (first > 0 && feasible[static_cast<std::size_t>(first - 1)]) --first;
  while (last + 1 < static_cast<long>(feasible.size()) && feasible[static_cast<std::size_t>(last + 1)]) ++last;
  std::vector<std::vector<double>> rows;
  const double start = res.pitch_deg[static_cast<std::size_t>(first)];
  for (long i = first; i <= last; ++i) {
    std::vector<double> row = {res.pitch_deg[static_cast<std::size_t>(i)] - start};
    const auto& u = excitations[static_cast<std::size_t>(i)];
    row.insert(row.end(), u.begin(), u.end());
    rows.push_back(std::move(row));
  }
  std::ofstream out = open_output(path);
  out << controls_storage_text(name, model, rows);
  out.flush();
  check_written(out, path);
}

}  // namespace

void StudyWriter::finish(const StudyResult& res, const std::string& study_text, const StudyExtras& extras) {
  const SelectResult* selection = extras.selection;
  const bool figures = res.study.figures;
  const std::size_t per_case = header_.pitch_deg.size() * header_.roll_deg.size();
  for (auto& fp : cases_) {
    CaseFiles& f = *fp;
    for (std::ofstream* out : {&f.table, &f.excitations_body, &f.forces_body, &f.maps}) out->close();
    check_written(f.table, f.table_path);
    std::vector<std::string> cols = {"time", "trunk_pitch", "trunk_roll"};
    for (const auto& ch : f.c.channels) cols.push_back(ch.name);
    write_storage_file(dir_ / (f.stem + "_excitations.sto"), f.stem + "_excitations", cols, f.feasible_rows,
                       f.excitations_body_path);
    // Muscle forces (N) along the same feasible postures, one column per muscle of the case.
    cols.resize(3);
    for (int m : f.muscles) cols.push_back(model_.muscles[static_cast<std::size_t>(m)].name);
    write_storage_file(dir_ / (f.stem + "_forces.sto"), f.stem + "_forces", cols, f.feasible_rows, f.forces_body_path);
    write_controls_file(dir_ / (f.stem + "_controls.sto"), f.stem + "_controls", res, model_, f.sweep_feasible,
                        f.sweep_excitations);
  }
  write_study_summaries(res, model_, dir_, study_text);
  if (selection) {
    const std::filesystem::path select_dir = dir_ / "select";
    std::error_code ec;
    std::filesystem::create_directories(select_dir, ec);
    if (ec) throw OutputError(select_dir.string() + ": cannot create the folder (" + ec.message() + ")");
    write_select_outputs(*selection, model_, select_dir, study_text);
  }
  if (extras.criteria) write_criteria_outputs(*extras.criteria, model_, dir_);
  if (extras.hand_force) write_hand_force_outputs(*extras.hand_force, figures, dir_);
  if (extras.robustness) {
    const std::filesystem::path robustness_dir = dir_ / "robustness";
    std::error_code ec;
    std::filesystem::create_directories(robustness_dir, ec);
    if (ec) throw OutputError(robustness_dir.string() + ": cannot create the folder (" + ec.message() + ")");
    write_robustness_outputs(*extras.robustness, robustness_dir, study_text);
  }
  if (figures) {
    // The figures read each case's maps back from its scratch file, one case at a time.
    auto maps_of = [&](std::size_t ci) {
      const CaseFiles& f = *cases_[ci];
      const std::size_t width = figure_record_width(f.c, f.excitation_maps);
      std::vector<double> record(per_case * width);
      std::ifstream in(f.maps_path, std::ios::binary);
      in.read(reinterpret_cast<char*>(record.data()), static_cast<std::streamsize>(record.size() * sizeof(double)));
      if (!in) throw OutputError(f.maps_path.string() + ": cannot read back the figure data written");
      CaseMaps maps;
      maps.feasible.resize(per_case);
      maps.load.resize(per_case);
      maps.excitation.assign(width - 2, std::vector<double>(per_case));
      for (std::size_t g = 0; g < per_case; ++g) {
        maps.feasible[g] = record[g * width];
        maps.load[g] = record[g * width + 1];
        for (std::size_t k = 2; k < width; ++k) maps.excitation[k - 2][g] = record[g * width + k];
      }
      return maps;
    };
    write_study_figures(res, dir_, excitation_cases_, maps_of);
    write_interactive_report(res, model_, mirror_, dir_, excitation_cases_, extras);
  }
  for (auto& f : cases_) std::filesystem::remove(f->maps_path);
}

std::string controls_storage_text(const std::string& name, const Model& model, const std::vector<std::vector<double>>& rows) {
  std::vector<std::string> columns = {"time"};
  for (const Muscle& m : model.muscles) columns.push_back(m.name);
  return storage_text(name, columns, rows, AngleUnit::Radians);
}

namespace {

// About 20 characters a number (17 significant digits, sign, exponent, separator).
constexpr double kBytesPerNumber = 20.0;

std::size_t case_muscles(const Case& c) {
  std::size_t muscles = 0;
  for (const auto& ch : c.channels) muscles += ch.muscles.size();
  return muscles;
}

double case_table_bytes_per_posture(const StudyResult& header, std::size_t case_index) {
  const Case& c = header.cases[case_index].c;
  return kBytesPerNumber * static_cast<double>(6 + header.dof_names.size() + c.channels.size() + case_muscles(c) +
                                               3 * header.coupled_levels.size());
}

}  // namespace

StudyOutputEstimate estimate_study_outputs(const StudyResult& header, const std::vector<int>& excitation_cases) {
  const bool figures = header.study.figures;
  StudyOutputEstimate e;
  const double postures = static_cast<double>(header.pitch_deg.size() * header.roll_deg.size());
  std::size_t widest = 0;
  for (std::size_t c = 0; c < header.cases.size(); ++c) {
    const Case& cs = header.cases[c].c;
    const bool mapped = std::find(excitation_cases.begin(), excitation_cases.end(), cs.id) != excitation_cases.end();
    const std::size_t width = figure_record_width(cs, mapped);
    widest = std::max(widest, width);
    e.disk_bytes += postures * estimated_bytes_per_posture(header, c);
    if (figures) {
      e.disk_bytes += 2e5 * static_cast<double>(width);                    // about 200 kB per map, PNG + SVG
      e.disk_bytes += postures * case_table_bytes_per_posture(header, c);  // the report's copy of the case table
    }
  }
  if (figures) e.disk_bytes += static_cast<double>(plotly_bundle_js().size());
  // The figures read one case's record back at a time, and hold about three copies while drawing.
  if (figures) e.memory_bytes = 3.0 * sizeof(double) * static_cast<double>(widest) * postures;
  return e;
}

double estimated_bytes_per_posture(const StudyResult& header, std::size_t case_index) {
  const Case& c = header.cases[case_index].c;
  const double sto = static_cast<double>((3 + c.channels.size()) + (3 + case_muscles(c)));
  return case_table_bytes_per_posture(header, case_index) + kBytesPerNumber * sto;
}

}  // namespace trunkfes
