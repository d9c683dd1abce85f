// What a long command will take, said before it starts and refused when it cannot fit; its progress
// while it runs; its time when it ends. Every command that may run for minutes uses these, so that
// they all say it the same way.
#pragma once
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include <trunkfes/io/machine.hpp>

namespace trunkfes::cli {

// A run's size, estimated before it starts.
struct RunSize {
  std::string what;                              // "study reference: 2 cases x 1701 postures"
  double seconds = -1;                           // wall time on `threads` threads (< 0: not estimated)
  int threads = 1;                               // threads the run uses
  double memory_bytes = 0;                       // the process's peak resident memory, what it holds already included
  double disk_bytes = 0;                         // what it writes
  std::string smaller = "make the run smaller";  // the advice a refusal gives
};

// Prints "WHAT; estimated T on N threads, M of memory, D on disk" on stdout, and refuses (an
// InputError naming `what` and --force) a run that needs more memory than is available or more disk
// than is free where `target` goes, unless `force` (then a warning on stderr). The estimate is
// kept for out_of_memory_message.
void check_run_size(const RunSize& size, const std::filesystem::path& target, bool force);

// What to tell when memory ran out (std::bad_alloc reached the command line): "out of memory", with
// the last estimate check_run_size was given and the memory available when it was made.
std::string out_of_memory_message();

// "0.42 s", "12.3 s", "4.2 min", "2.5 h"; "812.0 MB", "2.7 GB".
std::string duration(double seconds);
std::string megabytes(double bytes);

// The wall time since a command started, formatted (duration): what "in T" says when it ends,
// writing included.
class Stopwatch {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  std::string text() const { return duration(seconds()); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// A long run's progress on stderr, from progress(done, total) calls: on a terminal (and not under
// CI) a bar with the time elapsed and the time left; otherwise a line at most every 10 s
// (TRUNKFES_PROGRESS_EVERY_S)
// ("select reference: 40 % (680 of 1701 postures), 12.3 s elapsed, about 18.4 s left"), so that a
// batch job's log says where the run is. Nothing with `quiet`.
std::function<void(long, long)> progress_reporter(const std::string& what, const std::string& unit, bool quiet);

}  // namespace trunkfes::cli
