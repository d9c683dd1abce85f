// A posture evaluation and a case solve (with its maximum-load LP) allocate
// nothing once the workspace is sized (the buffers live in the workspaces). Counted by replacing malloc for this test binary
// (glibc's
// __libc_* entry points); left out of sanitizer builds, which replace malloc themselves.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/seated_statics.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "study_file_runs.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define TRUNKFES_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TRUNKFES_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef TRUNKFES_COUNT_ALLOCATIONS
#define TRUNKFES_COUNT_ALLOCATIONS 1
#endif

#if TRUNKFES_COUNT_ALLOCATIONS
namespace {
std::atomic<long> g_allocations{0};
}
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace trunkfes {
namespace {

// The built-in model and reference study, and their seated setup.
struct BuiltIn {
  Model model = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
  StudyDefinition study = read_study_string(std::string(builtin_reference_study_toml()), kBuiltinStudyLabel);
  SeatedSetup setup = make_study_setup(model, study);
};

TEST(Allocations, NoneInAPostureEvaluationOnceWarm) {
#if !TRUNKFES_COUNT_ALLOCATIONS
  GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's, not counted here";
#else
  const BuiltIn b;
  const Model& model = b.model;
  const SeatedSetup& setup = b.setup;
  SeatedWorkspace ws(model);
  PostureSolution sol;
  evaluate_seated_posture(model, setup, 0.0, 0.0, ws, sol);  // sizes every buffer
  long most = 0;
  // Postures over the grid, wraps switching on and off between them.
  for (double pitch = -25; pitch <= 55; pitch += 10)
    for (double roll = 0; roll <= 20; roll += 10) {
      const long before = g_allocations.load();
      evaluate_seated_posture(model, setup, pitch * kDeg, roll * kDeg, ws, sol);
      most = std::max(most, g_allocations.load() - before);
    }
  EXPECT_EQ(most, 0) << "heap allocations in one posture evaluation";
  // The counter counts: a vector's first element allocates.
  const long before = g_allocations.load();
  std::vector<double> grown(100);
  EXPECT_GE(g_allocations.load() - before, 1);
  EXPECT_EQ(grown.size(), 100u);
#endif
}

TEST(Allocations, NoneInACaseSolveOnceWarm) {
#if !TRUNKFES_COUNT_ALLOCATIONS
  GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's, not counted here";
#else
  const BuiltIn b;
  const Model& model = b.model;
  const StudyDefinition& study = b.study;
  const SeatedSetup& setup = b.setup;
  SeatedWorkspace ws(model);
  PostureSolution sol;
  int feasible = 0, infeasible = 0;
  for (const HandLoad load : {HandLoad::Skip, HandLoad::Maximize})
    for (const int id : {1, 8, 23}) {  // all muscles; case 8's channels; a weak case with infeasible postures
      const Case c = build_case(model, study, find_case(study, id));
      long most = 0;
      // The first pass sizes the buffers (the active set's only when a posture first needs it);
      // the second counts.
      for (const bool count : {false, true})
        for (double pitch = -25; pitch <= 55; pitch += 5)
          for (double roll = 0; roll <= 20; roll += 5) {
            evaluate_seated_posture(model, setup, pitch * kDeg, roll * kDeg, ws, sol);
            const long before = g_allocations.load();
            solve_evaluated_posture(model, setup, c, ws, sol, load);
            if (!count) continue;
            most = std::max(most, g_allocations.load() - before);
            ++(sol.feasible ? feasible : infeasible);
          }
      EXPECT_EQ(most, 0) << "heap allocations in one solve of case " << id << (load == HandLoad::Maximize ? " with" : " without")
                         << " the maximum-load LP";
    }
  // Both outcomes were counted: the dual Newton path, the active set and infeasibility proofs.
  EXPECT_GT(feasible, 0);
  EXPECT_GT(infeasible, 0);
#endif
}

}  // namespace
}  // namespace trunkfes
