// The checked reading of the project's TOML files (study files, scenario files): every value
// read by key, each error a StudyFileError naming the file, the line and the key, and what was
// expected. Private to src/setup.
#pragma once
#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <trunkfes/posture/posture.hpp>
#include <trunkfes/setup/study_file.hpp>

namespace trunkfes::study_toml {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& msg) const {
    std::string where = file_;
    if (n && n->source().begin.line > 0) where += ":" + std::to_string(n->source().begin.line);
    throw StudyFileError(where + ": " + key + ": " + msg);
  }
  void known_keys(const toml::table& t, const std::string& section, std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : t) {
      bool ok = false;
      for (const char* key : keys) ok |= k.str() == key;
      if (!ok) fail(&v, section.empty() ? std::string(k.str()) : section + "." + std::string(k.str()), "unknown key");
    }
  }
  const toml::table& table(const toml::table& t, const char* key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) fail(&t, where + key, "missing section");
    if (!n->is_table()) fail(n, where + key, "expected a table");
    return *n->as_table();
  }
  double number(const toml::table& t, const char* key, const std::string& where, std::optional<double> fallback = {}) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(&t, where + key, "missing");
    }
    const std::optional<double> v = n->value<double>();
    if (!v) fail(n, where + key, "expected a number");
    if (!std::isfinite(*v)) fail(n, where + key, "must be a finite number");
    return *v;
  }
  std::string string(const toml::table& t, const char* key, const std::string& where,
                     std::optional<std::string> fallback = {}) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(&t, where + key, "missing");
    }
    const auto v = n->value<std::string>();
    if (!v) fail(n, where + key, "expected a string");
    return *v;
  }
  // A name that goes into file headers (.sto/.mot's first line): no control characters, which
  // would end or break the header line.
  std::string name(const toml::table& t, const char* key, const std::string& where, const std::string& fallback) const {
    std::string v = string(t, key, where, fallback);
    for (char ch : v)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
        fail(t.get(key), where + key, "must not contain control characters (a newline or tab would break file headers)");
    return v;
  }
  std::vector<std::string> strings(const toml::node* n, const std::string& key) const {
    if (!n) fail(nullptr, key, "missing");
    const toml::array* a = n->as_array();
    if (!a) fail(n, key, "expected an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *a) {
      const auto v = e.value<std::string>();
      if (!v) fail(&e, key, "expected strings");
      out.push_back(*v);
    }
    return out;
  }
  // { coordinate = weight, ... }
  CoordinateWeights weights(const toml::node* n, const std::string& key, bool allow_missing = true) const {
    CoordinateWeights out;
    if (!n) {
      if (allow_missing) return out;
      fail(nullptr, key, "missing");
    }
    const toml::table* t = n->as_table();
    if (!t) fail(n, key, "expected { coordinate = number, ... }");
    for (const auto& [k, v] : *t) {
      const std::optional<double> w = v.value<double>();
      if (!w || !std::isfinite(*w)) fail(&v, key + "." + std::string(k.str()), "expected a finite number");
      out.push_back({std::string(k.str()), *w});
    }
    return out;
  }
  SeatedConfigurationSettings::Angle angle(const toml::table& t, const char* key, bool required) const {
    const std::string k = std::string("seated.") + key;
    SeatedConfigurationSettings::Angle a;
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(&t, k, "missing: give { sum = { coordinate = weight, ... } }");
      return a;
    }
    if (!n->is_table()) fail(n, k, "expected { sum = { ... }, move = { ... } }");
    known_keys(*n->as_table(), k, {"sum", "move"});
    a.sum = weights(n->as_table()->get("sum"), k + ".sum", false);
    if (a.sum.empty()) fail(n, k + ".sum", "empty");
    a.move = weights(n->as_table()->get("move"), k + ".move");
    return a;
  }
  GridAxis axis(const toml::table& grid, const char* key) const {
    const std::string k = std::string("grid.") + key;
    const toml::node* n = grid.get(key);
    if (!n || !n->is_table()) fail(n ? n : &grid, k, "expected { from = ..., to = ..., step = ... } in degrees");
    const toml::table& t = *n->as_table();
    known_keys(t, k, {"from", "to", "step"});
    GridAxis a{number(t, "from", k + "."), number(t, "to", k + "."), number(t, "step", k + ".")};
    if (!(a.step_deg > 0)) fail(n, k + ".step", "must be positive");
    if (a.to_deg < a.from_deg) fail(n, k, "'to' is smaller than 'from': the grid would be empty");
    if ((a.to_deg - a.from_deg) / a.step_deg > 100000) fail(n, k, "more than 100000 values");
    return a;
  }

 private:
  std::string file_;
};

// A user's TOML file's bytes; StudyFileError "PATH: cannot open the WHAT" when unreadable.
inline std::string read_toml_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StudyFileError(path + ": cannot open the " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The document, or StudyFileError "PATH:LINE: not valid TOML: ...".
inline toml::table parse_toml(const std::string& text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw StudyFileError(path + ":" + std::to_string(e.source().begin.line) +
                         ": not valid TOML: " + std::string(e.description()));
  }
}

}  // namespace trunkfes::study_toml
