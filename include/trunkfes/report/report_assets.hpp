// What the interactive study report (index.html) needs beside its data, compiled into the library
// (cmake/embed_files.cmake) and copied into each results folder's report/ folder, so the page
// opens from file:// with no network: the page's script and style (src/report/web/), the figure of
// the posture angles' signs, and the Plotly.js bundle the maps and bars are drawn with, with its
// licence (third_party/plotly/VENDORED.md).
#pragma once
#include <string_view>

namespace trunkfes {

std::string_view report_page_js();            // src/report/web/report.js
std::string_view report_page_css();           // src/report/web/report.css
std::string_view report_posture_signs_svg();  // src/report/web/posture_signs.svg
std::string_view plotly_bundle_js();          // third_party/plotly/plotly-cartesian.min.js (3.7.0, MIT)
std::string_view plotly_license_text();       // third_party/plotly/LICENSE

}  // namespace trunkfes
