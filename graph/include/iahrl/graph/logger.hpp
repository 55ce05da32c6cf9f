#pragma once
// A logger tagged with a component's instance name (STYLE 12). Lines go to stderr as
// "[LEVEL] [name]: message"; the level threshold comes from IAHRL_LOG_LEVEL
// (debug|info|warn|error).

#include <sstream>
#include <string>
#include <utility>

namespace iahrl::graph {

enum class LogLevel : int { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

class Logger {
 public:
  explicit Logger(std::string tag);

  const std::string& tag() const noexcept { return tag_; }
  bool enabled(LogLevel level) const noexcept;
  void write(LogLevel level, const std::string& message) const;

  template <class... Args>
  void debug(Args&&... args) const {
    log(LogLevel::kDebug, std::forward<Args>(args)...);
  }
  template <class... Args>
  void info(Args&&... args) const {
    log(LogLevel::kInfo, std::forward<Args>(args)...);
  }
  template <class... Args>
  void warn(Args&&... args) const {
    log(LogLevel::kWarn, std::forward<Args>(args)...);
  }
  template <class... Args>
  void error(Args&&... args) const {
    log(LogLevel::kError, std::forward<Args>(args)...);
  }

 private:
  template <class... Args>
  void log(LogLevel level, Args&&... args) const {
    if (!enabled(level)) return;
    std::ostringstream s;
    (s << ... << std::forward<Args>(args));
    write(level, s.str());
  }

  std::string tag_;
  LogLevel threshold_;
};

}  // namespace iahrl::graph
