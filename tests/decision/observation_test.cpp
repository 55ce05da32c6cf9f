// decision::observe: the ego frame, the repeated last point, padding and H-CtRL's flat stack,
// against values worked out by hand; make_agent's kinds.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "observation.hpp"

namespace iahrl::decision {
namespace {

TEST(Observation, TokensAreInTheEgoFrameScaledWithTheLastPointRepeated) {
  ObservationLayout l{2, 2, 3, 10.0};
  // the ego at (1, 2) heading +y: world +y is the ego's +x, world -x its +y
  const EgoPose ego{1, 2, M_PI / 2, 5};
  const std::vector<double> bx{1, 1}, by{12, 22}, empty;
  const std::vector<double> vx{-9}, vy{2}, vyaw{M_PI}, vv{3};
  const std::vector<Track> behaviours{{true, bx, by, empty, empty},
                                      {true, empty, empty, empty, empty}};
  const std::vector<Track> vehicles{{true, vx, vy, vyaw, vv}};
  const Transition t = observe(l, ego, behaviours, vehicles);
  ASSERT_EQ(t.ego.size(), 2u * 3 * 2);
  const std::vector<double> ego0{1, 0, 2, 0, 2, 0};  // (0,10)->(1,0), (0,20)->(2,0), repeated
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(t.ego[i], ego0[i], 1e-12) << i;
  for (std::size_t i = 6; i < 12; ++i) EXPECT_EQ(t.ego[i], 0.0) << i;  // no points: zeros
  ASSERT_EQ(t.veh.size(), 2u * 3 * 2);
  // the vehicle is 10 m along world -x: the ego's left, local (0, 1) after scaling
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(t.veh[static_cast<std::size_t>(2 * k)], 0.0, 1e-12);
    EXPECT_NEAR(t.veh[static_cast<std::size_t>(2 * k + 1)], 1.0, 1e-12);
  }
  for (std::size_t i = 6; i < 12; ++i) EXPECT_EQ(t.veh[i], 0.0);  // the padding slot
  EXPECT_EQ(t.mask, (std::vector<double>{1, 0}));
  ASSERT_EQ(static_cast<int>(t.flat.size()), l.flat_size());
  // x, y, speed / scale, relative heading / pi (pi - pi/2 = pi/2 -> 0.5), valid; then padding; ego
  const std::vector<double> flat{0, 1, 0.3, 0.5, 1, 0, 0, 0, 0, 0, 0.5};
  for (std::size_t i = 0; i < flat.size(); ++i) EXPECT_NEAR(t.flat[i], flat[i], 1e-12) << i;
}

TEST(Observation, AnInvalidVehicleIsPaddingAndExtraVehiclesAreIgnored) {
  ObservationLayout l{1, 1, 2, 1.0};
  const std::vector<double> x{5}, y{5}, e;
  const std::vector<Track> b{{true, x, y, e, e}};
  const std::vector<Track> v{{false, x, y, e, e}, {true, x, y, e, e}};
  const Transition t = observe(l, {}, b, v);
  EXPECT_EQ(t.mask, (std::vector<double>{0}));
  EXPECT_EQ(t.veh, (std::vector<double>{0, 0, 0, 0}));
  const ObsBatch one = batch_of_one(t, 1);
  EXPECT_EQ(one.B, 1);
  EXPECT_EQ(one.ego.rows(), 1);
  EXPECT_EQ(one.ego.cols(), 4);
}

TEST(Observation, ClearanceIsTheLeastTimeAlignedDistanceAndWhen) {
  ObservationLayout l{2, 3, 3, 10.0, true};
  ASSERT_EQ(l.token_size(), 8);
  // go: 0, 10, 20 m ahead; wait: standing; a vehicle coming from 30 m ahead to 20 m and stopping
  // there (its last point repeats); one 100 m off to the left; the third slot is padding
  const std::vector<double> gx{0, 10, 20}, gy{0, 0, 0}, wx{0, 0, 0}, wy{0, 0, 0}, e;
  const std::vector<double> vx{30, 20}, vy{0, 0}, fx{0}, fy{100};
  const std::vector<Track> b{{true, gx, gy, e, e}, {true, wx, wy, e, e}};
  const std::vector<Track> v{{true, vx, vy, e, e}, {true, fx, fy, e, e}};
  const Transition t = observe(l, {}, b, v);
  ASSERT_EQ(t.ego.size(), 2u * 8);
  ASSERT_EQ(t.veh.size(), 3u * 8);
  // go meets the vehicle at k = 2 (distance 0); waiting keeps 20 m, first at k = 1
  EXPECT_NEAR(t.ego[6], 0.0, 1e-12);
  EXPECT_NEAR(t.ego[7], 1.0, 1e-12);
  EXPECT_NEAR(t.ego[14], 2.0, 1e-12);
  EXPECT_NEAR(t.ego[15], 0.5, 1e-12);
  // the points themselves are as without clearance
  EXPECT_NEAR(t.ego[2], 1.0, 1e-12);
  EXPECT_NEAR(t.ego[4], 2.0, 1e-12);
  // the vehicles: the nearest behaviour's distance (go's), the far one capped at 50 m and the
  // last k, the padding slot all zeros
  EXPECT_NEAR(t.veh[6], 0.0, 1e-12);
  EXPECT_NEAR(t.veh[7], 1.0, 1e-12);
  EXPECT_NEAR(t.veh[14], ObservationLayout::kClearanceCapM / 10.0, 1e-12);
  EXPECT_NEAR(t.veh[15], 1.0, 1e-12);
  for (std::size_t i = 16; i < 24; ++i) EXPECT_EQ(t.veh[i], 0.0) << i;
  EXPECT_EQ(t.mask, (std::vector<double>{1, 1, 0}));
}

TEST(Observation, ClearanceWithoutPointsOrVehicles) {
  ObservationLayout l{2, 1, 2, 10.0, true};
  const std::vector<double> gx{0, 10}, gy{0, 0}, e;
  // no vehicle at all: the cap at the last point; a behaviour without points is all zeros
  const std::vector<Track> b{{true, gx, gy, e, e}, {true, e, e, e, e}};
  const Transition alone = observe(l, {}, b, {});
  EXPECT_EQ(alone.ego, (std::vector<double>{0, 0, 1, 0, ObservationLayout::kClearanceCapM / 10.0, 1,
                                            0, 0, 0, 0, 0, 0}));
  // a vehicle 5 m beside the ego's start is nearest go at k = 0, not the empty behaviour's zeros
  const std::vector<double> vx{0, 0}, vy{5, 5};
  const std::vector<Track> v{{true, vx, vy, e, e}};
  const Transition t = observe(l, {}, b, v);
  EXPECT_NEAR(t.veh[4], 0.5, 1e-12);
  EXPECT_NEAR(t.veh[5], 0.0, 1e-12);
  EXPECT_NEAR(t.ego[4], 0.5, 1e-12);
  // the agent takes the wider tokens
  auto a = make_agent("iahrl", l, 16, SacConfig{});
  EXPECT_NE(a->policy().signature().find("D=6"), std::string::npos) << a->policy().signature();
  EXPECT_EQ(a->probabilities(batch_of_one(t, 2)).size(), 2);
}

TEST(Observation, MakeAgentBuildsBothKindsAndRefusesOthers) {
  const ObservationLayout l{3, 4, 6, 10.0};
  auto a = make_agent("iahrl", l, 16, SacConfig{});
  auto h = make_agent("hctrl", l, 16, SacConfig{});
  EXPECT_NE(a->policy().signature(), h->policy().signature());
  EXPECT_THROW(make_agent("mlp", l, 16, SacConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace iahrl::decision
