// Cross-vendor interoperability smoke: iahrl's hot-path types published by Fast DDS through
// loaned samples are decoded by Cyclone DDS, field for field, and ControlCommand goes the other
// way. Cyclone knows the types only from its own idlc output of the same .idl files, registered
// under the ROS 2 type names, so this is what any ROS 2 reader on another vendor sees.
//
// usage: iahrl_interop_smoke [--type pkg/msg/T]... [--reverse pkg/msg/T]...
//   no arguments: every hot-path type forward and ControlCommand in reverse.
// Exit 0 when every value arrived exact and every layout check passed, 1 otherwise.

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "cyclone_peer.hpp"
#include "iahrl/idl/type_info.hpp"
#include "iahrl/testing/isolation.hpp"
#include "iahrl/testing/pattern.hpp"

namespace iahrl::idl {
std::span<const TypeInfo> types_of_iahrl_test_msgs();  // tests/interop/msg (padded on purpose)
}

namespace {

namespace dds = eprosima::fastdds::dds;
using iahrl::idl::TypeInfo;
using namespace std::chrono_literals;

constexpr auto kTimeout = 20s;

const char* const kHotPathTypes[] = {
    "iahrl_msgs/msg/EgoState",  "iahrl_msgs/msg/ObjectArray", "iahrl_msgs/msg/PredictedObjects",
    "iahrl_msgs/msg/Behaviors", "iahrl_msgs/msg/Decision",    "iahrl_msgs/msg/ControlCommand"};

const TypeInfo* lookup(const std::string& name) {
  if (const TypeInfo* t = iahrl::idl::find_type(name)) return t;
  for (const TypeInfo& t : iahrl::idl::types_of_iahrl_test_msgs()) {
    if (name == t.ros_name) return &t;
  }
  return nullptr;
}

std::string short_name(const TypeInfo& t) {
  const std::string n = t.ros_name;
  return n.substr(n.rfind('/') + 1);
}

std::size_t element_count(const TypeInfo& t) {
  std::size_t n = 0;
  for (const auto& f : t.fields) n += f.count;
  return n;
}

// One Fast DDS participant, restricted to loopback, with RAII cleanup.
class FastDdsSide {
 public:
  explicit FastDdsSide(uint32_t domain) {
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        domain, iahrl::testing::loopback_participant_qos("iahrl_interop_smoke"));
    if (!participant_) throw std::runtime_error("fast dds: cannot create participant");
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~FastDdsSide() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  dds::Topic* topic(const TypeInfo& t, const std::string& name) {
    dds::TypeSupport type(t.make_type());
    type.register_type(participant_);
    return participant_->create_topic(name, t.dds_name, dds::TOPIC_QOS_DEFAULT);
  }

  dds::DataWriter* writer(dds::Topic* topic) {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 4;
    return publisher_->create_datawriter(topic, q);
  }

  dds::DataReader* reader(dds::Topic* topic) {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    return subscriber_->create_datareader(topic, q);
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

bool report(const TypeInfo& t, const char* direction, const std::vector<std::string>& diffs) {
  if (diffs.empty()) {
    std::printf("  ok    %-18s %s: %zu values exact (%zu bytes)\n", short_name(t).c_str(),
                direction, element_count(t), t.cpp_size);
    return true;
  }
  std::printf("  FAIL  %-18s %s: %zu of %zu values differ\n", short_name(t).c_str(), direction,
              diffs.size(), element_count(t));
  for (std::size_t i = 0; i < diffs.size() && i < 8; ++i) {
    std::printf("          %s\n", diffs[i].c_str());
  }
  return false;
}

bool layout_ok(const TypeInfo& t) {
  try {
    iahrl::idl::check_plain_layout(t);
    return true;
  } catch (const iahrl::idl::LayoutError& e) {
    std::printf("  FAIL  layout check: %s\n", e.what());
    return false;
  }
}

// Fast DDS writes `t` through a loaned sample; Cyclone reads it.
bool forward(FastDdsSide& fast, iahrl::testing::CyclonePeer& cyclone, const TypeInfo& t) {
  const bool layout = layout_ok(t);
  const std::string topic = "rt/iahrl_interop/forward/" + short_name(t);
  if (cyclone.c_size(t.ros_name) != t.cpp_size) {
    std::printf("  FAIL  %s: Cyclone's C struct has %zu bytes, the C++ class %zu\n", t.ros_name,
                cyclone.c_size(t.ros_name), t.cpp_size);
    return false;
  }
  const int32_t reader = cyclone.create_reader(t.ros_name, t.dds_name, topic);
  dds::DataWriter* writer = fast.writer(fast.topic(t, topic));
  if (!writer)
    throw std::runtime_error(std::string("fast dds: cannot create writer for ") + t.ros_name);
  const unsigned seed = 1;
  std::vector<uint64_t> received;
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (std::chrono::steady_clock::now() < deadline) {
    dds::PublicationMatchedStatus matched;
    writer->get_publication_matched_status(matched);
    if (matched.current_count == 0) {
      std::this_thread::sleep_for(10ms);
      continue;
    }
    void* sample = nullptr;
    if (writer->loan_sample(sample,
                            dds::DataWriter::LoanInitializationKind::ZERO_LOAN_INITIALIZATION) !=
        ReturnCode_t::RETCODE_OK) {
      std::printf("  FAIL  %s: loan_sample refused (type not plain?)\n", t.ros_name);
      return false;
    }
    // The loan holds the XCDR1 size, which is less than sizeof for a padded type.
    const std::size_t loan_bytes =
        std::unique_ptr<dds::TopicDataType>(t.make_type())->m_typeSize - 4;
    iahrl::testing::fill_pattern(t, sample, loan_bytes, seed);
    writer->write(sample);
    if (cyclone.take(reader, received, 1000ms)) {
      return report(t, "Fast DDS loan -> Cyclone",
                    iahrl::testing::check_pattern(t, received.data(), seed)) &&
             layout;
    }
  }
  std::printf("  FAIL  %s: Cyclone received nothing within %llds\n", t.ros_name,
              static_cast<long long>(kTimeout.count()));
  return false;
}

// Cyclone writes `t`; Fast DDS reads and deserializes it.
bool reverse(FastDdsSide& fast, iahrl::testing::CyclonePeer& cyclone, const TypeInfo& t) {
  const std::string topic = "rt/iahrl_interop/reverse/" + short_name(t);
  dds::DataReader* reader = fast.reader(fast.topic(t, topic));
  if (!reader)
    throw std::runtime_error(std::string("fast dds: cannot create reader for ") + t.ros_name);
  const int32_t writer = cyclone.create_writer(t.ros_name, t.dds_name, topic);
  const unsigned seed = 2;
  std::vector<uint64_t> buffer((t.cpp_size + 7) / 8, 0);
  iahrl::testing::fill_pattern(t, buffer.data(), t.cpp_size, seed);
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(t.make_type());
  void* data = type->createData();
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  bool ok = false, got = false;
  while (!got && std::chrono::steady_clock::now() < deadline) {
    if (cyclone.matched_readers(writer) == 0) {
      std::this_thread::sleep_for(10ms);
      continue;
    }
    cyclone.write(writer, buffer.data());
    if (reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(1, 0))) {
      dds::SampleInfo info;
      if (reader->take_next_sample(data, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
        got = true;
        ok = report(t, "Cyclone -> Fast DDS", iahrl::testing::check_pattern(t, data, seed));
      }
    }
  }
  type->deleteData(data);
  if (!got) {
    std::printf("  FAIL  %s: Fast DDS received nothing within %llds\n", t.ros_name,
                static_cast<long long>(kTimeout.count()));
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> forward_types, reverse_types;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--type" || arg == "--reverse") && i + 1 < argc) {
      (arg == "--type" ? forward_types : reverse_types).push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--type pkg/msg/T]... [--reverse pkg/msg/T]...\n", argv[0]);
      return 2;
    }
  }
  if (forward_types.empty() && reverse_types.empty()) {
    forward_types.assign(std::begin(kHotPathTypes), std::end(kHotPathTypes));
    reverse_types = {"iahrl_msgs/msg/ControlCommand"};
  }

  const uint32_t domain = iahrl::testing::test_domain();
  std::printf("interop smoke on DDS domain %u, loopback only\n", domain);
  bool ok = true;
  try {
    FastDdsSide fast(domain);
    iahrl::testing::CyclonePeer cyclone(domain);
    for (const auto& list :
         {std::make_pair(&forward_types, true), std::make_pair(&reverse_types, false)}) {
      for (const std::string& name : *list.first) {
        const TypeInfo* t = lookup(name);
        if (!t || !t->plain) {
          std::printf("  FAIL  %s: %s\n", name.c_str(), t ? "not a plain type" : "unknown type");
          ok = false;
          continue;
        }
        ok = (list.second ? forward(fast, cyclone, *t) : reverse(fast, cyclone, *t)) && ok;
      }
    }
  } catch (const std::exception& e) {
    std::printf("  FAIL  %s\n", e.what());
    ok = false;
  }
  std::printf(ok ? "proved: every field of every type above crossed Fast DDS <-> Cyclone DDS "
                   "exactly, under ROS 2 type names, on loopback\n"
                 : "interop smoke FAILED\n");
  return ok ? 0 : 1;
}
