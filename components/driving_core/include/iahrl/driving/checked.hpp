#pragma once
// Subscription options whose validation hook is the message's driving::check (for components;
// the checks themselves have no graph dependency).

#include "iahrl/driving/checks.hpp"
#include "iahrl/graph/component.hpp"

namespace iahrl::driving {

template <class Msg>
graph::SubscriptionOptions<Msg> checked(graph::SubscriptionOptions<Msg> options = {}) {
  options.validate = [](const Msg& m) { return check(m); };
  return options;
}

// A latched topic (the task, the lane map, the route) read into a private copy: it is kept.
template <class Msg>
graph::SubscriptionOptions<Msg> latched_checked() {
  return checked<Msg>({graph::Qos::latched(), {}, /*copy=*/true});
}

}  // namespace iahrl::driving
