#pragma once
// "did you mean …?" for misspelled keys and plugin names (internal to libiahrl_graph).

#include <string>
#include <vector>

namespace iahrl::graph::detail {

// The candidate closest to `word` by edit distance, if within `max_distance`; else empty.
std::string closest(const std::string& word, const std::vector<std::string>& candidates,
                    std::size_t max_distance = 2);

}  // namespace iahrl::graph::detail
