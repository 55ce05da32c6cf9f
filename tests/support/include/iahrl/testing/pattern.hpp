#pragma once
// Deterministic field values for plain samples, written and checked through a type's leaf table
// (iahrl/idl/type_info.hpp), so a round trip through another DDS proves every field survived.

#include <cstddef>
#include <string>
#include <vector>

#include "iahrl/idl/type_info.hpp"

namespace iahrl::testing {

// Writes a distinct value into every primitive element of `sample` (C++ layout of `type`), for
// elements that lie entirely within the first `bytes` bytes. Values depend on `seed`.
void fill_pattern(const idl::TypeInfo& type, void* sample, std::size_t bytes, unsigned seed);

// Compares every element of `sample` with the value fill_pattern writes; returns one line per
// differing element ("objects[2].x_m[0]: expected 3.5, got 0"), empty when all match.
std::vector<std::string> check_pattern(const idl::TypeInfo& type, const void* sample,
                                       unsigned seed);

}  // namespace iahrl::testing
