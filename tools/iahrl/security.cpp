// iahrl security create_keystore | create_enclave | list_enclaves: keystores as SROS2 makes them.

#include <cstdio>

#include "cli.hpp"
#include "iahrl/graph/security.hpp"

namespace iahrl::cli {

int security_create_keystore(const std::string& dir) {
  graph::create_keystore(dir);
  std::printf("keystore %s\n", dir.c_str());
  return 0;
}

int security_create_enclave(const std::string& dir, const std::string& enclave) {
  graph::create_enclave(dir, enclave);
  std::printf("enclave %s in %s\n", enclave.c_str(),
              graph::enclave_directory(dir, enclave).c_str());
  return 0;
}

int security_create_permission(const std::string& dir, const std::string& enclave,
                               const std::string& policy) {
  graph::create_permission(dir, enclave, policy);
  std::printf("permissions of %s from %s\n", enclave.c_str(), policy.c_str());
  return 0;
}

int security_generate_policy(const graph::Bringup& bringup) {
  std::fputs(graph::policy_xml(graph::policy_of(bringup)).c_str(), stdout);
  return 0;
}

int security_list_enclaves(const std::string& dir) {
  for (const auto& e : graph::list_enclaves(dir)) std::printf("%s\n", e.c_str());
  return 0;
}

}  // namespace iahrl::cli
