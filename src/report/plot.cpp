#include <trunkfes/report/plot.hpp>

#include <plstream.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <tuple>
#include <utility>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

// Palette (cmap0): 0 background white, 1 axes black, then colour-blind-safe series colours (Okabe-Ito).
const PLINT kR[] = {255, 0, 0, 213, 0, 230, 86, 204, 240, 150, 200};
const PLINT kG[] = {255, 0, 114, 94, 158, 159, 180, 121, 228, 150, 200};
const PLINT kB[] = {255, 0, 178, 0, 115, 0, 233, 167, 66, 150, 200};
constexpr int kFirstSeriesColor = 2, kSeriesColors = 7, kLightGrey = 10;  // 9: grey

// The axes' window: every series point (with its error bar) and band, with a margin, unless the
// plot fixes a limit.
struct Window {
  double xmin, xmax, ymin, ymax;
};
Window plot_window(const LinePlot& p) {
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double e = i < s.y_error.size() ? s.y_error[i] : 0.0;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, s.y[i] - e);
      ymax = std::max(ymax, s.y[i] + e);
    }
  for (const auto& b : p.bands) {
    ymin = std::min(ymin, b.y_low);
    ymax = std::max(ymax, b.y_high);
  }
  if (!(xmax > xmin)) {
    xmin -= 1;
    xmax += 1;
  }
  if (!(ymax > ymin)) {
    ymin -= 1;
    ymax += 1;
  }
  const double ym = 0.08 * (ymax - ymin), xm = 0.02 * (xmax - xmin);
  return {p.x_min.value_or(xmin - xm), p.x_max.value_or(xmax + xm), p.y_min.value_or(ymin - ym), p.y_max.value_or(ymax + ym)};
}

// PLplot's legend takes parallel arrays, one entry per element.
struct Legend {
  std::vector<PLINT> opts, line_colors, line_styles, symbol_colors, symbol_numbers, box_colors, box_patterns, text_colors;
  std::vector<PLFLT> line_widths, symbol_scales, box_scales, box_widths;
  std::vector<const char*> texts, symbols;

  void add(const std::string& label, PLINT opt, int color, PLINT style) {
    if (label.empty()) return;
    opts.push_back(opt);
    texts.push_back(label.c_str());
    text_colors.push_back(1);
    line_colors.push_back(color);
    line_styles.push_back(style);
    line_widths.push_back(2.0);
    symbol_colors.push_back(color);
    symbol_scales.push_back(1.0);
    symbol_numbers.push_back(1);
    symbols.push_back("#(728)");
    box_colors.push_back(color);
    box_patterns.push_back(0);
    box_scales.push_back(0.8);
    box_widths.push_back(1.0);
  }
  void draw(plstream& pls) {  // outside the axes, on the right
    if (opts.empty()) return;
    PLFLT w = 0, h = 0;
    pls.schr(0, 0.9);
    pls.legend(&w, &h, PL_LEGEND_BACKGROUND, PL_POSITION_VIEWPORT | PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02, 0.0, 0.05, 0,
               1, 1, 0, 0, static_cast<PLINT>(opts.size()), opts.data(), 0.8, 0.75, 1.8, 0.0, text_colors.data(), texts.data(),
               box_colors.data(), box_patterns.data(), box_scales.data(), box_widths.data(), line_colors.data(),
               line_styles.data(), line_widths.data(), symbol_colors.data(), symbol_scales.data(), symbol_numbers.data(),
               symbols.data());
  }
};

// One series in colour c: a line (solid or dashed) or markers, with error bars when it has them.
void draw_series(plstream& pls, const PlotSeries& s, int c, Legend& legend) {
  pls.col0(c);
  pls.width(2.0);
  std::vector<PLFLT> x(s.x.begin(), s.x.end()), y(s.y.begin(), s.y.end());
  const auto n = static_cast<PLINT>(x.size());
  if (s.style == PlotStyle::Line || s.style == PlotStyle::Dashed) {
    pls.lsty(s.style == PlotStyle::Dashed ? 2 : 1);
    if (n > 0) pls.line(n, x.data(), y.data());
    pls.lsty(1);
    legend.add(s.label, PL_LEGEND_LINE, c, s.style == PlotStyle::Dashed ? 2 : 1);
  } else {
    pls.schr(0, 1.0);
    pls.string(n, x.data(), y.data(), "#(728)");
    if (s.style == PlotStyle::MarkersWithErrorBars && s.y_error.size() == s.x.size()) {
      std::vector<PLFLT> lo(n), hi(n);
      for (PLINT i = 0; i < n; ++i) {
        lo[i] = s.y[i] - s.y_error[i];
        hi[i] = s.y[i] + s.y_error[i];
      }
      pls.erry(n, x.data(), lo.data(), hi.data());
    }
    legend.add(s.label, PL_LEGEND_SYMBOL, c, 1);
  }
  pls.width(1.0);
}

void draw(const LinePlot& p, const char* device, const std::string& file) {
  plstream pls;
  pls.sdev(device);
  pls.sfnam(file.c_str());
  pls.spage(0, 0, 1100, 560, 0, 0);
  pls.scmap0(kR, kG, kB, static_cast<PLINT>(sizeof kR / sizeof kR[0]));
  pls.init();
  const Window win = plot_window(p);
  pls.col0(1);
  pls.schr(0, 1.0);
  pls.adv(0);
  pls.vpor(0.09, 0.66, 0.14, 0.90);  // room on the right for the legend and below for the x label
  pls.wind(win.xmin, win.xmax, win.ymin, win.ymax);
  pls.col0(kLightGrey);
  pls.box("g", 0, 0, "g", 0, 0);
  pls.col0(1);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.lab(p.x_label.c_str(), p.y_label.c_str(), "");
  pls.mtex("t", 1.6, 0.0, 0.0, p.title.c_str());  // left-aligned: long titles may run past the axes
  Legend legend;
  for (const auto& b : p.bands) {
    const int c = b.color >= 0 ? b.color : kLightGrey;
    const PLFLT bx[4] = {win.xmin, win.xmax, win.xmax, win.xmin}, by[4] = {b.y_low, b.y_low, b.y_high, b.y_high};
    pls.col0(c);
    pls.fill(4, bx, by);
    legend.add(b.label, PL_LEGEND_COLOR_BOX, c, 1);
  }
  int next = 0;
  for (const auto& s : p.series)
    draw_series(pls, s, kFirstSeriesColor + (s.color >= 0 ? s.color : next++) % kSeriesColors, legend);
  legend.draw(pls);
}

std::vector<std::string> title_lines(const std::string& title) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = title.find('\n', start)) != std::string::npos; start = nl + 1)
    lines.push_back(title.substr(start, nl - start));
  lines.push_back(title.substr(start));
  return lines;
}

double cell(const std::vector<double>& v, double fallback) { return v.size() > 1 ? v[1] - v[0] : fallback; }

void map_page(plstream& pls, const char* device, const std::string& file, PLINT width, PLINT height) {
  pls.sdev(device);
  pls.sfnam(file.c_str());
  pls.spage(0, 0, width, height, 0, 0);
  pls.scmap0(kR, kG, kB, static_cast<PLINT>(sizeof kR / sizeof kR[0]));
  pls.scmap1n(256);
}

void set_value_colours(plstream& pls, bool diverging) {
  if (diverging) {
    // Blue - grey - red (Moreland's cool-warm): the sign reads at a glance; the middle is grey
    // so that a zero difference is not the white of a posture not held.
    const PLFLT pos[3] = {0.0, 0.5, 1.0};
    const PLFLT r[3] = {0.230, 0.865, 0.706}, g[3] = {0.299, 0.865, 0.016}, b[3] = {0.754, 0.865, 0.150};
    pls.scmap1l(true, 3, pos, r, g, b, nullptr);
    return;
  }
  // A perceptually ordered colour map (viridis-like) for values.
  const PLFLT pos[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
  const PLFLT r[5] = {0.267, 0.229, 0.128, 0.369, 0.993}, g[5] = {0.005, 0.322, 0.567, 0.789, 0.906},
              b[5] = {0.329, 0.545, 0.551, 0.383, 0.144};
  pls.scmap1l(true, 5, pos, r, g, b, nullptr);
}

// One map in the current (sub)page.
// The map's colour bar, right of its axes (viewport x 0.74-0.92): drawn here rather than with
// plcolorbar, which drew a bar on a grid's first panel only.
void draw_colour_bar(plstream& pls, const MapPlot& p, double top) {
  constexpr int kStrips = 96;
  pls.vpor(0.77, 0.81, 0.15, top);
  pls.wind(0.0, 1.0, p.value_min, p.value_max);
  const double step = (p.value_max - p.value_min) / kStrips;
  for (int k = 0; k < kStrips; ++k) {
    pls.col1((k + 0.5) / kStrips);
    const double y0 = p.value_min + k * step, y1 = y0 + step;
    const PLFLT bx[4] = {0.0, 1.0, 1.0, 0.0}, by[4] = {y0, y0, y1, y1};
    pls.fill(4, bx, by);
  }
  pls.col0(1);
  pls.box("bc", 0, 0, "bcmtv", 0, 0);
  pls.mtex("r", 3.4, 0.5, 0.5, p.colorbar_label.c_str());
}

void draw_map_panel(plstream& pls, const MapPlot& p, int subpage) {
  const std::size_t nx = p.x.size(), ny = p.y.size();
  const double dx = cell(p.x, 1.0), dy = cell(p.y, 1.0);
  const double xmin = p.x.front() - dx / 2, xmax = p.x.back() + dx / 2, ymin = p.y.front() - dy / 2, ymax = p.y.back() + dy / 2;
  pls.adv(subpage);
  // Room above the axes for the title's lines (1.5 character heights each, and a margin).
  PLFLT def = 0, ht = 0, sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0;
  pls.gchr(def, ht);
  pls.gspa(sx0, sx1, sy0, sy1);
  const std::vector<std::string> lines = title_lines(p.title);
  const double top = std::min(0.90, 1.0 - (1.5 * static_cast<double>(lines.size()) + 1.2) * ht / std::max(1e-9, sy1 - sy0));
  // Room left and below for the tick labels and the axis titles.
  pls.vpor(0.23, p.binary ? 0.92 : 0.74, 0.15, top);
  pls.wind(xmin, xmax, ymin, ymax);
  set_value_colours(pls, p.diverging);
  for (std::size_t ix = 0; ix < nx; ++ix)
    for (std::size_t iy = 0; iy < ny; ++iy) {
      const double v = p.values[ix * ny + iy];
      if (std::isnan(v)) continue;
      if (p.binary) {
        if (!(v > 0.5)) continue;
        pls.col0(kLightGrey);
      } else {
        const double t = p.value_max > p.value_min ? (v - p.value_min) / (p.value_max - p.value_min) : 0.0;
        pls.col1(std::clamp(t, 0.0, 1.0));
      }
      const PLFLT cx[4] = {p.x[ix] - dx / 2, p.x[ix] + dx / 2, p.x[ix] + dx / 2, p.x[ix] - dx / 2};
      const PLFLT cy[4] = {p.y[iy] - dy / 2, p.y[iy] - dy / 2, p.y[iy] + dy / 2, p.y[iy] + dy / 2};
      pls.fill(4, cx, cy);
    }
  if (p.outline.size() == nx * ny) {  // the boundary between inside (> 0.5) and outside cells
    pls.col0(1);
    pls.width(2.0);
    auto in = [&](long ix, long iy) {
      return ix >= 0 && iy >= 0 && ix < static_cast<long>(nx) && iy < static_cast<long>(ny) &&
             p.outline[static_cast<std::size_t>(ix) * ny + static_cast<std::size_t>(iy)] > 0.5;
    };
    for (long ix = -1; ix < static_cast<long>(nx); ++ix)
      for (long iy = -1; iy < static_cast<long>(ny); ++iy) {
        const double x1 = xmin + (ix + 1) * dx, y1 = ymin + (iy + 1) * dy;
        if (in(ix, iy) != in(ix + 1, iy) && iy >= 0) pls.join(x1, y1 - dy, x1, y1);
        if (in(ix, iy) != in(ix, iy + 1) && ix >= 0) pls.join(x1 - dx, y1, x1, y1);
      }
    pls.width(1.0);
  }
  if (p.marker) {
    const PLFLT scale = def > 0 ? ht / def : 1.0;  // the caller's text scale, restored below
    pls.col0(1);
    pls.schr(0, 1.6 * scale);
    const PLFLT mx = p.marker->first, my = p.marker->second;
    pls.string(1, &mx, &my, "+");
    pls.schr(0, scale);
  }
  pls.col0(1);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  // The axis titles just beyond the tick labels (plot's own lab() sets the y title further out
  // than a grid's panel has room for).
  pls.mtex("b", 2.8, 0.5, 0.5, p.x_label.c_str());
  pls.mtex("l", 3.3, 0.5, 0.5, p.y_label.c_str());
  // A title of several lines (split by '\n') is stacked, the first on top.
  for (std::size_t i = 0; i < lines.size(); ++i)
    pls.mtex("t", 1.5 + 1.5 * static_cast<double>(lines.size() - 1 - i), 0.0, 0.0, lines[i].c_str());
  if (!p.binary) draw_colour_bar(pls, p, top);
}

void draw_map(const MapPlot& p, const char* device, const std::string& file) {
  plstream pls;
  map_page(pls, device, file, 620, 760);
  pls.init();
  draw_map_panel(pls, p, 0);
}

// Draws with `draw` into base.png and base.svg through temporary files.
template <class Draw>
void write_figure(const std::filesystem::path& base, const Draw& draw) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(base.parent_path().empty() ? fs::path(".") : base.parent_path(), ec);
  if (ec) throw OutputError(base.parent_path().string() + ": cannot create the output folder: " + ec.message());
  for (const auto& [device, ext] : {std::pair{"pngcairo", ".png"}, std::pair{"svg", ".svg"}}) {
    const fs::path final_path = base.string() + ext;
    const fs::path tmp = final_path.parent_path() / ("." + final_path.filename().string() + ".tmp" + std::to_string(::getpid()));
    draw(device, tmp.string());
    if (!fs::exists(tmp) || fs::file_size(tmp) == 0) {
      fs::remove(tmp, ec);
      throw OutputError(final_path.string() + ": the figure could not be written");
    }
    fs::rename(tmp, final_path, ec);
    if (ec) throw OutputError(final_path.string() + ": cannot move the figure into place: " + ec.message());
  }
}

}  // namespace

std::string wrap_title(const std::string& text, std::size_t width) {
  std::string out, line;
  std::istringstream words(text);
  for (std::string w; words >> w;) {
    if (!line.empty() && line.size() + 1 + w.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + w;
  }
  return out + line;
}

void write_map_plot(const MapPlot& p, const std::filesystem::path& base) {
  if (p.values.size() != p.x.size() * p.y.size() || p.x.empty() || p.y.empty())
    throw InputError(base.string() + ": map data does not match its grid");
  write_figure(base, [&](const char* device, const std::string& file) { draw_map(p, device, file); });
}

void write_map_grid(const std::vector<MapPlot>& maps, int columns, const std::filesystem::path& base) {
  if (maps.empty() || columns < 1) throw InputError(base.string() + ": no maps to draw");
  columns = std::min(columns, static_cast<int>(maps.size()));
  const int rows = (static_cast<int>(maps.size()) + columns - 1) / columns;
  write_figure(base, [&](const char* device, const std::string& file) {
    plstream pls;
    map_page(pls, device, file, 300 * columns, 380 * rows);
    pls.ssub(columns, rows);
    pls.init();
    // PLplot sizes text by the whole page ((width + height) / 2 / sqrt(rows)); scale it so that
    // text has the same size in every layout's (equal) panels as in a 6 x 3 grid.
    const double layout = 0.5 * (300.0 * columns + 380.0 * rows) / std::sqrt(static_cast<double>(rows));
    const double reference = 0.5 * (300.0 * 6 + 380.0 * 3) / std::sqrt(3.0);
    pls.schr(0, 0.8 * reference / layout);
    for (std::size_t i = 0; i < maps.size(); ++i) draw_map_panel(pls, maps[i], static_cast<int>(i) + 1);
  });
}

namespace {

// A tornado panel's axis: every bar end, padded, with the reference inside.
std::pair<double, double> tornado_range(const BarPanel& p) {
  double lo = p.reference.value_or(0.0), hi = lo;
  for (const auto* v : {&p.starts, &p.values, &p.second})
    for (double x : *v)
      if (std::isfinite(x)) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  const double pad = hi > lo ? 0.05 * (hi - lo) : 1.0;
  return {lo - pad, hi + pad};
}

// A tornado's key, right-aligned above its axes: the colours of the two ends and the nominal line.
void draw_tornado_key(plstream& pls, const BarPanel& p) {
  pls.col0(kFirstSeriesColor);
  pls.mtex("t", 1.2, 0.58, 1.0, p.first_name.c_str());
  pls.col0(kFirstSeriesColor + 1);
  pls.mtex("t", 1.2, 0.8, 1.0, p.second_name.c_str());
  pls.col0(1);
  pls.mtex("t", 1.2, 1.0, 1.0, "| nominal");
}

// One bar panel; `height` (px) of its subpage: a short panel keeps room for its title and x labels.
void draw_bar_panel(plstream& pls, const BarPanel& p, int subpage, double height) {
  const auto n = static_cast<double>(p.labels.size());
  const bool tornado = !p.starts.empty();
  double top = 0.0;
  for (double v : p.values)
    if (std::isfinite(v)) top = std::max(top, v);
  double xmin = 0.0, xmax = p.value_max.value_or(top > 0 ? 1.05 * top : 1.0);
  if (tornado) std::tie(xmin, xmax) = tornado_range(p);
  pls.adv(subpage);
  // The labels go left of the axes, in room for the longest (about 0.0125 of the 820 px panel a
  // character); at least 70 px below (ticks, then the axis label) and 48 px above (title, key).
  std::size_t longest = 0;
  for (const auto& l : p.labels) longest = std::max(longest, l.size());
  const double left = std::clamp(0.06 + 0.0125 * static_cast<double>(longest), 0.25, 0.65);
  pls.vpor(left, 0.96, std::max(0.08, 70.0 / height), std::min(0.93, 1.0 - 48.0 / height));
  pls.wind(xmin, xmax, 0.5, n + 0.5);  // item i at y = n - i: the first on top
  pls.col0(kLightGrey);
  pls.box("g", 0, 0, "", 0, 0);
  for (std::size_t i = 0; i < p.labels.size(); ++i) {
    const double y = n - static_cast<double>(i), v = p.values[i];
    const double at = (y - 0.5) / n;  // the label's place along the y axis, 0 bottom .. 1 top
    pls.col0(1);
    pls.mtex("lv", 0.6, at, 1.0, p.labels[i].c_str());
    if (!std::isfinite(v)) {
      pls.ptex(0.0, y, 1.0, 0.0, 0.0, " -");
      continue;
    }
    const double x0 = tornado ? p.starts[i] : 0.0;
    const PLFLT bx[4] = {x0, v, v, x0}, by[4] = {y - 0.38, y - 0.38, y + 0.38, y + 0.38};
    pls.col0(kFirstSeriesColor);
    pls.fill(4, bx, by);
    if (tornado && i < p.second.size() && std::isfinite(p.second[i])) {
      const PLFLT sx[4] = {x0, p.second[i], p.second[i], x0};
      pls.col0(kFirstSeriesColor + 1);
      pls.fill(4, sx, by);
    }
  }
  if (p.reference) {
    pls.col0(1);
    pls.width(2.0);
    pls.join(*p.reference, 0.5, *p.reference, n + 0.5);
    pls.width(1.0);
  }
  pls.col0(1);
  pls.box("bnst", 0, 0, "bc", 0, 0);
  pls.box("c", 0, 0, "", 0, 0);  // the top edge without ticks
  pls.mtex("b", 3.2, 0.5, 0.5, p.value_label.c_str());
  // The title from the panel's left edge (over the labels), the key over the axes' right end.
  pls.mtex("t", 1.2, -(left - 0.03) / (0.96 - left), 0.0, p.title.c_str());
  if (tornado) draw_tornado_key(pls, p);
}

}  // namespace

void write_bar_panels(const std::vector<BarPanel>& panels, const std::filesystem::path& base, int columns) {
  if (panels.empty()) throw InputError(base.string() + ": no bars to draw");
  for (const auto& p : panels)
    if (p.values.size() != p.labels.size()) throw InputError(base.string() + ": " + p.title + ": one value per label is needed");
  const int count = static_cast<int>(panels.size());
  columns = columns <= 0 ? count : std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  const std::size_t items = panels.front().labels.size();
  const int panel_height = static_cast<int>(130 + 22 * items);
  const auto width = static_cast<PLINT>(820 * columns), height = static_cast<PLINT>(panel_height * rows);
  write_figure(base, [&](const char* device, const std::string& file) {
    plstream pls;
    pls.sdev(device);
    pls.sfnam(file.c_str());
    pls.spage(0, 0, width, height, 0, 0);
    pls.scmap0(kR, kG, kB, static_cast<PLINT>(sizeof kR / sizeof kR[0]));
    pls.ssub(columns, rows);
    pls.init();
    // Text the size of a single 1100 x 560 line figure's, whatever the page: PLplot scales it by
    // the page's (width + height) / 2 over the square root of the rows of subpages.
    pls.schr(0, 0.8 * (1100.0 + 560.0) / (static_cast<double>(width) + height) * std::sqrt(static_cast<double>(rows)));
    for (int i = 0; i < count; ++i)
      draw_bar_panel(pls, panels[static_cast<std::size_t>(i)], i + 1, static_cast<double>(panel_height));
  });
}

MapPlot posture_map(const std::vector<double>& pitch_deg, const std::vector<double>& roll_deg) {
  MapPlot m;
  m.x_label = "trunk roll (deg)";
  m.y_label = "trunk pitch (deg, flexion +)";
  m.x = roll_deg;
  m.y = pitch_deg;
  m.marker = std::pair<double, double>{0.0, 0.0};
  return m;
}

void write_line_plot(const LinePlot& p, const std::filesystem::path& base) {
  write_figure(base, [&](const char* device, const std::string& file) { draw(p, device, file); });
}

}  // namespace trunkfes
