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

// "case_08" for case 8: the stem of every file of a case in a results folder.
std::string case_file_stem(int id);

}  // namespace trunkfes
