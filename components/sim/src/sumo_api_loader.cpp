#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "sumo_api.hpp"

namespace iahrl::sim {

namespace {

std::filesystem::path this_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_network_dir), &info) && info.dli_fname)
    return std::filesystem::path(info.dli_fname).parent_path();
  throw std::runtime_error("cannot locate libiahrl_sim.so");
}

}  // namespace

std::string default_network_dir() {
  if (const char* env = std::getenv("IAHRL_SUMO_NETWORKS")) return env;
  return (this_library_dir().parent_path() / "sumo").string();
}

std::unique_ptr<SumoApi> make_sumo_api(const SumoConnection& connection) {
  if (connection.backend != "libsumo" && connection.backend != "libtraci")
    throw std::runtime_error("unknown SUMO backend '" + connection.backend +
                             "' (libsumo or libtraci)");
  if (!std::getenv("SUMO_HOME")) setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const std::filesystem::path module =
      this_library_dir() / ("libiahrl_sumo_" + connection.backend + ".so");
  // Never unloaded: SUMO keeps global state for the life of the process.
  void* handle = dlopen(module.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle)
    throw std::runtime_error("cannot load the " + connection.backend + " backend: " + dlerror());
  using Factory = SumoApi* (*)(const SumoConnection*);
  auto factory = reinterpret_cast<Factory>(dlsym(handle, "iahrl_make_sumo_api"));
  if (!factory)
    throw std::runtime_error(module.string() + " has no iahrl_make_sumo_api: " + dlerror());
  return std::unique_ptr<SumoApi>(factory(&connection));
}

}  // namespace iahrl::sim
