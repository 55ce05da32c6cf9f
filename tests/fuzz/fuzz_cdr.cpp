// The CDR printers (`iahrl topic echo`, `iahrl bag echo`) on arbitrary payloads: the first byte
// picks one of the types this build knows, the rest is the payload (header included), rendered
// as YAML and as JSON. Only GraphError may come out.

#include <cstdint>
#include <vector>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/raw_type.hpp"
#include "iahrl/idl/type_info.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const auto types = iahrl::idl::all_types();
  if (size == 0 || types.empty()) return 0;
  const iahrl::idl::TypeInfo* t = types[data[0] % types.size()];
  const std::vector<uint8_t> payload(data + 1, data + size);
  try {
    (void)iahrl::graph::cdr_to_yaml(t->definition, t->ros_name, payload, 16);
  } catch (const iahrl::graph::GraphError&) {
  }
  try {
    (void)iahrl::graph::cdr_to_json(t->definition, t->ros_name, payload);
  } catch (const iahrl::graph::GraphError&) {
  }
  return 0;
}
