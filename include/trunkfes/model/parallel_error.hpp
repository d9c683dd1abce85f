// Errors raised in OpenMP loops (the study and controller stages).
#pragma once
#include <exception>
#include <limits>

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

}  // namespace trunkfes
