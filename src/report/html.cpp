#include <trunkfes/report/html.hpp>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace trunkfes {

std::string shown_value(double v, const std::string& missing) {
  if (std::isnan(v)) return missing;
  if (std::isinf(v)) return v > 0 ? "&infin;" : "&minus;&infin;";
  if (std::abs(v) < 1e-9) return "0";  // a rounding residue (3.6e-15 N m), as the page's script shows it
  char text[32];
  if (std::abs(v) >= 1e4)
    std::snprintf(text, sizeof text, "%.0f", v);
  else
    std::snprintf(text, sizeof text, "%.4g", v);
  std::string out = text;
  if (out.find_first_not_of("-0.") == std::string::npos) return "0";  // no "-0" or "-0.000"
  return out;
}

std::string case_file_stem(int id) {
  std::ostringstream s;
  s << "case_" << std::setw(2) << std::setfill('0') << id;
  return s.str();
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char ch : s)
    o += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : ch == '"' ? "&quot;" : std::string(1, ch);
  return o;
}

std::string standalone_page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
         "</title><style>body{font-family:sans-serif;margin:2em;max-width:1300px}table{border-collapse:collapse}td,th{border:1px "
         "solid #ccc;padding:3px 8px;text-align:right}td.l,th.l{text-align:left}th{background:#eee}img{max-width:100%}</style>"
         "</head><body>\n" +
         body + "</body></html>\n";
}

}  // namespace trunkfes
