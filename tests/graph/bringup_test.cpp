// Bringup validation: every malformed file of bringup_corpus/ fails with exactly the problems its
// "# expect:" lines name (file:line:col: message), and the project's own graphs pass.

#include <unistd.h>

#include <filesystem>
#include <limits>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/loader.hpp"

namespace {

namespace fs = std::filesystem;
using namespace iahrl::graph;

std::vector<std::string> expectations(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  std::string line;
  const std::string tag = "# expect: ";
  while (std::getline(in, line)) {
    if (line.rfind(tag, 0) == 0) out.push_back(line.substr(tag.size()));
  }
  return out;
}

std::vector<std::string> problems_of(const std::string& file,
                                     const std::vector<Override>& overrides = {}) {
  try {
    load_bringup(file, overrides, PluginIndex::load_default());
  } catch (const BringupError& e) {
    return e.problems();
  }
  return {};
}

TEST(Bringup, EveryMalformedFileFailsWithItsExpectedProblems) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(IAHRL_CORPUS_DIR)) {
    const fs::path path = entry.path();
    if (path.extension() != ".yaml" || path.string().ends_with(".params.yaml")) continue;
    ++files;
    const auto expected = expectations(path);
    ASSERT_FALSE(expected.empty()) << path << " has no '# expect:' line";
    const auto problems = problems_of(path.string());
    std::string all;
    for (const auto& p : problems) all += "\n  " + p;
    EXPECT_EQ(problems.size(), expected.size()) << path.filename() << " reported:" << all;
    for (const auto& want : expected) {
      const bool found = std::any_of(problems.begin(), problems.end(), [&](const std::string& p) {
        return p.find(want) != std::string::npos;
      });
      EXPECT_TRUE(found) << path.filename() << ": no problem contains\n  " << want
                         << "\nreported:" << all;
    }
    for (const auto& p : problems) {
      EXPECT_TRUE(p.find(path.parent_path().string()) == 0) << "not located in a file: " << p;
    }
  }
  EXPECT_GE(files, 12);
}

TEST(Bringup, ProjectGraphsAreValid) {
  for (const char* dir : {"/bringup", "/bringup/train", "/tests/bringup"}) {
    for (const auto& entry : fs::directory_iterator(std::string(IAHRL_SOURCE_DIR) + dir)) {
      if (entry.path().extension() != ".yaml") continue;
      EXPECT_EQ(problems_of(entry.path().string()), std::vector<std::string>{}) << entry.path();
    }
  }
}

TEST(Bringup, OverridesApplyAndAreChecked) {
  const std::string demo = std::string(IAHRL_SOURCE_DIR) + "/bringup/talker_listener.yaml";
  const Bringup b =
      load_bringup(demo, {parse_override("talker.rate_hz=50.0")}, PluginIndex::load_default());
  Parameters p = b.containers[0].components[0].params;
  EXPECT_DOUBLE_EQ(p.require<double>("rate_hz"), 50.0);
  EXPECT_EQ(p.location("rate_hz"), "--set talker.rate_hz=50.0");

  const auto bad =
      problems_of(demo, {parse_override("talker.rate_hz=fast"), parse_override("nobody.x=1"),
                         parse_override("listener.nope=1")});
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_NE(bad[0].find("no component named 'nobody'"), std::string::npos);
  EXPECT_NE(bad[1].find("--set talker.rate_hz=fast: component 'talker' (demo::Talker): "
                        "parameter 'rate_hz' must be of type double"),
            std::string::npos);
  EXPECT_NE(bad[2].find("does not declare parameter 'nope'"), std::string::npos);
  EXPECT_THROW(parse_override("no_equals_sign"), BringupError);
  EXPECT_THROW(parse_override("nodot=1"), BringupError);
}

TEST(Bringup, RecordsEndpointsAndTopicsThatCrossContainers) {
  const std::string file = std::string(IAHRL_SOURCE_DIR) + "/tests/bringup/two_containers.yaml";
  const Bringup b = load_bringup(file, {}, PluginIndex::load_default());
  ASSERT_EQ(b.containers.size(), 2u);
  EXPECT_TRUE(b.containers[0].shared_topics.count("/ping"));
  EXPECT_TRUE(b.containers[1].shared_topics.count("/ping"));
  const std::string dot = to_dot(b);
  EXPECT_NE(dot.find("\"node:/talker\" -> \"topic:/ping\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"topic:/ping\" -> \"node:/listener\""), std::string::npos) << dot;
}

// A container that may be respawned shares no topic by data sharing (and leaves the shared-memory
// transport out, container.cpp): a peer killed holding a data-sharing mutex took the survivor
// with it (tests/sim/abort_test.sh).
TEST(Bringup, RespawnedContainersShareNoTopicByDataSharing) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("iahrl_respawn_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "containers:\n"
                         "  - name: source\n"
                         "    components:\n"
                         "      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}\n"
                         "  - name: sink\n"
                         "    respawn: true\n"
                         "    components:\n"
                         "      - {plugin: demo::Listener, name: listener, params: {expect: 5}}\n";
  const Bringup b = load_bringup(file.string(), {}, PluginIndex::load_default());
  std::filesystem::remove(file);
  ASSERT_EQ(b.containers.size(), 2u);
  EXPECT_TRUE(b.containers[1].respawn);
  EXPECT_TRUE(b.containers[0].shared_topics.empty()) << "/ping touches the respawned container";
  EXPECT_TRUE(b.containers[1].shared_topics.empty());
  EXPECT_TRUE(b.containers[0].shared_memory);
  EXPECT_FALSE(b.containers[1].shared_memory) << "a respawned container leaves SHM out";
}

// `replicas: N`: N containers <name>_<i>, their components pushed into /<name>_<i> (relative
// topics with them), "$(replica...)" substituted (a container without replicas is replica 0 of
// 1); the count and parameters set from the command line (a name reaches every replica, a fully
// qualified name one, a substitution per replica).
TEST(Bringup, ReplicatedContainersAreNamedPushedAndSubstituted) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("iahrl_replicas_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "containers:\n"
                         "  - name: source\n"
                         "    components:\n"
                         "      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}\n"
                         "  - name: pair\n"
                         "    replicas: 3\n"
                         "    components:\n"
                         "      - plugin: demo::Listener\n"
                         "        name: listener\n"
                         "        params: {expect: $(replica * 10 + 2), log_level: info}\n";
  const PluginIndex& index = PluginIndex::load_default();
  const Bringup b = load_bringup(file.string(), {}, index);
  ASSERT_EQ(b.containers.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    const ContainerSpec& c = b.containers[static_cast<std::size_t>(i + 1)];
    EXPECT_EQ(c.name, "pair_" + std::to_string(i));
    ASSERT_EQ(c.components.size(), 1u);
    EXPECT_EQ(c.components[0].ns, "/pair_" + std::to_string(i));
    Parameters p = c.components[0].params;
    EXPECT_EQ(p.require<int64_t>("expect"), i * 10 + 2);
    EXPECT_NE(p.location("expect").find(":10:"), std::string::npos) << p.location("expect");
  }
  const auto readers = std::count_if(b.endpoints.begin(), b.endpoints.end(), [](const Endpoint& e) {
    return e.topic == "/pair_1/ping" && !e.publisher;
  });
  EXPECT_EQ(readers, 1) << "a relative topic moves with the replica's namespace";

  const Bringup two =
      load_bringup(file.string(),
                   {parse_override("pair.replicas=2"), parse_override("listener.expect=9"),
                    parse_override("/pair_1/listener.log_level=warn")},
                   index);
  ASSERT_EQ(two.containers.size(), 3u);
  Parameters p0 = two.containers[1].components[0].params;
  Parameters p1 = two.containers[2].components[0].params;
  EXPECT_EQ(p0.require<int64_t>("expect"), 9);
  EXPECT_EQ(p1.require<int64_t>("expect"), 9);
  EXPECT_EQ(p0.require<std::string>("log_level"), "info");
  EXPECT_EQ(p1.require<std::string>("log_level"), "warn");
  const Bringup seeds =
      load_bringup(file.string(), {parse_override("listener.expect=$(replica * 100 + 7)")}, index);
  EXPECT_EQ(Parameters(seeds.containers[3].components[0].params).require<int64_t>("expect"), 207)
      << "an override substituted per replica";

  const auto bad = problems_of(file.string(), {parse_override("pair.replicas=0")});
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].find("replicas must be an integer in [1, 1024]"), std::string::npos) << bad[0];
  std::ofstream(file)
      << "containers:\n"
         "  - name: one\n"
         "    components:\n"
         "      - {plugin: demo::Listener, name: a, params: {expect: $(replica)}}\n"
         "  - name: many\n"
         "    replicas: 2\n"
         "    components:\n"
         "      - {plugin: demo::Listener, name: b, params: {expect: $(replica*)}}\n";
  const auto wrong = problems_of(file.string());
  std::filesystem::remove(file);
  std::string all;
  for (const auto& w : wrong) all += "\n  [" + w + "]";
  ASSERT_EQ(wrong.size(), 2u) << all;  // also as the type error it leaves
  EXPECT_NE(wrong[0].find(":8:60: cannot read the substitution in '$(replica*)'"),
            std::string::npos)
      << wrong[0];
}

// A container's enclave: a ROS 2 enclave name, and with security enforced its keystore files must
// exist before anything starts (iahrl graph --check says so with the line).
TEST(Bringup, EnclavesAreCheckedAndEnforcedSecurityNeedsTheirFiles) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("iahrl_enclave_" + std::to_string(::getpid()) + ".yaml");
  auto write = [&](const std::string& enclave) {
    std::ofstream(file)
        << "containers:\n"
           "  - name: main\n"
           "    enclave: "
        << enclave
        << "\n"
           "    components:\n"
           "      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}\n";
  };
  write("/robot/sim");
  EXPECT_EQ(load_bringup(file.string(), {}, PluginIndex::load_default()).containers[0].enclave,
            "/robot/sim");
  write("robot");
  try {
    load_bringup(file.string(), {}, PluginIndex::load_default());
    ADD_FAILURE() << "an enclave without its leading / was accepted";
  } catch (const BringupError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_NE(e.problems()[0].find(":3:"), std::string::npos) << e.problems()[0];
    EXPECT_NE(e.problems()[0].find("starts with '/'"), std::string::npos) << e.problems()[0];
  }
  write("/robot/sim");
  struct SecurityEnv {  // set for this test only, whatever it ends with
    SecurityEnv() {
      ::setenv("ROS_SECURITY_ENABLE", "true", 1);
      ::setenv("ROS_SECURITY_STRATEGY", "Enforce", 1);
      ::setenv("ROS_SECURITY_KEYSTORE", "/nonexistent/keystore", 1);
    }
    ~SecurityEnv() {
      ::unsetenv("ROS_SECURITY_ENABLE");
      ::unsetenv("ROS_SECURITY_STRATEGY");
      ::unsetenv("ROS_SECURITY_KEYSTORE");
    }
  } env;
  try {
    load_bringup(file.string(), {}, PluginIndex::load_default());
    ADD_FAILURE() << "a missing keystore was accepted under Enforce";
  } catch (const BringupError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_NE(e.problems()[0].find("/nonexistent/keystore/enclaves/robot/sim/"), std::string::npos)
        << e.problems()[0];
  }
  ::setenv("ROS_SECURITY_STRATEGY", "Permissive", 1);
  EXPECT_NO_THROW(load_bringup(file.string(), {}, PluginIndex::load_default()));
  std::filesystem::remove(file);
}

TEST(Bringup, ParameterFilesFollowTheRos2Format) {
  const fs::path dir = fs::temp_directory_path() / ("iahrl_params_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "p.yaml") << "/**:\n  ros__parameters:\n    count: 7\n"
                                   "talker:\n  ros__parameters:\n    rate_hz: 3.0\n";
  std::ofstream(dir / "g.yaml")
      << "containers:\n  - name: c\n    components:\n"
         "      - {plugin: demo::Talker, name: talker, params_file: p.yaml,"
         " params: {count: 9}}\n";
  const Bringup b = load_bringup((dir / "g.yaml").string(), {}, PluginIndex::load_default());
  Parameters p = b.containers[0].components[0].params;
  EXPECT_DOUBLE_EQ(p.require<double>("rate_hz"), 3.0);
  EXPECT_EQ(p.require<int64_t>("count"), 9);  // inline params override the file
  EXPECT_NE(p.location("rate_hz").find("p.yaml:6:14"), std::string::npos) << p.location("rate_hz");
  fs::remove_all(dir);
}

// Every kind of value as the parameter file writes it: doubles with a point in the mantissa (YAML
// 1.1 readers such as PyYAML read 3e-05 as a string), YAML's infinities and NaN, strings quoted
// (a string "1" or "true" stays a string), arrays in flow style, dotted names nested; a name with
// a value and parameters under it is refused, in either order.
TEST(Bringup, ParameterFilesWriteEveryValueSoThatItReadsBackWithItsType) {
  const double inf = std::numeric_limits<double>::infinity();
  ComponentSpec c;
  c.name = "n";
  c.effective = {{"one", 1.0},
                 {"small", 3e-4},
                 {"tiny", 3e-5},
                 {"big", 1e20},
                 {"negative_zero", -0.0},
                 {"nan", std::numeric_limits<double>::quiet_NaN()},
                 {"inf", inf},
                 {"minus_inf", -inf},
                 {"number_text", std::string("1")},
                 {"bool_text", std::string("true")},
                 {"empty_text", std::string()},
                 {"no_ints", std::vector<int64_t>{}},
                 {"doubles", std::vector<double>{1.0, 2.5e-5}},
                 {"texts", std::vector<std::string>{"a b", "2"}},
                 {"flag", true},
                 {"count", int64_t{-7}},
                 {"group.x", int64_t{3}},
                 {"group.y", 0.5}};
  Bringup b;
  b.containers.emplace_back().components.push_back(c);
  const std::string text = to_param_file(b);
  for (const char* want :
       {"/n:\n  ros__parameters:\n", "    one: 1.0\n", "    small: 0.0003\n", "    tiny: 3.0e-05\n",
        "    big: 1.0e+20\n", "    negative_zero: -0.0\n", "    nan: .nan\n", "    inf: .inf\n",
        "    minus_inf: -.inf\n", "    number_text: \"1\"\n", "    bool_text: \"true\"\n",
        "    empty_text: \"\"\n", "    no_ints: []\n", "    doubles: [1.0, 2.5e-05]\n",
        "    texts: [\"a b\", \"2\"]\n", "    flag: true\n", "    count: -7\n",
        "    group:\n      x: 3\n      y: 0.5\n"})
    EXPECT_NE(text.find(want), std::string::npos) << "no '" << want << "' in\n" << text;
  const YAML::Node p = YAML::Load(text)["/n"]["ros__parameters"];
  EXPECT_EQ(p["small"].as<double>(), 3e-4);
  EXPECT_EQ(p["tiny"].as<double>(), 3e-5);
  EXPECT_EQ(p["big"].as<double>(), 1e20);
  EXPECT_EQ(p["doubles"][1].as<double>(), 2.5e-5);
  EXPECT_EQ(p["group"]["y"].as<double>(), 0.5);

  const std::vector<std::vector<std::string>> orders = {{"a", "a.b"}, {"a.b", "a"}};
  for (const auto& pair : orders) {
    c.effective = {{pair[0], int64_t{1}}, {pair[1], int64_t{2}}};
    Bringup conflict;
    conflict.containers.emplace_back().components.push_back(c);
    EXPECT_THROW(to_param_file(conflict), GraphError) << pair[0] << " then " << pair[1];
  }
}

// `iahrl graph FILE --params`: every declared parameter with its value in effect (defaults,
// files, entries, overrides), written as a ROS 2 parameter file that, read back as every
// component's params_file, gives each parameter the same value and type.
TEST(Bringup, EffectiveParametersRoundTripThroughAParameterFile) {
  const std::string file = std::string(IAHRL_SOURCE_DIR) + "/bringup/train/three_way_iahrl.yaml";
  const Bringup b =
      load_bringup(file, {parse_override("decision.sac.gamma=0.995")}, PluginIndex::load_default());
  const ComponentSpec* decision = nullptr;
  for (const ComponentSpec& c : b.containers[0].components)
    if (c.name == "decision") decision = &c;
  ASSERT_NE(decision, nullptr);
  auto value = [&](const std::string& name) -> const ParamValue* {
    for (const auto& [n, v] : decision->effective)
      if (n == name) return &v;
    return nullptr;
  };
  ASSERT_NE(value("sac.gamma"), nullptr);
  EXPECT_EQ(*value("sac.gamma"), ParamValue(0.995)) << "the override";
  ASSERT_NE(value("sac.batch"), nullptr) << "a default no file sets";
  EXPECT_EQ(type_of(*value("sac.batch")), ParamType::kInt);
  ASSERT_NE(value("policy"), nullptr);
  EXPECT_EQ(*value("policy"), ParamValue(std::string("iahrl"))) << "the entry's params";

  const std::string dump = to_param_file(b);
  EXPECT_NE(dump.find("/decision:\n  ros__parameters:\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("    sac:\n"), std::string::npos) << "dotted names nest\n" << dump;
  EXPECT_NE(dump.find("gamma: 0.995\n"), std::string::npos) << dump;

  const fs::path dir = fs::temp_directory_path() / ("iahrl_params_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "all.yaml") << dump;
  // The same graph with every component's parameters from the dump alone.
  YAML::Node root = YAML::LoadFile(file);
  for (YAML::Node container : root["containers"]) {
    for (YAML::Node c : container["components"]) {
      c.remove("params");
      c["params_file"] = (dir / "all.yaml").string();
    }
  }
  std::ofstream(dir / "graph.yaml") << YAML::Dump(root) << "\n";
  const Bringup again =
      load_bringup((dir / "graph.yaml").string(), {}, PluginIndex::load_default());
  fs::remove_all(dir);
  ASSERT_EQ(again.containers.size(), b.containers.size());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < b.containers.size(); ++i) {
    ASSERT_EQ(again.containers[i].components.size(), b.containers[i].components.size());
    for (std::size_t j = 0; j < b.containers[i].components.size(); ++j) {
      const auto& want = b.containers[i].components[j].effective;
      const auto& got = again.containers[i].components[j].effective;
      EXPECT_FALSE(want.empty()) << b.containers[i].components[j].name;
      EXPECT_EQ(got, want) << b.containers[i].components[j].name;
      compared += want.size();
    }
  }
  EXPECT_GT(compared, 100u);
  EXPECT_EQ(to_param_file(again), dump);
}

}  // namespace
