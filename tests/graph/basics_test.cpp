// Names, parameters and the executor: the framework's pure parts.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "iahrl/graph/atomic_file.hpp"
#include "iahrl/graph/crc32.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/executor.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/params.hpp"
#include "iahrl/testing/harness.hpp"

namespace {

using namespace iahrl::graph;
using namespace std::chrono_literals;

TEST(Naming, ResolvesRelativePrivateAndAbsoluteNames) {
  EXPECT_EQ(resolve_topic("/sim/ego", "/ns", "node"), "/sim/ego");
  EXPECT_EQ(resolve_topic("chatter", "/", "talker"), "/chatter");
  EXPECT_EQ(resolve_topic("chatter", "/robot", "talker"), "/robot/chatter");
  EXPECT_EQ(resolve_topic("~/output/x", "/robot", "talker"), "/robot/talker/output/x");
  EXPECT_EQ(resolve_topic("~/input", "/", "echo"), "/echo/input");
}

TEST(Naming, AppliesRemapsToResolvedNames) {
  const Remaps remaps = {{"/echo/input", "/ping"}};
  EXPECT_EQ(resolve_topic("~/input", "/", "echo", remaps), "/ping");
  EXPECT_EQ(resolve_topic("~/output", "/", "echo", remaps), "/echo/output");
}

TEST(Naming, RejectsInvalidNames) {
  EXPECT_THROW(resolve_topic("", "/", "n"), GraphError);
  EXPECT_THROW(resolve_topic("a b", "/", "n"), GraphError);
  EXPECT_THROW(resolve_topic("a//b", "/", "n"), GraphError);
  EXPECT_THROW(resolve_topic("/a/", "/", "n"), GraphError);
  EXPECT_THROW(resolve_topic("1abc", "/", "n"), GraphError);
  EXPECT_NE(node_name_problem("talker-1"), "");
  EXPECT_EQ(node_name_problem("talker_1"), "");
  EXPECT_NE(namespace_problem("relative"), "");
  EXPECT_EQ(namespace_problem("/a/b"), "");
}

TEST(Naming, MapsToRmwFastrtpsDdsNames) {
  EXPECT_EQ(dds_topic("/sim/ego"), "rt/sim/ego");
  EXPECT_EQ(ros_topic("rt/sim/ego"), "/sim/ego");
  EXPECT_EQ(ros_topic("ros_discovery_info"), "");
  EXPECT_EQ(ros_type("iahrl_msgs::msg::dds_::EgoState_"), "iahrl_msgs/msg/EgoState");
  EXPECT_EQ(ros_type("plain_name"), "plain_name");
}

TEST(Parameters, ConvertsStrictlyAndRemembersWhereValuesCameFrom) {
  Parameters p = iahrl::testing::parameters(
      "{rate: 10, ratio: 0.5, name: x, flag: true, quoted: '7', list: [1.0, 2], n: 3}", "f.yaml");
  EXPECT_DOUBLE_EQ(p.require<double>("rate"), 10.0);  // an integer where a double is declared
  EXPECT_DOUBLE_EQ(p.require<double>("ratio"), 0.5);
  EXPECT_EQ(p.require<std::string>("name"), "x");
  EXPECT_TRUE(p.require<bool>("flag"));
  EXPECT_EQ(p.require<std::string>("quoted"), "7");
  EXPECT_THROW(p.require<int64_t>("quoted"), ParameterError);  // a quoted number is a string
  EXPECT_THROW(p.require<int64_t>("ratio"), ParameterError);   // no double -> integer
  EXPECT_THROW(p.require<bool>("n"), ParameterError);
  EXPECT_EQ(p.require<std::vector<double>>("list"), (std::vector<double>{1.0, 2.0}));
  EXPECT_THROW(p.require<double>("missing"), ParameterError);
  EXPECT_EQ(p.get_or<int64_t>("absent", 42), 42);
  EXPECT_EQ(p.location("rate"), "f.yaml:1:8");
}

TEST(Parameters, FlattensNestedMapsAndReportsUndeclaredNames) {
  Parameters p = iahrl::testing::parameters("{sac: {lr: 0.001, batch: 128}, extra: 1}");
  EXPECT_DOUBLE_EQ(p.require<double>("sac.lr"), 0.001);
  EXPECT_EQ(p.get_or<int64_t>("sac.batch", 1), 128);
  EXPECT_EQ(p.undeclared(), std::vector<std::string>{"extra"});
  ASSERT_EQ(p.declarations().size(), 2u);
  EXPECT_TRUE(p.declarations()[0].required);
  EXPECT_FALSE(p.declarations()[1].required);
}

// A parameter read twice is declared once, in its first place, with the last read's default
// and value; a live parameter stays live when read again.
TEST(Parameters, AParameterReadTwiceIsDeclaredOnceWithTheLastRead) {
  Parameters p = iahrl::testing::parameters("{rate: 5}");
  EXPECT_EQ(p.get_or<double>("gain", 1.0), 1.0);
  EXPECT_EQ(p.get_or<int64_t>("rate", 1), 5);
  p.make_live("gain", [](const ParamValue&) { return std::optional<std::string>(); });
  EXPECT_EQ(p.get_or<double>("gain", 2.0), 2.0);
  ASSERT_EQ(p.declarations().size(), 2u);
  EXPECT_EQ(p.declarations()[0].name, "gain");
  EXPECT_EQ(std::get<double>(p.declarations()[0].value), 2.0);
  EXPECT_TRUE(p.declarations()[0].apply);
  EXPECT_EQ(p.declaration("gain"), &p.declarations()[0]);
  EXPECT_EQ(p.declarations()[1].name, "rate");
}

// Doubles as Python's repr (what rclpy's `ros2 param get` prints), always with a point so that a
// YAML 1.1 reader takes them for floats; each reads back to the same double.
TEST(Parameters, FormatsDoublesAsPythonReprWithAPoint) {
  const std::vector<std::pair<double, std::string>> cases = {
      {0.1, "0.1"},
      {20.0, "20.0"},
      {-0.5, "-0.5"},
      {0.0, "0.0"},
      {-0.0, "-0.0"},
      {3e-4, "0.0003"},
      {3e-5, "3.0e-05"},
      {1.5e-7, "1.5e-07"},
      {1e16, "1.0e+16"},
      {1234567890123456.0, "1234567890123456.0"},
      {2.0 / 3.0, "0.6666666666666666"}};
  for (const auto& [x, want] : cases) {
    EXPECT_EQ(format_double(x), want);
    EXPECT_EQ(std::strtod(format_double(x).c_str(), nullptr), x) << want;
  }
  EXPECT_EQ(format_double(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_double(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Executor, SerialisesTasksOfOneGroupAndRunsGroupsInParallel) {
  Executor ex(2);
  auto* a = ex.create_group();
  auto* b = ex.create_group();
  ex.start();
  std::atomic<int> in_a{0}, max_in_a{0}, done{0};
  std::atomic<bool> b_ran_while_a_busy{false}, b_ran{false};
  for (int i = 0; i < 20; ++i) {
    ex.post(a, [&, i] {
      const int now = ++in_a;
      max_in_a = std::max(max_in_a.load(), now);
      // The first task stays busy until b has run (at most 2 s): b can only see it busy if the
      // groups run in parallel, without depending on b landing inside a 1 ms task.
      const auto until = std::chrono::steady_clock::now() + 2s;
      while (i == 0 && !b_ran && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(100us);
      std::this_thread::sleep_for(1ms);
      --in_a;
      ++done;
    });
  }
  ex.post(b, [&] {
    const auto until = std::chrono::steady_clock::now() + 2s;  // a's first task may start later
    while (in_a.load() == 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(100us);
    if (in_a.load() > 0) b_ran_while_a_busy = true;
    b_ran = true;
    ++done;
  });
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (done < 21 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(done, 21);
  EXPECT_EQ(max_in_a, 1);
  EXPECT_TRUE(b_ran_while_a_busy);
}

// wake: lazy. A short task's posts wake no other thread: the posting thread runs them after it.
TEST(Executor, LazyWakeKeepsAChainOnThePostingThread) {
  Executor ex(2, Wake::kLazy, 10s);  // no periodic look within the test
  auto* a = ex.create_group();
  auto* b = ex.create_group();
  ex.start();
  std::this_thread::sleep_for(20ms);  // both threads asleep
  std::atomic<int> done{0};
  std::atomic<bool> same_thread{true};
  for (int i = 0; i < 50; ++i) {
    std::thread::id poster;
    std::atomic<bool> step_done{false};
    ex.post(a, [&] {
      poster = std::this_thread::get_id();
      ex.post(b, [&] {
        if (std::this_thread::get_id() != poster) same_thread = false;
        step_done = true;
      });
    });
    const auto until = std::chrono::steady_clock::now() + 2s;
    while (!step_done && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(50us);
    done += step_done ? 1 : 0;
  }
  EXPECT_EQ(done, 50);
  EXPECT_TRUE(same_thread) << "the follow-up ran on the thread that posted it";
}

// A lazily posting task that then blocks on what it posted cannot starve it: the idle thread
// looks again every lazy_after; wake_idle() hands it over at once.
TEST(Executor, LazyWakeNeverStarvesWorkABusyTaskQueued) {
  for (bool call_wake_idle : {false, true}) {
    Executor ex(2, Wake::kLazy, call_wake_idle ? 10s : 5ms);
    auto* a = ex.create_group();
    auto* b = ex.create_group();
    ex.start();
    std::this_thread::sleep_for(20ms);
    std::atomic<bool> b_ran{false}, a_saw_b{false};
    std::atomic<bool> finished{false};
    const auto t0 = std::chrono::steady_clock::now();
    ex.post(a, [&] {
      ex.post(b, [&] { b_ran = true; });
      if (call_wake_idle) ex.wake_idle();
      const auto until = std::chrono::steady_clock::now() + 3s;
      while (!b_ran && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(100us);
      a_saw_b = b_ran.load();
      finished = true;
    });
    const auto until = std::chrono::steady_clock::now() + 5s;
    while (!finished && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(1ms);
    EXPECT_TRUE(a_saw_b) << (call_wake_idle ? "wake_idle" : "lazy_after 5 ms")
                         << ": the other thread ran b while a was busy";
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  }
}

TEST(Executor, FiresWallTimersPeriodically) {
  Executor ex(1);
  auto* g = ex.create_group();
  std::atomic<int> ticks{0};
  ex.add_timer(g, 10ms, [&] { ++ticks; });
  ex.start();
  std::this_thread::sleep_for(205ms);
  ex.stop();
  ex.join();
  EXPECT_GE(ticks, 10);
  EXPECT_LE(ticks, 21);
}

}  // namespace

namespace {

using namespace iahrl::graph;

// An index whose entries point at a missing library and at a library without components.
std::string write_index(const std::string& name, const std::string& lines) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << lines;
  return path;
}

TEST(PluginLoader, NamesTheLibraryAndTheSymbolThatAreMissing) {
  const std::string real = PluginIndex::default_path();
  const std::string graph_lib = std::filesystem::path(real).parent_path() / "libiahrl_graph.so";
  PluginLoader loader(PluginIndex(write_index(
      "/iahrl_bad.index", "a::Gone\tno_such_lib.so\nb::NoSymbol\t" + graph_lib + "\n")));
  try {
    loader.factory("a::Gone");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("plugin 'a::Gone': library "), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no_such_lib.so does not exist"), std::string::npos);
  }
  try {
    loader.factory("b::NoSymbol");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("libiahrl_graph.so has no symbol iahrl_components"),
              std::string::npos)
        << e.what();
  }
  try {
    loader.factory("c::Unknown");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(
        std::string(e.what()).find("unknown plugin 'c::Unknown' (known: a::Gone, b::NoSymbol)"),
        std::string::npos)
        << e.what();
  }
}

TEST(PluginLoader, ReportsAClassTheLibraryDoesNotRegister) {
  const PluginIndex real = PluginIndex::load_default();
  const std::string lib = *real.library_for("demo::Talker");
  PluginLoader loader(PluginIndex(write_index("/iahrl_wrong.index", "demo::Ghost\t" + lib + "\n")));
  try {
    loader.factory("demo::Ghost");
    FAIL();
  } catch (const PluginError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("does not register it (it registers: demo::Talker"), std::string::npos)
        << what;
  }
  EXPECT_THROW(PluginIndex("/no/such/index"), PluginError);
}

TEST(PluginLoader, EveryIndexedClassLoads) {
  PluginLoader loader(PluginIndex::load_default());
  for (const auto& c : loader.index().classes()) EXPECT_NE(loader.factory(c), nullptr) << c;
}

}  // namespace

TEST(AtomicFile, WritesReplacesAndKeepsTheOldFileOnFailure) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("iahrl_atomic_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "out.bin";
  auto read = [&] {
    std::ifstream f(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  iahrl::graph::write_file_atomic(file, std::string_view("first\0x", 7));
  EXPECT_EQ(read(), std::string("first\0x", 7)) << "binary content, embedded NUL kept";
  iahrl::graph::write_file_atomic(file, "second");
  EXPECT_EQ(read(), "second");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bin.tmp")) << "no temporary left behind";
  // A directory where the target should go: the rename fails, the error names both paths.
  std::filesystem::create_directories(dir / "blocked" / "x");
  try {
    iahrl::graph::write_file_atomic(dir / "blocked", "data");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("blocked.tmp"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "blocked.tmp"));
  EXPECT_THROW(iahrl::graph::write_file_atomic(dir / "missing" / "f", "x"), std::runtime_error);
  EXPECT_EQ(read(), "second") << "the earlier file is intact";
  std::filesystem::remove_all(dir);
}

TEST(Crc32, IsTheStandardCrcAndContinuesFromASeed) {
  const std::string_view check = "123456789";  // the CRC catalogue's check input
  const auto bytes = std::as_bytes(std::span(check));
  EXPECT_EQ(iahrl::graph::crc32_of(bytes), 0xCBF43926u);
  EXPECT_EQ(iahrl::graph::crc32_of({}), 0u);
  EXPECT_EQ(iahrl::graph::crc32_of(bytes.subspan(4), iahrl::graph::crc32_of(bytes.first(4))),
            0xCBF43926u)
      << "a CRC fed in two pieces equals the CRC of the whole";
}
