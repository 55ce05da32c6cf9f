#pragma once
// Typed parameters of one component instance. Values come from the bringup (a ROS 2 parameter
// file, inline `params`, `--set` overrides, in that order of precedence) and keep the place they
// were written, so every error names a file, line and column.
//
// Supported types: bool, int64_t (and int), double, std::string, and std::vector of int64_t,
// double, std::string. An integer is accepted where a double is declared; nothing else converts.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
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

// A parameter's value; the alternatives in ParamType's order (an `int` parameter holds int64_t).
using ParamValue = std::variant<bool, int64_t, double, std::string, std::vector<int64_t>,
                                std::vector<double>, std::vector<std::string>>;
ParamType type_of(const ParamValue& v) noexcept;

// A finite double as Python's repr writes it: the shortest digits that read back to the same
// value, fixed-point for exponents -4..15 ("0.0003", "20.0"), else scientific ("3.0e-05"); always
// with a point, so a parameter file's reader (YAML 1.1 too) takes it for a float and `param get`
// prints what rclpy would. NaN and infinities: "nan", "inf", "-inf" (a YAML writer spells them
// itself).
std::string format_double(double x);

// Applies a new value of a live parameter; returns why it refuses the value, or nothing.
using ParamApplier = std::function<std::optional<std::string>(const ParamValue&)>;

struct ParamDeclaration {
  std::string name;
  ParamType type;
  bool required;            // false: a structural option with a default
  ParamValue value;         // the value in effect (the default when not set)
  bool narrow_int = false;  // declared as `int`: a new value must fit 32 bits
  ParamApplier apply;       // set for a live parameter (Context::param_live); null: read-only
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

  // Every declared parameter once, in the order first declared; a parameter read again keeps
  // the last read's declaration (its type, default and value).
  const std::vector<ParamDeclaration>& declarations() const;
  // The declaration of `name`, or null.
  const ParamDeclaration* declaration(const std::string& name) const;
  // Makes the declared parameter `name` live: `apply` gets every value set from outside.
  void make_live(const std::string& name, ParamApplier apply);
  // Why `value` cannot be set on `name` (undeclared, read-only, wrong type), or nothing. An
  // integer is accepted for a double, as in a parameter file.
  std::optional<std::string> check_settable(const std::string& name, const ParamValue& value) const;
  // Sets a live parameter: check_settable, then its applier; the value in effect changes only
  // when the applier accepts. Returns why not, or nothing.
  std::optional<std::string> set_live(const std::string& name, const ParamValue& value);
  // Names that were set but never declared by the component.
  std::vector<std::string> undeclared() const;

 private:
  ParamDeclaration* mutable_declaration(const std::string& name);  // declaration(), to change
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::graph
