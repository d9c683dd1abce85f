// The .osim reader's view of one XML document: messages that name the file, the line and the
// element; OpenSim's value properties (numbers, vectors, booleans, names, object lists) and its
// Function elements. Internal to the reader (src/io/osim_reader/).
#pragma once
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include <trunkfes/model/functions.hpp>
#include <trunkfes/model/transform.hpp>

namespace trunkfes {

class OsimDocument {
 public:
  // `text` must outlive the document; `label` names it in messages (a path or a built-in label).
  OsimDocument(const std::string& text, std::string label);

 protected:
  // Parses the text and returns its <Model> element: an OpenSimDocument of OpenSim 4 (Version
  // 30000 or later). Throws ModelFileError otherwise.
  pugi::xml_node model_element();

  // ------------------------------------------------------------- messages
  // Line (1-based) of a byte offset in the text, 0 for none; of an element.
  int line_at(std::ptrdiff_t offset) const;
  int line_of(const pugi::xml_node& n) const { return line_at(n.offset_debug()); }
  static std::string describe(const pugi::xml_node& n);
  [[noreturn]] void fail(const pugi::xml_node& n, const std::string& msg) const;

  // --------------------------------------------------------------- values
  static std::string trim(const std::string& s);
  std::vector<double> numbers(const pugi::xml_node& n) const;
  double number(const pugi::xml_node& parent, const char* tag, std::optional<double> fallback = {}) const;
  Vec3 vec3(const pugi::xml_node& parent, const char* tag, std::optional<Vec3> fallback = {}) const;
  bool boolean(const pugi::xml_node& parent, const char* tag, bool fallback) const;
  static std::vector<std::string> words(const std::string& s);
  static std::vector<pugi::xml_node> objects(const pugi::xml_node& set);
  std::string text(const pugi::xml_node& parent, const char* tag) const { return trim(parent.child(tag).child_value()); }
  std::string name_of(const pugi::xml_node& n) const;

  // ------------------------------------------------------------ functions
  FunctionPtr function(const pugi::xml_node& n) const;
  // The function element of a property: its one element child that is not
  // one of the owner's other properties (`others`), possibly wrapped in a
  // <function> element (older layout). Unknown types are errors.
  pugi::xml_node function_node(const pugi::xml_node& owner, std::initializer_list<const char*> others = {}) const;

  const std::string& text_;
  std::string label_;
  std::vector<std::size_t> newlines_;
  pugi::xml_document doc_;
};

}  // namespace trunkfes
