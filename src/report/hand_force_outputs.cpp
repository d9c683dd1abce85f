// hand_force/ of a results folder: tables, polytopes and figures (hand_force_outputs.hpp).
#include <trunkfes/report/hand_force_outputs.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {
namespace {

const char* status_name(HandForceStatus s) {
  switch (s) {
    case HandForceStatus::Empty:
      return "empty";
    case HandForceStatus::Bounded:
      return "bounded";
    case HandForceStatus::Unbounded:
      return "unbounded";
  }
  return "";
}

// The directional forces by name, in the tables' order.
struct Direction {
  const char* name;
  const char* label;
  double DirectionalHandForce::*value;
};
constexpr Direction kDirections[5] = {
    {"lift", "lift (N)", &DirectionalHandForce::lift},
    {"push", "push forward (N)", &DirectionalHandForce::push},
    {"pull", "pull back (N)", &DirectionalHandForce::pull},
    {"push_right", "push right (N)", &DirectionalHandForce::push_right},
    {"push_left", "push left (N)", &DirectionalHandForce::push_left},
};

std::string polytope_stem(const HandForceCase& hc, std::size_t p) {
  return case_file_stem(hc.c.id) + "_polytope_" + std::to_string(p + 1);
}

std::string posture_text(const std::pair<double, double>& p) {
  std::ostringstream s;
  s << "trunk pitch " << format_number(p.first) << " deg, roll " << format_number(p.second) << " deg";
  return s.str();
}

// The convex hull of 2D points, counter-clockwise (Andrew's monotone chain): a projection of a
// polytope is the hull of its projected vertices.
std::vector<std::array<double, 2>> hull_2d(std::vector<std::array<double, 2>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> h(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], q) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// A closed outline as a line series.
PlotSeries outline(const std::string& label, const std::vector<std::array<double, 2>>& v, PlotStyle style = PlotStyle::Line) {
  std::vector<double> x, y;
  for (const auto& p : v) {
    x.push_back(p[0]);
    y.push_back(p[1]);
  }
  if (!v.empty()) {
    x.push_back(v.front()[0]);
    y.push_back(v.front()[1]);
  }
  return PlotSeries(label, x, y, style);
}

// Axes with equal scales on a line plot's axes box (627 x 425 px): the ranges of `series`, padded.
void equal_axes(LinePlot& plot) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : plot.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (x0 > x1) return;
  const double aspect = 627.0 / 425.0;
  double w = std::max(1.0, 1.1 * (x1 - x0)), h = std::max(1.0, 1.1 * (y1 - y0));
  if (w < aspect * h)
    w = aspect * h;
  else
    h = w / aspect;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  plot.x_min = cx - w / 2;
  plot.x_max = cx + w / 2;
  plot.y_min = cy - h / 2;
  plot.y_max = cy + h / 2;
}

void write_direction_maps(const HandForceStudy& hf, const HandForceCase& hc, const std::filesystem::path& dir) {
  const std::size_t np = hf.pitch_deg.size(), nr = hf.roll_deg.size();
  std::vector<MapPlot> maps;
  for (const Direction& d : kDirections) {
    // Each direction on its own scale: the side pushes (some 20 N) would not show on the forward
    // push's (some 700 N).
    std::vector<double> v(hc.grid.size());
    double largest = 1.0;
    for (std::size_t g = 0; g < v.size(); ++g) {
      v[g] = hc.grid[g].directional.*d.value;
      if (std::isfinite(v[g])) largest = std::max(largest, v[g]);
    }
    MapPlot m = posture_map(hf.pitch_deg, hf.roll_deg);
    m.title = "case " + std::to_string(hc.c.id) + "\n" + d.label;
    m.colorbar_label = "N";
    m.values = map_values(np, nr, v);
    m.value_max = largest;
    maps.push_back(m);
  }
  write_map_grid(maps, 5, dir / (case_file_stem(hc.c.id) + "_directions"));
}

// Up to five pitches at roll 0 (the grid's ends, nominal, between), their sagittal polygons.
std::vector<std::size_t> sagittal_sample(const HandForceStudy& hf) {
  const std::size_t nr = hf.roll_deg.size();
  std::size_t r0 = 0;
  for (std::size_t i = 0; i < nr; ++i)
    if (std::abs(hf.roll_deg[i]) < std::abs(hf.roll_deg[r0])) r0 = i;
  std::vector<std::size_t> picks;
  const std::size_t np = hf.pitch_deg.size();
  for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const std::size_t ip = static_cast<std::size_t>(std::lround(f * static_cast<double>(np - 1)));
    if (picks.empty() || picks.back() != ip * nr + r0) picks.push_back(ip * nr + r0);
  }
  return picks;
}

void write_sagittal_figure(const HandForceStudy& hf, const HandForceCase& hc, const std::filesystem::path& dir) {
  LinePlot plot;
  plot.title = "Case " + std::to_string(hc.c.id) + ": hand forces held at roll 0 (sagittal plane)";
  plot.x_label = "forward force on the hands (N)";
  plot.y_label = "upward force on the hands (N)";
  const std::size_t nr = hf.roll_deg.size();
  for (std::size_t g : sagittal_sample(hf)) {
    const HandForcePolygon& poly = hc.grid[g].sagittal;
    if (poly.status == HandForceStatus::Empty) continue;
    std::ostringstream label;
    label << "pitch " << format_number(hf.pitch_deg[g / nr]) << " deg";
    plot.series.push_back(outline(label.str(), poly.vertices));
  }
  if (plot.series.empty()) return;
  PlotSeries origin("no hand force", {0.0}, {0.0}, PlotStyle::Markers);
  plot.series.push_back(origin);
  equal_axes(plot);
  write_line_plot(plot, dir / (case_file_stem(hc.c.id) + "_sagittal"));
}

// The 3D polytope's projections onto the three planes, a figure each (stem_sagittal, _frontal,
// _transverse); the sagittal one also draws the slice with no lateral force.
constexpr const char* kPlaneNames[3] = {"sagittal", "frontal", "transverse"};

void write_polytope_figures(const HandForceStudy& hf, const HandForceCase& hc, std::size_t p, const std::filesystem::path& dir) {
  const HandForcePolytope& poly = hc.polytopes[p];
  if (poly.status == HandForceStatus::Empty) return;
  const int planes[3][2] = {{0, 1}, {2, 1}, {0, 2}};  // components: forward 0, up 1, right 2
  const char* names[3] = {"forward", "up", "right"};
  // The sagittal slice at the same posture, when it is a grid posture.
  const std::pair<double, double>& at = hf.polytope_postures_deg[p];
  const HandForcePolygon* slice = nullptr;
  for (std::size_t g = 0; g < hc.grid.size(); ++g)
    if (hf.pitch_deg[g / hf.roll_deg.size()] == at.first && hf.roll_deg[g % hf.roll_deg.size()] == at.second)
      slice = &hc.grid[g].sagittal;
  for (int k = 0; k < 3; ++k) {
    std::vector<std::array<double, 2>> projected;
    for (const Vec3& v : poly.vertices) projected.push_back({v[planes[k][0]], v[planes[k][1]]});
    LinePlot plot;
    plot.title = "Case " + std::to_string(hc.c.id) + ", " + posture_text(at) + ": hand forces held, " + kPlaneNames[k] + " view";
    plot.x_label = std::string(names[planes[k][0]]) + " force on the hands (N)";
    plot.y_label = std::string(names[planes[k][1]]) + " force on the hands (N)";
    plot.series.push_back(outline("projection of the 3D set", hull_2d(projected)));
    if (k == 0 && slice && slice->status != HandForceStatus::Empty)
      plot.series.push_back(outline("no lateral force", slice->vertices, PlotStyle::Dashed));
    plot.series.push_back(PlotSeries("no hand force", {0.0}, {0.0}, PlotStyle::Markers));
    equal_axes(plot);
    write_line_plot(plot, dir / (polytope_stem(hc, p) + "_" + kPlaneNames[k]));
  }
}

nlohmann::json polytope_json(const HandForcePolytope& p, const std::pair<double, double>& posture) {
  nlohmann::json v = nlohmann::json::array(), t = nlohmann::json::array();
  for (const Vec3& x : p.vertices) v.push_back({x[0], x[1], x[2]});
  for (const auto& tri : p.triangles) t.push_back({tri[0], tri[1], tri[2]});
  return {{"pitch_deg", posture.first},
          {"roll_deg", posture.second},
          {"status", status_name(p.status)},
          {"flat", p.flat},
          {"volume_N3", p.volume()},
          {"support_lps", p.lp_count},
          {"vertices", v},
          {"triangles", t}};
}

}  // namespace

void write_hand_force_outputs(const HandForceStudy& hf, bool figures, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "hand_force";
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw OutputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
  const std::size_t nr = hf.roll_deg.size();
  std::ostringstream csv;
  csv << "case,pitch_deg,roll_deg,held_unloaded";
  for (const Direction& d : kDirections) csv << "," << d.name << "_N";
  csv << ",sagittal_status,sagittal_vertices,sagittal_area_N2\n";
  for (const HandForceCase& hc : hf.cases) {
    std::ostringstream vertices;
    vertices << "case,pitch_deg,roll_deg,vertex,forward_N,up_N\n";
    for (std::size_t g = 0; g < hc.grid.size(); ++g) {
      const HandForceAtPosture& at = hc.grid[g];
      const std::string posture = format_number(hf.pitch_deg[g / nr]) + "," + format_number(hf.roll_deg[g % nr]);
      csv << hc.c.id << "," << posture << "," << (at.held_unloaded ? 1 : 0);
      for (const Direction& d : kDirections) csv << "," << format_cell(at.directional.*d.value);
      csv << "," << status_name(at.sagittal.status) << "," << at.sagittal.vertices.size() << ","
          << format_number(at.sagittal.area()) << "\n";
      for (std::size_t i = 0; i < at.sagittal.vertices.size(); ++i)
        vertices << hc.c.id << "," << posture << "," << i << "," << format_number(at.sagittal.vertices[i][0]) << ","
                 << format_number(at.sagittal.vertices[i][1]) << "\n";
    }
    write_file_atomically(out / (case_file_stem(hc.c.id) + "_sagittal.csv"), vertices.str());
    nlohmann::json j = {
        {"case", hc.c.id},
        {"name", hc.c.name},
        {"units", "N"},
        {"frame",
         "external force on the hands, shared equally by the hand points: [forward, up, right]; up is against gravity "
         "as the seat sees it, right the seat's z axis"},
        {"postures", nlohmann::json::array()}};
    for (std::size_t p = 0; p < hc.polytopes.size(); ++p)
      j["postures"].push_back(polytope_json(hc.polytopes[p], hf.polytope_postures_deg[p]));
    write_file_atomically(out / (case_file_stem(hc.c.id) + "_polytopes.json"), j.dump(1) + "\n");
    if (figures) {
      write_direction_maps(hf, hc, out);
      write_sagittal_figure(hf, hc, out);
      for (std::size_t p = 0; p < hc.polytopes.size(); ++p) write_polytope_figures(hf, hc, p, out);
    }
  }
  write_file_atomically(out / "hand_force.csv", csv.str());
}

std::string hand_force_section_html(const HandForceStudy& hf, bool figures) {
  std::ostringstream h;
  auto num = [](double v) { return std::isinf(v) ? std::string("unbounded") : shown_value(v); };
  h << "<section id=\"hand-force\"><h2>Hand force in every direction</h2>\n<p>At each posture, the external forces on the "
       "hands (shared by both, as the hand load is) with which the case still holds it form a convex polytope, found "
       "exactly from linear programs. Where the case holds the posture unloaded, the largest force along each direction "
       "alone is mapped, named by what the user does: <em>lift</em> a weight (the study's maximum hand load), "
       "<em>push</em> forward, <em>pull</em> back, push to either side "
       "(<a href=\"hand_force/hand_force.csv\">hand_force/hand_force.csv</a>; the polygons' vertices and the 3D "
       "polytopes are in <code>hand_force/</code>).</p>\n"
       "<table><thead><tr><th>case</th><th>postures held</th><th>largest lift</th><th>largest push</th><th>largest "
       "pull</th><th>at nominal: lift</th><th>push</th><th>pull</th><th>push right</th><th>push left</th></tr></thead>"
       "<tbody>\n";
  const std::size_t nr = hf.roll_deg.size();
  long nominal = -1;
  for (std::size_t g = 0; g < hf.pitch_deg.size() * nr; ++g)
    if (hf.pitch_deg[g / nr] == 0.0 && hf.roll_deg[g % nr] == 0.0) nominal = static_cast<long>(g);
  for (const HandForceCase& hc : hf.cases) {
    int held = 0;
    double best[3] = {NAN, NAN, NAN};
    for (const HandForceAtPosture& at : hc.grid) {
      if (!at.held_unloaded) continue;
      ++held;
      for (int k = 0; k < 3; ++k) {
        const double v = at.directional.*kDirections[k].value;
        if (!(v <= best[k])) best[k] = v;
      }
    }
    h << "<tr><td>" << hc.c.id << "</td><td>" << held << "</td>";
    for (double v : best) h << "<td>" << num(v) << "</td>";
    const DirectionalHandForce at =
        nominal >= 0 ? hc.grid[static_cast<std::size_t>(nominal)].directional : DirectionalHandForce{};
    for (const Direction& d : kDirections) h << "<td>" << num(at.*d.value) << "</td>";
    h << "</tr>\n";
  }
  h << "</tbody></table>\n";
  if (figures)
    for (const HandForceCase& hc : hf.cases) {
      const std::string stem = "hand_force/" + case_file_stem(hc.c.id);
      h << "<h3>Case " << hc.c.id << ": " << html_escape(hc.c.name) << "</h3>\n<div class=\"figures\">";
      for (const std::string& part : {std::string("_directions"), std::string("_sagittal")})
        h << "<figure><a href=\"" << stem << part << ".svg\"><img src=\"" << stem << part << ".png\" alt=\"case " << hc.c.id
          << (part == "_sagittal" ? " sagittal hand-force polygons" : " directional hand forces") << "\"></a></figure>";
      for (std::size_t p = 0; p < hc.polytopes.size(); ++p) {
        if (hc.polytopes[p].status == HandForceStatus::Empty) continue;
        for (const char* plane : kPlaneNames) {
          const std::string s = "hand_force/" + polytope_stem(hc, p) + "_" + plane;
          h << "<figure><a href=\"" << s << ".svg\"><img src=\"" << s << ".png\" alt=\"case " << hc.c.id
            << " hand-force polytope, " << plane << " view\"></a><figcaption>" << posture_text(hf.polytope_postures_deg[p])
            << ": " << hc.polytopes[p].vertices.size() << " vertices, volume " << num(hc.polytopes[p].volume() / 1e6)
            << " &times; 10<sup>6</sup> N<sup>3</sup></figcaption></figure>";
        }
      }
      h << "</div>\n";
    }
  h << "</section>\n";
  return h.str();
}

}  // namespace trunkfes
