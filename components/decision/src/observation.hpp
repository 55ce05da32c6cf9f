#pragma once
// The high level's observation of one step, shared by decision::AttentionSac (which reads it off
// the step's messages) and the in-process stack of tools/rollout (which reads it off the core
// types): the ego behaviours' imagined points and the m predicted vehicles' points in the ego
// frame (the attention network's tokens), the vehicles' validity mask, and H-CtRL's flat
// current-state stack. With ObservationLayout::clearance every token also carries how close it
// comes to the other side's tokens at the same instant (a function of the tokens' own points: it
// adds no information, it spells out a pairwise comparison the attention's dot products cannot
// form).

#include <memory>
#include <span>
#include <string>

#include "sac.hpp"

namespace iahrl::decision {

struct ObservationLayout {
  int actions = 2;        // n ego-behaviour tokens
  int vehicles = 5;       // m vehicle tokens
  int points = 6;         // K + 1 points per token (the last point repeats when fewer)
  double scale_m = 10.0;  // positions are divided by this
  // Two more numbers per token: the least distance at the same point k (time-aligned, the last
  // point repeated as in the token) to any vehicle (a behaviour's token) or to any behaviour (a
  // vehicle's), capped at kClearanceCapM, divided by scale_m; and that k / (points - 1).
  bool clearance = false;
  static constexpr double kClearanceCapM = 50.0;
  int token_size() const noexcept { return 2 * points + (clearance ? 2 : 0); }
  int flat_size() const noexcept { return vehicles * 5 + 1; }
};

struct EgoPose {
  double x = 0, y = 0, yaw = 0, speed = 0;
};

// A trajectory's points (an imagined behaviour or a predicted vehicle).
struct Track {
  bool valid = true;  // false: a padding slot (vehicles only)
  std::span<const double> x, y, yaw, speed;
};

// The observation of s as the first half of a Transition (ego, veh, mask, flat). A behaviour
// without points is all zeros (its clearance too, and it is no vehicle's nearest); vehicles
// beyond `vehicles` and invalid ones are padding (zeros, mask 0). With no vehicle (or no
// behaviour) to compare with, a token's clearance is the cap at k = points - 1.
Transition observe(const ObservationLayout& layout, const EgoPose& ego,
                   std::span<const Track> behaviours, std::span<const Track> vehicles);

// The observation as a batch of one, for DiscreteSac::probabilities().
ObsBatch batch_of_one(const Transition& t, int actions);

// The agent of a policy kind ("iahrl": the attention network over the observation's tokens;
// "hctrl": the MLP over its flat stack) for `layout`, its policy and critic seeded from
// config.seed as decision::AttentionSac seeds them. Throws std::invalid_argument for another kind.
std::unique_ptr<DiscreteSac> make_agent(const std::string& kind, const ObservationLayout& layout,
                                        int hidden, const SacConfig& config);

}  // namespace iahrl::decision
