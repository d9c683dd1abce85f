// The export-controller folder (controller_outputs.hpp).
#include <trunkfes/report/controller_outputs.hpp>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/report/controller_runtime.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

namespace {

// Per node and channel: the excitation as the runtime's pulse width (us); 0 outside the region.
std::vector<double> node_pulse_widths(const ControllerTable& t) {
  const std::size_t nc = t.channels();
  std::vector<double> w(t.excitation.size(), 0.0);
  std::vector<trunkfes_recruitment_curve> curves;
  for (const RecruitmentCurve& c : t.recruitment) curves.push_back(runtime_curve(c));
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = trunkfes_recruitment_pulse_width(&curves[k % nc], t.excitation[k]);
  return w;
}

std::string symbol_prefix(const ControllerTable& t) { return "trunkfes_" + case_file_stem(t.c.id); }

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string c_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// `values` as a C initializer list, `per_line` a line.
template <class T, class Format>
std::string c_list(const std::vector<T>& values, std::size_t per_line, Format format) {
  std::string out = "{";
  for (std::size_t k = 0; k < values.size(); ++k) {
    out += k % per_line == 0 ? "\n    " : " ";
    out += format(values[k]) + (k + 1 < values.size() ? "," : "");
  }
  return out + "\n}";
}

nlohmann::ordered_json axis_json(const std::vector<double>& v) {
  return {{"from_deg", v.front()}, {"step_deg", v.size() > 1 ? v[1] - v[0] : 1.0}, {"count", v.size()}};
}

nlohmann::ordered_json error_json(const ControllerExport& x) {
  const InterpolationError& e = x.error;
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (std::size_t ch = 0; ch < e.channel_max.size(); ++ch)
    channels.push_back({{"name", x.table.c.channels[ch].name}, {"max", e.channel_max[ch]}, {"rms", e.channel_rms[ch]}});
  return {{"where", "the centre of every grid cell whose four nodes are in the region"},
          {"cells_checked", e.cells_checked},
          {"cells_not_held_exactly", e.cells_exact_infeasible},
          {"max", e.max},
          {"rms", e.rms},
          {"max_moment_residual_Nm", e.max_moment_residual},
          {"channels", channels}};
}

nlohmann::ordered_json controller_json(const ControllerExport& x, const ControllerProvenance& p) {
  const ControllerTable& t = x.table;
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (std::size_t ch = 0; ch < t.channels(); ++ch) {
    const RecruitmentCurve& r = t.recruitment[ch];
    channels.push_back({{"name", t.c.channels[ch].name},
                        {"muscles", x.channel_muscles.at(ch)},
                        {"recruitment",
                         {{"shape", kRecruitmentShapeNames[static_cast<int>(r.shape)]},
                          {"threshold_us", r.threshold_us},
                          {"saturation_us", r.saturation_us}}},
                        {"mirror", t.c.channels[static_cast<std::size_t>(t.channel_mirror[ch])].name}});
  }
  const std::size_t nc = t.channels(), nodes = t.region.size();
  const std::vector<double> widths = node_pulse_widths(t);
  nlohmann::ordered_json excitation = nlohmann::ordered_json::array(), pulse = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < nodes; ++k) {
    excitation.push_back(std::vector<double>(t.excitation.begin() + static_cast<long>(k * nc),
                                             t.excitation.begin() + static_cast<long>((k + 1) * nc)));
    pulse.push_back(
        std::vector<double>(widths.begin() + static_cast<long>(k * nc), widths.begin() + static_cast<long>((k + 1) * nc)));
  }
  return {
      {"format", "trunkfes-controller"},
      {"format_version", TRUNKFES_CONTROLLER_FORMAT},
      {"trunkfes", TRUNKFES_VERSION},
      {"study", {{"name", x.study_name}, {"file", p.study_file}, {"fnv1a64", fnv1a64_hex(p.study_text)}}},
      {"model", {{"file", p.model_file}, {"fnv1a64", fnv1a64_hex(p.model_text)}}},
      {"case", {{"id", t.c.id}, {"name", t.c.name}}},
      {"units", {{"angles", "deg"}, {"excitation", "1 (0 to 1)"}, {"pulse_width", "us"}}},
      {"posture", "trunk pitch (flexion +) and trunk roll (right lateral bend +) from the nominal upright posture"},
      {"grid",
       {{"pitch", axis_json(t.pitch_deg)},
        {"roll", axis_json(t.roll_deg)},
        {"node_index", "pitch_index * roll_count + roll_index"}}},
      {"region",
       "the feasible postures 4-connected to the nominal one; outside it the runtime returns the nearest region node's values"},
      {"mirror_roll", t.mirror_roll},
      {"mirror_reason", t.mirror_reason},
      {"channels", channels},
      {"feasible", t.feasible},
      {"in_region", t.region},
      {"excitation", excitation},
      {"pulse_width_us", pulse},
      {"interpolation_error", error_json(x)}};
}

std::string interpolation_csv(const ControllerExport& x) {
  const InterpolationError& e = x.error;
  const std::size_t nc = x.table.channels(), nr = e.roll_deg.size();
  std::ostringstream s;
  s << "pitch_deg,roll_deg,exact_held,moment_residual_Nm,max_error";
  for (const Channel& ch : x.table.c.channels) s << ",error_" << ch.name;
  s << "\n";
  for (std::size_t cell = 0; cell < e.checked.size(); ++cell) {
    if (!e.checked[cell]) continue;
    s << format_number(e.pitch_deg[cell / nr]) << "," << format_number(e.roll_deg[cell % nr]) << ","
      << int(e.exact_feasible[cell]) << "," << format_number(e.moment_residual[cell]) << "," << format_cell(e.max_error[cell]);
    for (std::size_t ch = 0; ch < nc; ++ch) s << "," << format_cell(e.error[cell * nc + ch]);
    s << "\n";
  }
  return s.str();
}

// The largest excitation error per cell, and the moment the table leaves unbalanced.
void write_error_figures(const ControllerExport& x, const std::filesystem::path& dir) {
  const InterpolationError& e = x.error;
  if (e.checked.empty()) return;
  const std::size_t np = e.pitch_deg.size(), nr = e.roll_deg.size();
  for (int which = 0; which < 2; ++which) {
    const std::vector<double>& v = which == 0 ? e.max_error : e.moment_residual;
    MapPlot m = posture_map(e.pitch_deg, e.roll_deg);
    m.title = wrap_title("Case " + std::to_string(x.table.c.id) +
                             (which == 0 ? ": the table's largest excitation error at each cell centre (|table - exact|)"
                                         : ": moment the table's excitations leave unbalanced at each cell centre (N m)"),
                         44);
    m.colorbar_label = which == 0 ? "excitation error" : "N m";
    m.values = map_values(np, nr, v);
    m.outline = map_values(np, nr, e.checked);
    double top = 0;
    for (const double d : v)
      if (std::isfinite(d)) top = std::max(top, d);
    m.value_max = top > 0 ? top : 1.0;
    write_map_plot(m, dir / (which == 0 ? "interpolation_error" : "moment_residual"));
  }
}

}  // namespace

std::string controller_c_header(const ControllerExport& x, const ControllerProvenance& p) {
  const ControllerTable& t = x.table;
  const std::string sym = symbol_prefix(t);
  const std::string guard = upper(sym) + "_H", define = upper(sym) + "_DEFINE";
  const std::size_t nc = t.channels(), nodes = t.region.size();
  const auto number = [](double v) { return format_number(v); };
  std::ostringstream h;
  h << "/* Generated by trunkfes " << TRUNKFES_VERSION << " export-controller; do not edit.\n"
    << " * Case " << t.c.id << " (" << t.c.name << ") of study " << x.study_name << ":\n"
    << " *   study file " << p.study_file << " (FNV-1a 64 " << fnv1a64_hex(p.study_text) << ")\n"
    << " *   model file " << p.model_file << " (FNV-1a 64 " << fnv1a64_hex(p.model_text) << ")\n"
    << " * Each channel's excitation over trunk pitch and roll (deg), read by trunkfes_controller.h:\n"
    << " *   trunkfes_controller_excitation(&" << sym << ", pitch_deg, roll_deg, excitation, &lookup);\n"
    << " * Define " << define << " in exactly one .c file before including this header. */\n"
    << "#ifndef " << guard << "\n#define " << guard << "\n\n#include \"trunkfes_controller.h\"\n\n"
    << "#define " << upper(sym) << "_CHANNELS " << nc << "\n#define " << upper(sym) << "_NODES " << nodes << "\n\n"
    << "extern const trunkfes_controller_table " << sym << ";\n"
    << "/* The same excitations as pulse widths (us) through each channel's recruitment curve. */\n"
    << "extern const double " << sym << "_pulse_width_us[" << nodes * nc << "];\n\n#ifdef " << define << "\n\n";
  std::vector<std::string> names;
  for (const Channel& ch : t.c.channels) names.push_back(ch.name);
  h << "static const char* const " << sym << "_channel_names[" << nc << "] = " << c_list(names, 8, c_string) << ";\n\n";
  h << "static const unsigned char " << sym << "_region[" << nodes
    << "] = " << c_list(t.region, 40, [](unsigned char v) { return std::to_string(int(v)); }) << ";\n\n";
  h << "static const double " << sym << "_excitation[" << nodes * nc << "] = " << c_list(t.excitation, nc, number) << ";\n\n";
  h << "const double " << sym << "_pulse_width_us[" << nodes * nc << "] = " << c_list(node_pulse_widths(t), nc, number)
    << ";\n\n";
  std::vector<std::string> curves;
  for (const RecruitmentCurve& c : t.recruitment)
    curves.push_back(std::string("{") +
                     (c.shape == RecruitmentShape::Smooth ? "TRUNKFES_RECRUITMENT_SMOOTH" : "TRUNKFES_RECRUITMENT_LINEAR") +
                     ", " + format_number(c.threshold_us) + ", " + format_number(c.saturation_us) + "}");
  h << "static const trunkfes_recruitment_curve " << sym << "_recruitment[" << nc
    << "] = " << c_list(curves, 1, [](const std::string& s) { return s; }) << ";\n\n";
  h << "static const int " << sym << "_channel_mirror[" << nc
    << "] = " << c_list(t.channel_mirror, 16, [](int v) { return std::to_string(v); }) << ";\n\n";
  const RuntimeTable rt(t);
  const trunkfes_controller_table& r = rt.get();
  h << "const trunkfes_controller_table " << sym << " = {\n    TRUNKFES_CONTROLLER_FORMAT, " << nc << ", " << sym
    << "_channel_names,\n    " << r.pitch_count << ", " << r.roll_count << ",\n    " << format_number(r.pitch_from_deg) << ", "
    << format_number(r.pitch_step_deg) << ",\n    " << format_number(r.roll_from_deg) << ", " << format_number(r.roll_step_deg)
    << ",\n    " << sym << "_region, " << sym << "_excitation, " << sym << "_recruitment,\n    " << r.mirror_roll << ", " << sym
    << "_channel_mirror};\n\n#endif /* " << define << " */\n#endif /* " << guard << " */\n";
  return h.str();
}

void write_controller_outputs(const ControllerExport& x, const ControllerProvenance& p, const std::filesystem::path& dir) {
  write_file_atomically(dir / "controller.json", controller_json(x, p).dump(1) + "\n");
  write_file_atomically(dir / ("controller_" + case_file_stem(x.table.c.id) + ".h"), controller_c_header(x, p));
  write_file_atomically(dir / "trunkfes_controller.h", std::string(controller_runtime_header()));
  write_file_atomically(dir / "trunkfes_controller.c", std::string(controller_runtime_source()));
  write_file_atomically(dir / "interpolation_error.csv", interpolation_csv(x));
  if (p.figures) write_error_figures(x, dir);
}

}  // namespace trunkfes
