#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/model/error.hpp>

#include <unistd.h>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace trunkfes {

void check_output_file(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (path.empty() || !path.has_filename()) throw InputError("the output file name is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string() + ": is a folder (expected an output file)");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK | X_OK) != 0)
    throw OutputError(path.string() + ": cannot write there (folder " + dir.string() + " cannot be created or written)");
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir.string() + ": cannot create the output folder: " + ec.message());
  const fs::path tmp = dir / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(path.string() + ": cannot write (is the folder writable?)");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw OutputError(path.string() + ": write failed (disk full?)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw OutputError(path.string() + ": cannot move the finished file into place: " + ec.message());
  }
}

std::string format_cell(double v) { return std::isnan(v) ? "" : format_number(v); }

std::string format_number(double v) {
  if (v == 0.0) return "0";  // -0 too: a sign on zero is an artefact of the arithmetic
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace trunkfes
