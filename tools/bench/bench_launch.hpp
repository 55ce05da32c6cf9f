#pragma once
// What the benchmark drivers share: every measurement is a bringup run by `iahrl launch`
// (found next to the driver), on loopback and a domain of its own.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace bench {

// Keeps benchmark traffic on this machine, on `default_domain` unless ROS_DOMAIN_ID is set.
inline void isolate(const char* default_domain) {
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  if (!std::getenv("ROS_DOMAIN_ID")) setenv("ROS_DOMAIN_ID", default_domain, 1);
}

// Runs `iahrl launch bringup` with output to `log`, at most `timeout_s`; returns its status.
inline int launch(const std::filesystem::path& bringup, const std::filesystem::path& log,
                  int timeout_s) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  const std::string iahrl = (std::filesystem::path(buf).parent_path() / "iahrl").string();
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " " + iahrl + " launch " +
                          bringup.string() + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

}  // namespace bench
