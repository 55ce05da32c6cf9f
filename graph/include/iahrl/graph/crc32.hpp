// CRC-32 over bytes (zlib's, the ISO-HDLC polynomial that MCAP also uses): checkpoints and policy
// files, the learner's parameter messages, MCAP records. DDS-free, in libiahrl_files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace iahrl::graph {

// The CRC-32 of `data`, continuing from `seed` (0 starts a fresh one), so that
// crc32_of(b, crc32_of(a)) is the CRC of a followed by b. Spans of any length (zlib's crc32 takes
// at most 4 GiB a call; longer ones are fed in pieces).
uint32_t crc32_of(std::span<const std::byte> data, uint32_t seed = 0);

}  // namespace iahrl::graph
