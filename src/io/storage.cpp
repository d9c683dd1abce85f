#include <trunkfes/io/storage.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>  // format_number
#include <trunkfes/model/error.hpp>

namespace trunkfes {

std::optional<AngleUnit> table_angle_unit(const StorageTable& table, std::optional<AngleUnit> given, const std::string& path,
                                          const std::string& given_as) {
  std::optional<AngleUnit> unit;
  if (table.units_declared) unit = table.in_degrees ? AngleUnit::Degrees : AngleUnit::Radians;
  if (!given) return unit;
  if (unit && *unit != *given)
    throw InputError(path + ": its header says inDegrees=" + (table.in_degrees ? "yes" : "no") + ", but " + given_as +
                     " was given");
  return given;
}

int StorageTable::find_column(const std::string& label) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == label) return static_cast<int>(i);
  return -1;
}

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Fields separated by tabs; when a line has no tab, by runs of spaces
// (hand-written and SIMM-era files). Labels may contain spaces only in
// tab-separated files, as in OpenSim's own writer.
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  if (line.find('\t') != std::string::npos) {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, '\t')) out.push_back(trim(f));
    while (!out.empty() && out.back().empty()) out.pop_back();  // trailing tab
  } else {
    std::istringstream ss(line);
    std::string f;
    while (ss >> f) out.push_back(f);
  }
  return out;
}

std::optional<long> parse_count(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < 0) return std::nullopt;
  return v;
}

}  // namespace

namespace {

// The reading position in a Storage text; errors name the file and line.
struct StorageLines {
  StorageLines(const std::string& text, const std::string& file_label) : in(text), label(file_label) {}
  std::istringstream in;
  const std::string& label;
  std::string line;
  int line_no = 0;
  bool next() {
    if (!std::getline(in, line)) return false;
    ++line_no;
    return true;
  }
  [[noreturn]] void fail(const std::string& msg) const { throw ModelFileError(label, line_no, msg); }
};

struct StorageHeader {
  std::optional<long> n_rows, n_columns;
};

// The header, through its 'endheader' line: name, row and column counts, inDegrees.
StorageHeader read_storage_header(StorageLines& r, StorageTable& t) {
  StorageHeader h;
  while (r.next()) {
    const std::string s = trim(r.line);
    if (s == "endheader") return h;
    if (r.line_no == 1 && s.find('=') == std::string::npos) {
      t.name = s;
      continue;
    }
    std::string key, value;
    if (const auto eq = s.find('='); eq != std::string::npos) {
      key = trim(s.substr(0, eq));
      value = trim(s.substr(eq + 1));
    } else {
      std::istringstream ss(s);
      ss >> key >> value;
    }
    if (key == "nRows" || key == "datarows") {
      if (!(h.n_rows = parse_count(value))) r.fail("header '" + key + "' expects a non-negative integer, got '" + value + "'");
    } else if (key == "nColumns" || key == "datacolumns") {
      if (!(h.n_columns = parse_count(value))) r.fail("header '" + key + "' expects a non-negative integer, got '" + value + "'");
    } else if (key == "inDegrees") {
      if (value != "yes" && value != "no") r.fail("header 'inDegrees' expects yes or no, got '" + value + "'");
      t.in_degrees = value == "yes";
      t.units_declared = true;
    }
    // Other header lines (version, range, comments, blank lines) carry nothing the statics need.
  }
  throw ModelFileError(r.label, 0, "no 'endheader' line: not an OpenSim Storage (.sto/.mot) file");
}

// Column labels: the first non-blank line after the header; unique, as many as declared.
void read_storage_labels(StorageLines& r, const StorageHeader& h, StorageTable& t) {
  while (r.next())
    if (!trim(r.line).empty()) break;
  t.columns = split_fields(r.line);
  if (t.columns.empty()) r.fail("expected a line of column labels after 'endheader'");
  std::set<std::string> seen;
  for (const auto& c : t.columns) {
    if (c.empty()) r.fail("empty column label");
    if (!seen.insert(c).second) r.fail("column label '" + c + "' appears twice");
  }
  if (h.n_columns && static_cast<std::size_t>(*h.n_columns) != t.columns.size())
    r.fail("header says nColumns=" + std::to_string(*h.n_columns) + " but the label line has " +
           std::to_string(t.columns.size()) + " labels");
}

// The data rows: one finite number per column label, as many rows as declared.
void read_storage_rows(StorageLines& r, const StorageHeader& h, StorageTable& t) {
  while (r.next()) {
    if (trim(r.line).empty()) continue;
    const auto fields = split_fields(r.line);
    if (fields.size() != t.columns.size())
      r.fail("row has " + std::to_string(fields.size()) + " values, expected " + std::to_string(t.columns.size()) +
             " (one per column label)");
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      char* end = nullptr;
      row[i] = std::strtod(fields[i].c_str(), &end);
      if (fields[i].empty() || *end != '\0' || !std::isfinite(row[i]))
        r.fail("column '" + t.columns[i] + "': expected a finite number, got '" + fields[i] + "'");
    }
    t.rows.push_back(std::move(row));
  }
  if (t.rows.empty()) r.fail("no data rows after the column labels");
  if (h.n_rows && static_cast<std::size_t>(*h.n_rows) != t.rows.size())
    throw ModelFileError(
        r.label, 0,
        "header says nRows=" + std::to_string(*h.n_rows) + " but the file has " + std::to_string(t.rows.size()) + " data rows");
}

}  // namespace

StorageTable read_storage_string(const std::string& text, const std::string& label) {
  StorageTable t;
  t.units_declared = false;
  StorageLines lines(text, label);
  const StorageHeader header = read_storage_header(lines, t);
  read_storage_labels(lines, header, t);
  read_storage_rows(lines, header, t);
  return t;
}

StorageTable read_storage_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ModelFileError(path, 0, "cannot open the file for reading");
  std::ostringstream ss;
  ss << f.rdbuf();
  return read_storage_string(ss.str(), path);
}

std::string storage_header(const std::string& name, const std::vector<std::string>& columns, std::size_t rows, AngleUnit angles) {
  // A newline in the name or a tab or newline in a label would make a file no reader reads back.
  auto has_control = [](const std::string& text) {
    return std::any_of(text.begin(), text.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f; });
  };
  if (has_control(name)) throw OutputError("a Storage file's name must not contain control characters: '" + name + "'");
  for (const std::string& c : columns)
    if (has_control(c)) throw OutputError("a Storage file's column label must not contain control characters: '" + c + "'");
  std::ostringstream s;
  s << name << "\nversion=1\nnRows=" << rows << "\nnColumns=" << columns.size()
    << "\ninDegrees=" << (angles == AngleUnit::Degrees ? "yes" : "no") << "\nendheader\n";
  for (std::size_t i = 0; i < columns.size(); ++i) s << (i ? "\t" : "") << columns[i];
  s << "\n";
  return s.str();
}

void append_storage_row(std::string& out, const std::vector<double>& row) {
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i) out += '\t';
    out += std::isnan(row[i]) ? "nan" : format_number(row[i]);
  }
  out += '\n';
}

std::string storage_text(const std::string& name, const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, AngleUnit angles) {
  std::string s = storage_header(name, columns, rows.size(), angles);
  for (const auto& r : rows) append_storage_row(s, r);
  return s;
}

}  // namespace trunkfes
