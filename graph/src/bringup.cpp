#include "iahrl/graph/bringup.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <ios>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "iahrl/graph/backend.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/security.hpp"
#include "iahrl/graph/transport.hpp"
#include "suggest.hpp"

namespace iahrl::graph {

namespace fs = std::filesystem;

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  const auto dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 >= eq) {
    throw BringupError({"--set " + text + ": expected <component>.<param>=<value>"});
  }
  return {text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
}

namespace {

std::string where(const std::string& file, const YAML::Mark& m) {
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Collects problems while walking the YAML tree.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  void add(const YAML::Node& at, const std::string& message) {
    add_line(where(file_, at.Mark()) + ": " + message);
  }
  void add(const std::string& location, const std::string& message) {
    add_line(location + ": " + message);
  }
  // A problem reported twice (an override that reaches every replica) is listed once.
  void add_line(const std::string& line) {
    if (std::find(problems.begin(), problems.end(), line) == problems.end())
      problems.push_back(line);
  }

  // Reports keys of `map` that are not in `allowed`, with a suggestion for near misses.
  void keys(const YAML::Node& map, const std::vector<std::string>& allowed,
            const std::string& what) {
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      const std::string near = detail::closest(key, allowed);
      const std::string hint = near.empty() ? "" : "; did you mean '" + near + "'?";
      add(kv.first,
          "unknown key '" + key + "' in " + what + " (expected: " + join(allowed) + ")" + hint);
    }
  }

  bool is_map(const YAML::Node& n, const std::string& what) {
    if (n.IsMap()) return true;
    add(n, what + " must be a map");
    return false;
  }

  std::optional<std::string> string(const YAML::Node& map, const char* key, bool required,
                                    const std::string& what) {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) add(map, what + ": '" + key + "' is required");
      return std::nullopt;
    }
    if (!n.IsScalar()) {
      add(n, what + ": '" + key + "' must be a string");
      return std::nullopt;
    }
    return n.Scalar();
  }

  std::optional<bool> boolean(const YAML::Node& map, const char* key, const std::string& what) {
    const YAML::Node n = map[key];
    if (!n) return std::nullopt;
    if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) {
      return n.Scalar() == "true";
    }
    add(n, what + ": '" + key + "' must be true or false, got '" + YAML::Dump(n) + "'");
    return std::nullopt;
  }

  std::optional<double> number(const YAML::Node& map, const char* key, double lo, double hi,
                               const std::string& what) {
    return bounded<double>(map, key, lo, hi, what, "a number");
  }

  std::optional<int64_t> integer(const YAML::Node& map, const char* key, int64_t lo, int64_t hi,
                                 const std::string& what) {
    return bounded<int64_t>(map, key, lo, hi, what, "an integer");
  }

  const std::string& file() const { return file_; }
  std::vector<std::string> problems;

 private:
  // The scalar under `key` as a T within [lo, hi]; `kind` names T in the problem.
  template <class T>
  std::optional<T> bounded(const YAML::Node& map, const char* key, T lo, T hi,
                           const std::string& what, const char* kind) {
    const YAML::Node n = map[key];
    if (!n) return std::nullopt;
    T v{};
    try {
      if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
      v = n.as<T>();
    } catch (const YAML::Exception&) {
      add(n, what + ": '" + key + "' must be " + kind + ", got '" + YAML::Dump(n) + "'");
      return std::nullopt;
    }
    if (!(v >= lo && v <= hi)) {
      add(n, what + ": '" + key + "' must be in [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "], got " + YAML::Dump(n));
      return std::nullopt;
    }
    return v;
  }

  std::string file_;
};

// Parameter maps whose names are all strings (a map or sequence as a key is reported, located);
// true when `map` can be handed to Parameters::set_map.
bool param_names_ok(Checker& check, const std::string& file, const YAML::Node& map) {
  bool ok = true;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) {
      check.add(where(file, kv.first.Mark()), "a parameter name must be a string");
      ok = false;
    } else if (kv.second.IsMap() && !param_names_ok(check, file, kv.second)) {
      ok = false;
    }
  }
  return ok;
}

// Parses the YAML file `file`; nothing when it cannot be read (yaml-cpp's BadFile, or the
// ios_base::failure its read throws for a directory) and `cannot_read` is called, rethrowing a
// syntax error as `syntax(location, message)`'s result.
template <class OnCannotRead, class OnSyntax>
std::optional<YAML::Node> load_yaml_file(const std::string& file, OnCannotRead cannot_read,
                                         OnSyntax syntax) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    cannot_read();
  } catch (const YAML::ParserException& e) {
    syntax(where(file, e.mark), e.msg);
  } catch (const std::ios_base::failure&) {
    cannot_read();
  }
  return std::nullopt;
}

// Applies a ROS 2 parameter file to one component: "/**" first, then entries naming the node.
void apply_params_file(Checker& check, const YAML::Node& at, const fs::path& path,
                       ComponentSpec& c) {
  YAML::Node root;
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {  // a directory makes yaml-cpp's read throw ios_failure
    check.add(at, "component '" + c.name + "': params_file " + file + " cannot be read" +
                      (fs::is_directory(path, ec) ? " (a directory)" : ""));
    return;
  }
  const std::optional<YAML::Node> loaded = load_yaml_file(
      file,
      [&] { check.add(at, "component '" + c.name + "': params_file " + file + " cannot be read"); },
      [&](const std::string& loc, const std::string& msg) {
        check.add(loc, "YAML error: " + msg);
      });
  if (!loaded) return;
  root = *loaded;
  if (!root.IsMap()) {
    check.add(where(file, root.Mark()), "a parameter file must be a map of node names");
    return;
  }
  const std::string fqn = node_fqn(c.ns, c.name);
  const std::vector<std::string> wildcard = {"/**"};
  const std::vector<std::string> specific = {c.name, fqn, fqn.substr(1), "/**/" + c.name};
  bool matched = false;
  for (const auto* keys : {&wildcard, &specific}) {
    for (const auto& kv : root) {
      const std::string key = kv.first.Scalar();
      if (std::find(keys->begin(), keys->end(), key) == keys->end()) continue;
      matched = true;
      // subscripting a scalar or a sequence throws: the shape first
      const YAML::Node params = kv.second.IsMap() ? kv.second["ros__parameters"] : YAML::Node();
      if (!kv.second.IsMap() || !params || !params.IsMap()) {
        check.add(where(file, kv.second.Mark()),
                  "entry '" + key + "' must hold a 'ros__parameters' map");
        continue;
      }
      for (const auto& p : kv.second) {
        if (p.first.Scalar() != "ros__parameters") {
          check.add(where(file, p.first.Mark()),
                    "unknown key '" + p.first.Scalar() + "' (expected: ros__parameters)");
        }
      }
      if (param_names_ok(check, file, params)) c.params.set_map(params, file);
    }
  }
  if (!matched) {
    check.add(at, "component '" + c.name + "': params_file " + file + " has no entry for " + fqn +
                      " (nor /**)");
  }
}

// A replicated container's copy: its index (for "$(replica...)" in parameters) and the
// namespace its components are pushed into. A container without replicas is replica 0 of 1.
struct Replica {
  int index = 0;   // "$(replica)"
  int count = 1;   // the container's replicas ("$(replicas)")
  std::string ns;  // "/<container>_<index>" (a replicated container), else empty
};

// Whether `text` has something of the form "$( replica...".
bool has_substitution(const std::string& text) {
  static const std::regex start(R"(\$\(\s*replica)");
  return std::regex_search(text, start);
}

// "$(replica)", "$(replica * K)", "$(replica + B)", "$(replica * K + B)" and "$(replicas)" in
// `text`, replaced by their values for replica `r` (a container without replicas is replica 0 of
// 1); nothing when the text has a "$(replica" that is none of these.
std::optional<std::string> substitute(std::string text, const Replica& r) {
  for (std::size_t at; (at = text.find("$(replicas)")) != std::string::npos;)
    text.replace(at, 11, std::to_string(r.count));
  static const std::regex expr(
      R"(\$\(\s*replica\s*(?:\*\s*([0-9]{1,12})\s*)?(?:\+\s*([0-9]{1,12})\s*)?\))");
  std::string value;
  auto begin = text.cbegin();
  std::smatch m;
  while (std::regex_search(begin, text.cend(), m, expr)) {
    const int64_t k = m[1].matched ? std::stoll(m[1].str()) : 1;
    const int64_t b = m[2].matched ? std::stoll(m[2].str()) : 0;
    value.append(begin, m[0].first);
    value += std::to_string(static_cast<int64_t>(r.index) * k + b);
    begin = m[0].second;
  }
  value.append(begin, text.cend());
  if (has_substitution(value)) return std::nullopt;
  return value;
}

std::string substitution_problem(const std::string& text) {
  return "cannot read the substitution in '" + text +
         "' (expected $(replicas), $(replica), $(replica * K), $(replica + B) or "
         "$(replica * K + B))";
}

// The scalars of an inline params map with substitutions: each such parameter (dotted name)
// with its value after them, to be set over the file's text; the value reads as a plain YAML
// scalar (a number stays a number).
struct Substituted {
  std::string name, value, location;
};
void substitute_params(Checker& check, const YAML::Node& node, const Replica& r,
                       const std::string& prefix, std::vector<Substituted>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node)
      if (kv.first.IsScalar())
        substitute_params(check, kv.second, r, prefix + kv.first.Scalar() + ".", out);
    return;
  }
  if (node.IsSequence()) {
    for (const auto& item : node)
      if (item.IsScalar() && has_substitution(item.Scalar()))
        check.add(item, "$(replica...) is not substituted inside a list (a scalar parameter only)");
    return;
  }
  if (!node.IsScalar() || !has_substitution(node.Scalar())) return;
  if (const auto value = substitute(node.Scalar(), r)) {
    out.push_back({prefix.substr(0, prefix.size() - 1), *value, where(check.file(), node.Mark())});
  } else {
    check.add(node, substitution_problem(node.Scalar()));
  }
}

ComponentSpec parse_component(Checker& check, const YAML::Node& n, const fs::path& dir,
                              const PluginIndex& index, const Replica& replica) {
  ComponentSpec c;
  c.location = where(check.file(), n.Mark());
  if (!check.is_map(n, "a component")) return c;
  check.keys(n, {"plugin", "name", "namespace", "params_file", "params", "remap"}, "a component");
  c.plugin = check.string(n, "plugin", true, "component").value_or("");
  c.name = check.string(n, "name", true, "component").value_or("");
  if (!c.name.empty()) {
    if (std::string p = node_name_problem(c.name); !p.empty()) check.add(n["name"], p);
  }
  if (!c.plugin.empty() && !index.library_for(c.plugin)) {
    check.add(n["plugin"], unknown_plugin_message(c.plugin, index));
  }
  if (auto ns = check.string(n, "namespace", false, "component '" + c.name + "'")) {
    if (std::string p = namespace_problem(*ns); !p.empty()) {
      check.add(n["namespace"], p);
    } else {
      c.ns = *ns;
    }
  }
  if (!replica.ns.empty()) c.ns = c.ns == "/" ? replica.ns : replica.ns + c.ns;
  c.replica = replica.index;
  c.replicas = replica.count;
  if (auto pf = check.string(n, "params_file", false, "component '" + c.name + "'")) {
    const fs::path path = fs::path(*pf).is_absolute() ? fs::path(*pf) : dir / *pf;
    apply_params_file(check, n["params_file"], path, c);
  }
  if (const YAML::Node params = n["params"]) {
    if (check.is_map(params, "component '" + c.name + "': params") &&
        param_names_ok(check, check.file(), params)) {
      c.params.set_map(params, check.file());
      std::vector<Substituted> substituted;
      substitute_params(check, params, replica, "", substituted);
      for (const Substituted& v : substituted) {
        try {
          c.params.set(v.name, YAML::Load(v.value), v.location);
        } catch (const YAML::Exception& e) {
          check.add(v.location, "the substituted value '" + v.value + "' is not YAML: " + e.msg);
        }
      }
    }
  }
  if (const YAML::Node remap = n["remap"]) {
    if (check.is_map(remap, "component '" + c.name + "': remap")) {
      for (const auto& kv : remap) {
        if (!kv.second.IsScalar()) {
          check.add(kv.second, "remap targets must be topic names");
          continue;
        }
        try {
          c.remaps[resolve_topic(kv.first.Scalar(), c.ns, c.name)] =
              resolve_topic(kv.second.Scalar(), c.ns, c.name);
        } catch (const GraphError& e) {
          check.add(kv.first, std::string("remap: ") + e.what());
        }
      }
    }
  }
  return c;
}

// Records what a component declares, creating nothing.
class Describer final : public Backend {
 public:
  struct Declared {
    std::string topic;
    std::string type;  // ROS type
    bool publisher;
    std::string written;  // the name as the component wrote it
  };

  explicit Describer(const ComponentSpec& spec) : spec_(spec) {}
  bool describing() const override { return true; }
  WriterPort* create_writer(Context&, const EndpointRequest& r) override {
    declare(r, true);
    ports_.emplace_back(resolve(r.topic));
    return &ports_.back();
  }
  void create_reader(Context&, const EndpointRequest& r, SampleHandler) override {
    declare(r, false);
  }
  void create_serialized_reader(Context&, const SerializedRequest& r, SerializedHandler) override {
    declared.push_back({resolve(r.topic), ros_type(dds_type(r.type)), false, r.topic});
  }
  SerializedWriterPort& create_serialized_writer(Context&, const SerializedRequest& r) override {
    declared.push_back({resolve(r.topic), ros_type(dds_type(r.type)), true, r.topic});
    return null_serialized_;
  }
  void watch_topics(Context&, std::function<void(const TopicInfo&)>) override {}
  void create_timer(Context&, std::chrono::nanoseconds, ClockKind, std::function<void()>) override {
  }
  Time now(ClockKind) const override { return {}; }
  void request_shutdown(Context&, int) override {}
  void parameter_problem(Context&, const std::string& message) override {
    problems.push_back(message);
  }

  std::vector<Declared> declared;
  std::vector<std::string> problems;

 private:
  class NullPort final : public WriterPort {
   public:
    explicit NullPort(std::string topic) : topic_(std::move(topic)) {}
    void* loan(bool) override { throw GraphError("cannot publish while describing"); }
    void publish_loan(void*) override { throw GraphError("cannot publish while describing"); }
    void discard_loan(void*) noexcept override {}
    void publish_copy(const void*) override { throw GraphError("cannot publish while describing"); }
    std::size_t matched_readers() const override { return 0; }
    const std::string& topic() const override { return topic_; }
    bool wait_for_all_acked(std::chrono::nanoseconds) override { return true; }

   private:
    std::string topic_;
  };

  std::string resolve(const std::string& topic) const {
    return resolve_topic(topic, spec_.ns, spec_.name, spec_.remaps);
  }
  void declare(const EndpointRequest& r, bool publisher) {
    declared.push_back({resolve(r.topic), r.type->ros_name, publisher, r.topic});
  }

  class NullSerialized final : public SerializedWriterPort {
   public:
    void publish(const std::vector<uint8_t>&) override {
      throw GraphError("cannot publish while describing");
    }
    std::size_t matched_readers() const override { return 0; }
  };

  const ComponentSpec& spec_;
  std::deque<NullPort> ports_;
  NullSerialized null_serialized_;
};

void describe(Checker& check, Bringup& b, PluginLoader& loader) {
  for (ContainerSpec& cs : b.containers) {
    for (ComponentSpec& c : cs.components) {
      if (c.plugin.empty() || !loader.index().library_for(c.plugin)) continue;
      const std::string who = "component '" + c.name + "' (" + c.plugin + ")";
      Describer d(c);
      Parameters params = c.params;
      try {
        const ComponentFactory factory = loader.factory(c.plugin);
        Context ctx(d, c.name, c.ns, c.plugin, params, c.location);
        ComponentPtr object = factory(ctx);
      } catch (const std::exception& e) {
        // After a parameter problem the constructor ran on placeholders (zero values): what it
        // threw then follows from the problem already reported.
        if (d.problems.empty()) check.add(c.location, who + ": " + e.what());
      }
      for (const auto& p : d.problems) check.add_line(p);
      std::vector<std::string> declared;
      c.effective.clear();
      for (const auto& decl : params.declarations()) {  // each once, the last read's value
        declared.push_back(decl.name);
        c.effective.emplace_back(decl.name, decl.value);
      }
      for (const auto& name : params.undeclared()) {
        check.add(params.location(name), who + " does not declare parameter '" + name +
                                             "' (it declares: " + join(declared) + ")");
      }
      for (const auto& e : d.declared) {
        b.endpoints.push_back(
            {e.topic, e.type, e.publisher, cs.name, node_fqn(c.ns, c.name), e.written, c.location});
      }
    }
  }
}

void check_topics(Checker& check, Bringup& b) {
  std::map<std::string, const Endpoint*> first;
  std::map<std::string, std::set<std::string>> containers;
  std::set<std::string> reported;
  for (const Endpoint& e : b.endpoints) {
    containers[e.topic].insert(e.container);
    auto [it, inserted] = first.emplace(e.topic, &e);
    if (inserted || it->second->type == e.type) continue;
    const std::string key = e.topic + "|" + e.component;
    if (!reported.insert(key).second) continue;
    // Reported at the second component's entry, saying how each wrote the topic (a remap or a
    // namespace is what usually joins two names that were not meant to meet).
    const auto side = [](const Endpoint& x) {
      std::string out =
          x.component + (x.publisher ? " publishes it as " : " subscribes to it as ") + x.type;
      if (x.written != x.topic) out += " (its '" + x.written + "')";
      return out;
    };
    check.add(e.location.empty() ? b.file : e.location, "topic " + e.topic + ": " + side(e) +
                                                            ", but " + side(*it->second) + " at " +
                                                            it->second->location);
  }
  // Loans cross containers by data sharing, except where a container may die and come back
  // (`respawn`): a process killed while it holds a data-sharing notification's mutex leaves it
  // locked, and Fast DDS 2.9 then throws from the survivor's event thread (its heartbeat's
  // notify), which ends that process too (tests/sim/abort_test.sh: 2 runs in 5). Such a
  // container also leaves the shared-memory transport out (ContainerOptions::shared_memory):
  // those topics cross by UDP.
  std::set<std::string> supervised;
  for (const ContainerSpec& cs : b.containers)
    if (cs.respawn) supervised.insert(cs.name);
  for (ContainerSpec& cs : b.containers) {
    cs.shared_memory = !cs.respawn;
    for (const auto& [topic, names] : containers) {
      if (names.size() < 2 || !names.count(cs.name)) continue;
      if (std::any_of(names.begin(), names.end(),
                      [&](const std::string& n) { return supervised.count(n) > 0; }))
        continue;
      cs.shared_topics.insert(topic);
    }
  }
}

}  // namespace

Bringup load_bringup(const std::string& file, const std::vector<Override>& overrides,
                     const PluginIndex& index) {
  Bringup b;
  b.file = file;
  Checker check(file);
  YAML::Node root;
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw BringupError({file + ": cannot read the bringup file (a directory)"});
  root = load_yaml_file(  // both handlers throw
             file, [&] { throw BringupError({file + ": cannot read the bringup file"}); },
             [&](const std::string& loc, const std::string& msg) {
               throw BringupError({loc + ": YAML error: " + msg});
             })
             .value();
  if (!root.IsMap()) throw BringupError({file + ":1:1: a bringup must be a map"});
  const fs::path dir = fs::absolute(file).parent_path();

  // 1. Top level.
  check.keys(root, {"domain_id", "ros_distro", "localhost_only", "use_sim_time", "containers"},
             "the bringup");
  try {
    b.domain_id = static_cast<uint32_t>(
        check.integer(root, "domain_id", 0, 232, "bringup").value_or(domain_id_from_env()));
  } catch (const GraphError& e) {
    check.add(root, e.what());
  }
  if (auto d = check.string(root, "ros_distro", false, "bringup")) {
    if (*d == "jazzy") {
      b.distro = RosDistro::kJazzy;
    } else if (*d == "humble") {
      b.distro = RosDistro::kHumble;
    } else {
      check.add(root["ros_distro"], "ros_distro must be jazzy or humble, got '" + *d + "'");
    }
  }
  // true: loopback only, whatever the environment says; absent or false: the environment's
  // discovery (transport.hpp), checked here so that a bad variable is reported before a start
  b.localhost_only = check.boolean(root, "localhost_only", "bringup").value_or(false);
  try {
    (void)discovery_from_env();
  } catch (const GraphError& e) {
    check.add(root, e.what());
  }
  const bool sim_time = check.boolean(root, "use_sim_time", "bringup").value_or(false);

  // 2. Containers and their components.
  const YAML::Node containers = root["containers"];
  if (!containers || !containers.IsSequence() || containers.size() == 0) {
    check.add(containers ? containers : root, "'containers' must be a non-empty list");
  } else {
    for (const YAML::Node& cn : containers) {
      ContainerSpec cs;
      cs.location = where(file, cn.Mark());
      if (!check.is_map(cn, "a container")) continue;
      check.keys(
          cn,
          {"name", "threads", "wake", "on_error", "use_sim_time", "parameter_services", "respawn",
           "respawn_delay", "respawn_max_retries", "enclave", "replicas", "components"},
          "a container");
      cs.name = check.string(cn, "name", true, "container").value_or("");
      if (!cs.name.empty()) {
        if (std::string p = node_name_problem(cs.name); !p.empty()) {
          check.add(cn["name"], "container " + p);
        }
      }
      const std::string what = "container '" + cs.name + "'";
      cs.threads = static_cast<int>(check.integer(cn, "threads", 1, 64, what).value_or(1));
      if (auto w = check.string(cn, "wake", false, what)) {
        if (*w == "lazy") {
          cs.wake = Wake::kLazy;
        } else if (*w != "eager") {
          check.add(cn["wake"], "wake must be eager or lazy, got '" + *w + "'");
        }
      }
      if (auto e = check.string(cn, "on_error", false, what)) {
        if (*e == "continue") {
          cs.on_error = OnError::kContinue;
        } else if (*e != "shutdown") {
          check.add(cn["on_error"], "on_error must be shutdown or continue, got '" + *e + "'");
        }
      }
      cs.use_sim_time = check.boolean(cn, "use_sim_time", what).value_or(sim_time);
      cs.parameter_services = check.boolean(cn, "parameter_services", what).value_or(true);
      cs.respawn = check.boolean(cn, "respawn", what).value_or(false);
      cs.respawn_delay_s = check.number(cn, "respawn_delay", 0.0, 3600.0, what).value_or(0.0);
      cs.respawn_max_retries = static_cast<int>(
          check.integer(cn, "respawn_max_retries", -1, 1000000, what).value_or(-1));
      if (auto e = check.string(cn, "enclave", false, what)) cs.enclave = *e;
      const YAML::Node enclave_at = cn["enclave"] ? cn["enclave"] : cn;
      if (const std::string problem = enclave_name_problem(cs.enclave); !problem.empty()) {
        check.add(enclave_at, what + ": security: " + problem);
      } else {
        try {
          // Enforce: a container that could not start securely is an error now, not at launch
          const SecurityOptions security = security_from_env(cs.enclave);
          const std::string missing = missing_security_file(security);
          if (!missing.empty() && security.enforce)
            check.add(enclave_at, what + ": security is enforced and enclave '" + security.enclave +
                                      "' lacks " + missing);
        } catch (const GraphError& e) {  // an override with a problem of its own
          check.add(enclave_at, what + ": " + e.what());
        }
      }
      // replicas: N copies <name>_0 .. <name>_N-1, each component pushed into the namespace
      // /<name>_<i> (relative topic names move with it, absolute ones are shared), and
      // "$(replica...)" in its params replaced; N from the file or --set <name>.replicas=N.
      std::optional<int64_t> replicas = check.integer(cn, "replicas", 1, 1024, what);
      for (const Override& o : overrides) {
        if (o.param != "replicas" || o.component != cs.name) continue;
        try {
          replicas = YAML::Load(o.value).as<int64_t>();
        } catch (const YAML::Exception&) {
          replicas = 0;
        }
        if (*replicas < 1 || *replicas > 1024) {
          check.add("--set " + o.component + ".replicas=" + o.value,
                    "replicas must be an integer in [1, 1024]");
          replicas = 1;
        }
      }
      const YAML::Node comps = cn["components"];
      if (!comps || !comps.IsSequence() || comps.size() == 0) {
        check.add(comps ? comps : cn, what + ": 'components' must be a non-empty list");
        b.containers.push_back(std::move(cs));
        continue;
      }
      const int copies = replicas ? static_cast<int>(*replicas) : 1;
      for (int i = 0; i < copies; ++i) {
        ContainerSpec copy = cs;
        Replica r;
        if (replicas) {
          r.index = i;
          r.count = copies;
          copy.name = cs.name + "_" + std::to_string(i);
          r.ns = "/" + copy.name;
        }
        // a copy's problems are the first's, bar its substitutions: each is reported once
        Checker own(file);
        for (const YAML::Node& n : comps)
          copy.components.push_back(parse_component(i == 0 ? check : own, n, dir, index, r));
        for (const std::string& p : own.problems) check.add_line(p);
        b.containers.push_back(std::move(copy));
      }
    }
  }

  // 3. Unique names.
  std::map<std::string, std::string> seen_containers, seen_nodes;
  for (const ContainerSpec& cs : b.containers) {
    if (!cs.name.empty() && !seen_containers.emplace(cs.name, cs.location).second) {
      check.add(cs.location, "duplicate container name '" + cs.name + "' (first at " +
                                 seen_containers[cs.name] + ")");
    }
    for (const ComponentSpec& c : cs.components) {
      if (c.name.empty()) continue;
      const std::string fqn = node_fqn(c.ns, c.name);
      if (!seen_nodes.emplace(fqn, c.location).second) {
        check.add(c.location,
                  "duplicate component name " + fqn + " (first at " + seen_nodes[fqn] + ")");
      }
    }
  }

  // 4. Command-line overrides.
  // A component's name sets it in every container that has it (each replica of a replicated
  // one); its fully qualified name ("/actor_1/sim") sets one.
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const Override& o = overrides[i];
    const bool container_replicas =
        o.param == "replicas" && containers && containers.IsSequence() &&
        std::any_of(containers.begin(), containers.end(), [&](const YAML::Node& cn) {
          return cn.IsMap() && cn["name"] && cn["name"].IsScalar() &&
                 cn["name"].Scalar() == o.component;
        });
    if (container_replicas) continue;  // taken in 2.
    std::vector<ComponentSpec*> targets;
    for (ContainerSpec& cs : b.containers) {
      for (ComponentSpec& c : cs.components) {
        if (c.name == o.component || node_fqn(c.ns, c.name) == o.component) targets.push_back(&c);
      }
    }
    const std::string loc = "--set " + o.component + "." + o.param + "=" + o.value;
    if (targets.empty()) {
      check.add(loc, "no component named '" + o.component + "'");
      continue;
    }
    for (ComponentSpec* target : targets) {
      const std::optional<std::string> text =
          substitute(o.value, {target->replica, target->replicas, ""});
      if (!text) {
        check.add(loc, substitution_problem(o.value));
        break;
      }
      try {
        target->params.set(o.param, YAML::Load(*text), loc);
      } catch (const YAML::Exception& e) {
        check.add(loc, "value is not YAML: " + e.msg);
        break;
      }
    }
  }

  // 5. What each component declares (components with a known plugin).
  PluginLoader loader(index);
  describe(check, b, loader);
  check_topics(check, b);
  if (!check.problems.empty()) throw BringupError(check.problems);
  return b;
}

namespace {

// A double as YAML reads it back as a double, in YAML 1.1 (PyYAML) as in 1.2: format_double's
// text (the shortest that round-trips, always with a point: 1.0, not 1; 3.0e-05, not 3e-05,
// which YAML 1.1 reads as a string), and YAML's spelling of infinity and NaN.
std::string yaml_double(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  return format_double(x);
}

void emit_value(YAML::Emitter& out, const ParamValue& v) {
  auto str = [&](const std::string& x) { out << YAML::DoubleQuoted << x; };
  switch (type_of(v)) {
    case ParamType::kBool:
      out << (std::get<bool>(v) ? "true" : "false");
      break;
    case ParamType::kInt:
      out << std::to_string(std::get<int64_t>(v));
      break;
    case ParamType::kDouble:
      out << yaml_double(std::get<double>(v));
      break;
    case ParamType::kString:
      str(std::get<std::string>(v));
      break;
    case ParamType::kIntArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (int64_t x : std::get<std::vector<int64_t>>(v)) out << std::to_string(x);
      out << YAML::EndSeq;
      break;
    case ParamType::kDoubleArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (double x : std::get<std::vector<double>>(v)) out << yaml_double(x);
      out << YAML::EndSeq;
      break;
    case ParamType::kStringArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (const std::string& x : std::get<std::vector<std::string>>(v)) str(x);
      out << YAML::EndSeq;
      break;
  }
}

// A tree of dotted names: leaves hold a value, inner nodes their children in first-seen order
// (keys[i] names children[i]; a vector of the incomplete type itself, which std::vector allows).
struct ParamTree {
  const ParamValue* value = nullptr;
  std::vector<std::string> keys;
  std::vector<ParamTree> children;
  ParamTree& child(const std::string& key);
};

ParamTree& ParamTree::child(const std::string& key) {
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i] == key) return children[i];
  keys.push_back(key);
  return children.emplace_back();
}

void emit_tree(YAML::Emitter& out, const ParamTree& t) {
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < t.keys.size(); ++i) {
    out << YAML::Key << t.keys[i] << YAML::Value;
    if (t.children[i].value)
      emit_value(out, *t.children[i].value);
    else
      emit_tree(out, t.children[i]);
  }
  out << YAML::EndMap;
}

}  // namespace

std::string to_param_file(const Bringup& b) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const ContainerSpec& cs : b.containers) {
    for (const ComponentSpec& c : cs.components) {
      ParamTree tree;
      const std::string fqn = node_fqn(c.ns, c.name);
      auto unwritable = [&](const std::string& name) {
        return GraphError("to_param_file: " + fqn + "'s parameter '" + name +
                          "' has a value and parameters under it; a parameter file holds one");
      };
      for (const auto& [name, value] : c.effective) {
        ParamTree* t = &tree;
        std::size_t from = 0;
        for (std::size_t dot; (dot = name.find('.', from)) != std::string::npos; from = dot + 1) {
          t = &t->child(name.substr(from, dot - from));
          if (t->value) throw unwritable(name.substr(0, dot));
        }
        t = &t->child(name.substr(from));
        if (!t->children.empty()) throw unwritable(name);
        t->value = &value;
      }
      out << YAML::Key << fqn << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "ros__parameters" << YAML::Value;
      emit_tree(out, tree);
      out << YAML::EndMap;
    }
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string to_dot(const Bringup& b) {
  std::ostringstream s;
  auto quote = [](const std::string& x) { return "\"" + x + "\""; };
  s << "digraph iahrl {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
  int cluster = 0;
  for (const ContainerSpec& cs : b.containers) {
    s << "  subgraph cluster_" << cluster++ << " {\n    label=" << quote("container " + cs.name)
      << ";\n    style=rounded;\n";
    for (const ComponentSpec& c : cs.components) {
      const std::string fqn = node_fqn(c.ns, c.name);
      s << "    " << quote("node:" + fqn) << " [shape=box, label=" << quote(fqn + "\\n" + c.plugin)
        << "];\n";
    }
    s << "  }\n";
  }
  std::map<std::string, std::string> topics;
  for (const Endpoint& e : b.endpoints) topics[e.topic] = e.type;
  for (const auto& [topic, type] : topics) {
    s << "  " << quote("topic:" + topic) << " [shape=ellipse, label=" << quote(topic + "\\n" + type)
      << "];\n";
  }
  for (const Endpoint& e : b.endpoints) {
    if (e.publisher) {
      s << "  " << quote("node:" + e.component) << " -> " << quote("topic:" + e.topic) << ";\n";
    } else {
      s << "  " << quote("topic:" + e.topic) << " -> " << quote("node:" + e.component) << ";\n";
    }
  }
  s << "}\n";
  return s.str();
}

}  // namespace iahrl::graph
