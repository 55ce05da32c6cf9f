#include "iahrl/graph/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "iahrl/graph/errors.hpp"

namespace iahrl::graph {

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  // The shortest round-trip digits in scientific form tell the decimal exponent.
  auto r = std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::scientific);
  std::string t(buf, r.ptr);
  const std::size_t e = t.find('e');
  const int exponent = std::atoi(t.c_str() + e + 1);
  std::size_t mantissa_end = e;
  if (exponent >= -4 && exponent < 16) {  // as Python's repr: fixed point in this range
    r = std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::fixed);
    t.assign(buf, r.ptr);
    mantissa_end = t.size();
  }
  // a point in the mantissa, so that YAML 1.1 readers (and Python) read a float back
  if (t.find('.') == std::string::npos) t.insert(mantissa_end, ".0");
  return t;
}

const char* to_string(ParamType t) noexcept {
  switch (t) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "integer";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kIntArray:
      return "integer array";
    case ParamType::kDoubleArray:
      return "double array";
    case ParamType::kStringArray:
      return "string array";
  }
  return "?";
}

ParamType type_of(const ParamValue& v) noexcept { return static_cast<ParamType>(v.index()); }

struct Parameters::Impl {
  struct Value {
    YAML::Node node;
    std::string location;
  };
  std::map<std::string, Value> values;
  std::vector<ParamDeclaration> declarations;

  // A parameter read twice is declared once: the last read's declaration, in the first's place
  // (a parameter made live stays live).
  ParamDeclaration& declare(ParamDeclaration d) {
    auto it = std::find_if(declarations.begin(), declarations.end(),
                           [&](const ParamDeclaration& x) { return x.name == d.name; });
    if (it == declarations.end()) return declarations.emplace_back(std::move(d));
    if (!d.apply) d.apply = std::move(it->apply);
    *it = std::move(d);
    return *it;
  }
};

Parameters::Parameters() : impl_(std::make_unique<Impl>()) {}
Parameters::~Parameters() = default;
Parameters::Parameters(Parameters&&) noexcept = default;
Parameters& Parameters::operator=(Parameters&&) noexcept = default;
Parameters::Parameters(const Parameters& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
Parameters& Parameters::operator=(const Parameters& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}

void Parameters::set(const std::string& name, const YAML::Node& value,
                     const std::string& location) {
  impl_->values[name] = {YAML::Clone(value), location};
}

void Parameters::set_map(const YAML::Node& map, const std::string& file,
                         const std::string& prefix) {
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) {  // a map or sequence as a key: as<std::string>() would throw
      const YAML::Mark k = kv.first.Mark();
      throw ParameterError(file + ":" + std::to_string(k.line + 1) + ":" +
                           std::to_string(k.column + 1) + ": a parameter name must be a string");
    }
    const std::string key = prefix + kv.first.Scalar();
    const YAML::Mark m = kv.second.Mark();
    const std::string loc =
        file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    if (kv.second.IsMap()) {
      set_map(kv.second, file, key + ".");
    } else {
      set(key, kv.second, loc);
    }
  }
}

bool Parameters::has(const std::string& name) const { return impl_->values.count(name) > 0; }

std::string Parameters::location(const std::string& name) const {
  auto it = impl_->values.find(name);
  return it == impl_->values.end() ? std::string() : it->second.location;
}

std::vector<std::string> Parameters::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : impl_->values) out.push_back(k);
  return out;
}

const std::vector<ParamDeclaration>& Parameters::declarations() const {
  return impl_->declarations;
}

const ParamDeclaration* Parameters::declaration(const std::string& name) const {
  const auto& d = impl_->declarations;
  auto it = std::find_if(d.begin(), d.end(), [&](const auto& x) { return x.name == name; });
  return it == d.end() ? nullptr : &*it;
}

ParamDeclaration* Parameters::mutable_declaration(const std::string& name) {
  return const_cast<ParamDeclaration*>(std::as_const(*this).declaration(name));
}

void Parameters::make_live(const std::string& name, ParamApplier apply) {
  ParamDeclaration* d = mutable_declaration(name);
  if (!d) throw ParameterError("parameter '" + name + "' is not declared");
  d->apply = std::move(apply);
}

namespace {

// An integer where a double is declared becomes that double (as in a parameter file).
ParamValue widened(const ParamDeclaration& d, const ParamValue& v) {
  if (d.type == ParamType::kDouble && std::holds_alternative<int64_t>(v)) {
    return static_cast<double>(std::get<int64_t>(v));
  }
  if (d.type == ParamType::kDoubleArray && std::holds_alternative<std::vector<int64_t>>(v)) {
    const auto& ints = std::get<std::vector<int64_t>>(v);
    return std::vector<double>(ints.begin(), ints.end());
  }
  return v;
}

}  // namespace

std::optional<std::string> Parameters::check_settable(const std::string& name,
                                                      const ParamValue& value) const {
  const ParamDeclaration* d = declaration(name);
  if (!d) return "parameter '" + name + "' is not declared";
  if (!d->apply) {
    return "parameter '" + name +
           "' is read-only: the component reads it once, when it is constructed (change it in "
           "the bringup or with --set)";
  }
  const ParamValue v = widened(*d, value);
  if (type_of(v) != d->type) {
    return "parameter '" + name + "' is of type " + to_string(d->type) + ", not " +
           to_string(type_of(value));
  }
  if (d->narrow_int) {
    const int64_t i = std::get<int64_t>(v);
    if (i < INT32_MIN || i > INT32_MAX) return "parameter '" + name + "' must fit 32 bits";
  }
  return std::nullopt;
}

std::optional<std::string> Parameters::set_live(const std::string& name, const ParamValue& value) {
  if (auto problem = check_settable(name, value)) return problem;
  ParamDeclaration* d = mutable_declaration(name);
  const ParamValue v = widened(*d, value);
  if (auto refused = d->apply(v)) return "parameter '" + name + "': " + *refused;
  d->value = v;
  return std::nullopt;
}

std::vector<std::string> Parameters::undeclared() const {
  std::vector<std::string> out;
  for (const auto& [name, v] : impl_->values) {
    const auto& d = impl_->declarations;
    if (std::none_of(d.begin(), d.end(), [&](const auto& x) { return x.name == name; })) {
      out.push_back(name);
    }
  }
  return out;
}

namespace {

template <class T>
constexpr ParamType type_of();
template <>
constexpr ParamType type_of<bool>() {
  return ParamType::kBool;
}
template <>
constexpr ParamType type_of<int64_t>() {
  return ParamType::kInt;
}
template <>
constexpr ParamType type_of<int>() {
  return ParamType::kInt;
}
template <>
constexpr ParamType type_of<double>() {
  return ParamType::kDouble;
}
template <>
constexpr ParamType type_of<std::string>() {
  return ParamType::kString;
}
template <>
constexpr ParamType type_of<std::vector<int64_t>>() {
  return ParamType::kIntArray;
}
template <>
constexpr ParamType type_of<std::vector<double>>() {
  return ParamType::kDoubleArray;
}
template <>
constexpr ParamType type_of<std::vector<std::string>>() {
  return ParamType::kStringArray;
}

// Strict scalar conversions: YAML "1.5" is no integer, "yes" is no number, and a quoted "1"
// is a string, never a number.
bool quoted(const YAML::Node& n) { return n.Tag() == "!"; }

bool convert(const YAML::Node& n, bool& out) {
  if (!n.IsScalar() || quoted(n)) return false;
  const std::string s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return (out = true), true;
  if (s == "false" || s == "False" || s == "FALSE") return (out = false), true;
  return false;
}
bool convert(const YAML::Node& n, int64_t& out) {
  if (!n.IsScalar() || quoted(n)) return false;
  const std::string s = n.Scalar();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 0);
  if (s.empty() || *end != '\0' || errno == ERANGE) return false;
  out = v;
  return true;
}
bool convert(const YAML::Node& n, int& out) {
  int64_t v;
  if (!convert(n, v) || v < INT32_MIN || v > INT32_MAX) return false;
  out = static_cast<int>(v);
  return true;
}
bool convert(const YAML::Node& n, double& out) {
  if (!n.IsScalar() || quoted(n)) return false;
  std::string s = n.Scalar();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return (out = std::nan("")), true;
  if (s == ".inf" || s == "+.inf" || s == ".Inf") return (out = HUGE_VAL), true;
  if (s == "-.inf" || s == "-.Inf") return (out = -HUGE_VAL), true;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') return false;
  out = v;
  return true;
}
bool convert(const YAML::Node& n, std::string& out) {
  if (!n.IsScalar()) return false;
  out = n.Scalar();
  return true;
}
template <class T>
bool convert(const YAML::Node& n, std::vector<T>& out) {
  if (!n.IsSequence()) return false;
  out.clear();
  for (const auto& e : n) {
    T v;
    if (!convert(e, v)) return false;
    out.push_back(v);
  }
  return true;
}

template <class T>
ParamValue as_value(const T& v) {
  if constexpr (std::is_same_v<T, int>) {
    return static_cast<int64_t>(v);
  } else {
    return v;
  }
}

}  // namespace

template <class T>
T Parameters::require(const std::string& name) {
  ParamDeclaration& decl =
      impl_->declare({name, type_of<T>(), true, as_value(T{}), std::is_same_v<T, int>, nullptr});
  auto it = impl_->values.find(name);
  if (it == impl_->values.end()) {
    throw ParameterError("parameter '" + name + "' (" + to_string(type_of<T>()) +
                         ") is required but not set");
  }
  T out{};
  if (!convert(it->second.node, out)) {
    throw ParameterError("parameter '" + name + "' must be of type " + to_string(type_of<T>()) +
                         ", got '" + YAML::Dump(it->second.node) + "'");
  }
  decl.value = as_value(out);
  return out;
}

template <class T>
T Parameters::get_or(const std::string& name, const T& fallback) {
  ParamDeclaration& decl = impl_->declare(
      {name, type_of<T>(), false, as_value(fallback), std::is_same_v<T, int>, nullptr});
  auto it = impl_->values.find(name);
  if (it == impl_->values.end()) return fallback;
  T out{};
  if (!convert(it->second.node, out)) {
    throw ParameterError("parameter '" + name + "' must be of type " + to_string(type_of<T>()) +
                         ", got '" + YAML::Dump(it->second.node) + "'");
  }
  decl.value = as_value(out);
  return out;
}

#define IAHRL_PARAM_TYPE(T)                              \
  template T Parameters::require<T>(const std::string&); \
  template T Parameters::get_or<T>(const std::string&, const T&);
IAHRL_PARAM_TYPE(bool)
IAHRL_PARAM_TYPE(int64_t)
IAHRL_PARAM_TYPE(int)
IAHRL_PARAM_TYPE(double)
IAHRL_PARAM_TYPE(std::string)
IAHRL_PARAM_TYPE(std::vector<int64_t>)
IAHRL_PARAM_TYPE(std::vector<double>)
IAHRL_PARAM_TYPE(std::vector<std::string>)
#undef IAHRL_PARAM_TYPE

}  // namespace iahrl::graph
