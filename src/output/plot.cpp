#include "output/plot.hpp"

#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace trunkfes {
namespace {

// Palette (cmap0): 0 background white, 1 axes black, then colour-blind-safe series colours (Okabe-Ito).
const PLINT kR[] = {255, 0, 0, 213, 0, 230, 86, 204, 240, 150, 200};
const PLINT kG[] = {255, 0, 114, 94, 158, 159, 180, 121, 228, 150, 200};
const PLINT kB[] = {255, 0, 178, 0, 115, 0, 233, 167, 66, 150, 200};
constexpr int kFirstSeriesColor = 2, kSeriesColors = 7, kGrey = 9, kLightGrey = 10;

void draw(const LinePlot& p, const char* device, const std::string& file) {
  plstream pls;
  pls.sdev(device);
  pls.sfnam(file.c_str());
  pls.spage(0, 0, 1100, 560, 0, 0);
  pls.scmap0(kR, kG, kB, static_cast<PLINT>(sizeof kR / sizeof kR[0]));
  pls.init();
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
  if (!(xmax > xmin)) { xmin -= 1; xmax += 1; }
  if (!(ymax > ymin)) { ymin -= 1; ymax += 1; }
  const double ym = 0.08 * (ymax - ymin), xm = 0.02 * (xmax - xmin);
  xmin = p.x_min.value_or(xmin - xm);
  xmax = p.x_max.value_or(xmax + xm);
  ymin = p.y_min.value_or(ymin - ym);
  ymax = p.y_max.value_or(ymax + ym);
  pls.col0(1);
  pls.schr(0, 1.0);
  pls.adv(0);
  pls.vpor(0.09, 0.66, 0.11, 0.91);  // room on the right for the legend
  pls.wind(xmin, xmax, ymin, ymax);
  pls.col0(kLightGrey);
  pls.box("g", 0, 0, "g", 0, 0);
  pls.col0(1);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.lab(p.x_label.c_str(), p.y_label.c_str(), "");
  pls.mtex("t", 1.6, 0.0, 0.0, p.title.c_str());  // left-aligned: long titles may run past the axes

  std::vector<PLINT> opts, line_colors, line_styles, symbol_colors, symbol_numbers, box_colors, box_patterns;
  std::vector<PLFLT> line_widths, symbol_scales, box_scales, box_widths;
  std::vector<const char*> texts, symbols;
  std::vector<PLINT> text_colors;
  auto legend_entry = [&](const std::string& label, PLINT opt, int color, PLINT style) {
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
  };
  for (const auto& b : p.bands) {
    const int c = b.color >= 0 ? b.color : kLightGrey;
    const PLFLT bx[4] = {xmin, xmax, xmax, xmin}, by[4] = {b.y_low, b.y_low, b.y_high, b.y_high};
    pls.col0(c);
    pls.fill(4, bx, by);
    legend_entry(b.label, PL_LEGEND_COLOR_BOX, c, 1);
  }
  int next = 0;
  for (const auto& s : p.series) {
    const int c = s.color >= 0 ? s.color : kFirstSeriesColor + (next++ % kSeriesColors);
    pls.col0(c);
    pls.width(2.0);
    std::vector<PLFLT> x(s.x.begin(), s.x.end()), y(s.y.begin(), s.y.end());
    const auto n = static_cast<PLINT>(x.size());
    if (s.style == PlotStyle::Line || s.style == PlotStyle::Dashed) {
      pls.lsty(s.style == PlotStyle::Dashed ? 2 : 1);
      if (n > 0) pls.line(n, x.data(), y.data());
      pls.lsty(1);
      legend_entry(s.label, PL_LEGEND_LINE, c, s.style == PlotStyle::Dashed ? 2 : 1);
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
      legend_entry(s.label, PL_LEGEND_SYMBOL, c, 1);
    }
    pls.width(1.0);
  }
  if (!opts.empty()) {
    PLFLT w = 0, h = 0;
    pls.schr(0, 0.9);
    pls.legend(&w, &h, PL_LEGEND_BACKGROUND, PL_POSITION_VIEWPORT | PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02, 0.0, 0.05,
               0, 1, 1, 0, 0, static_cast<PLINT>(opts.size()), opts.data(), 0.8, 0.75, 1.8, 0.0,
               text_colors.data(), texts.data(), box_colors.data(), box_patterns.data(), box_scales.data(),
               box_widths.data(), line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(),
               symbol_scales.data(), symbol_numbers.data(), symbols.data());
  }
}

}  // namespace

void write_line_plot(const LinePlot& p, const std::filesystem::path& base) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(base.parent_path().empty() ? fs::path(".") : base.parent_path(), ec);
  if (ec) throw std::runtime_error(base.parent_path().string() + ": cannot create the output folder: " + ec.message());
  for (const auto& [device, ext] : {std::pair{"pngcairo", ".png"}, std::pair{"svg", ".svg"}}) {
    const fs::path final_path = base.string() + ext;
    const fs::path tmp = final_path.parent_path() / ("." + final_path.filename().string() + ".tmp" + std::to_string(::getpid()));
    draw(p, device, tmp.string());
    if (!fs::exists(tmp) || fs::file_size(tmp) == 0) {
      fs::remove(tmp, ec);
      throw std::runtime_error(final_path.string() + ": the figure could not be written");
    }
    fs::rename(tmp, final_path, ec);
    if (ec) throw std::runtime_error(final_path.string() + ": cannot move the figure into place: " + ec.message());
  }
}

}  // namespace trunkfes
