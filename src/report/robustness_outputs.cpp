// The results folder of `trunkfes robustness` (robustness_outputs.hpp).
#include <trunkfes/report/robustness_outputs.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {
namespace {

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

constexpr const char* kSummaryLabels[5] = {"feasible postures (% of the grid)", "largest flexion (deg)",
                                           "largest extension (deg)", "largest lateral bend (deg)", "hand load at nominal (N)"};

nlohmann::json summary_json(const RobustnessSummary& s) {
  nlohmann::json j = {{"feasible_count", s.feasible_count}};
  for (int m = 0; m < 5; ++m) j[kRobustnessSummaryNames[m]] = jnum(summary_value(s, m));
  return j;
}

const char* distribution_name(Distribution d) { return d == Distribution::Uniform ? "uniform" : "normal"; }
const char* per_name(const UncertainParameter& p) {
  if (p.per == DrawPer::All) return "all";
  if (p.per == DrawPer::Segment) return "segment";
  if (p.per == DrawPer::Channel) return "channel";
  return p.kind == UncertainKind::Mass || p.kind == UncertainKind::MassCenterHeight ? "body" : "muscle";
}

nlohmann::json parameters_json(const RobustnessResult& r) {
  nlohmann::json a = nlohmann::json::array();
  for (const UncertainParameter& p : r.settings.parameters) {
    nlohmann::json j = {{"name", p.name},
                        {"kind", kUncertainKindNames[static_cast<int>(p.kind)]},
                        {"range", {p.low, p.high}},
                        {"distribution", distribution_name(p.distribution)},
                        {"per", per_name(p)}};
    if (p.distribution == Distribution::Normal) {
      j["mean"] = p.mean;
      j["sd"] = p.sd;
    }
    if (!p.segments.empty()) j["segments"] = p.segments;
    if (!p.bodies.empty()) j["bodies"] = p.bodies;
    if (p.kind == UncertainKind::HandLoadPosition) j["axis"] = std::string(1, static_cast<char>('x' + p.axis));
    a.push_back(j);
  }
  return a;
}

nlohmann::json case_json(const RobustnessResult& r, const RobustnessCase& rc) {
  nlohmann::json bands = nlohmann::json::object();
  for (int m = 0; m < 5; ++m)
    bands[kRobustnessSummaryNames[m]] = {{"p5", jnum(rc.bands[m].p5)},
                                         {"median", jnum(rc.bands[m].median)},
                                         {"p95", jnum(rc.bands[m].p95)},
                                         {"samples_defined", rc.bands[m].defined}};
  nlohmann::json tornado = nlohmann::json::array();
  for (std::size_t i = 0; i < r.parameter_names.size(); ++i)
    tornado.push_back(
        {{"parameter", r.parameter_names[i]}, {"low", summary_json(rc.low[i])}, {"high", summary_json(rc.high[i])}});
  const auto postures = static_cast<double>(rc.held_count.size());
  return {{"case", rc.c.id},
          {"name", rc.c.name},
          {"nominal", summary_json(rc.nominal)},
          {"worst_case", summary_json(rc.worst_case)},
          {"worst_case_exact", rc.worst_case_exact},
          {"worst_case_inexact_reason", rc.worst_case_inexact_reason},
          {"samples", bands},
          {"draws", rc.draw_labels},
          {"robust_postures", rc.robust_count},
          {"robust_percent", 100.0 * rc.robust_count / postures},
          {"tornado", tornado}};
}

std::string case_stem(const RobustnessCase& rc) { return case_file_stem(rc.c.id); }

void write_case_tables(const RobustnessResult& r, const RobustnessCase& rc, const std::filesystem::path& dir) {
  const std::size_t nr = r.roll_deg.size();
  std::ostringstream p;
  p << "pitch_deg,roll_deg,probability_held,nominal_held,worst_case_held\n";
  for (std::size_t g = 0; g < rc.held_count.size(); ++g)
    p << format_number(r.pitch_deg[g / nr]) << "," << format_number(r.roll_deg[g % nr]) << ","
      << format_number(static_cast<double>(rc.held_count[g]) / static_cast<double>(r.samples)) << "," << int(rc.nominal_held[g])
      << "," << int(rc.worst_held[g]) << "\n";
  write_file_atomically(dir / (case_stem(rc) + "_probability.csv"), p.str());
  std::ostringstream s;
  s << "sample,feasible_count";
  for (const char* n : kRobustnessSummaryNames) s << "," << n;
  for (const std::string& l : rc.draw_labels) s << ",\"" << l << "\"";
  s << "\n";
  for (std::size_t k = 0; k < rc.samples.size(); ++k) {
    s << k << "," << rc.samples[k].feasible_count;
    for (int m = 0; m < 5; ++m) s << "," << format_cell(summary_value(rc.samples[k], m));
    for (double d : rc.draws[k]) s << "," << format_number(d);
    s << "\n";
  }
  write_file_atomically(dir / (case_stem(rc) + "_samples.csv"), s.str());
}

// The probability map, the nominal region outlined.
void write_probability_map(const RobustnessResult& r, const RobustnessCase& rc, const std::filesystem::path& dir) {
  const std::size_t np = r.pitch_deg.size(), nr = r.roll_deg.size();
  std::vector<double> prob(rc.held_count.size());
  for (std::size_t g = 0; g < prob.size(); ++g) prob[g] = static_cast<double>(rc.held_count[g]) / static_cast<double>(r.samples);
  MapPlot m = posture_map(r.pitch_deg, r.roll_deg);
  m.title = wrap_title("Case " + std::to_string(rc.c.id) + ": share of " + std::to_string(r.samples) +
                           " samples holding each posture (line: the nominal model's region)",
                       44);
  m.colorbar_label = "probability";
  m.values = map_values(np, nr, prob);
  m.outline = map_values(np, nr, rc.nominal_held);
  write_map_plot(m, dir / (case_stem(rc) + "_probability"));
}

// Feasible % and load at nominal over the samples: each as its sorted values (an empirical
// distribution function), with the nominal and worst-case values.
void write_distribution(const RobustnessResult& r, const RobustnessCase& rc, const std::filesystem::path& dir) {
  for (int m : {0, 4}) {
    std::vector<double> v;
    for (const RobustnessSummary& s : rc.samples) v.push_back(summary_value(s, m));
    std::sort(v.begin(), v.end());
    std::vector<double> share(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) share[k] = (static_cast<double>(k) + 0.5) / static_cast<double>(v.size());
    LinePlot plot;
    plot.title = "Case " + std::to_string(rc.c.id) + ": " + kSummaryLabels[m] + " over " + std::to_string(r.samples) + " samples";
    plot.x_label = kSummaryLabels[m];
    plot.y_label = "share of samples at or below";
    plot.series.emplace_back("samples", v, share, PlotStyle::Line);
    const double nominal = summary_value(rc.nominal, m), worst = summary_value(rc.worst_case, m);
    plot.series.emplace_back("nominal model", std::vector<double>{nominal, nominal}, std::vector<double>{0.0, 1.0},
                             PlotStyle::Dashed);
    plot.series.emplace_back(rc.worst_case_exact ? "worst case (exact)" : "all strengths at their lower bounds",
                             std::vector<double>{worst, worst}, std::vector<double>{0.0, 1.0}, PlotStyle::Dashed);
    const Band& b = rc.bands[m];
    plot.series.emplace_back("5 % and 95 %", std::vector<double>{b.p5, b.p95}, std::vector<double>{0.05, 0.95},
                             PlotStyle::Markers);
    plot.y_min = 0.0;
    plot.y_max = 1.0;
    write_line_plot(plot, dir / (case_stem(rc) + (m == 0 ? "_feasible_distribution" : "_load_distribution")));
  }
}

// The tornado: per headline result, each parameter's low and high end (the others nominal),
// parameters ordered by how far they move it.
void write_tornado(const RobustnessResult& r, const RobustnessCase& rc, const std::filesystem::path& dir) {
  std::vector<BarPanel> panels;
  for (int m : {0, 1, 4}) {
    const double nominal = summary_value(rc.nominal, m);
    std::vector<std::size_t> order(r.parameter_names.size());
    std::iota(order.begin(), order.end(), 0);
    auto swing = [&](std::size_t i) {
      const double a = summary_value(rc.low[i], m), b = summary_value(rc.high[i], m);
      return std::abs((std::isnan(a) ? nominal : a) - (std::isnan(b) ? nominal : b));
    };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return swing(a) > swing(b); });
    BarPanel p;
    p.title = kSummaryLabels[m];
    p.value_label = kSummaryLabels[m];
    p.first_name = "low end";
    p.second_name = "high end";
    p.reference = nominal;
    for (std::size_t i : order) {
      p.labels.push_back(r.parameter_names[i]);
      p.starts.push_back(nominal);
      p.values.push_back(summary_value(rc.low[i], m));
      p.second.push_back(summary_value(rc.high[i], m));
    }
    panels.push_back(p);
  }
  write_bar_panels(panels, dir / (case_stem(rc) + "_tornado"), 1);  // stacked: a page-wide figure, readable
}

}  // namespace

std::string robustness_summary_html(const RobustnessResult& r, const std::string& prefix, int level) {
  std::ostringstream h;
  const std::string hy = "h" + std::to_string(level + 1);
  h << "<p>trunkfes " << TRUNKFES_VERSION << "; " << r.samples << " samples, seed " << r.seed
    << "; a posture is held robustly when at least " << shown_value(100.0 * r.probability)
    << " % of the samples hold it. Each sample draws every parameter below; the nominal model is the study's own. "
       "Tables: <a href=\""
    << prefix << "summary.json\">" << prefix << "summary.json</a>, <code>" << prefix << "case_NN_probability.csv</code>, <code>"
    << prefix << "case_NN_samples.csv</code>.</p>\n<" << hy << ">Uncertain parameters</" << hy
    << ">\n<table><thead><tr><th class=\"l\">name</th>"
       "<th class=\"l\">kind</th><th>range</th><th class=\"l\">distribution</th><th class=\"l\">drawn per</th></tr></thead>"
       "<tbody>\n";
  for (const UncertainParameter& p : r.settings.parameters)
    h << "<tr><td class=\"l\">" << html_escape(p.name) << "</td><td class=\"l\">" << kUncertainKindNames[static_cast<int>(p.kind)]
      << "</td><td>" << format_number(p.low) << " &ndash; " << format_number(p.high) << "</td><td class=\"l\">"
      << distribution_name(p.distribution) << "</td><td class=\"l\">" << per_name(p) << "</td></tr>\n";
  h << "</tbody></table>\n";
  // Where the nominal strength sits in its range matters for reading the bands: the study's
  // stimulated force factor at the top means no sample is stronger than the nominal model.
  const double nominal_strength = r.study.subject.stimulated_force_factor;
  for (const UncertainParameter& p : r.settings.parameters)
    if (p.kind == UncertainKind::Strength)
      h << "<p class=\"note\">The nominal stimulated strength, " << format_number(nominal_strength) << "&middot;Fmax, is "
        << (nominal_strength >= p.high  ? "the top of"
            : nominal_strength <= p.low ? "the bottom of"
                                        : "inside")
        << " the range of &lsquo;" << html_escape(p.name) << "&rsquo; (" << format_number(p.low) << "&ndash;"
        << format_number(p.high) << "): "
        << (nominal_strength >= p.high ? "no sample is stronger than the nominal model (the other parameters vary both "
                                         "ways)."
                                       : "samples are both weaker and stronger than the nominal model.")
        << "</p>\n";
  for (const RobustnessCase& rc : r.cases) {
    h << "<" << hy << ">Case " << rc.c.id << ": " << html_escape(rc.c.name) << "</" << hy
      << ">\n<p>Held robustly: " << rc.robust_count << " of " << rc.held_count.size()
      << " postures (nominal model: " << rc.nominal.feasible_count << "). The worst case is every "
      << "strength and moment-arm scale at its lower bound, the rest nominal; "
      << (rc.worst_case_exact ? std::string("it is the exact worst case over their intervals (each channel's muscles share "
                                            "their draws).")
                              : "it is <em>not</em> a bound here: " + html_escape(rc.worst_case_inexact_reason) + ".")
      << "</p>\n<table><thead><tr><th class=\"l\">result</th><th>nominal</th><th>worst case</th><th>5 %</th><th>median</th>"
         "<th>95 %</th></tr></thead><tbody>\n";
    for (int m = 0; m < 5; ++m)
      h << "<tr><td class=\"l\">" << kSummaryLabels[m] << "</td><td>" << shown_value(summary_value(rc.nominal, m)) << "</td><td>"
        << shown_value(summary_value(rc.worst_case, m)) << "</td><td>" << shown_value(rc.bands[m].p5) << "</td><td>"
        << shown_value(rc.bands[m].median) << "</td><td>" << shown_value(rc.bands[m].p95) << "</td></tr>\n";
    h << "</tbody></table>\n";
    if (!r.study.figures) continue;
    h << "<p class=\"note\">The map: the share of samples holding each posture. The distributions: each result over the "
         "samples, with the nominal model's and the worst case's. The tornado: each parameter alone at its low end (blue) "
         "and its high end (orange), the others nominal; the line is the nominal model.</p>\n<div class=\"figures\">";
    for (const char* f : {"_probability", "_feasible_distribution", "_load_distribution", "_tornado"})
      h << (std::string(f) == "_tornado" ? "<figure class=\"wide\">" : "<figure>") << "<a href=\"" << prefix << case_stem(rc) << f
        << ".svg\"><img src=\"" << prefix << case_stem(rc) << f << ".png\" alt=\"case " << rc.c.id << " " << (f + 1)
        << "\"></a></figure>";
    h << "</div>\n";
  }
  return h.str();
}

void write_robustness_outputs(const RobustnessResult& r, const std::filesystem::path& dir, const std::string& study_text) {
  nlohmann::json j = {{"trunkfes", TRUNKFES_VERSION},
                      {"study", r.study.name},
                      {"samples", r.samples},
                      {"seed", r.seed},
                      {"probability", r.probability},
                      {"parameters", parameters_json(r)},
                      {"cases", nlohmann::json::array()}};
  for (const RobustnessCase& rc : r.cases) {
    j["cases"].push_back(case_json(r, rc));
    write_case_tables(r, rc, dir);
    if (r.study.figures) {
      write_probability_map(r, rc, dir);
      write_distribution(r, rc, dir);
      write_tornado(r, rc, dir);
    }
  }
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
  if (r.study.figures)
    write_file_atomically(dir / "index.html", standalone_page("trunkfes robustness: " + r.study.name,
                                                              "<h1>Robustness of study " + html_escape(r.study.name) + "</h1>\n" +
                                                                  robustness_summary_html(r, "", 2)));
  write_file_atomically(dir / "study.toml",
                        "# Run by trunkfes " + std::string(TRUNKFES_VERSION) + " from " + r.study.file + "\n" + study_text);
}

}  // namespace trunkfes
