#pragma once
// Tolerance-aware assertions shared by the tests.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace axisbench::testing {

// Max-abs difference of two Eigen objects is at most `tol`.
template <typename A, typename B>
::testing::AssertionResult EigenNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                     double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape mismatch";
  }
  const double diff = (a - b).cwiseAbs().maxCoeff();
  if (diff <= tol) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "max |a-b| = " << diff << " > " << tol << "\na =\n" << a << "\nb =\n" << b;
  return ::testing::AssertionFailure() << s.str();
}

}  // namespace axisbench::testing
