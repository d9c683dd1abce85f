#include <trunkfes/report/html.hpp>

#include <iomanip>
#include <sstream>

namespace trunkfes {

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
