// iahrl: launch and inspect component graphs.

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.hpp"
#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/container.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/loader.hpp"

namespace {

constexpr const char* kUsage = R"(usage: iahrl <command> ...

  launch FILE [--set component.param=value]... [--record BAG]
                                                 start the bringup's containers (--record: every
                                                 topic into the bag BAG, recorded in process by
                                                 the first container)
  graph FILE --check [--set ...]                 validate a bringup, start nothing
  graph FILE --dot [OUT] [--set ...]             write the graph for Graphviz (stdout or OUT)
  graph FILE --params [OUT] [--set ...]          every component's parameters in effect, as a
                                                 ROS 2 parameter file (ros2 param dump's format)
  container FILE NAME [--set ...]                run one container of a bringup in this process
  plugins                                        list the component classes this build provides
  node list [--wait S]                           nodes on the domain (ours and ROS 2's)
  topic list [-t] [--wait S]                     topics on the domain, with -t their types
  topic echo TOPIC [--count N] [--timeout S] [--full]
  topic hz TOPIC [--duration S] [--timeout S]
  param list NODE | get NODE NAME | describe NODE NAME | set NODE NAME VALUE [--timeout S]
                                                 a node's parameters (its ROS 2 parameter
                                                 services); VALUE as YAML: 1, 0.5, true, [1, 2]
  bag record OUT [TOPIC...] [--regex R] [--compression zstd|lz4|none] [--duration S]
                 [--chunk-size BYTES]               record topics into a bag directory
  bag info BAG                                      topics, types, counts, duration, size
  bag play BAG [--rate R] [--loop] [--topics T...] [--delay S] [--no-clock]
  bag reindex BAG                                   rebuild the summary of a killed recording
  bag echo BAG [TOPIC...] [--json] [--full]         print the recorded messages (YAML, or one
                                                    JSON object per line: topic, type, times, msg)
  shm list [--leftover]                             Fast DDS's files in /dev/shm, each in use,
                                                    left behind by a process that is gone, or
                                                    abandoned half made (a segment with no lock)
  security create_keystore DIR                      a DDS Security keystore as ROS 2's
                                                    `ros2 security` makes it (CA, signed
                                                    governance); ROS_SECURITY_KEYSTORE=DIR,
                                                    ROS_SECURITY_ENABLE=true use it
  security create_enclave DIR NAME                  an enclave (NAME as /sim): its identity and
                                                    permissions for every topic, signed
  security list_enclaves DIR                        the keystore's enclaves
  security generate_policy FILE [--set ...]         the least-privilege policy of a bringup
                                                    (SROS2's policy XML, on stdout): each
                                                    container's enclave gets the topics its
                                                    components publish and subscribe
  security create_permission DIR NAME POLICY        the enclave's permissions from a policy
  shm clean [--min-age S]                           remove the ones left behind (at least S old,
                                                    default 2)

With ROS_SECURITY_ENABLE=true every participant uses its enclave's files under
ROS_SECURITY_KEYSTORE; --enclave NAME picks the enclave of node, topic, param and bag commands.
The domain is ROS_DOMAIN_ID (default 0). Discovery as ROS 2 Jazzy's:
ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (default) | LOCALHOST | OFF and ROS_STATIC_PEERS="a;b";
ROS_LOCALHOST_ONLY=1 keeps every participant on 127.0.0.1.
Exit codes: 0 ok, 1 a failure at run time, 2 bad usage or an invalid bringup.
)";

int usage() {
  std::fputs(kUsage, stderr);
  return 2;
}

struct Args {
  std::vector<std::string> positional;
  std::vector<std::string> sets;
  std::vector<std::string> flags;
  std::map<std::string, std::string> values;
};

// Flags that take a value.
bool takes_value(const std::string& f) {
  return f == "--set" || f == "--wait" || f == "--count" || f == "--timeout" || f == "--duration" ||
         f == "--regex" || f == "--compression" || f == "--rate" || f == "--delay" ||
         f == "--chunk-size" || f == "--record" || f == "--min-age" || f == "--enclave";
}

Args parse(int argc, char** argv, int from) {
  Args a;
  for (int i = from; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("-", 0) == 0 && s.size() > 1) {
      if (takes_value(s)) {
        if (i + 1 >= argc) throw iahrl::graph::GraphError(s + " needs a value");
        (s == "--set" ? a.sets.emplace_back() : a.values[s]) = argv[++i];
      } else {
        a.flags.push_back(s);
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

bool has(const Args& a, const char* flag) {
  return std::find(a.flags.begin(), a.flags.end(), flag) != a.flags.end();
}

double number(const Args& a, const char* key, double fallback) {
  auto it = a.values.find(key);
  return it == a.values.end() ? fallback : std::stod(it->second);
}

std::vector<iahrl::graph::Override> overrides(const Args& a) {
  std::vector<iahrl::graph::Override> out;
  for (const auto& s : a.sets) out.push_back(iahrl::graph::parse_override(s));
  return out;
}

int run(int argc, char** argv) {
  using namespace iahrl;
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const Args a = parse(argc, argv, 2);
  // --enclave NAME: this command's participants use that enclave's security files (as
  // ROS_SECURITY_ENCLAVE_OVERRIDE; ros2's --enclave)
  if (auto e = a.values.find("--enclave"); e != a.values.end())
    ::setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", e->second.c_str(), 1);
  auto text_of = [&](const char* k) {
    auto it = a.values.find(k);
    return it == a.values.end() ? std::string() : it->second;
  };
  if (cmd == "launch" && a.positional.size() == 1)
    return cli::launch(a.positional[0], a.sets, text_of("--record"));
  if (cmd == "graph" && a.positional.size() >= 1 &&
      (has(a, "--check") || has(a, "--dot") || has(a, "--params"))) {
    const auto index = graph::PluginIndex::load_default();
    const graph::Bringup b = graph::load_bringup(a.positional[0], overrides(a), index);
    if (has(a, "--dot") || has(a, "--params")) {
      const std::string text = has(a, "--dot") ? graph::to_dot(b) : graph::to_param_file(b);
      if (a.positional.size() == 2) {
        std::ofstream f(a.positional[1]);
        f << text;
        if (!f.flush()) throw std::runtime_error("cannot write " + a.positional[1]);
      } else {
        std::fputs(text.c_str(), stdout);
      }
      return 0;
    }
    std::size_t n = 0;
    for (const auto& c : b.containers) n += c.components.size();
    std::printf("%s: ok (%zu containers, %zu components, %zu endpoints)\n", b.file.c_str(),
                b.containers.size(), n, b.endpoints.size());
    return 0;
  }
  if (cmd == "container" && a.positional.size() == 2) {
    const auto index = graph::PluginIndex::load_default();
    graph::Bringup b = graph::load_bringup(a.positional[0], overrides(a), index);
    if (const std::string rec = text_of("--record"); !rec.empty())
      cli::add_recorder(b, rec, a.positional[1]);
    return graph::run_container(b, a.positional[1], index);
  }
  if (cmd == "plugins") {
    const auto index = graph::PluginIndex::load_default();
    for (const auto& c : index.classes()) {
      std::printf("%s\t%s\n", c.c_str(), index.library_for(c)->c_str());
    }
    return 0;
  }
  const double wait = number(a, "--wait", 2.0);
  if (cmd == "node" && a.positional == std::vector<std::string>{"list"}) {
    return cli::node_list(wait);
  }
  if (cmd == "param" && a.positional.size() >= 2) {
    const std::vector<std::string> rest(a.positional.begin() + 2, a.positional.end());
    const int rc = cli::param(a.positional[0], a.positional[1], rest, number(a, "--timeout", 5));
    if (rc != 2) return rc;
  }
  if (cmd == "topic" && !a.positional.empty()) {
    const std::string verb = a.positional[0];
    if (verb == "list" && a.positional.size() == 1) return cli::topic_list(wait, has(a, "-t"));
    if (verb == "echo" && a.positional.size() == 2) {
      return cli::topic_echo(a.positional[1], static_cast<int>(number(a, "--count", 0)),
                             number(a, "--timeout", 10), has(a, "--full"));
    }
    if (verb == "hz" && a.positional.size() == 2) {
      return cli::topic_hz(a.positional[1], number(a, "--duration", 0), number(a, "--timeout", 10));
    }
  }
  if (cmd == "security" && !a.positional.empty()) {
    const std::string& verb = a.positional[0];
    if (verb == "create_keystore" && a.positional.size() == 2)
      return cli::security_create_keystore(a.positional[1]);
    if (verb == "create_enclave" && a.positional.size() == 3)
      return cli::security_create_enclave(a.positional[1], a.positional[2]);
    if (verb == "list_enclaves" && a.positional.size() == 2)
      return cli::security_list_enclaves(a.positional[1]);
    if (verb == "create_permission" && a.positional.size() == 4)
      return cli::security_create_permission(a.positional[1], a.positional[2], a.positional[3]);
    if (verb == "generate_policy" && a.positional.size() == 2) {
      const auto index = graph::PluginIndex::load_default();
      return cli::security_generate_policy(
          graph::load_bringup(a.positional[1], overrides(a), index));
    }
  }
  if (cmd == "shm" && a.positional.size() == 1) {
    if (a.positional[0] == "list") return cli::shm_list(has(a, "--leftover"));
    if (a.positional[0] == "clean") return cli::shm_clean(number(a, "--min-age", 2.0));
  }
  if (cmd == "bag" && a.positional.size() >= 2) {
    const std::string verb = a.positional[0];
    const std::string bag = a.positional[1];
    const std::vector<std::string> rest(a.positional.begin() + 2, a.positional.end());
    auto text = [&](const char* k, const char* d) {
      auto it = a.values.find(k);
      return it == a.values.end() ? std::string(d) : it->second;
    };
    if (verb == "record") {
      return cli::bag_record(bag, rest, text("--regex", ""), text("--compression", "zstd"),
                             number(a, "--duration", 0),
                             static_cast<int64_t>(number(a, "--chunk-size", 1 << 20)));
    }
    if (verb == "info" && rest.empty()) return cli::bag_info(bag);
    if (verb == "reindex" && rest.empty()) return cli::bag_reindex(bag);
    if (verb == "echo") return cli::bag_echo(bag, rest, has(a, "--json"), has(a, "--full"));
    if (verb == "play") {
      std::vector<std::string> topics;
      if (has(a, "--topics")) topics = rest;
      return cli::bag_play(bag, number(a, "--rate", 1.0), has(a, "--loop"), topics,
                           number(a, "--delay", 1.0), !has(a, "--no-clock"));
    }
  }
  return usage();
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const iahrl::graph::BringupError& e) {
    for (const auto& p : e.problems()) std::fprintf(stderr, "%s\n", p.c_str());
    std::fprintf(stderr, "iahrl: %zu problem%s; nothing started\n", e.problems().size(),
                 e.problems().size() == 1 ? "" : "s");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iahrl: %s\n", e.what());
    return 1;
  }
}
