// recorder::McapRecorder in the component harness, and its topic filter.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "iahrl/graph/bag.hpp"
#include "iahrl/graph/mcap.hpp"
#include "iahrl/graph/raw_type.hpp"
#include "cyclone_peer.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl/testing/isolation.hpp"
#include "iahrl/testing/pattern.hpp"
#include "iahrl_msgs/msg/ping.hpp"
#include "recorder_core.hpp"
#include "std_msgs/msg/string.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(TopicFilter, AllOrListedOrMatching) {
  EXPECT_TRUE(recorder::TopicFilter({}, "").accepts("/anything"));
  const recorder::TopicFilter listed({"/a", "/b"}, "");
  EXPECT_TRUE(listed.accepts("/a"));
  EXPECT_FALSE(listed.accepts("/c"));
  const recorder::TopicFilter regex({}, "/sim/.*");
  EXPECT_TRUE(regex.accepts("/sim/ego"));
  EXPECT_FALSE(regex.accepts("/x/sim/ego"));
  EXPECT_THROW(recorder::TopicFilter({}, "("), std::invalid_argument);
}

class Recorder : public iahrl::testing::ComponentHarness {};

TEST_F(Recorder, RecordsEveryTopicWithDefinitionsAndQos) {
  const std::string dir =
      (fs::path(::testing::TempDir()) / ("iahrl_rec_" + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  auto ping = publisher<iahrl_msgs::msg::Ping>("/ping");
  auto text = publisher<std_msgs::msg::String>("/text", iahrl::graph::Qos::latched());
  load("recorder::McapRecorder", "recorder",
       "{output: " + dir + ", compression: lz4, chunk_size_bytes: 1000}");
  ASSERT_TRUE(wait_matched(ping));
  ASSERT_TRUE(wait_matched(text));
  for (uint64_t i = 0; i < 50; ++i) {
    auto s = ping.loan_zeroed();
    s->seq(i);
    ping.publish(std::move(s));
    std::this_thread::sleep_for(1ms);
  }
  std_msgs::msg::String t;
  t.data("latched");
  text.publish(t);
  std::this_thread::sleep_for(300ms);
  start({});  // stops the container: the recorder closes its bag

  const std::string file = iahrl::graph::bag::mcap_file(dir);
  iahrl::graph::mcap::Reader r(file);
  const auto s = r.summary();
  ASSERT_TRUE(s.has_summary);
  std::map<std::string, std::string> types;
  // /ping and /text; /rosout (every container's log lines) and /parameter_events (the
  // recorder announcing its own parameters) are recorded too
  uint64_t ours = 0;
  for (const auto& ch : s.channels) {
    if (ch.topic != "/rosout" && ch.topic != "/parameter_events") {
      ours += s.statistics.channel_message_counts.at(ch.id);
    }
    for (const auto& sc : s.schemas) {
      if (sc.id == ch.schema_id) types[ch.topic] = sc.name;
    }
    bool reliable = false, latched = false;
    iahrl::graph::bag::parse_offered_qos(ch.metadata.at("offered_qos_profiles"), reliable, latched);
    EXPECT_TRUE(reliable);
    EXPECT_EQ(latched, ch.topic == "/text" || ch.topic == "/rosout") << ch.topic;
  }
  EXPECT_EQ(ours, 51u);
  EXPECT_EQ(types["/ping"], "iahrl_msgs/msg/Ping");
  EXPECT_EQ(types["/text"], "std_msgs/msg/String");
  const auto ping_schema = std::find_if(s.schemas.begin(), s.schemas.end(),
                                        [](auto& x) { return x.name == "iahrl_msgs/msg/Ping"; });
  ASSERT_NE(ping_schema, s.schemas.end());
  EXPECT_NE(ping_schema->data.find("MSG: iahrl_msgs/StepStamp"), std::string::npos);

  uint64_t expected = 0;
  r.for_each_message([&](const iahrl::graph::mcap::Channel& ch,
                         const iahrl::graph::mcap::Message& m) {
    if (ch.topic != "/ping") return;
    const std::string yaml = iahrl::graph::cdr_to_yaml(
        ping_schema->data, "iahrl_msgs/msg/Ping", std::vector<uint8_t>(m.data, m.data + m.size));
    EXPECT_NE(yaml.find("seq: " + std::to_string(expected)), std::string::npos) << yaml;
    EXPECT_GT(m.log_time, 0u);
    ++expected;
  });
  EXPECT_EQ(expected, 50u);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "metadata.yaml"));
  fs::remove_all(dir);
}

// A type a plugin brings (not in the type table of the program), published in the recorder's
// own container: recorded through the type support that component registered.
TEST_F(Recorder, RecordsAPluginsOwnTypeInTheSameContainer) {
  ASSERT_EQ(iahrl::idl::find_type("iahrl_bench_msgs/msg/Payload1K"), nullptr)
      << "the case needs a type the program's type table lacks";
  const std::string dir =
      (fs::path(::testing::TempDir()) / ("iahrl_rec4_" + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  load("recorder::McapRecorder", "recorder", "{output: " + dir + ", topics: [/flood]}");
  load("bench::Flood1K", "flood", "{count: 20, drain_s: 5.0}", "/", {{"/flood/out", "/flood"}});
  std::this_thread::sleep_for(2s);  // matching, the flood's 0.5 s settling, 20 samples
  start({});

  iahrl::graph::mcap::Reader r(iahrl::graph::bag::mcap_file(dir));
  unsigned n = 0;
  r.for_each_message(
      [&](const iahrl::graph::mcap::Channel& ch, const iahrl::graph::mcap::Message& m) {
        if (ch.topic != "/flood") return;
        EXPECT_GT(m.size, 1024u);
        ++n;
      });
  EXPECT_EQ(n, 20u);
  fs::remove_all(dir);
}

// The JSON printer of `iahrl bag echo --json`: strings escaped, NaN and infinities as null,
// nested types and arrays in full, the same walk as the YAML printer.
void append(std::vector<uint8_t>& v, const void* bytes, std::size_t n) {
  const std::size_t at = v.size();
  v.resize(at + n);
  std::memcpy(v.data() + at, bytes, n);
}

TEST(CdrPrinters, JsonOfHandMadePayloads) {
  std::vector<uint8_t> text = {0x00, 0x01, 0x00, 0x00};
  const std::string s = "say \"hi\"\n\\";
  const uint32_t n = static_cast<uint32_t>(s.size() + 1);
  append(text, &n, 4);
  append(text, s.c_str(), s.size() + 1);
  EXPECT_EQ(iahrl::graph::cdr_to_json("string data\n", "std_msgs/msg/String", text),
            "{\"data\":\"say \\\"hi\\\"\\u000a\\\\\"}");

  std::vector<uint8_t> pose = {0x00, 0x01, 0x00, 0x00};
  for (const double v : {1.5, std::nan(""), -std::numeric_limits<double>::infinity(), 0.25, 2.0})
    append(pose, &v, 8);
  const std::string def = "Point p\nfloat64[2] w\n" + std::string(80, '=') +
                          "\nMSG: pkg/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
  EXPECT_EQ(iahrl::graph::cdr_to_json(def, "pkg/msg/T", pose),
            "{\"p\":{\"x\":1.5,\"y\":null,\"z\":null},\"w\":[0.25,2]}");
  EXPECT_NE(iahrl::graph::cdr_to_yaml(def, "pkg/msg/T", pose).find("y: nan"), std::string::npos);
  pose.resize(pose.size() - 4);
  EXPECT_THROW(iahrl::graph::cdr_to_json(def, "pkg/msg/T", pose), iahrl::graph::GraphError);
}

TEST_F(Recorder, RefusesToOverwriteABag) {
  const std::string dir =
      (fs::path(::testing::TempDir()) / ("iahrl_rec2_" + std::to_string(getpid()))).string();
  fs::create_directories(dir);
  std::ofstream(fs::path(dir) / "metadata.yaml") << "x";
  EXPECT_THROW(load("recorder::McapRecorder", "recorder", "{output: " + dir + "}"),
               iahrl::graph::GraphError);
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST_F(Recorder, RecordsTopicsOfAForeignDdsParticipant) {
  // A Cyclone DDS writer (another vendor, its own C types) offers a topic; the recorder finds
  // it through discovery and keeps its bytes as sent.
  const std::string dir =
      (fs::path(::testing::TempDir()) / ("iahrl_rec3_" + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  load("recorder::McapRecorder", "recorder", "{output: " + dir + ", regex: /cyclone/.*}");
  iahrl::testing::CyclonePeer cyclone(iahrl::testing::test_domain());
  const auto& type = *iahrl::idl::find_type("iahrl_msgs/msg/ControlCommand");
  const int32_t w = cyclone.create_writer(type.ros_name, type.dds_name, "rt/cyclone/command");
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (cyclone.matched_readers(w) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(cyclone.matched_readers(w), 0u) << "the recorder never subscribed";
  std::vector<uint64_t> sample((type.cpp_size + 7) / 8, 0);
  for (unsigned i = 0; i < 5; ++i) {
    iahrl::testing::fill_pattern(type, sample.data(), type.cpp_size, i);
    cyclone.write(w, sample.data());
  }
  std::this_thread::sleep_for(500ms);
  start({});

  iahrl::graph::mcap::Reader r(iahrl::graph::bag::mcap_file(dir));
  unsigned n = 0;
  r.for_each_message(
      [&](const iahrl::graph::mcap::Channel& ch, const iahrl::graph::mcap::Message& m) {
        EXPECT_EQ(ch.topic, "/cyclone/command");
        ASSERT_EQ(m.size, 4 + type.cdr_size);
        EXPECT_EQ(iahrl::testing::check_pattern(type, m.data + 4, n), std::vector<std::string>{});
        ++n;
      });
  EXPECT_EQ(n, 5u);
  fs::remove_all(dir);
}

}  // namespace
