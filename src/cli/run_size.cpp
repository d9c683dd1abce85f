#include "cli/run_size.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

#include <trunkfes/io/machine.hpp>
#include <trunkfes/model/error.hpp>

namespace trunkfes::cli {

namespace {
// The last estimate, for out_of_memory_message.
struct LastEstimate {
  std::string what;
  double memory_bytes = -1, available_bytes = -1;
};
LastEstimate& last_estimate() {
  static LastEstimate e;
  return e;
}
}  // namespace

std::string megabytes(double bytes) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (bytes >= 1e9)
    s << bytes / 1e9 << " GB";
  else
    s << bytes / 1e6 << " MB";
  return s.str();
}

std::string duration(double seconds) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(seconds < 10 ? 2 : 1);
  if (seconds >= 7200)
    s << seconds / 3600 << " h";
  else if (seconds >= 120)
    s << seconds / 60 << " min";
  else
    s << seconds << " s";
  return s.str();
}

void check_run_size(const RunSize& size, const std::filesystem::path& target, bool force) {
  std::cout << size.what << "; estimated ";
  if (size.seconds >= 0)
    std::cout << duration(size.seconds) << " on " << size.threads << " thread" << (size.threads == 1 ? "" : "s") << ", ";
  std::cout << megabytes(size.memory_bytes) << " of memory, " << megabytes(size.disk_bytes) << " on disk\n" << std::flush;
  const double free_memory = available_memory_bytes();
  last_estimate() = {size.what, size.memory_bytes, free_memory};
  std::error_code ec;
  const auto space = std::filesystem::space(target.has_parent_path() ? target.parent_path() : std::filesystem::path("."), ec);
  std::string why;
  if (free_memory >= 0 && size.memory_bytes > free_memory)
    why = "needs an estimated " + megabytes(size.memory_bytes) + " of memory and " + megabytes(free_memory) + " is available";
  else if (!ec && size.disk_bytes > static_cast<double>(space.available))
    why = "needs an estimated " + megabytes(size.disk_bytes) + " on disk and " + megabytes(static_cast<double>(space.available)) +
          " is free where " + target.string() + " goes";
  if (why.empty()) return;
  // The run is named by what it is ("study reference"), before the colon of its description.
  const std::string name = size.what.substr(0, size.what.find(':'));
  if (!force) throw InputError(name + " " + why + ": " + size.smaller + ", or say --force to run it anyway");
  std::cerr << "trunkfes: warning: " << name << " " << why << " (--force: running anyway)\n";
}

std::string out_of_memory_message() {
  const LastEstimate& e = last_estimate();
  std::string text = "out of memory";
  if (e.memory_bytes < 0) return text + " (this command makes no estimate of its memory)";
  text += " (estimated " + megabytes(e.memory_bytes) + " for " + e.what.substr(0, e.what.find(':'));
  if (e.available_bytes >= 0) text += "; " + megabytes(e.available_bytes) + " was available when it started";
  return text + "): make the run smaller, or free memory";
}

std::function<void(long, long)> progress_reporter(const std::string& what, const std::string& unit, bool quiet) {
  if (quiet) return {};
  struct State {
    std::string what, unit;
    bool terminal = false;
    Stopwatch clock;
    double last_line = 0, every = 10;
    std::mutex lock;
  };
  auto s = std::make_shared<State>();
  // TRUNKFES_PROGRESS_EVERY_S: the seconds between lines without a terminal (10 unless set).
  if (const char* every = std::getenv("TRUNKFES_PROGRESS_EVERY_S")) s->every = std::max(0.01, std::atof(every));
  s->what = what;
  s->unit = unit;
  s->terminal = isatty(2) && !std::getenv("CI");
  return [s](long done, long total) {
    const std::lock_guard<std::mutex> guard(s->lock);
    const double elapsed = s->clock.seconds();
    const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const std::string left = done > 0 && done < total ? ", about " + duration(elapsed * (1.0 / fraction - 1.0)) + " left" : "";
    if (s->terminal) {
      const int width = 30, filled = static_cast<int>(std::floor(width * fraction));
      std::cerr << "\r[" << std::string(static_cast<std::size_t>(filled), '#')
                << std::string(static_cast<std::size_t>(width - filled), '.') << "] " << done << "/" << total << " " << s->unit
                << ", " << duration(elapsed) << left << "   " << std::flush;
      if (done >= total) std::cerr << "\n";
      return;
    }
    // Without a terminal: a line every 10 s, and the last one if any was written.
    if (elapsed - s->last_line < s->every && !(done >= total && s->last_line > 0)) return;
    s->last_line = elapsed;
    std::cerr << s->what << ": " << static_cast<int>(std::floor(100 * fraction)) << " % (" << done << " of " << total << " "
              << s->unit << "), " << duration(elapsed) << " elapsed" << left << "\n";
  };
}

}  // namespace trunkfes::cli
