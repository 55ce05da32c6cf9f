#pragma once
// A logger tagged with a component's instance name (STYLE 12). Lines go to stderr as
// "[LEVEL] [name]: message"; the level threshold comes from IAHRL_LOG_LEVEL
// (debug|info|warn|error) and may change while running (a component's live `log_level`
// parameter); copies of a logger share its threshold. A logger may also have a sink (the
// container's /rosout publisher), which gets every line that passes the threshold with the place it
// was logged from.

#include <atomic>
#include <concepts>
#include <functional>
#include <memory>
#include <optional>
#include <source_location>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace iahrl::graph {

enum class LogLevel : int { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

// "debug", "info", "warn", "error" (as IAHRL_LOG_LEVEL and the log_level parameter spell them).
std::optional<LogLevel> parse_log_level(std::string_view name) noexcept;
const char* log_level_name(LogLevel level) noexcept;
// IAHRL_LOG_LEVEL's level; info when it is unset or not a level.
LogLevel log_level_from_env() noexcept;

// Where a line was logged from: the first argument of a log call carries the call site.
struct LogFirst {
  template <class T>
  requires std::convertible_to<const T&, std::string_view> LogFirst(
      const T& text, std::source_location where = std::source_location::current())
      : text(text), where(where) {}
  std::string_view text;
  std::source_location where;
};

// tag, level, message, call site.
using LogSink = std::function<void(const std::string&, LogLevel, const std::string&,
                                   const std::source_location&)>;

class Logger {
 public:
  explicit Logger(std::string tag, std::shared_ptr<const LogSink> sink = nullptr);

  const std::string& tag() const noexcept { return tag_; }
  bool enabled(LogLevel level) const noexcept;
  LogLevel threshold() const noexcept;
  void set_threshold(LogLevel level) noexcept;  // for this logger and its copies
  void write(LogLevel level, const std::string& message,
             const std::source_location& where = std::source_location::current()) const;

  template <class... Args>
  void debug(LogFirst first, Args&&... args) const {
    log(LogLevel::kDebug, first, std::forward<Args>(args)...);
  }
  template <class... Args>
  void info(LogFirst first, Args&&... args) const {
    log(LogLevel::kInfo, first, std::forward<Args>(args)...);
  }
  template <class... Args>
  void warn(LogFirst first, Args&&... args) const {
    log(LogLevel::kWarn, first, std::forward<Args>(args)...);
  }
  template <class... Args>
  void error(LogFirst first, Args&&... args) const {
    log(LogLevel::kError, first, std::forward<Args>(args)...);
  }

 private:
  template <class... Args>
  void log(LogLevel level, const LogFirst& first, Args&&... args) const {
    if (!enabled(level)) return;
    std::ostringstream s;
    s << first.text;
    ((s << std::forward<Args>(args)), ...);
    write(level, s.str(), first.where);
  }

  std::string tag_;
  std::shared_ptr<std::atomic<LogLevel>> threshold_;
  std::shared_ptr<const LogSink> sink_;
};

}  // namespace iahrl::graph
