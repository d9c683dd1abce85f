// Sizing the Eigen buffers a workspace reuses, so that running out of memory leaves them valid.
#pragma once
#include <Eigen/Core>

namespace trunkfes {

// Resizes a dynamic Eigen matrix to rows x cols (contents unspecified), releasing the old storage
// first when the size changes. Eigen 3.4's own resize frees the old storage and then allocates;
// when that allocation throws std::bad_alloc the object keeps the freed pointer, and its destructor
// frees it a second time while the exception unwinds. Returns the matrix, for .setZero() and the like.
template <class Derived>
Derived& resize_buffer(Eigen::PlainObjectBase<Derived>& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() * m.cols() != rows * cols) m.resize(0, 0);
  m.resize(rows, cols);
  return m.derived();
}

// The same for a dynamic vector of `size` entries.
template <class Derived>
Derived& resize_buffer(Eigen::PlainObjectBase<Derived>& v, Eigen::Index size) {
  if (v.size() != size) v.resize(0);
  v.resize(size);
  return v.derived();
}

}  // namespace trunkfes
