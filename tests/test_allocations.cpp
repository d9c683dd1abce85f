// A posture evaluation and a case solve (with its maximum-load LP) allocate nothing once the
// workspace is sized (the buffers live in the workspaces), and an allocation that fails anywhere in
// a study unwinds cleanly: std::bad_alloc reaches the caller and nothing is freed twice. Counted,
// failed on purpose and checked by replacing malloc for this test binary (glibc's __libc_* entry
// points); left out of sanitizer builds, which replace malloc themselves.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/seated_statics.hpp>
#include <trunkfes/study/study.hpp>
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
// The allocation (by its count) that returns null, as the system does when memory runs out.
std::atomic<long> g_fail_at{-1};

// While tracking, the pointers freed and not handed out again: a second free of one is counted,
// not done. Open addressing over a fixed table (nothing here may allocate); 0 is an empty slot, 1 a
// deleted one.
constexpr int kSlotBits = 20;
constexpr std::size_t kSlots = std::size_t{1} << kSlotBits;
std::uintptr_t g_freed[kSlots];
std::atomic<bool> g_tracking{false}, g_table_full{false};
std::atomic<long> g_double_frees{0};
std::atomic_flag g_lock = ATOMIC_FLAG_INIT;

std::size_t slot_of(std::uintptr_t p) { return static_cast<std::size_t>(((p >> 4) * 0x9E3779B97F4A7C15ULL) >> (64 - kSlotBits)); }

// The slot holding p, or kSlots.
std::size_t find_freed(std::uintptr_t p) {
  for (std::size_t i = slot_of(p), n = 0; n < kSlots && g_freed[i] != 0; i = (i + 1) % kSlots, ++n)
    if (g_freed[i] == p) return i;
  return kSlots;
}

// Under the lock: a pointer handed out is live again.
void forget_freed(void* p) {
  if (p == nullptr || !g_tracking.load(std::memory_order_relaxed)) return;
  while (g_lock.test_and_set(std::memory_order_acquire)) {
  }
  const std::size_t i = find_freed(reinterpret_cast<std::uintptr_t>(p));
  if (i < kSlots) g_freed[i] = 1;
  g_lock.clear(std::memory_order_release);
}

// Under the lock: whether p may be freed now (false: it was freed already).
bool note_free(void* p) {
  if (p == nullptr || !g_tracking.load(std::memory_order_relaxed)) return true;
  while (g_lock.test_and_set(std::memory_order_acquire)) {
  }
  const auto u = reinterpret_cast<std::uintptr_t>(p);
  bool first = find_freed(u) == kSlots;
  if (!first) {
    g_double_frees.fetch_add(1);
  } else {
    std::size_t i = slot_of(u), n = 0;
    for (; n < kSlots && g_freed[i] > 1; i = (i + 1) % kSlots, ++n) {
    }
    if (n < kSlots)
      g_freed[i] = u;
    else
      g_table_full.store(true);
  }
  g_lock.clear(std::memory_order_release);
  return first;
}

// Whether the allocation asked for from `caller` is the one that fails. OpenMP's runtime ends the
// process on an allocation of its own that fails (gomp_fatal), so there is no unwinding to check
// there: the failure moves on to the next allocation.
bool fails_now(void* caller) {
  const long n = g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (n != g_fail_at.load(std::memory_order_relaxed)) return false;
  Dl_info info{};
  if (dladdr(caller, &info) != 0 && info.dli_fname != nullptr && std::strstr(info.dli_fname, "libgomp") != nullptr) {
    g_fail_at.store(n + 1, std::memory_order_relaxed);
    return false;
  }
  errno = ENOMEM;
  return true;
}
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  if (fails_now(__builtin_return_address(0))) return nullptr;
  void* p = __libc_malloc(size);
  forget_freed(p);
  return p;
}
void* calloc(std::size_t n, std::size_t size) {
  if (fails_now(__builtin_return_address(0))) return nullptr;
  void* p = __libc_calloc(n, size);
  forget_freed(p);
  return p;
}
void* realloc(void* p, std::size_t size) {
  if (fails_now(__builtin_return_address(0))) return nullptr;
  if (p != nullptr && size == 0) {
    free(p);
    return nullptr;
  }
  void* r = __libc_realloc(p, size);
  if (r != nullptr && r != p && p != nullptr) note_free(p);  // moved: the old block was freed
  forget_freed(r);
  return r;
}
// Aligned allocations (aligned operator new, OpenMP's teams) hand out blocks too.
static void* aligned_block(std::size_t alignment, std::size_t size, void* caller) {
  if (fails_now(caller)) return nullptr;
  void* p = __libc_memalign(alignment, size);
  forget_freed(p);
  return p;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  return aligned_block(alignment, size, __builtin_return_address(0));
}
void* memalign(std::size_t alignment, std::size_t size) { return aligned_block(alignment, size, __builtin_return_address(0)); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  void* p = aligned_block(alignment, size, __builtin_return_address(0));
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) {
  if (note_free(p)) __libc_free(p);
}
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

#if TRUNKFES_COUNT_ALLOCATIONS
// Runs `job` once to count its allocations, then again with each of up to `points` of them (spread
// evenly) failing: every run either completes or throws std::bad_alloc, and nothing is freed twice.
template <class Job>
void fail_each_allocation(const char* what, long points, const Job& job) {
  const long before = g_allocations.load();
  job();
  const long total = g_allocations.load() - before;
  ASSERT_GT(total, 0) << what;
  const long stride = std::max(1L, total / points);
  long failed = 0, completed = 0;
  g_double_frees.store(0);
  g_tracking.store(true);
  for (long k = 0; k < total; k += stride) {
    g_fail_at.store(g_allocations.load() + k);
    try {
      job();
      ++completed;
    } catch (const std::bad_alloc&) {
      ++failed;
    }
    g_fail_at.store(-1);
  }
  g_tracking.store(false);
  EXPECT_EQ(g_double_frees.load(), 0) << what << ": blocks freed twice after a failed allocation";
  EXPECT_FALSE(g_table_full.load()) << what << ": the freed-pointer table filled; the check is incomplete";
  // Most failures reach the caller; a few land where a failed allocation is recovered from.
  EXPECT_GT(failed, (failed + completed) / 2) << what << " (of " << total << " allocations, every " << stride << "th failed)";
}

// The built-in study on a coarse grid (24 postures) and a small search: the runs the failures are
// injected into.
BuiltIn small_study() {
  BuiltIn b;
  b.study.pitch = {-20, 50, 10};
  b.study.roll = {0, 20, 10};
  b.study.select.min_per_side = b.study.select.max_per_side = 2;
  return b;
}
#endif

// The grid held in memory, the grid streamed block by block (the path the command line takes),
// and a controller's table: the workspaces are resized from case to case.
TEST(Allocations, AFailedAllocationInAStudyUnwindsCleanly) {
#if !TRUNKFES_COUNT_ALLOCATIONS
  GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's, not replaced here";
#else
  const BuiltIn b = small_study();
  const StudyPlan plan = plan_study(b.model, b.study, {1, 8, 23});
  fail_each_allocation("run_study", 400, [&] { run_study(b.model, plan, 1); });
  fail_each_allocation("run_study_streamed", 400, [&] {
    run_study_streamed(
        b.model, plan, 1, [](long, std::vector<std::vector<PostureSolution> >&) {}, {}, 16);
  });
  const StudyPlan one = plan_study(b.model, b.study, {8});
  fail_each_allocation("export_controller", 400, [&] { export_controller(b.model, one, b.study.controller, 8, 1); });
#endif
}

// The analyses: a small search, a few Monte Carlo samples, the hand-force polytopes (qhull's
// own out-of-memory exit is told as std::bad_alloc too).
TEST(Allocations, AFailedAllocationInAnAnalysisUnwindsCleanly) {
#if !TRUNKFES_COUNT_ALLOCATIONS
  GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's, not replaced here";
#else
  const BuiltIn b = small_study();
  fail_each_allocation("run_select", 300, [&] { run_select(b.model, b.study, 1); });
  fail_each_allocation("run_robustness", 300, [&] { run_robustness(b.model, b.study, {8}, 1, 3); });
  fail_each_allocation("run_hand_force", 150, [&] { run_hand_force(b.model, b.study, {8}, 1); });
#endif
}

}  // namespace
}  // namespace trunkfes
