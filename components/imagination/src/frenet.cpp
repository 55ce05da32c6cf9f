#include "frenet.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace iahrl::imagination {

FrenetFrame::FrenetFrame(Reference ref) : ref_(std::move(ref)) {
  if (ref_.empty())
    throw std::invalid_argument("a Frenet frame needs a reference of two points or more");
  const std::size_t n = ref_.s.size();
  dkappa_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? i : i + 1;
    const double ds = ref_.s[b] - ref_.s[a];
    dkappa_[i] = ds > 0 ? (ref_.curvature[b] - ref_.curvature[a]) / ds : 0.0;
  }
}

RefPoint FrenetFrame::at(double s) const {
  const std::size_t n = ref_.s.size();
  RefPoint p;
  if (s <= ref_.s.front() || s >= ref_.s.back()) {  // straight extension along the end heading
    const std::size_t i = s <= ref_.s.front() ? 0 : n - 1;
    const double ds = s - ref_.s[i];
    p.yaw = ref_.yaw[i];
    p.x = ref_.x[i] + ds * std::cos(p.yaw);
    p.y = ref_.y[i] + ds * std::sin(p.yaw);
    return p;
  }
  const std::size_t hi =
      static_cast<std::size_t>(std::upper_bound(ref_.s.begin(), ref_.s.end(), s) - ref_.s.begin());
  const std::size_t lo = hi - 1;
  const double u = (s - ref_.s[lo]) / (ref_.s[hi] - ref_.s[lo]);
  // Within a segment, integrate the interpolated curvature (a clothoid piece) for position and
  // heading.
  const double ds = s - ref_.s[lo];
  const double k0 = ref_.curvature[lo], k1 = ref_.curvature[hi];
  const double seg = ref_.s[hi] - ref_.s[lo];
  const double dk = (k1 - k0) / seg;
  p.kappa = k0 + dk * ds;
  p.dkappa = dkappa_[lo] + u * (dkappa_[hi] - dkappa_[lo]);
  // Simpson's rule on cos/sin of the heading along the piece
  auto heading = [&](double q) { return ref_.yaw[lo] + k0 * q + 0.5 * dk * q * q; };
  const double h0 = heading(0), hm = heading(ds / 2), h1 = heading(ds);
  p.x = ref_.x[lo] + ds / 6 * (std::cos(h0) + 4 * std::cos(hm) + std::cos(h1));
  p.y = ref_.y[lo] + ds / 6 * (std::sin(h0) + 4 * std::sin(hm) + std::sin(h1));
  p.yaw = driving::wrap_angle(h1);
  return p;
}

double FrenetFrame::project(double x, double y) const {
  // closest sample, then Newton steps on the station
  const std::size_t n = ref_.s.size();
  std::size_t best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double d = (ref_.x[i] - x) * (ref_.x[i] - x) + (ref_.y[i] - y) * (ref_.y[i] - y);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  double s = ref_.s[best];
  for (int it = 0; it < 6; ++it) {
    const RefPoint r = at(s);
    const double tx = std::cos(r.yaw), ty = std::sin(r.yaw);
    const double along = (x - r.x) * tx + (y - r.y) * ty;
    if (std::abs(along) < 1e-10) break;
    const double lat = -(x - r.x) * ty + (y - r.y) * tx;
    s += along / std::max(1e-3, 1 - r.kappa * lat);
  }
  return s;
}

FrenetState FrenetFrame::to_frenet(const CartesianState& c) const {
  FrenetState f;
  f.s = project(c.x, c.y);
  const RefPoint r = at(f.s);
  const double dx = c.x - r.x, dy = c.y - r.y;
  f.d = std::copysign(std::hypot(dx, dy), -dx * std::sin(r.yaw) + dy * std::cos(r.yaw));
  const double dtheta = driving::wrap_angle(c.yaw - r.yaw);
  const double one = 1 - r.kappa * f.d;
  const double tan_dt = std::tan(dtheta), cos_dt = std::cos(dtheta);
  const double d_prime = one * tan_dt;  // dd/ds
  const double kd = r.dkappa * f.d + r.kappa * d_prime;
  const double d_pp = -kd * tan_dt + one / (cos_dt * cos_dt) * (c.kappa * one / cos_dt - r.kappa);
  f.s_d = c.speed * cos_dt / one;
  const double delta_prime = one / cos_dt * c.kappa - r.kappa;
  f.s_dd = (c.accel * cos_dt - f.s_d * f.s_d * (d_prime * delta_prime - kd)) / one;
  f.d_d = d_prime * f.s_d;
  f.d_dd = d_pp * f.s_d * f.s_d + d_prime * f.s_dd;
  return f;
}

CartesianState FrenetFrame::to_cartesian(const FrenetState& f) const {
  return to_cartesian(f, at(f.s));
}

CartesianState FrenetFrame::to_cartesian(const FrenetState& f, const RefPoint& r) {
  CartesianState c;
  c.x = r.x - std::sin(r.yaw) * f.d;
  c.y = r.y + std::cos(r.yaw) * f.d;
  const double one = 1 - r.kappa * f.d;
  const double s_d = f.s_d;
  const double d_prime = std::abs(s_d) > 1e-6 ? f.d_d / s_d : 0.0;
  const double d_pp = std::abs(s_d) > 1e-6 ? (f.d_dd - d_prime * f.s_dd) / (s_d * s_d) : 0.0;
  const double dtheta = std::atan2(d_prime, one);
  c.yaw = driving::wrap_angle(r.yaw + dtheta);
  const double cos_dt = std::cos(dtheta), tan_dt = std::tan(dtheta);
  const double kd = r.dkappa * f.d + r.kappa * d_prime;
  c.kappa = ((d_pp + kd * tan_dt) * cos_dt * cos_dt / one + r.kappa) * cos_dt / one;
  c.speed = std::sqrt(std::pow(one * s_d, 2) + std::pow(s_d * d_prime, 2));
  const double delta_prime = one / cos_dt * c.kappa - r.kappa;
  c.accel = f.s_dd * one / cos_dt + s_d * s_d / cos_dt * (d_prime * delta_prime - kd);
  return c;
}

QuinticPolynomial::QuinticPolynomial(double x0, double v0, double a0, double x1, double v1,
                                     double a1, double T)
    : T_(T) {
  c_[0] = x0;
  c_[1] = v0;
  c_[2] = a0 / 2;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const double h0 = x1 - (c_[0] + c_[1] * T + c_[2] * T2);
  const double h1 = v1 - (c_[1] + 2 * c_[2] * T);
  const double h2 = a1 - 2 * c_[2];
  // [T3 T4 T5; 3T2 4T3 5T4; 6T 12T2 20T3] [c3 c4 c5] = [h0 h1 h2], solved in closed form
  c_[3] = (10 * h0 - 4 * h1 * T + 0.5 * h2 * T2) / T3;
  c_[4] = (-15 * h0 + 7 * h1 * T - h2 * T2) / T4;
  c_[5] = (6 * h0 - 3 * h1 * T + 0.5 * h2 * T2) / T5;
}
double QuinticPolynomial::x(double t) const {
  return c_[0] + t * (c_[1] + t * (c_[2] + t * (c_[3] + t * (c_[4] + t * c_[5]))));
}
double QuinticPolynomial::v(double t) const {
  return c_[1] + t * (2 * c_[2] + t * (3 * c_[3] + t * (4 * c_[4] + t * 5 * c_[5])));
}
double QuinticPolynomial::a(double t) const {
  return 2 * c_[2] + t * (6 * c_[3] + t * (12 * c_[4] + t * 20 * c_[5]));
}
double QuinticPolynomial::jerk(double t) const {
  return 6 * c_[3] + t * (24 * c_[4] + t * 60 * c_[5]);
}
double QuinticPolynomial::jerk_integral() const {
  // j(t) = A + B t + C t^2: integral of j^2 = A^2 T + A B T^2 + (B^2 + 2 A C) T^3 / 3 + B C T^4 / 2
  // + C^2 T^5 / 5
  const double A = 6 * c_[3], B = 24 * c_[4], C = 60 * c_[5], T = T_;
  return A * A * T + A * B * T * T + (B * B + 2 * A * C) * T * T * T / 3 +
         B * C * std::pow(T, 4) / 2 + C * C * std::pow(T, 5) / 5;
}

QuarticPolynomial::QuarticPolynomial(double x0, double v0, double a0, double v1, double a1,
                                     double T)
    : T_(T) {
  c_[0] = x0;
  c_[1] = v0;
  c_[2] = a0 / 2;
  const double T2 = T * T, T3 = T2 * T;
  const double h1 = v1 - (c_[1] + 2 * c_[2] * T);
  const double h2 = a1 - 2 * c_[2];
  // [3T2 4T3; 6T 12T2] [c3 c4] = [h1 h2]
  c_[3] = (3 * h1 - h2 * T) / (3 * T2);
  c_[4] = (h2 * T - 2 * h1) / (4 * T3);
}
double QuarticPolynomial::x(double t) const {
  return c_[0] + t * (c_[1] + t * (c_[2] + t * (c_[3] + t * c_[4])));
}
double QuarticPolynomial::v(double t) const {
  return c_[1] + t * (2 * c_[2] + t * (3 * c_[3] + t * 4 * c_[4]));
}
double QuarticPolynomial::a(double t) const { return 2 * c_[2] + t * (6 * c_[3] + t * 12 * c_[4]); }
double QuarticPolynomial::jerk(double t) const { return 6 * c_[3] + t * 24 * c_[4]; }
double QuarticPolynomial::jerk_integral() const {
  const double A = 6 * c_[3], B = 24 * c_[4], T = T_;
  return A * A * T + A * B * T * T + B * B * T * T * T / 3;
}

}  // namespace iahrl::imagination
