// Helpers shared by the tests.
#pragma once
#include <filesystem>
#include <string>

#include "modelfile/osim_reader.hpp"

namespace trunkfes::test {

inline std::filesystem::path reference_models_dir() {
  return std::filesystem::path(TRUNKFES_SHARED_DIR) / "reference" / "models";
}

inline std::filesystem::path test_data(const std::string& name) { return std::filesystem::path(TRUNKFES_TEST_DATA) / name; }

// Skips the calling test (saying why) when the reference model is absent.
#define TRUNKFES_REQUIRE_REFERENCE(file)                                                                  \
  do {                                                                                                    \
    if (!std::filesystem::exists(::trunkfes::test::reference_models_dir() / (file)))                     \
      GTEST_SKIP() << "reference model " << (file) << " not found in "                                   \
                   << ::trunkfes::test::reference_models_dir() << " (../shared is absent): skipped";     \
  } while (0)

}  // namespace trunkfes::test
