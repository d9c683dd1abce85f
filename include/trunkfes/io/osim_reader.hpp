// Reader for OpenSim 4 model documents (.osim, Version >= 30000).
// Everything that changes the statics is read or rejected with the file,
// line, element and name; what does not (display, markers, contact,
// actuators, controllers, probes) is skipped with one summary warning.
#pragma once
#include <string>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/model.hpp>

namespace trunkfes {

// A model or motion file that cannot be used, with its file and line (0: the whole file).
class ModelFileError : public FileError {
 public:
  ModelFileError(const std::string& file, int line, const std::string& message)
      : FileError(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message), file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

Model read_osim_file(const std::string& path);
// `label` names the document in messages.
Model read_osim_string(const std::string& xml, const std::string& label);

}  // namespace trunkfes
