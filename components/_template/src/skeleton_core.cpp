#include "skeleton_core.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace iahrl::skeleton {

std::string Params::validate() const {
  std::ostringstream o;
  if (!(limit_mps > 0 && limit_mps <= 100))
    o << "limit_mps must be in (0, 100] (got " << limit_mps << ")";
  return o.str();
}

Limited limit_speed(const Params& p, double speed_mps) noexcept {
  return {std::min(speed_mps, p.limit_mps), std::max(0.0, speed_mps - p.limit_mps)};
}

}  // namespace iahrl::skeleton
