// Errors raised in OpenMP loops (the study and controller stages), and the per-thread state those
// loops use.
#pragma once
#include <exception>
#include <limits>
#include <vector>

namespace trunkfes {

// The error of the lowest index raised inside a parallel loop, rethrown as it was (its type
// kept) after it: an exception must not leave an OpenMP region, and which error is told must not
// depend on the thread count (every index runs). Call record() inside the catch block.
class ParallelError {
 public:
  void record(long index) {
#pragma omp critical(trunkfes_parallel_error)
    if (index < index_) {
      index_ = index;
      error_ = std::current_exception();
    }
  }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  long index_ = std::numeric_limits<long>::max();
  std::exception_ptr error_;
};

// One T(args...) per thread of a team of `team` threads, built before the parallel region: an
// exception (std::bad_alloc when memory runs out) may not leave an OpenMP region, and a
// constructor inside one would throw there. The region's thread omp_get_thread_num() takes
// element [omp_get_thread_num()]; a team is never larger than asked for.
template <class T, class... Args>
std::vector<T> per_thread(int team, const Args&... args) {
  std::vector<T> v;
  v.reserve(static_cast<std::size_t>(team > 0 ? team : 1));
  for (int t = 0; t < team || t == 0; ++t) v.emplace_back(args...);
  return v;
}

}  // namespace trunkfes
