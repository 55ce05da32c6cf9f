#pragma once
// Exceptions of the component framework (STYLE 10): construction, configuration and misuse.
// Expected per-step outcomes are values, never exceptions.

#include <stdexcept>
#include <string>
#include <vector>

namespace iahrl::graph {

// Misuse of the framework or a failure to create a DDS entity.
class GraphError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A parameter that is missing, of the wrong type or out of range.
class ParameterError : public GraphError {
 public:
  using GraphError::GraphError;
};

// A plugin that cannot be found or loaded.
class PluginError : public GraphError {
 public:
  using GraphError::GraphError;
};

// An endpoint a secure participant could not create: DDS Security's access control (the
// enclave's permissions) may not grant it.
class AccessDenied : public GraphError {
 public:
  using GraphError::GraphError;
};

// One or more problems in a bringup file; each line is "file:line:col: message".
class BringupError : public GraphError {
 public:
  explicit BringupError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const noexcept { return problems_; }

 private:
  std::vector<std::string> problems_;
};

}  // namespace iahrl::graph
