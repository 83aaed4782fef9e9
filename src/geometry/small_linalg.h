// Cholesky solve for the small symmetric positive definite systems of the
// pose solver and the tension QP, on cv::Matx storage, without allocation.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>

namespace haptic::spidar {

// Solves M·x = b for the leading n x n block of an N x N SPD matrix, where
// only the indices idx[0..n) take part (a principal submatrix). On return
// x[idx[k]] holds the solution; other entries of x are untouched. False when
// the block is not positive definite.
template <int N>
bool cholesky_solve_subset(const cv::Matx<double, N, N> &m, const cv::Vec<double, N> &b,
                           const int *idx, int n, cv::Vec<double, N> *x) noexcept {
  double l[N][N];
  double y[N];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = m(idx[i], idx[j]);
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      if (i == j) {
        if (!(s > 0.0)) return false;
        l[i][i] = std::sqrt(s);
      } else {
        l[i][j] = s / l[j][j];
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    double s = b[idx[i]];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s / l[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * (*x)[idx[k]];
    (*x)[idx[i]] = s / l[i][i];
  }
  return true;
}

// Full N x N solve.
template <int N>
bool cholesky_solve(const cv::Matx<double, N, N> &m, const cv::Vec<double, N> &b,
                    cv::Vec<double, N> *x) noexcept {
  int idx[N];
  for (int i = 0; i < N; ++i) idx[i] = i;
  return cholesky_solve_subset<N>(m, b, idx, N, x);
}

}  // namespace haptic::spidar
