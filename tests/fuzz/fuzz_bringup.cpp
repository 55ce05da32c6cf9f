// Bringup files and their parameter files on arbitrary text: the input is written both as the
// bringup and as `input.params.yaml` (which a bringup may name), and checked against an empty
// plugin index (no component library is loaded). The first line is also parsed as a command-line
// override. Only BringupError may come out.

#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const iahrl::fuzz::Scratch scratch;
  static const iahrl::graph::PluginIndex index(scratch.write("empty.index", ""));
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string file = scratch.write("input.yaml", text);
  scratch.write("input.params.yaml", text);
  try {
    (void)iahrl::graph::load_bringup(file, {}, index);
  } catch (const iahrl::graph::BringupError&) {
  }
  try {
    (void)iahrl::graph::parse_override(text.substr(0, text.find('\n')));
  } catch (const iahrl::graph::BringupError&) {
  }
  return 0;
}
