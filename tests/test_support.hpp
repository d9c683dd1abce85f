// Helpers shared by the tests.
#pragma once
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>

#include <trunkfes/io/osim_reader.hpp>

namespace trunkfes::test {

inline std::filesystem::path reference_models_dir() {
  return std::filesystem::path(TRUNKFES_SHARED_DIR) / "reference" / "models";
}

// The whole file as text (empty if it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An edit of a good input file (replace `from` by `to`) that must make it fail with `message`.
struct BadEdit {
  const char* from;
  const char* to;
  const char* message;
};
inline void PrintTo(const BadEdit& b, std::ostream* os) { *os << b.message; }

inline std::filesystem::path test_data(const std::string& name) { return std::filesystem::path(TRUNKFES_TEST_DATA) / name; }

// Skips the calling test (saying why) when the reference model is absent.
#define TRUNKFES_REQUIRE_REFERENCE(file)                                                                  \
  do {                                                                                                    \
    if (!std::filesystem::exists(::trunkfes::test::reference_models_dir() / (file)))                     \
      GTEST_SKIP() << "reference model " << (file) << " not found in "                                   \
                   << ::trunkfes::test::reference_models_dir() << " (../shared is absent): skipped";     \
  } while (0)

}  // namespace trunkfes::test
