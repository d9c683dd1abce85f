// criteria/ of a results folder: the recruitment criteria side by side (criteria_outputs.hpp).
#include <trunkfes/report/criteria_outputs.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {
namespace {

const char* name_of(RecruitmentCriterion c) { return kRecruitmentCriterionNames[static_cast<int>(c)]; }

std::vector<double> map_field(const StudyResult& res, const std::vector<double>& by_grid) {
  return map_values(res.pitch_deg.size(), res.roll_deg.size(), by_grid);
}

std::string figure_stem(const CaseResult& c, std::size_t channel) {
  return case_file_stem(c.c.id) + "_" + c.c.channels[channel].name;
}

// Per case and channel: its excitation under each criterion (one figure), and each other
// criterion's difference from the study's (another, on one symmetric colour range), on the
// postures held.
void write_case_figures(const std::vector<CriterionRun>& runs, std::size_t c, const std::filesystem::path& dir) {
  const StudyResult& base = runs.front().result;
  const CaseResult& cr = base.cases[c];
  const std::size_t postures = cr.grid.size();
  for (std::size_t k = 0; k < cr.c.channels.size(); ++k) {
    std::vector<std::vector<double>> u(runs.size(), std::vector<double>(postures, NAN));
    for (std::size_t r = 0; r < runs.size(); ++r)
      for (std::size_t g = 0; g < postures; ++g) {
        const PostureSolution& p = runs[r].result.cases[c].grid[g];
        if (p.feasible) u[r][g] = p.excitation[static_cast<Eigen::Index>(k)];
      }
    std::vector<MapPlot> maps;
    MapPlot m = posture_map(base.pitch_deg, base.roll_deg);
    m.colorbar_label = "excitation";
    for (std::size_t r = 0; r < runs.size(); ++r) {
      m.title = cr.c.channels[k].name + "\n" + name_of(runs[r].criterion);
      m.values = map_field(base, u[r]);
      m.value_min = 0.0;
      m.value_max = 1.0;
      maps.push_back(m);
    }
    write_map_grid(maps, static_cast<int>(maps.size()), dir / figure_stem(cr, k));
    // The differences in a figure of their own, on one symmetric scale (its colour bar).
    std::vector<std::vector<double>> d(runs.size(), std::vector<double>(postures, NAN));
    double largest = 1e-6;
    for (std::size_t r = 1; r < runs.size(); ++r)
      for (std::size_t g = 0; g < postures; ++g)
        if (!std::isnan(u[r][g])) {
          d[r][g] = u[r][g] - u[0][g];
          largest = std::max(largest, std::abs(d[r][g]));
        }
    maps.clear();
    // Small differences are drawn scaled, the power of ten in the label: PLplot's own exponent
    // label sits above the bar, where the panel's edge cuts it.
    const int exponent = static_cast<int>(std::floor(std::log10(largest)));
    const double scale = exponent < 0 ? std::pow(10.0, -exponent) : 1.0;
    m.colorbar_label = exponent < 0 ? "difference (x10#u" + std::to_string(exponent) + "#d)" : "difference";
    m.diverging = true;
    m.value_min = -largest * scale;
    m.value_max = largest * scale;
    for (std::size_t r = 1; r < runs.size(); ++r) {
      m.title = cr.c.channels[k].name + ": " + name_of(runs[r].criterion) + "\nminus " + name_of(runs[0].criterion);
      for (double& x : d[r]) x *= scale;
      m.values = map_field(base, d[r]);
      maps.push_back(m);
    }
    if (!maps.empty()) write_map_grid(maps, static_cast<int>(maps.size()), dir / (figure_stem(cr, k) + "_difference"));
  }
}

}  // namespace

CriterionSummary summarise_criterion(const std::vector<CriterionRun>& runs, std::size_t run, std::size_t c, const Model& model) {
  CriterionSummary s;
  const auto& grid = runs[run].result.cases[c].grid;
  const auto& base = runs.front().result.cases[c].grid;
  double diff_sum = 0;
  long diff_count = 0;
  for (std::size_t g = 0; g < grid.size(); ++g) {
    const PostureSolution& p = grid[g];
    if (!p.feasible) continue;
    ++s.held;
    double squares = 0, cubes = 0;
    for (Eigen::Index i = 0; i < p.force.size(); ++i) {
      const double ratio = p.force[i] / model.muscles[static_cast<std::size_t>(i)].max_isometric_force;
      squares += ratio * ratio;
      cubes += ratio * ratio * ratio;
    }
    const double largest = p.excitation.size() > 0 ? p.excitation.maxCoeff() : 0.0;
    s.mean_sum_squares += squares;
    s.mean_sum_cubes += cubes;
    s.mean_max_excitation += largest;
    s.max_max_excitation = std::max(s.max_max_excitation, largest);
    for (Eigen::Index k = 0; k < p.excitation.size(); ++k) {
      const double d = std::abs(p.excitation[k] - base[g].excitation[k]);
      diff_sum += d;
      ++diff_count;
      s.max_difference = std::max(s.max_difference, d);
    }
  }
  if (s.held > 0) {
    s.mean_sum_squares /= s.held;
    s.mean_sum_cubes /= s.held;
    s.mean_max_excitation /= s.held;
  }
  if (diff_count > 0) s.mean_difference = diff_sum / static_cast<double>(diff_count);
  return s;
}

void write_criteria_outputs(const std::vector<CriterionRun>& runs, const Model& model, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "criteria";
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw OutputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
  const StudyResult& base = runs.front().result;
  std::ostringstream csv;
  csv << "case,criterion,held_postures,mean_sum_squared_stress,mean_sum_cubed_stress,mean_max_excitation,max_max_excitation,"
         "mean_abs_excitation_difference,max_abs_excitation_difference\n";
  for (std::size_t c = 0; c < base.cases.size(); ++c)
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const CriterionSummary s = summarise_criterion(runs, r, c, model);
      csv << base.cases[c].c.id << "," << name_of(runs[r].criterion) << "," << s.held << "," << format_cell(s.mean_sum_squares)
          << "," << format_cell(s.mean_sum_cubes) << "," << format_cell(s.mean_max_excitation) << ","
          << format_cell(s.max_max_excitation) << "," << format_cell(s.mean_difference) << "," << format_cell(s.max_difference)
          << "\n";
    }
  write_file_atomically(out / "criteria.csv", csv.str());
  if (!base.study.figures) return;
  for (std::size_t c = 0; c < base.cases.size(); ++c) write_case_figures(runs, c, out);
}

std::string criteria_section_html(const std::vector<CriterionRun>& runs, const Model& model) {
  const StudyResult& base = runs.front().result;
  std::ostringstream h;
  h << "<section id=\"criteria\"><h2>Recruitment criteria</h2>\n<p>The study's criterion is <code>"
    << name_of(runs.front().criterion)
    << "</code>. Every criterion holds the same postures (one feasible set); it chooses only which excitations hold "
       "them. Below, each criterion's excitations measured by every criterion (means over the postures held), and "
       "how far they are from the study's (<a href=\"criteria/criteria.csv\">criteria/criteria.csv</a>).</p>\n"
       "<table><thead><tr><th>case</th><th class=\"l\">criterion</th><th>held</th><th>mean sum (F/Fmax)<sup>2</sup></th>"
       "<th>mean sum (F/Fmax)<sup>3</sup></th><th>mean largest excitation</th><th>largest excitation</th><th>mean "
       "|difference|</th><th>largest |difference|</th></tr></thead><tbody>\n";
  for (std::size_t c = 0; c < base.cases.size(); ++c)
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const CriterionSummary s = summarise_criterion(runs, r, c, model);
      h << "<tr><td>" << base.cases[c].c.id << "</td><td class=\"l\">" << name_of(runs[r].criterion) << "</td><td>" << s.held
        << "</td><td>" << shown_value(s.mean_sum_squares) << "</td><td>" << shown_value(s.mean_sum_cubes) << "</td><td>"
        << shown_value(s.mean_max_excitation) << "</td><td>" << shown_value(s.max_max_excitation) << "</td><td>"
        << shown_value(s.mean_difference) << "</td><td>" << shown_value(s.max_difference) << "</td></tr>\n";
    }
  h << "</tbody></table>\n";
  if (base.study.figures)
    for (const CaseResult& cr : base.cases) {
      h << "<h3>Case " << cr.c.id << ": " << html_escape(cr.c.name)
        << "</h3>\n<p class=\"note\">Each channel's excitation under each criterion, then the differences from the "
           "study's.</p>\n<div class=\"figures\">";
      for (std::size_t k = 0; k < cr.c.channels.size(); ++k) {
        const std::string stem = "criteria/" + figure_stem(cr, k);
        for (const std::string& part : {std::string(), std::string("_difference")})
          if (part.empty() || runs.size() > 1)
            h << "<figure><a href=\"" << stem << part << ".svg\"><img src=\"" << stem << part << ".png\" alt=\""
              << html_escape(cr.c.channels[k].name) << (part.empty() ? " under each criterion" : ": the differences")
              << "\"></a></figure>";
      }
      h << "</div>\n";
    }
  h << "</section>\n";
  return h.str();
}

}  // namespace trunkfes
