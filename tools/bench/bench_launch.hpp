#pragma once
// What the benchmark drivers share: every measurement is a bringup run by `iahrl launch`
// (found next to the driver), on loopback and a domain of its own.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/types.h>

namespace bench {

// Keeps benchmark traffic on this machine, on `default_domain` unless ROS_DOMAIN_ID is set.
inline void isolate(const char* default_domain) {
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  if (!std::getenv("ROS_DOMAIN_ID")) setenv("ROS_DOMAIN_ID", default_domain, 1);
}

// The `iahrl` command beside the running driver.
inline std::string iahrl_command() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  buf[n > 0 ? n : 0] = '\0';
  return (std::filesystem::path(buf).parent_path() / "iahrl").string();
}

// Runs `iahrl launch bringup` with output to `log`, at most `timeout_s`; returns its status.
inline int launch(const std::filesystem::path& bringup, const std::filesystem::path& log,
                  int timeout_s) {
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " " + iahrl_command() +
                          " launch " + bringup.string() + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

// DDS Security for the measurements that compare it: a keystore at `keystore` with the enclave
// /bench (every topic), made by `iahrl security`; false (said on stderr) when that failed.
inline bool make_keystore(const std::filesystem::path& keystore) {
  const std::string k = keystore.string();
  const std::string cmd = iahrl_command() + " security create_keystore " + k + " > /dev/null && " +
                          iahrl_command() + " security create_enclave " + k + " /bench > /dev/null";
  if (std::system(cmd.c_str()) == 0) return true;
  std::fprintf(stderr, "cannot make a keystore with `iahrl security` in %s\n", k.c_str());
  return false;
}

// With `keystore` non-empty, every participant launched from here on runs secure (Enforce, the
// enclave /bench, encrypted and signed: the keystore's governance); empty: security off.
inline void use_security(const std::filesystem::path& keystore) {
  if (keystore.empty()) {
    for (const char* v : {"ROS_SECURITY_ENABLE", "ROS_SECURITY_STRATEGY", "ROS_SECURITY_KEYSTORE",
                          "ROS_SECURITY_ENCLAVE_OVERRIDE"})
      unsetenv(v);
    return;
  }
  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_STRATEGY", "Enforce", 1);
  setenv("ROS_SECURITY_KEYSTORE", std::filesystem::absolute(keystore).c_str(), 1);
  setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", "/bench", 1);
}

}  // namespace bench
