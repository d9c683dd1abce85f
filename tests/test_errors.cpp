// One error hierarchy: every error the library raises is a trunkfes::Error, and its
// kind says whose it is to fix: InputError (FileError for files) for the caller's, OutputError for
// what could not be written, SolverError for an answer that failed its own check.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <type_traits>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/functions.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/statics/passive_moments.hpp>

using namespace trunkfes;

static_assert(std::is_base_of_v<Error, InputError> && std::is_base_of_v<InputError, FileError>);
static_assert(std::is_base_of_v<FileError, ModelFileError> && std::is_base_of_v<FileError, StudyFileError>);
static_assert(std::is_base_of_v<Error, OutputError> && std::is_base_of_v<Error, SolverError>);
static_assert(!std::is_base_of_v<InputError, OutputError> && !std::is_base_of_v<InputError, SolverError>);

// The kind thrown, as its most derived name among the hierarchy's (empty: nothing thrown).
template <class F>
std::string kind_thrown(F f) {
  try {
    f();
  } catch (const ModelFileError&) {
    return "ModelFileError";
  } catch (const StudyFileError&) {
    return "StudyFileError";
  } catch (const InputError&) {
    return "InputError";
  } catch (const OutputError&) {
    return "OutputError";
  } catch (const Error&) {
    return "Error";
  } catch (const std::exception& e) {
    return std::string("outside the hierarchy: ") + e.what();
  }
  return "";
}

TEST(Errors, EachFailureRaisesItsKind) {
  EXPECT_EQ(kind_thrown([] { read_osim_string("<OpenSimDocument", "broken.osim"); }), "ModelFileError");
  EXPECT_EQ(kind_thrown([] { read_storage_string("no header here\n", "broken.sto"); }), "ModelFileError");
  EXPECT_EQ(kind_thrown([] { read_study_string("[study\n", "broken.toml"); }), "StudyFileError");
  EXPECT_EQ(kind_thrown([] { SimmSpline({0.0}, {1.0}); }), "InputError");
  EXPECT_EQ(kind_thrown([] { hip_passive_by_name("nonsense"); }), "InputError");
  // An output under a regular file cannot be created.
  const auto dir = std::filesystem::temp_directory_path() / "trunkfes_errors_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a_file") << "x";
  EXPECT_EQ(kind_thrown([&] { write_file_atomically(dir / "a_file" / "out.txt", "y"); }), "OutputError");
  // A results folder over an existing file is the caller's to fix.
  EXPECT_EQ(kind_thrown([&] { ResultsFolder f((dir / "a_file").string(), {}); }), "InputError");
  std::filesystem::remove_all(dir);
}
