#include "iahrl/graph/loader.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <sstream>

#include "iahrl/graph/errors.hpp"
#include "suggest.hpp"

namespace iahrl::graph {

namespace fs = std::filesystem;

PluginIndex::PluginIndex(const std::string& path) : path_(path) {
  std::ifstream in(path);
  if (!in) throw PluginError("cannot read the plugin index " + path);
  const fs::path dir = fs::path(path).parent_path();
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos) {
      throw PluginError(path + ":" + std::to_string(n) + ": expected 'class<TAB>library'");
    }
    const fs::path lib = line.substr(tab + 1);
    libraries_[line.substr(0, tab)] = (lib.is_absolute() ? lib : dir / lib).string();
  }
}

std::string PluginIndex::default_path() {
  if (const char* env = std::getenv("IAHRL_PLUGIN_INDEX")) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&PluginIndex::default_path), &info) && info.dli_fname) {
    return (fs::path(info.dli_fname).parent_path() / "iahrl_plugins.index").string();
  }
  throw PluginError("cannot locate the plugin index: set IAHRL_PLUGIN_INDEX");
}

PluginIndex PluginIndex::load_default() { return PluginIndex(default_path()); }

std::optional<std::string> PluginIndex::library_for(const std::string& class_name) const {
  auto it = libraries_.find(class_name);
  if (it == libraries_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> PluginIndex::classes() const {
  std::vector<std::string> out;
  for (const auto& [c, l] : libraries_) out.push_back(c);
  return out;
}

std::string unknown_plugin_message(const std::string& class_name, const PluginIndex& index) {
  std::ostringstream s;
  s << "unknown plugin '" << class_name << "'";
  const auto known = index.classes();
  const std::string best = detail::closest(class_name, known);
  if (!best.empty()) s << "; did you mean '" << best << "'?";
  s << " (known: ";
  for (std::size_t i = 0; i < known.size(); ++i) s << (i ? ", " : "") << known[i];
  s << ")";
  return s.str();
}

PluginLoader::PluginLoader(PluginIndex index) : index_(std::move(index)) {}

PluginLoader::~PluginLoader() {
  for (auto& [path, handle] : handles_) dlclose(handle);
}

ComponentFactory PluginLoader::factory(const std::string& class_name) {
  const auto lib = index_.library_for(class_name);
  if (!lib) throw PluginError(unknown_plugin_message(class_name, index_));
  void*& handle = handles_[*lib];
  if (!handle) {
    if (!fs::exists(*lib)) {
      handles_.erase(*lib);
      throw PluginError("plugin '" + class_name + "': library " + *lib + " does not exist");
    }
    handle = dlopen(lib->c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const std::string why = dlerror();
      handles_.erase(*lib);
      throw PluginError("plugin '" + class_name + "': cannot load " + *lib + ": " + why);
    }
  }
  using Table = const ComponentEntry* (*)(std::size_t*);
  auto table = reinterpret_cast<Table>(dlsym(handle, "iahrl_components"));
  if (!table) {
    throw PluginError("plugin '" + class_name + "': library " + *lib +
                      " has no symbol iahrl_components (not built with iahrl_add_component?)");
  }
  std::size_t n = 0;
  const ComponentEntry* entries = table(&n);
  std::string provided;
  for (std::size_t i = 0; i < n; ++i) {
    if (class_name == entries[i].class_name) return entries[i].factory;
    provided += (provided.empty() ? "" : ", ") + std::string(entries[i].class_name);
  }
  throw PluginError("plugin '" + class_name + "': library " + *lib +
                    " does not register it (it registers: " + provided +
                    "); is IAHRL_REGISTER_COMPONENT(" + class_name + ") in its sources?");
}

}  // namespace iahrl::graph
