// The SAC checkpoint and policy-file loader on arbitrary bytes, into a small MLP agent (2 inputs,
// 8 hidden, 2 actions; the seeds were written by that agent). The CRC-32 over the file is the
// first check a corrupt file meets: the harness recomputes it over the mutated bytes (the last 4
// bytes hold it), so that inputs reach the parser behind it. Only std::runtime_error may come
// out; a loaded agent must still act.

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "nets.hpp"
#include "sac.hpp"

namespace dec = iahrl::decision;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const iahrl::fuzz::Scratch scratch;
  std::string b(reinterpret_cast<const char*>(data), size);
  if (b.size() >= 4) {
    const uint32_t crc = static_cast<uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(b.data()), static_cast<uInt>(b.size() - 4)));
    std::memcpy(b.data() + b.size() - 4, &crc, 4);
  }
  const std::string path = scratch.write("input.ckpt", b);
  dec::SacConfig c;
  c.batch = 2;
  c.replay = 16;
  c.warmup = 0;
  dec::DiscreteSac sac(c, dec::make_mlp_net(2, 8, 2, 1), dec::make_mlp_net(2, 8, 2, 2), 2);
  try {
    sac.load(path);
  } catch (const std::runtime_error&) {
    return 0;
  }
  dec::ObsBatch s;
  s.B = 1;
  s.flat = dec::Matrix::Zero(1, 2);
  (void)sac.act(s, true);
  return 0;
}
