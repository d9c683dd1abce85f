// What every page and results folder of the report layer shares: escaping text for HTML, a plain
// page of its own, and the stem of a case's files.
#pragma once
#include <string>

namespace trunkfes {

// `s` with <, >, & and " written as HTML entities: text for an HTML page.
std::string html_escape(const std::string& s);

// A page of its own (select's, robustness's index.html): `title` (text) and `body` (HTML), with
// plain table and figure styles, no script.
std::string standalone_page(const std::string& title, const std::string& body);

// A value as the pages show it: 4 significant digits (149.9, 98.54, 0.6928), a value of 10^4 or
// more rounded to a whole number (13844), below 1e-9 in magnitude 0 (a rounding residue), never
// "-0"; `missing` for NaN. The CSV and JSON files
// keep every digit.
std::string shown_value(double v, const std::string& missing = "&ndash;");

// "case_08" for case 8: the stem of every file of a case in a results folder.
std::string case_file_stem(int id);

}  // namespace trunkfes
