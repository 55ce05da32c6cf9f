// Writes the policy network of a training checkpoint as a policy file (the network alone, with
// its signature and a CRC-32): what bringup/policies/ ships and what evaluation loads.
//
//   iahrl_export_policy --policy iahrl|hctrl --actions N [--vehicles 5] [--points 6] [--hidden H]
//   [--clearance] CHECKPOINT OUT
//
// (the layout as the bringup that trained it: --clearance for decision.clearance true)

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "observation.hpp"
#include "sac.hpp"

int main(int argc, char** argv) {
  std::string policy = "iahrl", in, out;
  int actions = 2, vehicles = 5, points = 6, hidden = -1;
  bool clearance = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--policy" && i + 1 < argc) {
      policy = argv[++i];
    } else if (a == "--actions" && i + 1 < argc) {
      actions = std::atoi(argv[++i]);
    } else if (a == "--vehicles" && i + 1 < argc) {
      vehicles = std::atoi(argv[++i]);
    } else if (a == "--points" && i + 1 < argc) {
      points = std::atoi(argv[++i]);
    } else if (a == "--hidden" && i + 1 < argc) {
      hidden = std::atoi(argv[++i]);
    } else if (a == "--clearance") {
      clearance = true;
    } else if (in.empty()) {
      in = a;
    } else if (out.empty()) {
      out = a;
    } else {
      in.clear();
      break;
    }
  }
  if (in.empty() || out.empty() || (policy != "iahrl" && policy != "hctrl")) {
    std::fprintf(
        stderr,
        "usage: %s --policy iahrl|hctrl --actions N [--vehicles 5] [--points 6] [--hidden H] "
        "[--clearance] CHECKPOINT OUT\n",
        argv[0]);
    return 2;
  }
  using namespace iahrl::decision;
  try {
    const ObservationLayout layout{actions, vehicles, points, 10.0, clearance};
    const std::unique_ptr<DiscreteSac> agent =
        make_agent(policy, layout, hidden > 0 ? hidden : 64, SacConfig{});
    DiscreteSac& sac = *agent;
    sac.load(in);
    sac.save_policy(out);
    std::printf("%s: %s policy of %s (%lld updates) -> %s\n", argv[0], policy.c_str(), in.c_str(),
                static_cast<long long>(sac.updates()), out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
