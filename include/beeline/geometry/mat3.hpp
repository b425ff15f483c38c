// The 3 x 3 algebra of the plane fits: a symmetric positive definite solve
// (equilibrated LDL^T with a pivot test that reports degeneracy), a general
// 3 x 3 solve for the minimal samples of RANSAC, and the eigenvectors of a
// symmetric 3 x 3 matrix (cyclic Jacobi) for the 3D fit.
//
// Why our own code and not fixed-size Eigen: the core must build without
// Eigen (CMakeLists.txt finds it QUIET; only remap table generation needs
// it, and firmware that flashes precomputed tables must not need it); these
// three routines are short, branch on nothing but the degeneracy tests we
// want to control and report (Eigen's LDLT reports only "not positive", not
// how close to singular), hold everything in plain arrays, so no allocation
// can happen whatever the configuration, and compile warning-free in float
// under -Wdouble-promotion -Wfloat-conversion, which Eigen's headers do not
// promise.
//
// T is float (targets) or double (desktop); no double appears in the float path.
#pragma once

#include <cmath>

namespace beeline::mat3 {

template <typename T>
constexpr T dot(const T a[3], const T b[3]) noexcept {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <typename T>
inline T norm(const T a[3]) noexcept {
  return std::sqrt(dot(a, a));
}

// Solves A x = b for a symmetric positive semi-definite A (only the upper
// triangle is read). A is first equilibrated, B = S A S with S = diag(1 /
// sqrt(a_ii)), so that B has a unit diagonal and the pivot test below is
// independent of the units of the three unknowns. The LDL^T pivots of B lie
// in (0, 1]; a pivot at or below `pivot_tol` means the points do not
// constrain all three directions (for the disparity-space fit: all points in
// one image column, whose rays span only a plane). Returns false then, and
// for a non-positive diagonal, leaving x unchanged.
template <typename T>
inline bool solve_spd(const T A[3][3], const T b[3], T x[3], T pivot_tol) noexcept {
  T s[3];
  for (int i = 0; i < 3; ++i) {
    if (!(A[i][i] > T(0))) return false;
    s[i] = T(1) / std::sqrt(A[i][i]);
  }
  const T b01 = A[0][1] * s[0] * s[1], b02 = A[0][2] * s[0] * s[2], b12 = A[1][2] * s[1] * s[2];
  const T d0 = T(1);
  const T l10 = b01, l20 = b02;
  const T d1 = T(1) - l10 * l10;
  if (!(d1 > pivot_tol)) return false;
  const T l21 = (b12 - l20 * l10) / d1;
  const T d2 = T(1) - l20 * l20 - l21 * l21 * d1;
  if (!(d2 > pivot_tol)) return false;
  // B y = S b, then x = S y.
  const T c0 = b[0] * s[0], c1 = b[1] * s[1], c2 = b[2] * s[2];
  const T y0 = c0, y1 = c1 - l10 * y0, y2 = c2 - l20 * y0 - l21 * y1;
  const T z2 = y2 / d2, z1 = y1 / d1, z0 = y0 / d0;
  const T w2 = z2, w1 = z1 - l21 * w2, w0 = z0 - l10 * w1 - l20 * w2;
  x[0] = w0 * s[0];
  x[1] = w1 * s[1];
  x[2] = w2 * s[2];
  return true;
}

// Solves M x = b (rows of M are m[0], m[1], m[2]) by Cramer's rule. Returns
// false when |det M| <= rel_tol * |m0| |m1| |m2|, i.e. when the three rows are
// nearly coplanar (the sine of the "volume angle" is below rel_tol).
template <typename T>
inline bool solve_general(const T m[3][3], const T b[3], T x[3], T rel_tol) noexcept {
  const T c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const T c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  const T c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const T det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  const T scale = norm(m[0]) * norm(m[1]) * norm(m[2]);
  if (!(std::fabs(det) > rel_tol * scale)) return false;
  const T inv = T(1) / det;
  // x = adj(M) b / det, adj(M) the transposed cofactor matrix.
  const T c10 = m[0][2] * m[2][1] - m[0][1] * m[2][2];
  const T c11 = m[0][0] * m[2][2] - m[0][2] * m[2][0];
  const T c12 = m[0][1] * m[2][0] - m[0][0] * m[2][1];
  const T c20 = m[0][1] * m[1][2] - m[0][2] * m[1][1];
  const T c21 = m[0][2] * m[1][0] - m[0][0] * m[1][2];
  const T c22 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  x[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) * inv;
  x[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) * inv;
  x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv;
  return true;
}

// Eigen-decomposition of a symmetric 3 x 3 matrix by cyclic Jacobi rotations:
// on return eval[i] is an eigenvalue and evec[.][i] (column i) its unit
// eigenvector. Jacobi converges quadratically; 3 x 3 matrices need 4 to 6
// sweeps in double, so the sweep bound (12) is never the limit in practice.
template <typename T>
inline void symmetric_eigen(const T A[3][3], T eval[3], T evec[3][3]) noexcept {
  T a[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      a[i][j] = A[i][j];
      evec[i][j] = i == j ? T(1) : T(0);
    }
  for (int sweep = 0; sweep < 12; ++sweep) {
    const T off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const T diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= diag * T(1e-30) || off == T(0)) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == T(0)) continue;
        // The rotation that zeroes a[p][q] (Golub and Van Loan, 8.5.2).
        const T theta = (a[q][q] - a[p][p]) / (T(2) * a[p][q]);
        const T t = (theta >= T(0) ? T(1) : T(-1)) / (std::fabs(theta) + std::sqrt(theta * theta + T(1)));
        const T c = T(1) / std::sqrt(t * t + T(1));
        const T s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, q)
          const T akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, q)
          const T apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // V <- V J
          const T vkp = evec[k][p], vkq = evec[k][q];
          evec[k][p] = c * vkp - s * vkq;
          evec[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i) eval[i] = a[i][i];
}

}  // namespace beeline::mat3
