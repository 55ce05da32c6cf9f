// DDS Security: keystores as SROS2 lays them out, checked with the openssl command (an
// independent reader of the certificates and S/MIME files), and secure containers on a domain
// of their own: two enclaves of one keystore exchange samples, a container without security
// receives none and matches nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <unistd.h>

#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/container.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/security.hpp"
#include "iahrl/testing/isolation.hpp"
#include "iahrl_msgs/msg/ping.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using iahrl::graph::GraphError;
using iahrl_msgs::msg::Ping;

namespace {

struct Command {
  int rc;
  std::string out;
};

// Runs `cmd` through the shell with stderr joined to stdout.
Command shell(const std::string& cmd) {
  Command c{-1, {}};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return c;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) c.out.append(buf, n);
  c.rc = ::pclose(p);
  return c;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("iahrl_keystore_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string ks() const { return dir_.string(); }
  fs::path dir_;
};

TEST_F(Keystore, LayoutAsSros2AndEveryFileVerifiesWithOpenssl) {
  iahrl::graph::create_keystore(ks());
  iahrl::graph::create_enclave(ks(), "/talker");
  iahrl::graph::create_enclave(ks(), "/robot/sim");
  for (const char* f :
       {"public/ca.cert.pem", "public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
        "private/ca.key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
        "enclaves/governance.xml", "enclaves/governance.p7s"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  EXPECT_TRUE(fs::is_symlink(dir_ / "public/identity_ca.cert.pem"));
  EXPECT_EQ(fs::status(dir_ / "private/ca.key.pem").permissions() & fs::perms::others_read,
            fs::perms::none);
  const fs::path e = dir_ / "enclaves/robot/sim";
  for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                        "governance.p7s", "permissions.xml", "permissions.p7s"})
    EXPECT_TRUE(fs::exists(e / f)) << f;
  EXPECT_EQ(iahrl::graph::list_enclaves(ks()), (std::vector<std::string>{"/robot/sim", "/talker"}));

  const std::string ca = (dir_ / "public/identity_ca.cert.pem").string();
  Command v = shell("openssl verify -CAfile " + ca + " " + (e / "cert.pem").string());
  EXPECT_EQ(v.rc, 0) << v.out;
  Command subject = shell("openssl x509 -noout -subject -in " + (e / "cert.pem").string());
  EXPECT_NE(subject.out.find("CN = /robot/sim"), std::string::npos) << subject.out;
  Command key = shell("openssl pkey -noout -text -in " + (e / "key.pem").string());
  EXPECT_NE(key.out.find("prime256v1"), std::string::npos) << key.out;
  // the enclave's key belongs to its certificate
  Command pub1 = shell("openssl pkey -pubout -in " + (e / "key.pem").string());
  Command pub2 = shell("openssl x509 -noout -pubkey -in " + (e / "cert.pem").string());
  EXPECT_EQ(pub1.out, pub2.out);

  const std::string pca = (dir_ / "public/permissions_ca.cert.pem").string();
  for (const auto& [p7s, xml] : {std::pair{e / "governance.p7s", dir_ / "enclaves/governance.xml"},
                                 std::pair{e / "permissions.p7s", e / "permissions.xml"}}) {
    const fs::path out = dir_ / "verified.xml";
    Command s = shell("openssl smime -verify -text -in " + p7s.string() + " -CAfile " + pca +
                      " -out " + out.string());
    EXPECT_EQ(s.rc, 0) << p7s << ": " << s.out;
    std::string signed_text = slurp(out);
    std::erase(signed_text, '\r');  // S/MIME's text mode signs CRLF line ends
    EXPECT_EQ(signed_text, slurp(xml)) << p7s;
  }
  EXPECT_NE(slurp(e / "permissions.xml").find("<subject_name>CN=/robot/sim</subject_name>"),
            std::string::npos);
}

TEST_F(Keystore, ATamperedPermissionsFileFailsVerification) {
  iahrl::graph::create_keystore(ks());
  iahrl::graph::create_enclave(ks(), "/x");
  const fs::path p7s = dir_ / "enclaves/x/permissions.p7s";
  std::string text = slurp(p7s);
  const auto at = text.find("<publish>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "<publisH>");
  std::ofstream(p7s, std::ios::binary | std::ios::trunc) << text;
  Command s = shell("openssl smime -verify -text -in " + p7s.string() + " -CAfile " +
                    (dir_ / "public/permissions_ca.cert.pem").string() + " -out /dev/null");
  EXPECT_NE(s.rc, 0) << s.out;
}

TEST_F(Keystore, CreatingAgainKeepsWhatExistsAndNamesAreChecked) {
  iahrl::graph::create_keystore(ks());
  iahrl::graph::create_enclave(ks(), "/a");
  const std::string ca = slurp(dir_ / "public/ca.cert.pem");
  const std::string cert = slurp(dir_ / "enclaves/a/cert.pem");
  iahrl::graph::create_keystore(ks());
  iahrl::graph::create_enclave(ks(), "/a");
  EXPECT_EQ(slurp(dir_ / "public/ca.cert.pem"), ca);
  EXPECT_EQ(slurp(dir_ / "enclaves/a/cert.pem"), cert);
  for (const char* bad : {"a", "", "/a//b", "/../a", "/a/."})
    EXPECT_THROW(iahrl::graph::create_enclave(ks(), bad), GraphError) << bad;
  EXPECT_THROW(iahrl::graph::create_enclave((dir_ / "nothing").string(), "/a"), GraphError);
}

// A bringup's policy: each container's enclave gets its components' topics; the policy file
// reads back as it was written.
TEST_F(Keystore, ABringupsPolicyGrantsEachEnclaveItsComponentsTopics) {
  fs::create_directories(dir_);
  const fs::path file = dir_ / "graph.yaml";
  std::ofstream(file) << "containers:\n"
                         "  - name: source\n"
                         "    enclave: /source\n"
                         "    components:\n"
                         "      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}\n"
                         "  - name: sink\n"
                         "    enclave: /robot/sink\n"
                         "    components:\n"
                         "      - {plugin: demo::Listener, name: listener, namespace: /robot}\n";
  const auto b =
      iahrl::graph::load_bringup(file.string(), {}, iahrl::graph::PluginIndex::load_default());
  const auto policy = iahrl::graph::policy_of(b);
  ASSERT_EQ(policy.size(), 2u);
  EXPECT_EQ(policy[0].path, "/robot/sink");
  ASSERT_EQ(policy[0].nodes.size(), 1u);
  EXPECT_EQ(policy[0].nodes[0].ns, "/robot");
  EXPECT_TRUE(policy[0].nodes[0].publish.empty());
  EXPECT_EQ(policy[1].path, "/source");
  ASSERT_EQ(policy[1].nodes.size(), 1u);
  EXPECT_TRUE(policy[1].nodes[0].subscribe.empty());
  EXPECT_FALSE(policy[1].nodes[0].publish.empty());
  // every topic the listener reads is one the talker writes, resolved in the listener's namespace
  for (const auto& t : policy[0].nodes[0].subscribe) EXPECT_EQ(t.rfind("/robot/", 0), 0u) << t;
  const fs::path xml = dir_ / "policy.xml";
  std::ofstream(xml) << iahrl::graph::policy_xml(policy);
  const auto back = iahrl::graph::read_policy(xml.string());
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].path, policy[i].path);
    EXPECT_EQ(back[i].nodes[0].publish, policy[i].nodes[0].publish);
    EXPECT_EQ(back[i].nodes[0].subscribe, policy[i].nodes[0].subscribe);
  }
  std::ofstream(xml) << "<policy><enclaves><enclave><profiles/></enclave></enclaves></policy>";
  EXPECT_THROW(iahrl::graph::read_policy(xml.string()), GraphError);
}

TEST_F(Keystore, EnforceNamesTheMissingFilePermissiveRunsWithout) {
  iahrl::graph::create_keystore(ks());
  iahrl::graph::SecurityOptions s;
  s.enabled = true;
  s.keystore = ks();
  s.enclave = "/absent";
  s.enforce = true;
  eprosima::fastdds::dds::DomainParticipantQos q;
  try {
    iahrl::graph::apply_security(q, s);
    FAIL() << "a missing enclave was accepted";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("enclaves/absent/"), std::string::npos) << e.what();
  }
  s.enforce = false;
  const std::size_t before = q.properties().properties().size();
  EXPECT_FALSE(iahrl::graph::apply_security(q, s));
  EXPECT_EQ(q.properties().properties().size(), before);
  iahrl::graph::create_enclave(ks(), "/absent");
  EXPECT_TRUE(iahrl::graph::apply_security(q, s));
  EXPECT_EQ(q.properties().properties().size(), before + 9);  // three plugins, six files
}

// The participant advertises the enclave whose files it uses (the override's, as rcl), and a
// bad name is reported, not thrown, by the check the bringup uses.
TEST_F(Keystore, AParticipantAdvertisesTheEnclaveItRunsAs) {
  ::setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", "/robot/tool", 1);
  const iahrl::graph::SecurityOptions s = iahrl::graph::security_from_env("/sim");
  ::unsetenv("ROS_SECURITY_ENCLAVE_OVERRIDE");
  EXPECT_EQ(s.enclave, "/robot/tool");
  eprosima::fastdds::dds::DomainParticipantQos q;
  EXPECT_FALSE(iahrl::graph::set_ros_participant(q, s)) << "security is off";
  const auto& data = q.user_data().data_vec();
  EXPECT_EQ(std::string(data.begin(), data.end()), std::string("enclave=/robot/tool;\0", 21));
  EXPECT_EQ(iahrl::graph::security_from_env("/sim").enclave, "/sim");
  EXPECT_EQ(iahrl::graph::enclave_name_problem("/"), "");
  EXPECT_EQ(iahrl::graph::enclave_name_problem("/robot/sim"), "");
  for (const char* bad : {"a", "", "/a//b", "/../a", "/a/.", "/a/"})
    EXPECT_NE(iahrl::graph::enclave_name_problem(bad), "") << bad;
  EXPECT_EQ(iahrl::graph::enclave_directory("ks", "/"), "ks/enclaves");
  EXPECT_EQ(iahrl::graph::enclave_directory("ks", "/robot/sim"), "ks/enclaves/robot/sim");
}

// Two secure containers (enclaves /pub and /sub of one keystore) and an outsider container, all
// on this test's domain with discovery on loopback. The secure writer's samples must all reach
// the secure reader; none may reach the outsider, none of the outsider's may reach the secure
// reader, and neither side may match the other. An outsider whose own files Fast DDS refuses
// (an expired certificate, tampered permissions) cannot even create its participant: it then
// joined nothing, which the test reports.
class SecureGraph : public Keystore {
 protected:
  static iahrl::graph::ContainerOptions options(const std::string& name,
                                                const std::string& keystore,
                                                const std::string& enclave, bool secure) {
    iahrl::graph::ContainerOptions o;
    o.name = name;
    o.domain_id = iahrl::testing::test_domain();
    o.localhost_only = true;
    o.enclave = enclave;
    iahrl::graph::SecurityOptions s;
    s.enabled = secure;
    s.keystore = keystore;
    s.enclave = enclave;
    s.enforce = true;
    o.security = s;
    return o;
  }

  void SetUp() override {
    Keystore::SetUp();
    iahrl::graph::create_keystore(ks());
    iahrl::graph::create_enclave(ks(), "/pub");
    iahrl::graph::create_enclave(ks(), "/sub");
  }

  void expect_isolated(const iahrl::graph::ContainerOptions& outsider_options) {
    const auto index = iahrl::graph::PluginIndex::load_default();
    iahrl::graph::Container pub_c(options("pub_c", ks(), "/pub", true), index);
    iahrl::graph::Container sub_c(options("sub_c", ks(), "/sub", true), index);
    std::unique_ptr<iahrl::graph::Container> outsider;
    try {
      outsider = std::make_unique<iahrl::graph::Container>(outsider_options, index);
    } catch (const GraphError& e) {
      std::printf("the outsider could not create its participant: %s\n", e.what());
    }
    // seq < 1000: the secure writer's samples; from 1000: the outsider's
    std::atomic<int> secure_got{0}, intruded{0}, leaked{0};
    auto& ps = pub_c.make_context("talker");
    auto& ss = sub_c.make_context("listener");
    ss.subscribe<Ping>("/secret",
                       [&](const Ping& p) { ++(p.seq() < 1000 ? secure_got : intruded); });
    auto writer = ps.publisher<Ping>("/secret");
    std::optional<iahrl::graph::Publisher<Ping>> outsider_writer;
    if (outsider) {
      auto& os = outsider->make_context("eavesdropper");
      os.subscribe<Ping>("/secret", [&](const Ping& p) {
        if (p.seq() < 1000) ++leaked;
      });
      outsider_writer = os.publisher<Ping>("/secret");
    }
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (writer.matched_readers() < 1 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(10ms);
    ASSERT_EQ(writer.matched_readers(), 1u) << "the secure reader was not matched";
    std::this_thread::sleep_for(1s);  // time for an outsider's handshake, were it accepted
    for (uint64_t i = 0; i < 50; ++i) {
      auto s = writer.loan_zeroed();
      s->seq(i);
      writer.publish(std::move(s));
      if (outsider_writer) {
        auto o = outsider_writer->loan_zeroed();
        o->seq(1000 + i);
        outsider_writer->publish(std::move(o));
      }
      std::this_thread::sleep_for(10ms);
    }
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (secure_got.load() < 50 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(10ms);
    std::this_thread::sleep_for(500ms);  // anything still on its way
    EXPECT_EQ(secure_got.load(), 50) << "every sample of the authenticated writer";
    EXPECT_EQ(intruded.load(), 0) << "the outsider's samples reached a secure reader";
    EXPECT_EQ(leaked.load(), 0) << "the secure writer's samples reached the outsider";
    EXPECT_EQ(writer.matched_readers(), 1u) << "the outsider's reader matched the secure writer";
    // the outsider's own reader, in its own participant, is all its writer may match
    if (outsider_writer) {
      EXPECT_EQ(outsider_writer->matched_readers(), 1u) << "a secure reader matched the outsider";
    }
  }
};

TEST_F(SecureGraph, AContainerWithoutSecurityIsShutOut) {
  expect_isolated(options("outsider", ks(), "/", false));
}

TEST_F(SecureGraph, AnIdentityFromAnotherCaIsShutOut) {
  const std::string other = ks() + "_other";
  iahrl::graph::create_keystore(other);
  iahrl::graph::create_enclave(other, "/pub");  // the same enclave name, another CA
  expect_isolated(options("outsider", other, "/pub", true));
  fs::remove_all(other);
}

TEST_F(SecureGraph, AnExpiredCertificateIsShutOut) {
  iahrl::graph::KeystoreOptions expired;
  expired.valid_days = -1;
  iahrl::graph::create_enclave(ks(), "/expired", expired);
  expect_isolated(options("outsider", ks(), "/expired", true));
}

TEST_F(SecureGraph, TamperedPermissionsAreShutOut) {
  iahrl::graph::create_enclave(ks(), "/tampered");
  const fs::path p7s = dir_ / "enclaves/tampered/permissions.p7s";
  std::string text = slurp(p7s);
  const auto at = text.find("<default>DENY</default>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 23, "<default>ALLOW</default>");
  std::ofstream(p7s, std::ios::binary | std::ios::trunc) << text;
  expect_isolated(options("outsider", ks(), "/tampered", true));
}

// Least privilege: an enclave whose permissions (from a policy) grant it only the subscription
// to /secret gets /secret, and cannot put anything on /control/command.
TEST_F(SecureGraph, APublishThePermissionsDoNotGrantNeverArrives) {
  const fs::path policy = dir_ / "policy.xml";
  std::ofstream(policy) << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                           "<policy version=\"0.2.0\"><enclaves><enclave path=\"/limited\">\n"
                           "<profiles><profile ns=\"/\" node=\"eavesdropper\">\n"
                           "<topics subscribe=\"ALLOW\"><topic>secret</topic></topics>\n"
                           "</profile></profiles></enclave></enclaves></policy>\n";
  iahrl::graph::create_enclave(ks(), "/limited");
  iahrl::graph::create_permission(ks(), "/limited", policy.string());
  EXPECT_EQ(slurp(dir_ / "enclaves/limited/permissions.xml").find("rt/control/command"),
            std::string::npos);

  const auto index = iahrl::graph::PluginIndex::load_default();
  iahrl::graph::Container pub_c(options("pub_c", ks(), "/pub", true), index);
  iahrl::graph::Container sub_c(options("sub_c", ks(), "/sub", true), index);
  iahrl::graph::Container limited(options("limited", ks(), "/limited", true), index);
  std::atomic<int> commands{0}, secrets{0};
  sub_c.make_context("controller").subscribe<Ping>("/control/command", [&](const Ping&) {
    ++commands;
  });
  auto& lc = limited.make_context("eavesdropper");
  lc.subscribe<Ping>("/secret", [&](const Ping&) { ++secrets; });
  auto secret = pub_c.make_context("talker").publisher<Ping>("/secret");
  std::optional<iahrl::graph::Publisher<Ping>> forged;
  try {
    forged = lc.publisher<Ping>("/control/command");
  } catch (const GraphError& e) {
    std::printf("the writer was refused: %s\n", e.what());
  }
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (secret.matched_readers() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(secret.matched_readers(), 1u) << "the granted subscription was not matched";
  std::this_thread::sleep_for(1s);
  for (uint64_t i = 0; i < 20; ++i) {
    auto s = secret.loan_zeroed();
    s->seq(i);
    secret.publish(std::move(s));
    if (forged) {
      auto f = forged->loan_zeroed();
      f->seq(i);
      forged->publish(std::move(f));
    }
    std::this_thread::sleep_for(10ms);
  }
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (secrets.load() < 20 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(secrets.load(), 20) << "the granted subscription";
  EXPECT_EQ(commands.load(), 0) << "a command from an enclave without the grant arrived";
  if (forged) {
    EXPECT_EQ(forged->matched_readers(), 0u);
  }
}

TEST_F(SecureGraph, TheSameTestWithoutSecurityWouldSeeTheOutsider) {
  // The check above, with every side unsecured: it must see the outsider, or it proves nothing.
  const auto index = iahrl::graph::PluginIndex::load_default();
  iahrl::graph::Container a(options("a", ks(), "/pub", false), index);
  iahrl::graph::Container b(options("b", ks(), "/", false), index);
  std::atomic<int> got{0};
  a.make_context("listener").subscribe<Ping>("/secret", [&](const Ping&) { ++got; });
  auto w = b.make_context("talker").publisher<Ping>("/secret");
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (w.matched_readers() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_EQ(w.matched_readers(), 1u);
  for (uint64_t i = 0; i < 5; ++i) {
    auto s = w.loan_zeroed();
    s->seq(i);
    w.publish(std::move(s));
    std::this_thread::sleep_for(10ms);
  }
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (got.load() < 5 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(10ms);
  EXPECT_EQ(got.load(), 5);
}

}  // namespace
