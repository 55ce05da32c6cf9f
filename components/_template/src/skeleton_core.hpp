#pragma once
// The core of the template component: plain values in, plain values out; no DDS, no generated
// message headers, no container API (STYLE.md 2). Replace it with your algorithm.

#include <string>

namespace iahrl::skeleton {

// Parameters, read once by the shell (units in the names, ranges beside them).
struct Params {
  double limit_mps = 13.89;      // (0, 100]: the speed above which the ego is clamped
  std::string validate() const;  // empty when sane, else what is wrong, naming the parameter
};

struct Limited {
  double speed_mps = 0;   // min(speed, limit)
  double excess_mps = 0;  // how far above the limit the input was (0 when below)
};

// Clamps `speed_mps` to the limit. Inference math is noexcept (STYLE.md 10).
Limited limit_speed(const Params& p, double speed_mps) noexcept;

}  // namespace iahrl::skeleton
