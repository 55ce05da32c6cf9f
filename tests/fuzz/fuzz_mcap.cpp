// The MCAP reader on arbitrary bytes: the summary (from the footer's summary section, else by
// scanning), every message, and reindexing the file as a killed recording would be. Only
// McapError may come out; anything else (a crash, a sanitizer report, another exception) is a
// finding.

#include <cstdint>

#include "fuzz_support.hpp"
#include "iahrl/graph/mcap.hpp"

namespace mcap = iahrl::graph::mcap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const iahrl::fuzz::Scratch scratch;
  const std::string path = scratch.write("input.mcap", data, size);
  try {
    mcap::Reader reader(path);
    (void)reader.summary();
    uint64_t n = 0;
    reader.for_each_message([&](const mcap::Channel&, const mcap::Message&) { ++n; });
  } catch (const mcap::McapError&) {
  }
  try {
    (void)mcap::reindex(path, mcap::Compression::kNone);
    mcap::Reader again(path);  // what reindex wrote must read back
    (void)again.summary();
    again.for_each_message([](const mcap::Channel&, const mcap::Message&) {});
  } catch (const mcap::McapError&) {
  }
  return 0;
}
