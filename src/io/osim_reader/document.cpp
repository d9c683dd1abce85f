#include "document.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include <trunkfes/io/osim_reader.hpp>  // ModelFileError
#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

const std::set<std::string> kFunctionTypes = {
    "Constant",           "LinearFunction",     "SimmSpline", "NaturalCubicSpline", "PiecewiseLinearFunction",
    "PolynomialFunction", "MultiplierFunction", "Sine"};

}  // namespace

OsimDocument::OsimDocument(const std::string& text, std::string label) : text_(text), label_(std::move(label)) {
  for (std::size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') newlines_.push_back(i);
}

pugi::xml_node OsimDocument::model_element() {
  const pugi::xml_parse_result ok = doc_.load_buffer(text_.data(), text_.size(), pugi::parse_default);
  if (!ok) throw ModelFileError(label_, line_at(ok.offset), std::string("not well-formed XML: ") + ok.description());
  const pugi::xml_node root = doc_.document_element();
  if (std::string(root.name()) != "OpenSimDocument")
    fail(root, "the root element is <" + std::string(root.name()) + ">, expected <OpenSimDocument>");
  const pugi::xml_attribute version = root.attribute("Version");
  if (!version) fail(root, "<OpenSimDocument> has no Version attribute");
  const int v = version.as_int(-1);
  if (v < 30000)
    fail(root, "OpenSim document Version " + std::string(version.value()) +
                   " is older than OpenSim 4 (30000); open and save it in OpenSim 4 first");
  const pugi::xml_node m = root.child("Model");
  if (!m) fail(root, "no <Model> element");
  return m;
}

int OsimDocument::line_at(std::ptrdiff_t offset) const {
  if (offset < 0) return 0;
  return static_cast<int>(std::upper_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(offset)) -
                          newlines_.begin()) +
         1;
}

std::string OsimDocument::describe(const pugi::xml_node& n) {
  std::string s = "<" + std::string(n.name());
  if (n.attribute("name")) s += " name=\"" + std::string(n.attribute("name").value()) + "\"";
  return s + ">";
}

void OsimDocument::fail(const pugi::xml_node& n, const std::string& msg) const {
  // Name the nearest named ancestor too, so "<location>" errors say which point.
  std::string where = describe(n);
  for (pugi::xml_node p = n.parent(); p && p.type() == pugi::node_element; p = p.parent())
    if (p.attribute("name") && p != n) {
      if (!n.attribute("name")) where += " in " + describe(p);
      break;
    }
  throw ModelFileError(label_, line_of(n), where + ": " + msg);
}

std::string OsimDocument::trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::vector<double> OsimDocument::numbers(const pugi::xml_node& n) const {
  std::vector<double> out;
  const std::string text = n.child_value();
  const char* p = text.c_str();
  while (true) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (!*p) break;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(p, &end);
    if (end == p || (*end && *end != ' ' && *end != '\t' && *end != '\n' && *end != '\r'))
      fail(n, "expected numbers, found '" + trim(text) + "'");
    if (!std::isfinite(v) || errno == ERANGE) fail(n, "value is not a finite number: '" + trim(text) + "'");
    out.push_back(v);
    p = end;
  }
  return out;
}

double OsimDocument::number(const pugi::xml_node& parent, const char* tag, std::optional<double> fallback) const {
  const pugi::xml_node n = parent.child(tag);
  if (!n) {
    if (fallback) return *fallback;
    fail(parent, std::string("missing <") + tag + ">");
  }
  const auto v = numbers(n);
  if (v.size() != 1) fail(n, "expected one number, found " + std::to_string(v.size()));
  return v[0];
}

Vec3 OsimDocument::vec3(const pugi::xml_node& parent, const char* tag, std::optional<Vec3> fallback) const {
  const pugi::xml_node n = parent.child(tag);
  if (!n) {
    if (fallback) return *fallback;
    fail(parent, std::string("missing <") + tag + ">");
  }
  const auto v = numbers(n);
  if (v.size() != 3) fail(n, "expected 3 numbers, found " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

bool OsimDocument::boolean(const pugi::xml_node& parent, const char* tag, bool fallback) const {
  const pugi::xml_node n = parent.child(tag);
  if (!n) return fallback;
  const std::string t = trim(n.child_value());
  if (t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  fail(n, "expected true or false, found '" + t + "'");
}

std::vector<std::string> OsimDocument::words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<pugi::xml_node> OsimDocument::objects(const pugi::xml_node& set) {
  std::vector<pugi::xml_node> out;
  for (pugi::xml_node c : set.child("objects").children())
    if (c.type() == pugi::node_element) out.push_back(c);
  return out;
}

std::string OsimDocument::name_of(const pugi::xml_node& n) const {
  std::string s = n.attribute("name").value();
  if (s.empty()) fail(n, "element has no name attribute");
  return s;
}

FunctionPtr OsimDocument::function(const pugi::xml_node& n) const {
  const std::string t = n.name();
  try {
    if (t == "Constant") return std::make_shared<ConstantFunction>(number(n, "value"));
    if (t == "LinearFunction") {
      const auto c = numbers(n.child("coefficients"));
      if (c.size() != 2) fail(n, "LinearFunction needs 2 coefficients (slope intercept)");
      return std::make_shared<LinearFunction>(c[0], c[1]);
    }
    if (t == "SimmSpline" || t == "NaturalCubicSpline" || t == "PiecewiseLinearFunction") {
      auto x = numbers(n.child("x"));
      auto y = numbers(n.child("y"));
      if (t == "SimmSpline") return std::make_shared<SimmSpline>(std::move(x), std::move(y));
      if (t == "NaturalCubicSpline") return std::make_shared<NaturalCubicSpline>(std::move(x), std::move(y));
      return std::make_shared<PiecewiseLinearFunction>(std::move(x), std::move(y));
    }
    if (t == "PolynomialFunction") {
      auto c = numbers(n.child("coefficients"));
      if (c.empty()) fail(n, "PolynomialFunction needs coefficients");
      return std::make_shared<PolynomialFunction>(std::move(c));
    }
    if (t == "MultiplierFunction") {
      const pugi::xml_node inner = function_node(n, {"scale"});
      if (!inner) fail(n, "MultiplierFunction has no inner function");
      return std::make_shared<MultiplierFunction>(function(inner), number(n, "scale", 1.0));
    }
    if (t == "Sine")
      return std::make_shared<SineFunction>(number(n, "amplitude", 1.0), number(n, "omega", 1.0), number(n, "phase", 0.0),
                                            number(n, "offset", 0.0));
  } catch (const InputError& e) {
    fail(n, e.what());
  }
  fail(n,
       "unsupported function type (supported: Constant, LinearFunction, SimmSpline, NaturalCubicSpline, "
       "PiecewiseLinearFunction, PolynomialFunction, MultiplierFunction, Sine)");
}

pugi::xml_node OsimDocument::function_node(const pugi::xml_node& owner, std::initializer_list<const char*> others) const {
  for (pugi::xml_node c : owner.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string nm = c.name();
    if (std::any_of(others.begin(), others.end(), [&](const char* o) { return nm == o; })) continue;
    if (kFunctionTypes.count(nm)) return c;
    if (nm == "function") {
      for (pugi::xml_node g : c.children())
        if (g.type() == pugi::node_element) {
          if (kFunctionTypes.count(g.name())) return g;
          fail(g, "unsupported function type");
        }
      return {};
    }
    fail(c,
         "unsupported function type (supported: Constant, LinearFunction, SimmSpline, NaturalCubicSpline, "
         "PiecewiseLinearFunction, PolynomialFunction, MultiplierFunction, Sine)");
  }
  return {};
}
}  // namespace trunkfes
