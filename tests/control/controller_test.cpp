// Trajectory tracking in closed loop with the ego's bicycle model: a straight line and a circle,
// plus the component in the harness (lockstep: one command per step, matching stamps).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "cyclone_peer.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl/testing/isolation.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "tracking_controller.hpp"

namespace iahrl::control {
namespace {

using namespace std::chrono_literals;

// A trajectory along a path given as a function of arc length, at constant speed v.
template <class Path>
Trajectory along(Path path, double s0, double v, int n = 80, double dt = 0.1) {
  Trajectory t;
  t.dt = dt;
  for (int i = 0; i < n; ++i) {
    double x, y;
    path(s0 + v * dt * i, x, y);
    t.x.push_back(x);
    t.y.push_back(y);
    t.speed.push_back(v);
    t.accel.push_back(0);
  }
  return t;
}

struct Result {
  double max_lateral = 0, max_speed_error = 0;
};

template <class Path>
Result track(Path path, double v, driving::EgoKinematics ego, int steps, int settle) {
  ControllerConfig cfg;
  TrackingController ctl(cfg);
  driving::BicycleModel model(cfg.vehicle);
  Result r;
  for (int k = 0; k < steps; ++k) {
    // re-plan from the closest point each step, as the imagination does
    double best_s = 0, best_d = 1e18;
    for (double s = 0; s < 400; s += 0.05) {
      double x, y;
      path(s, x, y);
      const double d = std::hypot(x - ego.x, y - ego.y);
      if (d < best_d) {
        best_d = d;
        best_s = s;
      }
    }
    const Tracking t = ctl.update(ego, along(path, best_s, v), 0.1);
    ego = model.step(ego, t.command, 0.1);
    if (k >= settle) {
      r.max_lateral = std::max(r.max_lateral, best_d);
      r.max_speed_error = std::max(r.max_speed_error, std::abs(ego.speed - v));
    }
  }
  return r;
}

TEST(TrackingController, Straight) {
  auto line = [](double s, double& x, double& y) {
    x = s;
    y = 0;
  };
  driving::EgoKinematics ego;
  ego.y = 1.0;  // starts 1 m to the side, at rest
  const Result r = track(line, 8.0, ego, 300, 100);
  EXPECT_LT(r.max_lateral, 0.05);
  EXPECT_LT(r.max_speed_error, 0.1);
}

TEST(TrackingController, Circle) {
  const double radius = 20;
  auto circle = [&](double s, double& x, double& y) {
    x = radius * std::sin(s / radius);
    y = radius - radius * std::cos(s / radius);
  };
  driving::EgoKinematics ego;
  ego.speed = 6;
  const Result r = track(circle, 6.0, ego, 200, 50);
  EXPECT_LT(r.max_lateral, 0.3) << "pure pursuit cuts the corner by a little";
  EXPECT_LT(r.max_speed_error, 0.1);
}

TEST(TrackingController, StopsAndHolds) {
  ControllerConfig cfg;
  TrackingController ctl(cfg);
  driving::BicycleModel model(cfg.vehicle);
  driving::EgoKinematics ego;
  ego.speed = 8;
  Trajectory stop;
  for (int i = 0; i < 80; ++i) {
    stop.x.push_back(10);
    stop.y.push_back(0);
    stop.speed.push_back(0);
    stop.accel.push_back(0);
  }
  for (int k = 0; k < 60; ++k) ego = model.step(ego, ctl.update(ego, stop, 0.1).command, 0.1);
  EXPECT_EQ(ego.speed, 0.0);
  const Tracking t = ctl.update(ego, stop, 0.1);
  EXPECT_GE(t.command.brake, cfg.hold_brake);
  EXPECT_EQ(t.command.throttle, 0.0);
}

TEST(TrackingController, BadGainsAreNamed) {
  ControllerConfig c;
  c.speed.kp = -1;
  EXPECT_NE(c.validate().find("gains"), std::string::npos);
  c = {};
  c.lookahead_min_m = 0;
  EXPECT_NE(c.validate().find("lookahead_min_m"), std::string::npos);
}

// The live parameters (speed gains, lookahead) go through reconfigure(): a bad value changes
// nothing, a good one is used from the next update on, and the PID state is kept.
TEST(TrackingController, ReconfigureValidatesAndKeepsTheState) {
  ControllerConfig cfg;
  TrackingController ctl(cfg);
  ControllerConfig bad = cfg;
  bad.speed.kp = -1;
  EXPECT_NE(ctl.reconfigure(bad).find("gains"), std::string::npos);
  EXPECT_EQ(ctl.config().speed.kp, cfg.speed.kp);
  driving::EgoKinematics ego;
  ego.speed = 2;
  Trajectory fast;
  for (int i = 0; i < 80; ++i) {
    fast.x.push_back(i);
    fast.y.push_back(0);
    fast.speed.push_back(8);
    fast.accel.push_back(0);
  }
  TrackingController twin(cfg);
  const double before = twin.update(ego, fast, 0.1).command.throttle;
  ControllerConfig soft = cfg;
  soft.speed.kp = cfg.speed.kp / 4;
  EXPECT_EQ(ctl.reconfigure(soft), "");
  EXPECT_EQ(ctl.config().speed.kp, soft.speed.kp);
  EXPECT_LT(ctl.update(ego, fast, 0.1).command.throttle, before)
      << "a smaller speed gain asks for less throttle on the same error";
}

class PidControllerComponent : public testing::ComponentHarness {};

// A decision for `step` whose behaviour runs straight along +x at 8 m/s.
iahrl_msgs::msg::Decision straight_at_8(uint64_t step) {
  iahrl_msgs::msg::Decision d;
  d.stamp().step(step);
  auto& b = d.behavior();
  b.point_count(50);
  b.dt_s(0.1);
  for (int i = 0; i < 50; ++i) {
    b.x_m()[i] = i * 0.8;
    b.speed_mps()[i] = 8.0;
  }
  return d;
}

TEST_F(PidControllerComponent, AnswersEachStepOnceWhenEgoAndDecisionMatch) {
  load("control::PidController", "controller",
       "{speed: {kp: 1.0, ki: 0.1, kd: 0.0}, lookahead_min_m: 3.0, lookahead_time_s: 0.6}");
  auto& commands = inbox<iahrl_msgs::msg::ControlCommand>("/control/command");
  auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
  auto dec_pub = publisher<iahrl_msgs::msg::Decision>("/decision/behavior");
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(dec_pub));
  auto send_ego = [&](uint64_t step) {
    iahrl_msgs::msg::EgoState e;
    e.stamp().step(step);
    e.speed_mps(2.0);
    e.y_m(0.5);
    ego_pub.publish(e);
  };
  auto send_decision = [&](uint64_t step) { dec_pub.publish(straight_at_8(step)); };
  send_ego(0);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(commands.size(), 0u) << "no behaviour for step 0 yet";
  send_decision(0);
  ASSERT_TRUE(commands.wait(1));
  send_decision(0);  // a repeat does not produce a second command
  send_decision(1);
  send_ego(1);
  ASSERT_TRUE(commands.wait(2));
  std::this_thread::sleep_for(200ms);
  const auto c = commands.samples();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].stamp().step(), 0u);
  EXPECT_EQ(c[1].stamp().step(), 1u);
  EXPECT_GT(c[0].throttle(), 0.0) << "2 m/s below the reference";
  EXPECT_EQ(c[0].brake(), 0.0);
  EXPECT_LT(c[0].steering_rad(), 0.0) << "0.5 m left of the path: steer right";
}

TEST_F(PidControllerComponent, RejectsAnOversizedBehaviour) {
  load("control::PidController", "controller",
       "{speed: {kp: 1.0, ki: 0.1, kd: 0.0}, lookahead_min_m: 3.0, lookahead_time_s: 0.6}");
  auto& commands = inbox<iahrl_msgs::msg::ControlCommand>("/control/command");
  auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
  auto dec_pub = publisher<iahrl_msgs::msg::Decision>("/decision/behavior");
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(dec_pub));
  iahrl_msgs::msg::Decision d;
  d.behavior().point_count(500);
  dec_pub.publish(d);
  iahrl_msgs::msg::EgoState e;
  ego_pub.publish(e);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(commands.size(), 0u);
}

// An episode's start offered again (sim::SumoBridge after an unanswered start: the same episode,
// a new step, its /sim/task published again first) starts the speed loop afresh: the same inputs
// give the same command as at the first offer, not one with a step of integrated error in it.
TEST_F(PidControllerComponent, AStartOfferedAgainStartsTheSpeedLoopAfresh) {
  load("control::PidController", "controller",
       "{speed: {kp: 0.5, ki: 2.0, kd: 0.0}, lookahead_min_m: 3.0, lookahead_time_s: 0.6}");
  auto& commands = inbox<iahrl_msgs::msg::ControlCommand>("/control/command");
  auto task_pub = publisher<iahrl_msgs::msg::TaskInfo>("/sim/task", graph::Qos::latched());
  auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
  auto dec_pub = publisher<iahrl_msgs::msg::Decision>("/decision/behavior");
  ASSERT_TRUE(wait_matched(task_pub));
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(dec_pub));
  auto step = [&](uint64_t k, bool start) {
    if (start) {
      iahrl_msgs::msg::TaskInfo t;
      t.stamp().step(k);
      t.target_lane(-1);
      task_pub.publish(t);
      std::this_thread::sleep_for(200ms);  // the bridge publishes the task before the step
    }
    iahrl_msgs::msg::EgoState e;
    e.stamp().step(k);
    e.speed_mps(7.8);  // 0.2 m/s below the reference: inside the integral's zone
    ego_pub.publish(e);
    dec_pub.publish(straight_at_8(k));
  };
  step(10, true);
  ASSERT_TRUE(commands.wait(1));
  step(11, false);  // a step into the episode: the integral has grown
  ASSERT_TRUE(commands.wait(2));
  step(12, true);  // the start offered again
  ASSERT_TRUE(commands.wait(3));
  const auto c = commands.samples();
  ASSERT_EQ(c.size(), 3u);
  EXPECT_GT(c[1].throttle(), c[0].throttle()) << "the integral acts within an episode";
  EXPECT_EQ(c[2].throttle(), c[0].throttle()) << "a start offered again resets it";
  EXPECT_EQ(c[2].brake(), c[0].brake());
  EXPECT_EQ(c[2].steering_rad(), c[0].steering_rad());
}

// A malformed peer (Cyclone DDS, another vendor) publishes on /sim/ego beside the simulator:
// NaN and infinite states, negative dimensions, a stamp far ahead and stale ones. The controller
// drops each, keeps running, and answers every step exactly as it does without the peer.
TEST_F(PidControllerComponent, AMalformedPeerNeitherStopsNorChangesTheCommands) {
  const auto run = [&](bool with_peer) {
    start({});
    load("control::PidController", "controller",
         "{speed: {kp: 1.0, ki: 0.1, kd: 0.0}, lookahead_min_m: 3.0, lookahead_time_s: 0.6}");
    auto& commands = inbox<iahrl_msgs::msg::ControlCommand>("/control/command");
    auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
    auto dec_pub = publisher<iahrl_msgs::msg::Decision>("/decision/behavior");
    EXPECT_TRUE(wait_matched(ego_pub));
    EXPECT_TRUE(wait_matched(dec_pub));
    std::optional<testing::CyclonePeer> peer;
    int32_t w = -1;
    if (with_peer) {
      peer.emplace(testing::test_domain());
      EXPECT_EQ(peer->c_size("iahrl_msgs/msg/EgoState"), sizeof(iahrl_msgs::msg::EgoState));
      w = peer->create_writer("iahrl_msgs/msg/EgoState", "iahrl_msgs::msg::dds_::EgoState_",
                              "rt/sim/ego");
      const auto deadline = std::chrono::steady_clock::now() + 20s;
      while (peer->matched_readers(w) == 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(10ms);
      EXPECT_GT(peer->matched_readers(w), 0u) << "the controller never matched the peer";
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (uint64_t step = 0; step < 6; ++step) {
      iahrl_msgs::msg::EgoState e;
      e.stamp().step(step);
      e.speed_mps(2.0 + 0.3 * static_cast<double>(step));
      e.y_m(0.5 - 0.05 * static_cast<double>(step));
      if (peer) {
        for (int kind = 0; kind < 4; ++kind) {
          iahrl_msgs::msg::EgoState bad = e;
          if (kind == 0) bad.speed_mps(nan);
          if (kind == 1) bad.x_m(inf);
          if (kind == 2) bad.width_m(-2.0);
          if (kind == 3) bad.stamp().step(step + 1000);  // well-formed, for no step there is
          peer->write(w, &bad);
        }
        if (step > 0) {
          iahrl_msgs::msg::EgoState stale = e;
          stale.stamp().step(step - 1);  // a step already answered, sent again with NaN
          stale.yaw_rad(nan);
          peer->write(w, &stale);
        }
        std::this_thread::sleep_for(20ms);
      }
      ego_pub.publish(e);
      dec_pub.publish(straight_at_8(step));
      EXPECT_TRUE(commands.wait(step + 1)) << "no command for step " << step;
    }
    std::this_thread::sleep_for(200ms);
    return commands.samples();
  };
  const auto clean = run(false);
  const auto attacked = run(true);
  ASSERT_EQ(clean.size(), 6u);
  ASSERT_EQ(attacked.size(), 6u) << "one command per step, none for the peer's samples";
  for (std::size_t i = 0; i < clean.size(); ++i) {
    EXPECT_EQ(attacked[i].stamp().step(), i);
    EXPECT_TRUE(std::isfinite(attacked[i].throttle()) && std::isfinite(attacked[i].brake()) &&
                std::isfinite(attacked[i].steering_rad()));
    EXPECT_EQ(attacked[i].throttle(), clean[i].throttle()) << "step " << i;
    EXPECT_EQ(attacked[i].brake(), clean[i].brake()) << "step " << i;
    EXPECT_EQ(attacked[i].steering_rad(), clean[i].steering_rad()) << "step " << i;
  }
}

}  // namespace
}  // namespace iahrl::control
