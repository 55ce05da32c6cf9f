#pragma once
// The plugin index (fully qualified class -> shared library, written by the build) and the
// loader that opens libraries and finds component factories in them.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iahrl/graph/component.hpp"

namespace iahrl::graph {

class PluginIndex {
 public:
  // Reads an index file: lines "ns::Class<TAB>library", libraries relative to the file.
  // Throws PluginError when it cannot be read.
  explicit PluginIndex(const std::string& path);
  // IAHRL_PLUGIN_INDEX when set, else iahrl_plugins.index next to libiahrl_graph.
  static PluginIndex load_default();
  static std::string default_path();

  // Absolute path of the library that provides `class_name`, if indexed.
  std::optional<std::string> library_for(const std::string& class_name) const;
  std::vector<std::string> classes() const;
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  std::map<std::string, std::string> libraries_;
};

class PluginLoader {
 public:
  explicit PluginLoader(PluginIndex index);
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  // The factory of `class_name`. Throws PluginError: unknown class (listing the known ones),
  // library missing or not loadable, library without the entry symbol or without the class
  // (naming both).
  ComponentFactory factory(const std::string& class_name);
  const PluginIndex& index() const noexcept { return index_; }

 private:
  PluginIndex index_;
  std::map<std::string, void*> handles_;  // library path -> dlopen handle
};

// "unknown plugin 'x' (known: a, b)" text shared by the loader and the bringup validator.
std::string unknown_plugin_message(const std::string& class_name, const PluginIndex& index);

}  // namespace iahrl::graph
