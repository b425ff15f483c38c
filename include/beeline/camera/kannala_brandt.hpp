// The generic radially symmetric camera model of Kannala and Brandt (2006),
// as in geometry.md:
//   d(theta) = k1 theta + k2 theta^3 + k3 theta^5 + k4 theta^7 + k5 theta^9
//   u = m_u d(theta) cos phi + u0,   v = m_v d(theta) sin phi + v0
// theta is the ray's angle from the optical axis z, taken with atan2 so that
// rays beyond 90 degrees (fisheye lenses over 180 degrees) project.
// Pixel convention: Kalibr / OpenCV, the centre of the top-left pixel is (0, 0).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

namespace beeline {

template <typename T>
struct KannalaBrandt {
  static_assert(std::is_floating_point<T>::value, "KannalaBrandt<T>: T must be float or double");

  T fu = 1;  // m_u, pixels per unit of d
  T fv = 1;  // m_v
  T u0 = 0;
  T v0 = 0;
  T k[5] = {1, 0, 0, 0, 0};  // k1..k5 of d(theta)

  // Equidistant unit model d = theta, valid up to pi.
  KannalaBrandt() noexcept { update_range(); }

  KannalaBrandt(T m_u, T m_v, T c_u, T c_v, const T (&coeffs)[5]) noexcept : fu(m_u), fv(m_v), u0(c_u), v0(c_v) {
    for (int i = 0; i < 5; ++i) k[i] = coeffs[i];
    update_range();
  }

  // OpenCV's fisheye model, and Kalibr's "equidistant" (the same form):
  // theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
  // x = fx theta_d cos phi + cx. That is k = {1, k1, k2, k3, k4}, m = f.
  static KannalaBrandt from_opencv_fisheye(T fx, T fy, T cx, T cy, T k1, T k2, T k3, T k4) noexcept {
    const T c[5] = {T(1), k1, k2, k3, k4};
    return KannalaBrandt(fx, fy, cx, cy, c);
  }

  // d(theta), Horner in theta^2.
  T distort(T theta) const noexcept {
    const T t2 = theta * theta;
    return theta * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * (k[3] + t2 * k[4]))));
  }

  // d'(theta).
  T distort_derivative(T theta) const noexcept {
    const T t2 = theta * theta;
    return k[0] + t2 * (T(3) * k[1] + t2 * (T(5) * k[2] + t2 * (T(7) * k[3] + t2 * (T(9) * k[4]))));
  }

  // The model's valid range: d is strictly increasing on [0, theta_max()], so
  // it can be inverted there. At most pi; 0 for a model with k1 <= 0 (invalid).
  T theta_max() const noexcept { return theta_max_; }

  // Recomputes theta_max(). The constructors call it; call it again after
  // changing k directly (kept as a member so project() does not search per call).
  void update_range() noexcept { theta_max_ = static_cast<T>(first_nonpositive_slope()); }

  // Ray (x, y, z) in the camera frame to pixel (u, v). False for a zero or
  // non-finite ray, the backward axis (phi undefined), or theta beyond theta_max().
  bool project(T x, T y, T z, T& u, T& v) const noexcept {
    const T r = std::sqrt(x * x + y * y);
    if (!(r > T(0))) {
      // On the axis: only the forward direction is defined.
      if (!(r == T(0)) || !(z > T(0))) return false;
      u = u0;
      v = v0;
      return true;
    }
    const T theta = std::atan2(r, z);
    if (!(theta <= theta_max_)) return false;
    const T d = distort(theta);
    u = fu * d * (x / r) + u0;
    v = fv * d * (y / r) + v0;
    return std::isfinite(u) && std::isfinite(v);
  }

  // Pixel (u, v) to the unit ray (x, y, z). Safeguarded Newton on d(theta) = rd
  // within [0, theta_max()]: false if the pixel lies beyond d(theta_max()) or
  // the iteration does not settle within its bound.
  bool unproject(T u, T v, T& x, T& y, T& z) const noexcept {
    if (!(fu != T(0)) || !(fv != T(0))) return false;
    const T mx = (u - u0) / fu;
    const T my = (v - v0) / fv;
    const T rd = std::sqrt(mx * mx + my * my);
    if (!std::isfinite(rd) || !(theta_max_ > T(0))) return false;
    if (rd == T(0)) {
      x = T(0);
      y = T(0);
      z = T(1);
      return true;
    }
    T lo = T(0);
    T hi = theta_max_;
    if (!(distort(hi) >= rd)) return false;
    const T tol = T(8) * std::numeric_limits<T>::epsilon();
    T theta = rd / k[0];  // the linear term's inverse: close for small theta
    if (!(theta > lo && theta < hi)) theta = T(0.5) * (lo + hi);
    bool converged = false;
    for (int it = 0; it < max_newton_iterations; ++it) {
      const T f = distort(theta) - rd;
      if (f == T(0)) {
        converged = true;
        break;
      }
      if (f < T(0)) {
        lo = theta;
      } else {
        hi = theta;
      }
      T next = theta - f / distort_derivative(theta);
      // A step leaving the bracket (possible where d bends) falls back to bisection.
      if (!(next > lo && next < hi)) next = T(0.5) * (lo + hi);
      const T step = next - theta;
      theta = next;
      if (std::fabs(step) <= tol * (T(1) + theta) || hi - lo <= tol * (T(1) + theta)) {
        converged = true;
        break;
      }
    }
    if (!converged) return false;
    const T s = std::sin(theta) / rd;
    x = s * mx;
    y = s * my;
    z = std::cos(theta);
    return true;
  }

 private:
  // Enough for bisection alone to reach double precision on [0, pi].
  static constexpr int max_newton_iterations = 64;

  // The first theta in (0, pi] where d' stops being positive, or pi. A scan
  // finds the first sign change, bisection refines it; done in double also
  // for float models, once per model.
  double first_nonpositive_slope() const noexcept {
    constexpr double pi = 3.14159265358979323846;
    const double c[5] = {static_cast<double>(k[0]), static_cast<double>(k[1]), static_cast<double>(k[2]),
                         static_cast<double>(k[3]), static_cast<double>(k[4])};
    for (double ci : c) {
      if (!std::isfinite(ci)) return 0.0;
    }
    const auto slope = [&c](double t) {
      const double t2 = t * t;
      return c[0] + t2 * (3.0 * c[1] + t2 * (5.0 * c[2] + t2 * (7.0 * c[3] + t2 * (9.0 * c[4]))));
    };
    if (!(slope(0.0) > 0.0)) return 0.0;
    constexpr int steps = 2048;
    double prev = 0.0;
    for (int i = 1; i <= steps; ++i) {
      const double t = pi * static_cast<double>(i) / steps;
      if (!(slope(t) > 0.0)) {
        double lo = prev;
        double hi = t;
        for (int j = 0; j < 60; ++j) {
          const double mid = 0.5 * (lo + hi);
          if (slope(mid) > 0.0) {
            lo = mid;
          } else {
            hi = mid;
          }
        }
        return lo;
      }
      prev = t;
    }
    return pi;
  }

  T theta_max_ = 0;
};

}  // namespace beeline
