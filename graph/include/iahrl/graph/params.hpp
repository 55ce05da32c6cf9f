#pragma once
// Typed parameters of one component instance. Values come from the bringup (a ROS 2 parameter
// file, inline `params`, `--set` overrides, in that order of precedence) and keep the place they
// were written, so every error names a file, line and column.
//
// Supported types: bool, int64_t (and int), double, std::string, and std::vector of int64_t,
// double, std::string. An integer is accepted where a double is declared; nothing else converts.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace iahrl::graph {

enum class ParamType : uint8_t {
  kBool,
  kInt,
  kDouble,
  kString,
  kIntArray,
  kDoubleArray,
  kStringArray
};
const char* to_string(ParamType t) noexcept;

struct ParamDeclaration {
  std::string name;
  ParamType type;
  bool required;  // false: a structural option with a default
};

class Parameters {
 public:
  Parameters();
  ~Parameters();
  Parameters(Parameters&&) noexcept;
  Parameters& operator=(Parameters&&) noexcept;
  Parameters(const Parameters&);
  Parameters& operator=(const Parameters&);

  // Sets or overrides `name` (dotted for nested maps) with a YAML scalar or sequence written at
  // `location` ("file:line:col").
  void set(const std::string& name, const YAML::Node& value, const std::string& location);
  // Flattens a YAML map into dotted names, each keeping its own location in `file`.
  void set_map(const YAML::Node& map, const std::string& file, const std::string& prefix = {});

  bool has(const std::string& name) const;
  std::string location(const std::string& name) const;  // empty when not set
  std::vector<std::string> names() const;

  // The value of a required parameter. Throws ParameterError when it is missing or of the wrong
  // type (location(name) says where it was set). Records the declaration.
  template <class T>
  T require(const std::string& name);
  // The value of an optional parameter, or `fallback` when not set. Throws ParameterError when
  // set with the wrong type. Records the declaration.
  template <class T>
  T get_or(const std::string& name, const T& fallback);

  const std::vector<ParamDeclaration>& declarations() const;
  // Names that were set but never declared by the component.
  std::vector<std::string> undeclared() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::graph
