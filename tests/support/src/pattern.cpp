#include "iahrl/testing/pattern.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>

namespace iahrl::testing {
namespace {

using idl::Prim;

// The value of element `index` as a number of the field's kind, written into `out`. Floats are
// multiples of 1/8 (exact in binary); integers stay inside every kind's range.
void pattern_value(Prim p, uint64_t index, void* out) {
  const uint64_t n = index * 7 + 3;
  switch (p) {
    case Prim::kBool: {
      bool v = (index % 2) == 1;
      std::memcpy(out, &v, 1);
      break;
    }
    case Prim::kInt8: {
      int8_t v = static_cast<int8_t>(n % 127) - 60;
      std::memcpy(out, &v, 1);
      break;
    }
    case Prim::kUint8: {
      uint8_t v = static_cast<uint8_t>(n % 251);
      std::memcpy(out, &v, 1);
      break;
    }
    case Prim::kInt16: {
      int16_t v = static_cast<int16_t>(n % 30011) - 15000;
      std::memcpy(out, &v, 2);
      break;
    }
    case Prim::kUint16: {
      uint16_t v = static_cast<uint16_t>(n % 65521);
      std::memcpy(out, &v, 2);
      break;
    }
    case Prim::kInt32: {
      int32_t v = -static_cast<int32_t>(n % 2000000011);
      std::memcpy(out, &v, 4);
      break;
    }
    case Prim::kUint32: {
      uint32_t v = static_cast<uint32_t>(n * 2654435761u);
      std::memcpy(out, &v, 4);
      break;
    }
    case Prim::kInt64: {
      int64_t v = -static_cast<int64_t>(n * 1000003);
      std::memcpy(out, &v, 8);
      break;
    }
    case Prim::kUint64: {
      uint64_t v = n * 0x9E3779B97F4A7C15ull;
      std::memcpy(out, &v, 8);
      break;
    }
    case Prim::kFloat32: {
      float v = static_cast<float>(n % 100000) / 8.0f - 5.0f;
      std::memcpy(out, &v, 4);
      break;
    }
    case Prim::kFloat64: {
      double v = static_cast<double>(n) / 8.0 - 1000.0;
      std::memcpy(out, &v, 8);
      break;
    }
  }
}

std::string format(Prim p, const void* v) {
  std::ostringstream s;
  switch (p) {
    case Prim::kBool:
      s << (*static_cast<const uint8_t*>(v) ? "true" : "false");
      break;
    case Prim::kInt8:
      s << int{*static_cast<const int8_t*>(v)};
      break;
    case Prim::kUint8:
      s << unsigned{*static_cast<const uint8_t*>(v)};
      break;
    case Prim::kInt16: {
      int16_t x;
      std::memcpy(&x, v, 2);
      s << x;
      break;
    }
    case Prim::kUint16: {
      uint16_t x;
      std::memcpy(&x, v, 2);
      s << x;
      break;
    }
    case Prim::kInt32: {
      int32_t x;
      std::memcpy(&x, v, 4);
      s << x;
      break;
    }
    case Prim::kUint32: {
      uint32_t x;
      std::memcpy(&x, v, 4);
      s << x;
      break;
    }
    case Prim::kInt64: {
      int64_t x;
      std::memcpy(&x, v, 8);
      s << x;
      break;
    }
    case Prim::kUint64: {
      uint64_t x;
      std::memcpy(&x, v, 8);
      s << x;
      break;
    }
    case Prim::kFloat32: {
      float x;
      std::memcpy(&x, v, 4);
      s << x;
      break;
    }
    case Prim::kFloat64: {
      double x;
      std::memcpy(&x, v, 8);
      s << x;
      break;
    }
  }
  return s.str();
}

// Calls f(field, element, global element index, byte offset) for every primitive element.
template <typename F>
void for_each_element(const idl::TypeInfo& type, unsigned seed, F&& f) {
  uint64_t index = seed * 1009ull;
  for (const idl::Field& field : type.fields) {
    const std::size_t size = idl::prim_size(field.prim);
    for (uint32_t k = 0; k < field.count; ++k, ++index) {
      f(field, k, index, field.cpp_offset + k * size);
    }
  }
}

}  // namespace

void fill_pattern(const idl::TypeInfo& type, void* sample, std::size_t bytes, unsigned seed) {
  auto* base = static_cast<unsigned char*>(sample);
  for_each_element(type, seed, [&](const idl::Field& f, uint32_t, uint64_t i, std::size_t off) {
    if (off + idl::prim_size(f.prim) <= bytes) pattern_value(f.prim, i, base + off);
  });
}

std::vector<std::string> check_pattern(const idl::TypeInfo& type, const void* sample,
                                       unsigned seed) {
  std::vector<std::string> diffs;
  const auto* base = static_cast<const unsigned char*>(sample);
  for_each_element(type, seed, [&](const idl::Field& f, uint32_t k, uint64_t i, std::size_t off) {
    unsigned char expected[8];
    pattern_value(f.prim, i, expected);
    const std::size_t size = idl::prim_size(f.prim);
    if (std::memcmp(expected, base + off, size) != 0) {
      std::ostringstream line;
      line << f.path;
      if (f.count > 1) line << '[' << k << ']';
      line << ": expected " << format(f.prim, expected) << ", got " << format(f.prim, base + off);
      diffs.push_back(line.str());
    }
  });
  return diffs;
}

}  // namespace iahrl::testing
