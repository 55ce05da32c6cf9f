// Compiled into every component library by iahrl_add_component (with hidden visibility), so
// each library has its own registry and exports exactly one symbol for the loader.

#include "iahrl/graph/component.hpp"

namespace iahrl::graph::detail {

std::vector<ComponentEntry>& library_components() {
  static std::vector<ComponentEntry> entries;
  return entries;
}

}  // namespace iahrl::graph::detail

extern "C" __attribute__((visibility("default"))) const iahrl::graph::ComponentEntry*
iahrl_components(std::size_t* count) {
  auto& entries = iahrl::graph::detail::library_components();
  *count = entries.size();
  return entries.data();
}
