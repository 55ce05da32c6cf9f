#include "iahrl/driving/core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace iahrl::driving {

const char* to_string(EndReason r) {
  switch (r) {
    case EndReason::kNone:
      return "none";
    case EndReason::kSuccess:
      return "success";
    case EndReason::kCollision:
      return "collision";
    case EndReason::kTimeout:
      return "timeout";
    case EndReason::kOffRoute:
      return "off_route";
    case EndReason::kAborted:
      return "aborted";
  }
  return "unknown";
}

EndReason end_reason_of(unsigned reason) {
  if (reason > static_cast<unsigned>(EndReason::kAborted))
    throw std::invalid_argument("end reason " + std::to_string(reason) + " is not one of 0..5");
  return static_cast<EndReason>(reason);
}

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}
double nav_deg_to_yaw(double deg) { return wrap_angle((90.0 - deg) * kPi / 180.0); }
double yaw_to_nav_deg(double yaw) {
  double d = 90.0 - yaw * 180.0 / kPi;
  d = std::fmod(d, 360.0);
  return d < 0 ? d + 360.0 : d;
}

std::string VehicleLimits::validate() const {
  std::ostringstream o;
  auto pos = [&](const char* n, double v) {
    if (!(v > 0) || !std::isfinite(v)) o << n << " must be > 0 (got " << v << "); ";
  };
  pos("wheelbase_m", wheelbase_m);
  pos("length_m", length_m);
  pos("width_m", width_m);
  pos("max_steer_rad", max_steer_rad);
  pos("max_steer_rate_radps", max_steer_rate_radps);
  pos("max_accel_mps2", max_accel_mps2);
  pos("max_brake_mps2", max_brake_mps2);
  pos("max_speed_mps", max_speed_mps);
  if (!(rear_overhang_m >= 0) || rear_overhang_m + wheelbase_m > length_m)
    o << "rear_overhang_m + wheelbase_m must fit in length_m; ";
  if (max_steer_rad >= kPi / 2) o << "max_steer_rad must be below pi/2; ";
  return o.str();
}

EgoKinematics BicycleModel::step(const EgoKinematics& s, const Actuation& u, double dt) const {
  auto clamp01 = [](double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; };
  const double target_steer =
      std::isfinite(u.steering_rad)
          ? std::clamp(u.steering_rad, -lim_.max_steer_rad, lim_.max_steer_rad)
          : s.steer;
  const double max_delta = lim_.max_steer_rate_radps * dt;
  EgoKinematics n = s;
  n.steer = s.steer + std::clamp(target_steer - s.steer, -max_delta, max_delta);
  const double a =
      clamp01(u.throttle) * lim_.max_accel_mps2 - clamp01(u.brake) * lim_.max_brake_mps2;
  const double v1 = std::clamp(s.speed + a * dt, 0.0, lim_.max_speed_mps);
  n.accel = (v1 - s.speed) / dt;
  n.speed = v1;
  // Midpoint integration over the step (speed and steering averaged).
  const double v_mid = 0.5 * (s.speed + v1);
  const double steer_mid = 0.5 * (s.steer + n.steer);
  n.yaw_rate = v_mid * std::tan(steer_mid) / lim_.wheelbase_m;
  const double yaw_mid = s.yaw + 0.5 * n.yaw_rate * dt;
  n.x = s.x + v_mid * std::cos(yaw_mid) * dt;
  n.y = s.y + v_mid * std::sin(yaw_mid) * dt;
  n.yaw = wrap_angle(s.yaw + n.yaw_rate * dt);
  return n;
}

void Box::corners(double ox[4], double oy[4]) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double hl = length / 2, hw = width / 2;
  const double lx[4] = {hl, -hl, -hl, hl}, ly[4] = {hw, hw, -hw, -hw};
  for (int i = 0; i < 4; ++i) {
    ox[i] = cx + c * lx[i] - s * ly[i];
    oy[i] = cy + s * lx[i] + c * ly[i];
  }
}

namespace {

// Projections of a box's corners on an axis.
void extent(const double x[4], const double y[4], double ax, double ay, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (int i = 0; i < 4; ++i) {
    const double p = x[i] * ax + y[i] * ay;
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
}

double point_segment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

}  // namespace

BoxCorners corners_of(const Box& b, double c, double s) {
  BoxCorners out;
  const double hl = b.length / 2, hw = b.width / 2;
  const double lx[4] = {hl, -hl, -hl, hl}, ly[4] = {hw, hw, -hw, -hw};
  for (int i = 0; i < 4; ++i) {
    out.x[i] = b.cx + c * lx[i] - s * ly[i];
    out.y[i] = b.cy + s * lx[i] + c * ly[i];
  }
  out.c = c;
  out.s = s;
  return out;
}

BoxCorners corners_of(const Box& b) { return corners_of(b, std::cos(b.yaw), std::sin(b.yaw)); }

bool boxes_overlap(const BoxCorners& a, const BoxCorners& b) {
  for (const BoxCorners* box : {&a, &b}) {
    for (const auto& [u, v] : {std::pair{box->c, box->s}, std::pair{-box->s, box->c}}) {
      double lo1, hi1, lo2, hi2;
      extent(a.x, a.y, u, v, lo1, hi1);
      extent(b.x, b.y, u, v, lo2, hi2);
      if (hi1 < lo2 || hi2 < lo1) return false;
    }
  }
  return true;
}

bool boxes_overlap(const Box& a, const Box& b) {
  return boxes_overlap(corners_of(a), corners_of(b));
}

double box_gap(const Box& a, const Box& b) {
  if (boxes_overlap(a, b)) return 0.0;
  double ax[4], ay[4], bx[4], by[4];
  a.corners(ax, ay);
  b.corners(bx, by);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    for (int k = 0; k < 4; ++k) {
      best = std::min(best, point_segment(ax[k], ay[k], bx[i], by[i], bx[j], by[j]));
      best = std::min(best, point_segment(bx[k], by[k], ax[i], ay[i], ax[j], ay[j]));
    }
  }
  return best;
}

Polyline Polyline::from_points(const std::vector<double>& x, const std::vector<double>& y) {
  Polyline p;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!p.x.empty() && std::hypot(x[i] - p.x.back(), y[i] - p.y.back()) < 1e-9) continue;
    const double ds = p.x.empty() ? 0.0 : std::hypot(x[i] - p.x.back(), y[i] - p.y.back());
    p.s.push_back(p.s.empty() ? 0.0 : p.s.back() + ds);
    p.x.push_back(x[i]);
    p.y.push_back(y[i]);
  }
  return p;
}

Projection project(const Polyline& line, double px, double py) {
  Projection best;
  best.distance = std::numeric_limits<double>::infinity();
  const std::size_t n = line.x.size();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dx = line.x[i + 1] - line.x[i], dy = line.y[i + 1] - line.y[i];
    const double len = line.s[i + 1] - line.s[i];
    const double t_raw = ((px - line.x[i]) * dx + (py - line.y[i]) * dy) / (len * len);
    const bool first = i == 0, last = i + 2 == n;
    const double t = std::clamp(t_raw, first ? -1e18 : 0.0, last ? 1e18 : 1.0);
    const double lat = (dx * (py - line.y[i]) - dy * (px - line.x[i])) / len;
    const double tc = std::clamp(t, 0.0, 1.0);
    const double d = std::hypot(px - (line.x[i] + tc * dx), py - (line.y[i] + tc * dy));
    if (d < best.distance) {
      best.distance = d;
      best.s = line.s[i] + t * len;
      best.lateral = lat;
      best.heading = std::atan2(dy, dx);
    }
  }
  return best;
}

void point_at(const Polyline& line, double s, double& x, double& y, double& heading) {
  const std::size_t n = line.x.size();
  if (n < 2) {
    x = n ? line.x[0] : 0.0;
    y = n ? line.y[0] : 0.0;
    heading = 0;
    return;
  }
  std::size_t i =
      static_cast<std::size_t>(std::upper_bound(line.s.begin(), line.s.end(), s) - line.s.begin());
  i = std::clamp<std::size_t>(i, 1, n - 1) - 1;
  const double len = line.s[i + 1] - line.s[i];
  const double t = (s - line.s[i]) / len;  // extrapolates beyond the ends
  x = line.x[i] + t * (line.x[i + 1] - line.x[i]);
  y = line.y[i] + t * (line.y[i + 1] - line.y[i]);
  heading = std::atan2(line.y[i + 1] - line.y[i], line.x[i + 1] - line.x[i]);
}

}  // namespace iahrl::driving
