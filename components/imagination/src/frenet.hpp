#pragma once
// Frenet frame on a reference path and Werling's polynomials, without DDS.

#include <array>
#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::imagination {

// A reference path sampled by arc length (as /route/reference carries it).
struct Reference {
  std::vector<double> s, x, y, yaw, curvature;
  bool empty() const { return s.size() < 2; }
  double length() const { return s.empty() ? 0.0 : s.back(); }
};

struct RefPoint {
  double x = 0, y = 0, yaw = 0, kappa = 0, dkappa = 0;
};

struct FrenetState {
  double s = 0, s_d = 0, s_dd = 0;  // station and its time derivatives
  double d = 0, d_d = 0, d_dd = 0;  // lateral offset (left positive) and its time derivatives
};

struct CartesianState {
  double x = 0, y = 0, yaw = 0, speed = 0, accel = 0, kappa = 0;
};

class FrenetFrame {
 public:
  explicit FrenetFrame(Reference ref);
  const Reference& reference() const noexcept { return ref_; }
  RefPoint at(double s) const;               // interpolated; extrapolated straight beyond the ends
  double project(double x, double y) const;  // the station of the closest point
  // Exact conversions (the curvature and its derivative of the reference included).
  FrenetState to_frenet(const CartesianState& c) const;
  CartesianState to_cartesian(const FrenetState& f) const;
  // The same with the reference point at f.s already looked up (at(f.s)).
  static CartesianState to_cartesian(const FrenetState& f, const RefPoint& r);

 private:
  Reference ref_;
  std::vector<double> dkappa_;
};

// x(t) = sum a_i t^i from (x0, v0, a0) to (x1, v1, a1) at T.
class QuinticPolynomial {
 public:
  QuinticPolynomial(double x0, double v0, double a0, double x1, double v1, double a1, double T);
  double x(double t) const;
  double v(double t) const;
  double a(double t) const;
  double jerk(double t) const;
  double jerk_integral() const;  // integral of jerk^2 over [0, T], exact
  double T() const noexcept { return T_; }

 private:
  std::array<double, 6> c_{};
  double T_;
};

// Velocity keeping: x(t) from (x0, v0, a0) to (v1, a1) at T (position free).
class QuarticPolynomial {
 public:
  QuarticPolynomial(double x0, double v0, double a0, double v1, double a1, double T);
  double x(double t) const;
  double v(double t) const;
  double a(double t) const;
  double jerk(double t) const;
  double jerk_integral() const;
  double T() const noexcept { return T_; }

 private:
  std::array<double, 5> c_{};
  double T_;
};

}  // namespace iahrl::imagination
