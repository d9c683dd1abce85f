// Line figures drawn with PLplot (cairo PNG and SVG drivers). Each figure is
// written as NAME.png and NAME.svg, atomically (temporary name, then rename),
// and the bytes depend only on the data.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace trunkfes {

enum class PlotStyle { Line, Dashed, Markers, MarkersWithErrorBars };

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  PlotStyle style = PlotStyle::Line;
  std::vector<double> y_error;  // for MarkersWithErrorBars
  int color = -1;               // series palette index (0 first colour); -1 = next unused by auto-coloured series
  PlotSeries(std::string l, std::vector<double> xs, std::vector<double> ys, PlotStyle st = PlotStyle::Line)
      : label(std::move(l)), x(std::move(xs)), y(std::move(ys)), style(st) {}
};

// A shaded horizontal band (a published range) drawn under the series.
struct PlotBand {
  std::string label;
  double y_low = 0.0, y_high = 0.0;
  int color = -1;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  std::optional<double> x_min, x_max, y_min, y_max;  // default: the data range with margin
  bool legend_left = false;
};

// Writes base.png and base.svg; throws OutputError naming the file on failure.
void write_line_plot(const LinePlot& plot, const std::filesystem::path& base);

// Horizontal bars, one per labelled item, listed top to bottom as given; a NaN value draws no
// bar, only "-" at the axis. Values start at 0; the axis ends at value_max, else past the largest.
struct BarPanel {
  std::string title, value_label;
  std::vector<std::string> labels;
  std::vector<double> values;  // one per label
  std::optional<double> value_max;
  // A tornado chart: bar i spans starts[i] to values[i], and a second bar in the next colour spans
  // starts[i] to second[i]; a vertical line marks `reference` (the nominal value). The axis then
  // covers every end. Empty: bars from 0.
  std::vector<double> starts, second;
  std::optional<double> reference;
  std::string first_name = "low end", second_name = "high end";  // a tornado's key
};
// Bar panels in one figure (base.png and base.svg), `columns` a row (0: all in one row), each
// 820 px wide and 130 + 22 px a bar high.
void write_bar_panels(const std::vector<BarPanel>& panels, const std::filesystem::path& base, int columns = 0);

// A map over a regular grid of cells (x: roll, y: pitch, say): either a binary
// region (grey where value > 0.5) or values on a colour scale with a colour
// bar; NaN cells stay white. `outline` (same layout) is drawn as the boundary
// between its cells > 0.5 and the rest; `marker` puts a "+" at a point.
struct MapPlot {
  std::string title, x_label, y_label, colorbar_label;  // a title may have two lines, split by '\n'
  std::vector<double> x, y;                             // cell centres, equally spaced
  std::vector<double> values;                           // values[ix * y.size() + iy]
  std::vector<double> outline;                          // optional, same layout
  bool binary = false;
  bool diverging = false;  // a signed quantity (a difference): blue below the middle, red above
  double value_min = 0.0, value_max = 1.0;
  std::optional<std::pair<double, double>> marker;
};

void write_map_plot(const MapPlot& plot, const std::filesystem::path& base);
// A map over a study grid: x roll, y pitch (deg, their cell centres), the axes labelled, a "+" at
// the nominal posture (0, 0); the title, values and scale are the caller's.
MapPlot posture_map(const std::vector<double>& pitch_deg, const std::vector<double>& roll_deg);
// A study grid's field (by grid index: pitch index * rolls + roll index) as MapPlot::values
// (x = roll, y = pitch).
template <class T>
std::vector<double> map_values(std::size_t pitches, std::size_t rolls, const std::vector<T>& by_grid_index) {
  std::vector<double> v(pitches * rolls);
  for (std::size_t ip = 0; ip < pitches; ++ip)
    for (std::size_t ir = 0; ir < rolls; ++ir) v[ir * pitches + ip] = static_cast<double>(by_grid_index[ip * rolls + ir]);
  return v;
}
// `text` broken into lines of at most `width` characters at spaces ('\n' between; a longer word
// stays whole): a title that fits its figure.
std::string wrap_title(const std::string& text, std::size_t width);
// Several maps side by side, `columns` per row, in one figure.
void write_map_grid(const std::vector<MapPlot>& maps, int columns, const std::filesystem::path& base);

}  // namespace trunkfes
