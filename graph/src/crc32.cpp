#include "iahrl/graph/crc32.hpp"

#include <algorithm>
#include <limits>

#include <zlib.h>

namespace iahrl::graph {

uint32_t crc32_of(std::span<const std::byte> data, uint32_t seed) {
  uLong crc = seed;
  constexpr std::size_t kMaxPiece = std::numeric_limits<uInt>::max();
  while (!data.empty()) {
    const std::size_t n = std::min(data.size(), kMaxPiece);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(n));
    data = data.subspan(n);
  }
  return static_cast<uint32_t>(crc);
}

}  // namespace iahrl::graph
