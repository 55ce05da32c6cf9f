// The Frenet planner: polynomials, the Frenet frame on a curved path, and each behaviour in
// closed loop with the tracking controller and the ego's bicycle model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frenet.hpp"
#include "planner.hpp"
#include "tracking_controller.hpp"

namespace iahrl::imagination {
namespace {

Reference straight(double length = 400, double spacing = 0.5) {
  Reference r;
  for (double s = 0; s <= length; s += spacing) {
    r.s.push_back(s);
    r.x.push_back(s);
    r.y.push_back(0);
    r.yaw.push_back(0);
    r.curvature.push_back(0);
  }
  return r;
}

Reference arc(double radius, double length, double spacing = 0.5) {
  Reference r;
  for (double s = 0; s <= length; s += spacing) {
    r.s.push_back(s);
    r.x.push_back(radius * std::sin(s / radius));
    r.y.push_back(radius * (1 - std::cos(s / radius)));
    r.yaw.push_back(s / radius);
    r.curvature.push_back(1 / radius);
  }
  return r;
}

TEST(Polynomials, BoundaryConditions) {
  for (double T : {1.0, 2.5, 6.0}) {
    const QuinticPolynomial q(1.5, 2.0, -0.5, 30.0, 4.0, 0.3, T);
    EXPECT_NEAR(q.x(0), 1.5, 1e-9);
    EXPECT_NEAR(q.v(0), 2.0, 1e-9);
    EXPECT_NEAR(q.a(0), -0.5, 1e-9);
    EXPECT_NEAR(q.x(T), 30.0, 1e-9);
    EXPECT_NEAR(q.v(T), 4.0, 1e-9);
    EXPECT_NEAR(q.a(T), 0.3, 1e-9);
    const QuarticPolynomial p(1.5, 2.0, -0.5, 7.0, 0.0, T);
    EXPECT_NEAR(p.x(0), 1.5, 1e-9);
    EXPECT_NEAR(p.v(0), 2.0, 1e-9);
    EXPECT_NEAR(p.a(0), -0.5, 1e-9);
    EXPECT_NEAR(p.v(T), 7.0, 1e-9);
    EXPECT_NEAR(p.a(T), 0.0, 1e-9);
    // the jerk integral against a fine numerical quadrature
    double num = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) * T / n;
      num += q.jerk(t) * q.jerk(t) * T / n;
    }
    EXPECT_NEAR(q.jerk_integral(), num, 1e-6 * std::max(1.0, num));
  }
}

TEST(FrenetFrame, RoundTripOnACurvedPath) {
  const FrenetFrame f(arc(30, 60));
  for (double s : {5.0, 20.0, 41.3}) {
    for (double d : {-1.5, 0.0, 0.7, 2.0}) {
      FrenetState in;
      in.s = s;
      in.s_d = 6.0;
      in.s_dd = 0.4;
      in.d = d;
      in.d_d = 0.5;
      in.d_dd = -0.2;
      const CartesianState c = f.to_cartesian(in);
      // the point is where it should be on the circle of radius 30 - d around (0, 30)
      EXPECT_NEAR(std::hypot(c.x, c.y - 30), 30 - d, 1e-6);
      const FrenetState out = f.to_frenet(c);
      EXPECT_NEAR(out.s, in.s, 1e-6);
      EXPECT_NEAR(out.d, in.d, 1e-6);
      EXPECT_NEAR(out.s_d, in.s_d, 1e-6);
      EXPECT_NEAR(out.d_d, in.d_d, 1e-6);
      EXPECT_NEAR(out.s_dd, in.s_dd, 1e-6);
      EXPECT_NEAR(out.d_dd, in.d_dd, 1e-6);
    }
  }
}

// Closed loop: plan every step from the ego's state, track with the controller, move the ego with
// the bicycle model; obstacles move at constant velocity and are predicted exactly.
struct Mover {
  double x, y, yaw, v;
  Obstacle predict(int points, double dt) const {
    Obstacle o;
    o.dt_s = dt;
    for (int i = 0; i < points; ++i) {
      o.x.push_back(x + v * std::cos(yaw) * dt * i);
      o.y.push_back(y + v * std::sin(yaw) * dt * i);
      o.yaw.push_back(yaw);
    }
    return o;
  }
  void step(double dt) {
    x += v * std::cos(yaw) * dt;
    y += v * std::sin(yaw) * dt;
  }
};

struct Loop {
  PlannerConfig pc;
  control::ControllerConfig cc;
  FrenetFrame frame;
  explicit Loop(Reference r) : frame(std::move(r)) {}
  driving::EgoKinematics ego;
  std::vector<Mover> movers;
  double min_gap = 1e9;
  Behaviour last;
  void run(Action action, int steps, double target_speed = 8.0, double s_stop = -1,
           double target_d = 0) {
    BehaviourPlanner planner(pc);
    control::TrackingController ctl(cc);
    driving::BicycleModel model(cc.vehicle);
    for (int k = 0; k < steps; ++k) {
      PlanInput in;
      in.frame = &frame;
      in.ego = {ego.x,     ego.y,     ego.yaw,
                ego.speed, ego.accel, std::tan(ego.steer) / cc.vehicle.wheelbase_m};
      for (const Mover& m : movers) in.obstacles.push_back(m.predict(6, 0.5));
      in.target_speed_mps = target_speed;
      in.s_stop = s_stop;
      in.target_d_m = target_d;
      const Behaviour previous = last;
      in.previous = k > 0 ? &previous : nullptr;
      last = planner.plan(action, in);
      control::Trajectory t{last.x, last.y, last.speed, last.accel, last.dt_s};
      ego = model.step(ego, ctl.update(ego, t, 0.1).command, 0.1);
      for (Mover& m : movers) {
        m.step(0.1);
        const double off = cc.vehicle.length_m / 2 - cc.vehicle.rear_overhang_m;
        const driving::Box e{ego.x + off * std::cos(ego.yaw), ego.y + off * std::sin(ego.yaw),
                             ego.yaw, 4.5, 1.8};
        min_gap = std::min(min_gap, driving::box_gap(e, {m.x, m.y, m.yaw, 4.5, 1.8}));
      }
    }
  }
};

TEST(Behaviours, YieldStopsBeforeTheStopLine) {
  Loop l(straight());
  l.ego.speed = 8;
  l.run(Action::kYield, 150, 8.0, 40.0);
  const double front = l.ego.x + l.cc.vehicle.length_m - l.cc.vehicle.rear_overhang_m;
  EXPECT_LT(l.ego.speed, 0.05) << "standing";
  EXPECT_LT(l.ego.x, 40.0) << "the rear axle halts before s_stop";
  EXPECT_GT(l.ego.x, 40.0 - l.pc.stop_margin_m - l.pc.stop_samples * l.pc.stop_step_m - 0.5)
      << "and near it";
  EXPECT_LT(front, 40.0 + 4.0) << "the front bumper just past it at most";
  EXPECT_TRUE(l.last.feasible);
  // from further away the stop behaviour has its full grid of candidates
  BehaviourPlanner planner(l.pc);
  PlanInput in;
  FrenetFrame frame(straight());
  in.frame = &frame;
  in.ego = {0, 0, 0, 8, 0, 0};
  in.s_stop = 40;
  EXPECT_GE(planner.plan(Action::kYield, in).candidates_total, 500u);
}

TEST(Behaviours, GoFollowsALeadAtD0PlusTauV) {
  Loop l(straight());
  l.ego.speed = 6;
  l.movers.push_back({40, 0, 0, 5.0});  // a slower lead 40 m ahead (centre)
  l.run(Action::kGo, 400, 10.0);
  const double ego_front = l.ego.x + l.cc.vehicle.length_m - l.cc.vehicle.rear_overhang_m;
  const double lead_rear = l.movers[0].x - 2.25;
  const double desired = l.pc.d0_m + l.pc.tau_s * 5.0;
  // The following target is the lead's station minus D0 + tau v (both measured on the reference,
  // the ego's rear axle against the lead's centre).
  EXPECT_NEAR(l.movers[0].x - l.ego.x, desired, 1.5) << "gap kept in closed loop";
  EXPECT_NEAR(l.ego.speed, 5.0, 0.2);
  EXPECT_GT(lead_rear - ego_front, 0.5);
  EXPECT_GT(l.min_gap, 0.5) << "never close";
}

TEST(Behaviours, ACrossingVehicleIsAvoided) {
  Loop l(straight());
  l.ego.speed = 8;
  // crossing the reference at x = 50 from the right, timed to meet a constant-speed ego
  // the ego reaches x = 50 in ~6 s at 8 m/s; the crosser (6 m/s) starts 36 m to the side
  l.movers.push_back({50, -36.0, driving::kPi / 2, 6.0});
  l.run(Action::kGo, 120, 8.0);
  EXPECT_GT(l.min_gap, 0.3) << "no contact with the crossing vehicle";
  EXPECT_GT(l.ego.x, 60.0) << "and the ego went on";
}

TEST(Behaviours, LaneChangeEndsOnTheTargetLaneCentre) {
  Loop l(straight());
  l.ego.speed = 7;
  l.run(Action::kChangeLane, 120, 7.0, -1, 3.2);
  EXPECT_NEAR(l.ego.y, 3.2, 0.1);
  EXPECT_NEAR(l.ego.yaw, 0.0, 0.02);
  EXPECT_TRUE(l.last.feasible);
}

TEST(Behaviours, ABlockedTargetLaneHoldsTheCurrentLane) {
  // A platoon beside the ego on the target lane (every 7 m at the ego's speed): no way in.
  Loop l(straight());
  l.ego.speed = 7;
  for (int i = -4; i <= 4; ++i) l.movers.push_back({7.0 * i, 3.2, 0, 7.0});
  l.run(Action::kChangeLane, 50, 7.0, -1, 3.2);
  EXPECT_FALSE(l.last.feasible) << "flagged: the change is not possible now";
  EXPECT_EQ(l.last.action, Action::kChangeLane);
  EXPECT_NEAR(l.ego.y, 0.0, 0.1) << "the ego stays in its lane";
  EXPECT_GT(l.ego.speed, 6.0) << "at speed, not braking in front of the traffic behind";
  EXPECT_GT(l.min_gap, 0.5);
  EXPECT_GT(l.last.candidates_checked, l.last.candidates_total / 2)
      << "both the change and the hold were evaluated";
}

TEST(Behaviours, KeepingTheLaneAfterCrossingOverFinishesTheChange) {
  Loop l(straight());
  l.ego.speed = 7;
  l.ego.y = 2.0;  // past the middle between the lanes (0 and 3.2)
  l.run(Action::kKeepFast, 150, 7.0, -1, 3.2);
  // Within one lateral grid step: replanning from the stitched state, an end offset of d_step
  // costs less (k_p d_step^2) than the jerk of closing it in a short plan, so lane keeping settles
  // there; what matters here is which lane.
  const double tol = l.pc.d_step_m + 0.05;
  EXPECT_NEAR(l.ego.y, 3.2, tol) << "the lane the ego is in is the target lane";
  Loop back(straight());
  back.ego.speed = 7;
  back.ego.y = 1.2;  // not yet past the middle: keeping the lane returns to it
  back.run(Action::kKeepFast, 150, 7.0, -1, 3.2);
  EXPECT_NEAR(back.ego.y, 0.0, tol);
}

TEST(Behaviours, NoValidCandidateIsAFlaggedEmergencyStop) {
  FrenetFrame frame(straight());
  BehaviourPlanner planner(PlannerConfig{});
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 10, 0, 0};
  in.obstacles.push_back(
      Mover{9, 0, 0, 0}.predict(6, 0.5));  // standing 9 m ahead: cannot stop in time
  const Behaviour b = planner.plan(Action::kGo, in);
  EXPECT_FALSE(b.feasible);
  EXPECT_EQ(b.candidates_checked, b.candidates_total) << "all were visited";
  PlannerConfig full;
  full.fast_rejection = false;
  const Behaviour r = BehaviourPlanner(full).plan(Action::kGo, in);
  EXPECT_EQ(r.x, b.x);
  EXPECT_LE(b.samples_tested, r.samples_tested)
      << "here every candidate already fails at the first sample the scan tests";
  ASSERT_EQ(b.x.size(), 61u) << "never empty";
  EXPECT_NEAR(b.speed.back(), 0.0, 1e-9);
  EXPECT_NEAR(b.accel.front(), -PlannerConfig{}.max_decel_mps2, 1e-9);
  ASSERT_EQ(b.zeta_x.size(), 6u);
}

// The first sample at which a behaviour's footprint, grown by the margin, comes within reach of a
// vehicle moving at constant velocity (box gap below the margin: the planner's inflated overlap
// test is at least as strict along the sides); the sample count when it never does.
std::size_t first_contact(const Behaviour& b, const Mover& m, double margin) {
  const PlannerConfig c;
  const double off = c.vehicle.length_m / 2 - c.vehicle.rear_overhang_m;
  for (std::size_t k = 0; k < b.x.size(); ++k) {
    const double t = b.dt_s * static_cast<double>(k);
    const driving::Box e{b.x[k] + off * std::cos(b.yaw[k]), b.y[k] + off * std::sin(b.yaw[k]),
                         b.yaw[k], c.vehicle.length_m, c.vehicle.width_m};
    const driving::Box o{m.x + m.v * std::cos(m.yaw) * t, m.y + m.v * std::sin(m.yaw) * t, m.yaw,
                         4.5, 1.8};
    if (driving::box_gap(e, o) < margin) return k;
  }
  return b.x.size();
}

// With nothing valid, the longest-safe fallback drives the trajectory whose first violation
// comes latest: braking in place in front of a faster vehicle from behind is rear-ended sooner
// than going on at speed, so it goes on; both are flagged infeasible, and the full scan chooses
// the same.
TEST(Behaviours, TheLongestSafeFallbackOutlastsTheStop) {
  FrenetFrame frame(straight());
  PlanInput in;
  in.frame = &frame;
  in.ego = {30, 0, 0, 8, 0, 0};
  in.target_speed_mps = 8.33;
  const Mover behind{16, 0, 0, 14};  // 14 m/s, 14 m behind the rear axle: it reaches any plan
  in.obstacles = {behind.predict(6, 0.5)};
  PlannerConfig stop, longest, longest_full;
  longest.fallback = PlannerConfig::Fallback::kLongestSafe;
  longest_full = longest;
  longest_full.fast_rejection = false;
  const Behaviour s = BehaviourPlanner(stop).plan(Action::kGo, in);
  const Behaviour l = BehaviourPlanner(longest).plan(Action::kGo, in);
  const Behaviour r = BehaviourPlanner(longest_full).plan(Action::kGo, in);
  ASSERT_FALSE(s.feasible);
  ASSERT_FALSE(l.feasible) << "a fallback stays flagged";
  EXPECT_TRUE(std::isinf(l.cost));
  EXPECT_NEAR(s.accel.front(), -stop.max_decel_mps2, 1e-9) << "the stop brakes in full";
  const std::size_t stop_hit = first_contact(s, behind, stop.collision_margin_m);
  const std::size_t longest_hit = first_contact(l, behind, stop.collision_margin_m);
  EXPECT_LT(stop_hit, s.x.size()) << "the stop is rear-ended";
  EXPECT_GT(longest_hit, stop_hit + 5) << "going on holds the vehicle behind off longer";
  EXPECT_GT(l.speed.back(), 1.0) << "it does not stop";
  ASSERT_EQ(l.zeta_x.size(), 6u);
  ASSERT_EQ(l.frenet.size(), l.x.size());
  for (std::size_t k = 0; k < l.x.size(); ++k) {  // the stitching state is the trajectory's
    const CartesianState c = frame.to_cartesian(l.frenet[k]);
    EXPECT_NEAR(c.x, l.x[k], 1e-9) << k;
    EXPECT_NEAR(c.y, l.y[k], 1e-9) << k;
  }
  EXPECT_EQ(l.x, r.x) << "fast rejection chooses the same fallback";
  EXPECT_EQ(l.speed, r.speed);
  EXPECT_EQ(l.curvature, r.curvature);
  PlannerConfig::Fallback f{};
  EXPECT_TRUE(fallback_of("longest_safe", f));
  EXPECT_EQ(f, PlannerConfig::Fallback::kLongestSafe);
  EXPECT_TRUE(fallback_of("stop", f));
  EXPECT_EQ(f, PlannerConfig::Fallback::kStop);
  EXPECT_FALSE(fallback_of("brake", f));
}

// Where nothing lasts longer than full braking (a standing vehicle too close to stop for), the
// longest-safe fallback is the emergency stop; and a stop that touches nothing is kept over any
// candidate.
TEST(Behaviours, TheLongestSafeFallbackKeepsAStopNothingOutlasts) {
  FrenetFrame frame(straight());
  PlannerConfig stop, longest;
  longest.fallback = PlannerConfig::Fallback::kLongestSafe;
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 10, 0, 0};
  in.obstacles.push_back(Mover{9, 0, 0, 0}.predict(6, 0.5));
  const Behaviour s = BehaviourPlanner(stop).plan(Action::kGo, in);
  const Behaviour l = BehaviourPlanner(longest).plan(Action::kGo, in);
  ASSERT_FALSE(l.feasible);
  EXPECT_EQ(l.x, s.x) << "the stop brakes hardest: nothing comes later";
  EXPECT_EQ(l.speed, s.speed);
  // go blocked by a vehicle entering the lane 20 m ahead (1 m/s across it, no lead yet: its
  // centre 4 m aside), which the stop (5.3 m) never reaches
  in.ego = {0, 0, 0, 8, 0, 0};
  in.obstacles = {Mover{20, -4, driving::kPi / 2, 1}.predict(6, 0.5)};
  const Behaviour s2 = BehaviourPlanner(stop).plan(Action::kGo, in);
  const Behaviour l2 = BehaviourPlanner(longest).plan(Action::kGo, in);
  ASSERT_FALSE(s2.feasible) << "every go candidate meets the crossing vehicle";
  EXPECT_EQ(l2.x, s2.x) << "a safe stop is the fallback";
}

// Fast rejection (witness samples, per-sample lazy tables, precomputed obstacle corners) is an
// optimisation only: on random scenes, straight and curved, with stop lines and stitching from
// the previous cycle, every behaviour equals the reference scan's bit for bit (under either
// fallback), and in the blocked
// ones the checks test far fewer samples.
class FastRejection : public ::testing::TestWithParam<PlannerConfig::Fallback> {};

TEST_P(FastRejection, ChoosesWhatTheFullScanChooses) {
  PlannerConfig fast_cfg;
  fast_cfg.fallback = GetParam();
  PlannerConfig ref_cfg = fast_cfg;
  ref_cfg.fast_rejection = false;
  const BehaviourPlanner fast(fast_cfg), reference(ref_cfg);
  const FrenetFrame line(straight()), bend(arc(40, 200));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int infeasible = 0, compared = 0;
  uint64_t fast_tests = 0, ref_tests = 0;
  int not_stopped = 0;  // infeasible behaviours whose fallback is not the emergency stop
  const BehaviourPlanner stop_only{PlannerConfig{}};
  for (int scene = 0; scene < 300; ++scene) {
    const FrenetFrame& frame = scene % 3 == 2 ? bend : line;
    PlanInput in;
    in.frame = &frame;
    const CartesianState start = frame.to_cartesian(FrenetState{20, 0, 0, 0, 0, 0});
    in.ego = {start.x, start.y, start.yaw, 9 * u(rng), 0, 0};
    in.target_speed_mps = 8.33;
    in.s_stop = u(rng) < 0.5 ? 45 : -1;
    in.target_d_m = 3.2;
    for (int v = 0; v < 6; ++v) {
      const double x = in.ego.x + 70 * u(rng) - 30, y = in.ego.y + 16 * u(rng) - 8;
      if (std::hypot(x - in.ego.x, y - in.ego.y) < 6.5) continue;
      in.obstacles.push_back(Mover{x, y, 2 * driving::kPi * u(rng), 10 * u(rng)}.predict(6, 0.5));
    }
    for (uint32_t n : {2u, 3u}) {
      // as the component plans: keep fast first, offered to the lane change's hold (fast only)
      std::vector<Behaviour> fast_out(n);
      for (uint32_t a : n == 3 ? std::vector<uint32_t>{1, 0, 2} : std::vector<uint32_t>{0, 1}) {
        PlanInput cycle = in;
        const Behaviour first = reference.plan(action_of(a, n), cycle);
        cycle.previous = &first;  // the next cycle stitches onto this one
        const Behaviour r = reference.plan(action_of(a, n), cycle);
        cycle.keep_fast = n == 3 && a == 0 ? &fast_out[1] : nullptr;
        const Behaviour f = fast.plan(action_of(a, n), cycle);
        fast_out[a] = f;
        ++compared;
        infeasible += r.feasible ? 0 : 1;
        ASSERT_EQ(f.feasible, r.feasible) << "scene " << scene << " action " << a << "/" << n;
        ASSERT_EQ(f.cost, r.cost) << "scene " << scene;
        ASSERT_EQ(f.x, r.x) << "scene " << scene;
        ASSERT_EQ(f.y, r.y);
        ASSERT_EQ(f.yaw, r.yaw);
        ASSERT_EQ(f.speed, r.speed);
        ASSERT_EQ(f.accel, r.accel);
        ASSERT_EQ(f.curvature, r.curvature);
        ASSERT_EQ(f.zeta_x, r.zeta_x);
        ASSERT_EQ(f.zeta_speed, r.zeta_speed);
        ASSERT_EQ(f.stitched, r.stitched);
        ASSERT_EQ(f.candidates_checked, r.candidates_checked) << "both visit in cost order";
        if (!r.feasible) {
          fast_tests += f.samples_tested;
          ref_tests += r.samples_tested;
          if (GetParam() == PlannerConfig::Fallback::kLongestSafe &&
              stop_only.plan(action_of(a, n), cycle).x != f.x)
            ++not_stopped;
        }
      }
    }
  }
  EXPECT_GT(infeasible, compared / 10) << "the scenes include blocked behaviours";
  EXPECT_LT(infeasible, compared * 9 / 10) << "and free ones";
  EXPECT_LT(2 * fast_tests, ref_tests) << "blocked behaviours: witnesses cut the samples tested";
  if (GetParam() == PlannerConfig::Fallback::kLongestSafe) {
    EXPECT_GT(not_stopped, 10) << "the scenes include fallbacks that are not the stop";
  }
}

INSTANTIATE_TEST_SUITE_P(Fallbacks, FastRejection,
                         ::testing::Values(PlannerConfig::Fallback::kStop,
                                           PlannerConfig::Fallback::kLongestSafe),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// A blocked lane change holds the lane with the keep-fast plan; offered this cycle's keep-fast
// plan from the same start, it reuses it instead of planning it again, with the same result.
TEST(Behaviours, ABlockedChangeReusesThisCyclesKeepFastPlan) {
  FrenetFrame frame(straight());
  BehaviourPlanner planner(PlannerConfig{});
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 7, 0, 0};
  in.target_speed_mps = 7;
  in.target_d_m = 3.2;
  for (int i = -4; i <= 4; ++i) in.obstacles.push_back(Mover{7.0 * i, 3.2, 0, 7.0}.predict(6, 0.5));
  const Behaviour keep = planner.plan(Action::kKeepFast, in);
  const Behaviour alone = planner.plan(Action::kChangeLane, in);
  in.keep_fast = &keep;
  const Behaviour reused = planner.plan(Action::kChangeLane, in);
  ASSERT_FALSE(alone.feasible) << "the target lane is blocked";
  EXPECT_EQ(reused.x, alone.x);
  EXPECT_EQ(reused.speed, alone.speed);
  EXPECT_EQ(reused.zeta_y, alone.zeta_y);
  EXPECT_EQ(reused.feasible, alone.feasible);
  EXPECT_EQ(reused.action, Action::kChangeLane);
  EXPECT_EQ(reused.candidates_checked, alone.candidates_checked);
  EXPECT_LT(reused.samples_tested, alone.samples_tested) << "the hold was not planned again";
  // from another start (stitched onto a plan the ego is on) the hold is planned afresh
  Behaviour moved = keep;
  moved.start.s += 1.0;
  in.keep_fast = &moved;
  EXPECT_EQ(planner.plan(Action::kChangeLane, in).samples_tested, alone.samples_tested);
}

// obstacle_points: the checks read only the first points of a prediction, exactly as if the
// prediction had only those (the high level's imagination horizon can grow without moving the
// low level's view).
TEST(Behaviours, ObstaclePointsLimitWhatTheChecksRead) {
  FrenetFrame frame(straight());
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 8, 0, 0};
  in.target_speed_mps = 8;
  // standing well off the road for 2.5 s (6 points), then on the ego's path 30 m ahead
  Obstacle o = Mover{30, 40, 0, 0}.predict(6, 0.5);
  for (int i = 0; i < 7; ++i) {
    o.x.push_back(30);
    o.y.push_back(0);
    o.yaw.push_back(0);
  }
  Obstacle first6 = o;
  first6.x.resize(6);
  first6.y.resize(6);
  first6.yaw.resize(6);

  PlannerConfig all, six;
  six.obstacle_points = 6;
  in.obstacles = {o};
  const Behaviour b_all = BehaviourPlanner(all).plan(Action::kGo, in);
  const Behaviour b_six = BehaviourPlanner(six).plan(Action::kGo, in);
  in.obstacles = {first6};
  const Behaviour b_first6 = BehaviourPlanner(all).plan(Action::kGo, in);

  EXPECT_EQ(b_six.x, b_first6.x) << "the limit is the truncated prediction";
  EXPECT_EQ(b_six.speed, b_first6.speed);
  EXPECT_EQ(b_six.cost, b_first6.cost);
  EXPECT_NE(b_all.speed, b_six.speed) << "the later points matter when read: a vehicle on the path";
  EXPECT_LT(b_all.speed.back(), b_six.speed.back());

  PlannerConfig bad;
  bad.obstacle_points = -1;
  EXPECT_NE(bad.validate().find("obstacle_points"), std::string::npos);
}

TEST(Behaviours, AGrowingMarginKeepsFartherFromWhatIsFartherAhead) {
  FrenetFrame frame(straight());
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 8, 0, 0};
  in.target_speed_mps = 8;
  // a vehicle standing beside the path 40 m ahead, a 1.1-m gap from a centred ego: the fixed
  // 0.6-m margin lets the ego pass it on the centre line, 0.2 m/s more does not (1.5 m by then)
  in.obstacles = {Mover{40, 2.9, 0, 0}.predict(6, 0.5)};
  PlannerConfig fixed, growing;
  growing.collision_margin_growth_mps = 0.2;
  const Behaviour a = BehaviourPlanner(fixed).plan(Action::kGo, in);
  const Behaviour b = BehaviourPlanner(growing).plan(Action::kGo, in);
  ASSERT_TRUE(a.feasible && b.feasible);
  const double off = fixed.vehicle.length_m / 2 - fixed.vehicle.rear_overhang_m;
  auto gap = [&](const Behaviour& p, std::size_t k) {
    const driving::Box e{p.x[k] + off * std::cos(p.yaw[k]), p.y[k] + off * std::sin(p.yaw[k]),
                         p.yaw[k], fixed.vehicle.length_m, fixed.vehicle.width_m};
    return driving::box_gap(e, {40, 2.9, 0, 4.5, 1.8});
  };
  double closest_a = 1e9;
  for (std::size_t k = 0; k < a.x.size(); ++k) closest_a = std::min(closest_a, gap(a, k));
  EXPECT_LT(closest_a, 1.2) << "the fixed margin passes close";
  for (std::size_t k = 0; k < b.x.size(); ++k)
    EXPECT_GT(gap(b, k), 0.6 + 0.2 * 0.1 * static_cast<double>(k) - 1e-6)
        << "the grown margin holds at sample " << k;
  PlannerConfig bad;
  bad.collision_margin_growth_mps = -0.1;
  EXPECT_NE(bad.validate().find("collision_margin_growth_mps"), std::string::npos);
}

TEST(Behaviours, LazyEvaluationChecksFewCandidatesOnAFreeRoad) {
  FrenetFrame frame(straight());
  BehaviourPlanner planner(PlannerConfig{});
  PlanInput in;
  in.frame = &frame;
  in.ego = {0, 0, 0, 8, 0, 0};
  in.target_speed_mps = 8;
  const Behaviour b = planner.plan(Action::kGo, in);
  EXPECT_TRUE(b.feasible);
  EXPECT_GE(b.candidates_total, 500u);
  EXPECT_LE(b.candidates_checked, 3u);
  EXPECT_NEAR(b.speed.back(), 8.0, 0.05);
}

}  // namespace
}  // namespace iahrl::imagination

// The component in the harness: a straight reference, a task with two actions, one predicted
// vehicle ahead; one Behaviors sample per step with both behaviours filled.
#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/task_info.hpp"

namespace iahrl::imagination {
namespace {

using namespace std::chrono_literals;
namespace msg = iahrl_msgs::msg;

class FrenetImaginationComponent : public testing::ComponentHarness {};

TEST_F(FrenetImaginationComponent, OneBehaviourPerActionEveryStep) {
  auto& out = inbox<msg::Behaviors>("/imagination/behaviors");
  auto ref_pub = publisher<msg::ReferencePath>("/route/reference", graph::Qos::latched());
  auto task_pub = publisher<msg::TaskInfo>("/sim/task", graph::Qos::latched());
  auto ego_pub = publisher<msg::EgoState>("/sim/ego");
  auto pred_pub = publisher<msg::PredictedObjects>("/perception/predictions");
  load("imagination::FrenetImagination", "imagination");
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(pred_pub));
  ASSERT_TRUE(wait_matched(ref_pub));
  msg::ReferencePath ref;
  ref.status(msg::ReferencePath_Constants::STATUS_OK);
  ref.point_count(400);
  ref.spacing_m(0.5);
  for (int i = 0; i < 400; ++i) {
    ref.s_m()[i] = 0.5 * i;
    ref.x_m()[i] = 0.5 * i;
  }
  ref_pub.publish(ref);
  msg::TaskInfo task;
  task.action_count(2);
  task.target_speed_mps(8.33);
  task.target_lane(-1);
  task_pub.publish(task);
  std::this_thread::sleep_for(200ms);
  msg::PredictedObjects p;
  p.count(2);
  auto& o = p.objects()[0];
  o.valid(1);
  o.point_count(6);
  o.dt_s(0.5);
  o.length_m(4.5);
  o.width_m(1.8);
  for (int i = 0; i < 6; ++i) o.x_m()[i] = 40 + 2.0 * i;  // a slower vehicle ahead
  pred_pub.publish(p);
  msg::EgoState e;
  e.speed_mps(6);
  e.wheelbase_m(2.7);
  ego_pub.publish(e);
  ASSERT_TRUE(out.wait(1));
  const msg::Behaviors b = out.samples()[0];
  EXPECT_EQ(b.count(), 2u);
  for (uint32_t i = 0; i < 2; ++i) {
    EXPECT_EQ(b.items()[i].action(), i);
    EXPECT_EQ(b.items()[i].feasible(), 1u);
    EXPECT_EQ(b.items()[i].point_count(), 61u) << "6 s at 0.1 s";
    EXPECT_EQ(b.items()[i].imagined_count(), 6u);
    EXPECT_GT(b.items()[i].candidates_checked(), 0u);
  }
  EXPECT_GT(b.items()[0].speed_mps()[60], 1.39) << "go: above 5 km/h";
  EXPECT_LT(b.items()[1].speed_mps()[60], 1.39 + 1e-9) << "yield: below";
  EXPECT_LT(b.items()[0].x_m()[60] + 3.7, 40 + 2.0 * 12 - 2.25)
      << "go follows behind the vehicle ahead";
}

TEST_F(FrenetImaginationComponent, RefusesAFallbackItDoesNotKnow) {
  EXPECT_THROW(load("imagination::FrenetImagination", "imagination", "{fallback: swerve}"),
               std::exception);
}

TEST_F(FrenetImaginationComponent, TakesTheLongestSafeFallback) {
  EXPECT_NO_THROW(
      load("imagination::FrenetImagination", "imagination", "{fallback: longest_safe}"));
}

}  // namespace
}  // namespace iahrl::imagination
