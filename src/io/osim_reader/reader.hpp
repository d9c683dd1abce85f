// The .osim reader: a Model from an OpenSim 4 document, element family by element family
// (model.cpp: the model, its bodies and frames; joints.cpp: joints and coupler constraints;
// forces.cpp: muscles, path points and wrap objects). Internal to src/io/osim_reader/.
#pragma once
#include <map>
#include <string>
#include <utility>

#include <trunkfes/model/model.hpp>

#include "document.hpp"

namespace trunkfes {

struct FrameDef {
  std::string parent;  // resolved absolute path of the socket_parent
  Transform offset;
  pugi::xml_node node;
};

class ModelReader : private OsimDocument {
 public:
  using OsimDocument::OsimDocument;
  // The model, validated, with its tree structure; throws ModelFileError naming the element.
  Model read();

 private:
  void skipped(const std::string& what) { ++skipped_[what]; }

  // --------------------------------------------------------------- frames
  // A frame path relative to its owner's, made absolute.
  static std::string normalize(const std::string& owner, const std::string& rel);
  // Body index and the frame's pose in that body.
  std::pair<int, Transform> resolve_frame(const std::string& path, const pugi::xml_node& where, int depth = 0) const;
  void collect_frames(const pugi::xml_node& container, const std::string& owner_path);

  // ---------------------------------------------------------------- model
  void read_model(const pugi::xml_node& m);
  void finish_warnings();

  // --------------------------------------------------- joints, constraints
  int coordinate_index(const std::string& ref, const pugi::xml_node& where) const;
  void read_joints(const pugi::xml_node& set);
  void set_joint_axes(const pugi::xml_node& jn, Joint& j);
  void read_spatial_transform(const pugi::xml_node& jn, Joint& j);
  void read_constraints(const pugi::xml_node& set);

  // ------------------------------------- forces, muscles, paths and wraps
  void read_forces(const pugi::xml_node& set);
  Muscle read_muscle(const pugi::xml_node& f);
  PathPoint read_path_point(const pugi::xml_node& pn);
  void read_wrap_objects(const pugi::xml_node& owner, int body);

  Model model_;
  std::map<std::string, int> body_paths_;
  std::map<std::string, FrameDef> frames_;
  std::map<std::string, int> skipped_;
};

}  // namespace trunkfes
