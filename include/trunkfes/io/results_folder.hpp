// A results folder that is complete or absent. Every file of a run
// is written into a staging folder beside the target; commit() swaps it into
// place whole. Until then the target keeps whatever it held, and an error, an
// exception, Ctrl-C (SIGINT) or SIGTERM removes the staging folder again. What
// a run killed outright (SIGKILL) left beside the target is cleaned up by the
// next run into it: the staging folder removed, results it had moved aside in
// the middle of commit() put back when the target is missing.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace trunkfes {

// The file trunkfes writes into every results folder: a folder that holds it
// may be replaced by a new run; any other existing folder is refused.
inline constexpr const char* kResultsMarker = ".trunkfes-results";

class ResultsFolder {
 public:
  // Checks `target` before any computation and creates the staging folder;
  // throws InputError naming the path when the target is empty,
  // an existing file, a folder trunkfes did not write, or a folder holding
  // one of `inputs` (a run must not replace its own input), and
  // OutputError when its parent cannot be created or written.
  ResultsFolder(const std::string& target, const std::vector<std::filesystem::path>& inputs);
  ~ResultsFolder();  // removes the staging folder unless committed
  ResultsFolder(const ResultsFolder&) = delete;
  ResultsFolder& operator=(const ResultsFolder&) = delete;

  // Where this run's files go until commit().
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  // Replaces the target by the staging folder (two renames: the old results
  // move aside, the new ones into place, the old ones are removed).
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace trunkfes
