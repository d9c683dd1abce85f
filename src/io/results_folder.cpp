#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/model/error.hpp>

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

namespace trunkfes {
namespace {

namespace fs = std::filesystem;

// What the signal handler removes: the live ResultsFolder's staging folder, or, once committed,
// the earlier results being deleted (one per process: the commands write one results folder each).
char g_staging[4096] = {0};
struct sigaction g_previous_int, g_previous_term;

// Removes everything inside the open folder `fd` (a results folder has one level of subfolders,
// report/; up to kRemoveDepth levels are removed) with async-signal-safe calls only, and closes it.
constexpr int kRemoveDepth = 4;
void remove_contents_signal_safe(int fd, int depth) {
  alignas(8) static char buf[kRemoveDepth][8192];  // one buffer per level: a handler runs once
  long n;
  while ((n = syscall(SYS_getdents64, fd, buf[depth], sizeof buf[depth])) > 0)
    for (long off = 0; off < n;) {
      // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name
      unsigned short reclen;
      std::memcpy(&reclen, buf[depth] + off + 16, sizeof reclen);
      const char* name = buf[depth] + off + 19;
      if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0 && unlinkat(fd, name, 0) != 0 && depth + 1 < kRemoveDepth) {
        // Not a file (EISDIR): a subfolder, emptied and removed.
        const int sub = openat(fd, name, O_RDONLY | O_DIRECTORY);
        if (sub >= 0) {
          remove_contents_signal_safe(sub, depth + 1);
          unlinkat(fd, name, AT_REMOVEDIR);
        }
      }
      off += reclen;
    }
  close(fd);
}

// Removes the staging folder, then dies of the signal as it would have.
extern "C" void remove_staging_and_reraise(int sig) {
  if (g_staging[0] != 0) {
    const int fd = open(g_staging, O_RDONLY | O_DIRECTORY);
    if (fd >= 0) remove_contents_signal_safe(fd, 0);
    rmdir(g_staging);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

bool contains(const fs::path& folder, const fs::path& file) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(fs::absolute(file), ec).parent_path();
  const fs::path d = fs::weakly_canonical(fs::absolute(folder), ec);
  return !ec && f == d;
}

// What a run killed outright (SIGKILL, a power cut) left beside `target`: its staging folder, or
// the earlier results it had moved aside in the middle of commit(). Entries of processes that
// are gone are cleaned up: a staging folder is removed; moved-aside results go back into place
// when the target is missing (the kill fell between the two renames), else they are removed.
void recover_after_kill(const fs::path& target) {
  const std::string name = target.filename().string();
  const std::string staging = "." + name + ".staging-", aside = "." + name + ".old-";
  std::error_code ec;
  std::vector<std::pair<fs::path, bool>> left;  // path, is the moved-aside results
  for (const auto& e : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string f = e.path().filename().string();
    const bool is_staging = f.rfind(staging, 0) == 0, is_aside = f.rfind(aside, 0) == 0;
    if (!is_staging && !is_aside) continue;
    const std::string pid = f.substr((is_staging ? staging : aside).size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    const pid_t p = static_cast<pid_t>(std::stol(pid));
    if (p == getpid() || kill(p, 0) == 0 || errno != ESRCH) continue;  // its run is still going
    if (!fs::exists(e.path() / kResultsMarker, ec)) continue;          // not ours: leave it
    left.push_back({e.path(), is_aside});
  }
  for (const auto& [path, is_aside] : left) {
    if (is_aside && !fs::exists(target, ec))
      fs::rename(path, target, ec);
    else
      fs::remove_all(path, ec);
  }
}

}  // namespace

ResultsFolder::ResultsFolder(const std::string& target, const std::vector<fs::path>& inputs) {
  if (target.empty()) throw InputError("the output folder is empty (-o \"\")");
  target_ = fs::absolute(fs::path(target)).lexically_normal();
  if (!target_.has_filename()) target_ = target_.parent_path();  // a trailing slash
  std::error_code ec;
  if (fs::is_directory(target_.parent_path(), ec)) recover_after_kill(target_);
  const auto st = fs::status(target_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw InputError(target_.string() + ": exists and is not a folder (expected a results folder)");
    for (const fs::path& in : inputs)
      if (contains(target_, in))
        throw InputError(target_.string() + ": holds the input " + in.string() +
                         " (a run replaces its output folder whole; choose another -o)");
    if (!fs::exists(target_ / kResultsMarker) && !fs::is_empty(target_, ec))
      throw InputError(target_.string() + ": exists and is not a trunkfes results folder (no " + std::string(kResultsMarker) +
                       "); a run replaces its output folder whole, so it "
                       "writes only into a new, empty or earlier results folder");
  }
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec || access(parent.c_str(), W_OK | X_OK) != 0)
    throw OutputError(parent.string() + ": cannot create or write the folder for " + target_.filename().string());
  staging_ = parent / ("." + target_.filename().string() + ".staging-" + std::to_string(getpid()));
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw OutputError(target_.string() + ": cannot create the results folder (its staging folder " +
                      staging_.filename().string() + ": " + ec.message() + ")");
  std::strncpy(g_staging, staging_.c_str(), sizeof g_staging - 1);
  struct sigaction sa {};
  sa.sa_handler = remove_staging_and_reraise;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_previous_int);
  sigaction(SIGTERM, &sa, &g_previous_term);
  std::ofstream(staging_ / kResultsMarker) << "written by trunkfes; this folder is replaced whole by the next run\n";
}

ResultsFolder::~ResultsFolder() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_staging[0] = 0;
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void ResultsFolder::commit() {
  // Signals now would leave a half-swapped folder: block them for the two renames.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, &old);
  std::error_code ec;
  const fs::path aside = target_.parent_path() / ("." + target_.filename().string() + ".old-" + std::to_string(getpid()));
  const bool had_old = fs::exists(target_, ec);
  if (had_old) fs::rename(target_, aside, ec);
  if (!ec) fs::rename(staging_, target_, ec);
  const std::error_code failed = ec;
  if (failed && had_old) fs::rename(aside, target_, ec);  // put the old results back
  if (!failed) {
    // The earlier results are what a signal from now on must clean up: the
    // handler removes them, so an interrupt while they are deleted leaves no .old folder behind.
    committed_ = true;
    g_staging[0] = 0;
    if (had_old) std::strncpy(g_staging, aside.c_str(), sizeof g_staging - 1);
  }
  sigprocmask(SIG_SETMASK, &old, nullptr);
  if (failed) throw OutputError(target_.string() + ": cannot move the results into place (" + failed.message() + ")");
  if (had_old) fs::remove_all(aside, ec);
  g_staging[0] = 0;
}

}  // namespace trunkfes
