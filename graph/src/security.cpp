#include "iahrl/graph/security.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <tinyxml2.h>

#include "iahrl/graph/atomic_file.hpp"
#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/ros_graph.hpp"

namespace iahrl::graph {
namespace {

namespace fs = std::filesystem;

// OpenSSL's objects, freed by their own functions.
template <class T, void (*Free)(T*)>
struct Freer {
  void operator()(T* p) const { Free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Freer<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Freer<X509, X509_free>>;
using Bio = std::unique_ptr<BIO, Freer<BIO, BIO_free_all>>;
using Pkcs7 = std::unique_ptr<PKCS7, Freer<PKCS7, PKCS7_free>>;
using Extension = std::unique_ptr<X509_EXTENSION, Freer<X509_EXTENSION, X509_EXTENSION_free>>;
using BigNum = std::unique_ptr<BIGNUM, Freer<BIGNUM, BN_free>>;

// `what` with OpenSSL's first queued error, the queue emptied.
[[noreturn]] void fail(const std::string& what) {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  std::string msg = what;
  if (e) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    msg += std::string(" (") + buf + ")";
  }
  throw GraphError("security: " + msg);
}

std::string read_text(const fs::path& p) {
  try {
    return read_file(p);
  } catch (const std::runtime_error& e) {
    throw GraphError(std::string("security: ") + e.what());
  }
}

Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) fail("cannot make an ECDSA P-256 key");
  return k;
}

void write_key(const fs::path& p, EVP_PKEY* key) {
  {  // owner-only before the key is in it
    std::ofstream touch(p, std::ios::binary | std::ios::trunc);
    if (!touch) throw GraphError("security: cannot write " + p.string());
  }
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  Bio out(BIO_new_file(p.c_str(), "w"));
  if (!out) fail("cannot write " + p.string());
  if (!PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr))
    fail("cannot write the key " + p.string());
}

Key read_key(const fs::path& p) {
  Bio in(BIO_new_file(p.c_str(), "r"));
  if (!in) fail("cannot read " + p.string());
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!k) fail("no private key in " + p.string());
  return k;
}

void write_cert(const fs::path& p, X509* cert) {
  Bio out(BIO_new_file(p.c_str(), "w"));
  if (!out || !PEM_write_bio_X509(out.get(), cert)) fail("cannot write " + p.string());
}

Cert read_cert(const fs::path& p) {
  Bio in(BIO_new_file(p.c_str(), "r"));
  if (!in) fail("cannot read " + p.string());
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) fail("no certificate in " + p.string());
  return c;
}

void add_extension(X509* cert, X509V3_CTX* ctx, int nid, const char* value) {
  Extension ext(X509V3_EXT_conf_nid(nullptr, ctx, nid, value));
  if (!ext || !X509_add_ext(cert, ext.get(), -1)) fail(std::string("cannot add ") + value);
}

// An X.509 v3 certificate for `common_name`'s key, signed by `issuer` (itself when null).
Cert make_cert(const std::string& common_name, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key,
               bool ca, int valid_days) {
  Cert c(X509_new());
  if (!c) fail("cannot make a certificate");
  X509_set_version(c.get(), 2);
  BigNum serial(BN_new());
  if (!serial || !BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) ||
      !BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get())))
    fail("cannot draw a serial number");
  X509_gmtime_adj(X509_getm_notBefore(c.get()), 0);
  X509_time_adj_ex(X509_getm_notAfter(c.get()), valid_days, 0, nullptr);
  X509_NAME* name = X509_get_subject_name(c.get());
  if (!X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                  reinterpret_cast<const unsigned char*>(common_name.c_str()), -1,
                                  -1, 0))
    fail("cannot name the certificate " + common_name);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name);
  if (!X509_set_pubkey(c.get(), key)) fail("cannot set the certificate's key");
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer ? issuer : c.get(), c.get(), nullptr, nullptr, 0);
  add_extension(c.get(), &ctx, NID_basic_constraints,
                ca ? "critical,CA:TRUE,pathlen:1" : "critical,CA:FALSE");
  add_extension(c.get(), &ctx, NID_subject_key_identifier, "hash");
  add_extension(c.get(), &ctx, NID_authority_key_identifier, "keyid:always");
  // No key usage: the CA also signs governance and permissions (S/MIME), and a key usage
  // without digitalSignature would make its certificate unsuitable for that.
  if (X509_sign(c.get(), issuer_key, EVP_sha256()) <= 0) fail("cannot sign " + common_name);
  return c;
}

// `data` signed as S/MIME (detached, text: the signed part is the data as text/plain, as the
// DDS Security plugins read governance and permissions) with `cert`'s key.
void sign_smime(const std::string& data, const fs::path& out_file, X509* cert, EVP_PKEY* key) {
  Bio in(BIO_new_mem_buf(data.data(), static_cast<int>(data.size())));
  Pkcs7 p7(PKCS7_sign(cert, key, nullptr, in.get(), PKCS7_DETACHED | PKCS7_TEXT));
  if (!p7) fail("cannot sign " + out_file.string());
  Bio again(BIO_new_mem_buf(data.data(), static_cast<int>(data.size())));
  Bio out(BIO_new_file(out_file.c_str(), "w"));
  if (!out || !SMIME_write_PKCS7(out.get(), p7.get(), again.get(), PKCS7_DETACHED | PKCS7_TEXT))
    fail("cannot write " + out_file.string());
}

std::string utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

constexpr const char* kXmlHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"";

std::string domains_xml(const KeystoreOptions& o, const char* indent) {
  std::ostringstream s;
  s << indent << "<domains>\n"
    << indent << "  <id_range><min>" << o.domain_min << "</min><max>" << o.domain_max
    << "</max></id_range>\n"
    << indent << "</domains>\n";
  return s.str();
}

// Governance for every domain of the keystore: only authenticated participants join, discovery
// and liveliness encrypted, every message signed, every topic's data encrypted and access to
// every topic decided by the permissions.
std::string governance_xml(const KeystoreOptions& o) {
  std::ostringstream s;
  s << kXmlHead
    << " xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n"
    << "    <domain_rule>\n"
    << domains_xml(o, "      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n"
    << "        <topic_rule>\n"
    << "          <topic_expression>*</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
    << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
    << "        </topic_rule>\n"
    << "      </topic_access_rules>\n"
    << "    </domain_rule>\n"
    << "  </domain_access_rules>\n"
    << "</dds>\n";
  return s.str();
}

std::string xml_escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string topics_xml(const char* verb, const std::vector<std::string>& topics) {
  std::ostringstream s;
  s << "        <" << verb << ">\n          <topics>\n";
  for (const auto& t : topics) s << "            <topic>" << xml_escape(t) << "</topic>\n";
  s << "          </topics>\n        </" << verb << ">\n";
  return s.str();
}

// Permissions for one enclave: publish and subscribe the DDS topics named (patterns: `*` is
// every topic) on the keystore's domains, everything else denied.
std::string permissions_xml(const std::string& enclave, const KeystoreOptions& o,
                            const std::vector<std::string>& publish = {"*"},
                            const std::vector<std::string>& subscribe = {"*"}) {
  const std::time_t now = std::time(nullptr);
  std::ostringstream s;
  s << kXmlHead
    << " xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n"
    << "    <grant name=\"" << xml_escape(enclave) << "\">\n"
    << "      <subject_name>CN=" << xml_escape(enclave) << "</subject_name>\n"
    << "      <validity>\n"
    << "        <not_before>" << utc(now) << "</not_before>\n"
    << "        <not_after>" << utc(now + static_cast<std::time_t>(o.valid_days) * 86400)
    << "</not_after>\n"
    << "      </validity>\n"
    << "      <allow_rule>\n"
    << domains_xml(o, "        ") << topics_xml("publish", publish)
    << topics_xml("subscribe", subscribe) << "      </allow_rule>\n"
    << "      <default>DENY</default>\n"
    << "    </grant>\n"
    << "  </permissions>\n"
    << "</dds>\n";
  return s.str();
}

void make_link(const fs::path& target, const fs::path& link_path) {
  std::error_code ec;
  if (fs::is_symlink(link_path, ec) || fs::exists(link_path, ec)) return;
  fs::create_symlink(target, link_path, ec);
  if (ec) throw GraphError("security: cannot link " + link_path.string() + ": " + ec.message());
}

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

}  // namespace

std::string enclave_name_problem(const std::string& enclave) {
  if (enclave.empty() || enclave[0] != '/')
    return "an enclave name starts with '/' (got '" + enclave + "')";
  if (enclave == "/") return {};
  for (std::size_t at = 1; at <= enclave.size();) {  // every part, the one after a last '/' too
    const std::size_t next = std::min(enclave.find('/', at), enclave.size());
    const std::string part = enclave.substr(at, next - at);
    if (part.empty() || part == "." || part == "..")
      return "enclave '" + enclave + "' has an empty, '.' or '..' part";
    at = next + 1;
  }
  return {};
}

std::string enclave_directory(const std::string& keystore, const std::string& enclave) {
  if (const std::string problem = enclave_name_problem(enclave); !problem.empty())
    throw GraphError("security: " + problem);
  // enclaves/ and the name's parts below it ("/" is enclaves/ itself)
  const fs::path dir = fs::path(keystore) / "enclaves";
  return enclave == "/" ? dir.string() : (dir / enclave.substr(1)).string();
}

SecurityOptions security_from_env(const std::string& enclave) {
  SecurityOptions s;
  const char* enable = env("ROS_SECURITY_ENABLE");
  s.enabled = enable && std::string(enable) == "true";
  if (const char* k = env("ROS_SECURITY_KEYSTORE")) s.keystore = k;
  const char* over = env("ROS_SECURITY_ENCLAVE_OVERRIDE");
  s.enclave = over ? over : enclave;
  const char* strategy = env("ROS_SECURITY_STRATEGY");
  s.enforce = strategy && std::string(strategy) == "Enforce";
  return s;
}

std::string missing_security_file(const SecurityOptions& s) {
  if (!s.enabled) return {};
  if (s.keystore.empty()) return "ROS_SECURITY_KEYSTORE (no keystore named)";
  const fs::path dir = enclave_directory(s.keystore, s.enclave);
  for (const char* f : {"identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem",
                        "governance.p7s", "permissions.p7s"}) {
    std::error_code ec;
    if (!fs::exists(dir / f, ec)) return (dir / f).string();
  }
  return {};
}

bool apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityOptions& s) {
  if (!s.enabled) return false;
  if (const std::string missing = missing_security_file(s); !missing.empty()) {
    if (s.enforce)
      throw GraphError("security is enforced but enclave '" + s.enclave + "' lacks " + missing);
    std::fprintf(stderr,
                 "[security] enclave '%s' lacks %s: running without security "
                 "(ROS_SECURITY_STRATEGY is not Enforce)\n",
                 s.enclave.c_str(), missing.c_str());
    return false;
  }
  const std::string dir =
      fs::absolute(enclave_directory(s.keystore, s.enclave)).lexically_normal().string();
  auto& p = qos.properties().properties();
  auto plugin = [&p](const char* name, const char* value) { p.emplace_back(name, value); };
  auto file = [&p, &dir](const char* name, const char* file_name) {
    p.emplace_back(name, "file://" + dir + "/" + file_name);
  };
  plugin("dds.sec.auth.plugin", "builtin.PKI-DH");
  file("dds.sec.auth.builtin.PKI-DH.identity_ca", "identity_ca.cert.pem");
  file("dds.sec.auth.builtin.PKI-DH.identity_certificate", "cert.pem");
  file("dds.sec.auth.builtin.PKI-DH.private_key", "key.pem");
  plugin("dds.sec.access.plugin", "builtin.Access-Permissions");
  file("dds.sec.access.builtin.Access-Permissions.permissions_ca", "permissions_ca.cert.pem");
  file("dds.sec.access.builtin.Access-Permissions.governance", "governance.p7s");
  file("dds.sec.access.builtin.Access-Permissions.permissions", "permissions.p7s");
  plugin("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return true;
}

bool set_ros_participant(eprosima::fastdds::dds::DomainParticipantQos& qos,
                         const SecurityOptions& s) {
  set_ros_participant_identity(qos, s.enclave);
  return apply_security(qos, s);
}

void create_keystore(const std::string& keystore, const KeystoreOptions& o) {
  const fs::path root(keystore);
  const fs::path pub = root / "public", priv = root / "private", enclaves = root / "enclaves";
  std::error_code ec;
  for (const fs::path& d : {pub, priv, enclaves}) {
    fs::create_directories(d, ec);
    if (ec) throw GraphError("security: cannot create " + d.string() + ": " + ec.message());
  }
  fs::permissions(priv, fs::perms::owner_all, fs::perm_options::replace, ec);
  if (!fs::exists(pub / "ca.cert.pem") || !fs::exists(priv / "ca.key.pem")) {
    const Key key = new_key();
    const Cert ca = make_cert(o.ca_name, key.get(), nullptr, key.get(), true, o.valid_days);
    write_key(priv / "ca.key.pem", key.get());
    write_cert(pub / "ca.cert.pem", ca.get());
  }
  for (const char* role : {"identity_ca", "permissions_ca"}) {
    make_link("ca.cert.pem", pub / (std::string(role) + ".cert.pem"));
    make_link("ca.key.pem", priv / (std::string(role) + ".key.pem"));
  }
  if (!fs::exists(enclaves / "governance.p7s")) {
    write_file_atomic(enclaves / "governance.xml", governance_xml(o));
    sign_with_permissions_ca(keystore, (enclaves / "governance.xml").string(),
                             (enclaves / "governance.p7s").string());
  }
}

void sign_with_permissions_ca(const std::string& keystore, const std::string& xml_file,
                              const std::string& p7s_file) {
  const fs::path root(keystore);
  const Cert ca = read_cert(root / "public" / "permissions_ca.cert.pem");
  const Key key = read_key(root / "private" / "permissions_ca.key.pem");
  sign_smime(read_text(xml_file), p7s_file, ca.get(), key.get());
}

void create_enclave(const std::string& keystore, const std::string& enclave,
                    const KeystoreOptions& o) {
  const fs::path root(keystore);
  if (!fs::exists(root / "public" / "identity_ca.cert.pem") ||
      !fs::exists(root / "enclaves" / "governance.p7s"))
    throw GraphError("security: " + keystore + " is not a keystore (create_keystore first)");
  const fs::path dir = enclave_directory(keystore, enclave);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw GraphError("security: cannot create " + dir.string() + ": " + ec.message());
  if (!fs::exists(dir / "cert.pem") || !fs::exists(dir / "key.pem")) {
    const Cert ca = read_cert(root / "public" / "identity_ca.cert.pem");
    const Key ca_key = read_key(root / "private" / "identity_ca.key.pem");
    const Key key = new_key();
    const Cert cert = make_cert(enclave, key.get(), ca.get(), ca_key.get(), false, o.valid_days);
    write_key(dir / "key.pem", key.get());
    write_cert(dir / "cert.pem", cert.get());
  }
  // links relative to the enclave's directory, so the keystore can be moved
  const fs::path up = fs::relative(root, dir);
  make_link(up / "public" / "identity_ca.cert.pem", dir / "identity_ca.cert.pem");
  make_link(up / "public" / "permissions_ca.cert.pem", dir / "permissions_ca.cert.pem");
  if (dir != root / "enclaves")
    make_link(fs::relative(root / "enclaves", dir) / "governance.p7s", dir / "governance.p7s");
  if (!fs::exists(dir / "permissions.p7s")) {
    write_file_atomic(dir / "permissions.xml", permissions_xml(enclave, o));
    sign_with_permissions_ca(keystore, (dir / "permissions.xml").string(),
                             (dir / "permissions.p7s").string());
  }
}

std::vector<std::string> list_enclaves(const std::string& keystore) {
  const fs::path base = fs::path(keystore) / "enclaves";
  std::error_code ec;
  if (!fs::is_directory(base, ec)) throw GraphError("security: no " + base.string());
  std::vector<std::string> out;
  if (fs::exists(base / "cert.pem")) out.push_back("/");
  for (auto it = fs::recursive_directory_iterator(base, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->is_directory() && fs::exists(it->path() / "cert.pem")) {
      std::string name = "/";
      name += fs::relative(it->path(), base).generic_string();
      out.push_back(std::move(name));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// A policy's topic name as an absolute ROS name: "~/x" under the node, "x" under its namespace.
std::string absolute_topic(const PolicyNode& n, const std::string& topic) {
  if (!topic.empty() && topic[0] == '/') return topic;
  if (topic.rfind("~/", 0) == 0) return node_fqn(n.ns, n.node) + topic.substr(1);
  std::string out = n.ns == "/" ? std::string() : n.ns;
  out += "/";
  out += topic;
  return out;
}

std::string line_of(const tinyxml2::XMLElement* e) { return std::to_string(e->GetLineNum()); }

}  // namespace

std::vector<PolicyEnclave> policy_of(const Bringup& bringup) {
  std::map<std::string, PolicyEnclave> by_path;
  for (const ContainerSpec& cs : bringup.containers) {
    PolicyEnclave& e = by_path[cs.enclave];
    e.path = cs.enclave;
    e.clock = e.clock || cs.use_sim_time;
    for (const ComponentSpec& c : cs.components) {
      PolicyNode n;
      n.ns = c.ns;
      n.node = c.name;
      n.parameter_services = cs.parameter_services;
      std::set<std::string> pub, subs;
      const std::string fqn = node_fqn(c.ns, c.name);
      for (const Endpoint& ep : bringup.endpoints) {
        if (ep.container != cs.name || ep.component != fqn) continue;
        (ep.publisher ? pub : subs).insert(ep.topic);
      }
      n.publish.assign(pub.begin(), pub.end());
      n.subscribe.assign(subs.begin(), subs.end());
      e.nodes.push_back(std::move(n));
    }
  }
  std::vector<PolicyEnclave> out;
  for (auto& [path, e] : by_path) out.push_back(std::move(e));
  return out;
}

std::string policy_xml(const std::vector<PolicyEnclave>& policy) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<policy version=\"0.2.0\">\n  <enclaves>\n";
  for (const PolicyEnclave& e : policy) {
    s << "    <enclave path=\"" << xml_escape(e.path) << "\">\n      <profiles>\n";
    for (const PolicyNode& n : e.nodes) {
      s << "        <profile ns=\"" << xml_escape(n.ns) << "\" node=\"" << xml_escape(n.node)
        << "\">\n";
      for (const auto& [verb, topics] :
           {std::pair{"publish", &n.publish}, std::pair{"subscribe", &n.subscribe}}) {
        if (topics->empty()) continue;
        s << "          <topics " << verb << "=\"ALLOW\">\n";
        for (const auto& t : *topics) s << "            <topic>" << xml_escape(t) << "</topic>\n";
        s << "          </topics>\n";
      }
      s << "        </profile>\n";
    }
    s << "      </profiles>\n    </enclave>\n";
  }
  s << "  </enclaves>\n</policy>\n";
  return s.str();
}

std::vector<PolicyEnclave> read_policy(const std::string& file) {
  auto bad = [&](const std::string& what) {
    return GraphError("security: policy " + file + ": " + what);
  };
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS)
    throw bad(doc.ErrorStr() ? doc.ErrorStr() : "unreadable");
  const tinyxml2::XMLElement* root = doc.FirstChildElement("policy");
  const tinyxml2::XMLElement* enclaves = root ? root->FirstChildElement("enclaves") : nullptr;
  if (!enclaves) throw bad("no <policy><enclaves>");
  std::vector<PolicyEnclave> out;
  for (auto* e = enclaves->FirstChildElement("enclave"); e; e = e->NextSiblingElement("enclave")) {
    PolicyEnclave pe;
    const char* path = e->Attribute("path");
    if (!path) throw bad("line " + line_of(e) + ": an <enclave> without a path");
    pe.path = path;
    if (const std::string problem = enclave_name_problem(pe.path); !problem.empty())
      throw bad("line " + line_of(e) + ": " + problem);
    const tinyxml2::XMLElement* profiles = e->FirstChildElement("profiles");
    for (auto* p = profiles ? profiles->FirstChildElement("profile") : nullptr; p;
         p = p->NextSiblingElement("profile")) {
      PolicyNode n;
      const char* node = p->Attribute("node");
      if (!node) throw bad("line " + line_of(p) + ": a <profile> without a node");
      n.node = node;
      if (const char* ns = p->Attribute("ns")) n.ns = ns;
      for (auto* t = p->FirstChildElement("topics"); t; t = t->NextSiblingElement("topics")) {
        const bool pub = t->Attribute("publish", "ALLOW") != nullptr;
        const bool subs = t->Attribute("subscribe", "ALLOW") != nullptr;
        for (auto* topic = t->FirstChildElement("topic"); topic;
             topic = topic->NextSiblingElement("topic")) {
          if (!topic->GetText()) throw bad("line " + line_of(topic) + ": an empty <topic>");
          const std::string name = absolute_topic(n, topic->GetText());
          if (pub) n.publish.push_back(name);
          if (subs) n.subscribe.push_back(name);
        }
      }
      pe.nodes.push_back(std::move(n));
    }
    out.push_back(std::move(pe));
  }
  return out;
}

void create_permission(const std::string& keystore, const std::string& enclave,
                       const std::string& policy_file, const KeystoreOptions& o) {
  const std::vector<PolicyEnclave> policy = read_policy(policy_file);
  const auto it = std::find_if(policy.begin(), policy.end(),
                               [&](const PolicyEnclave& e) { return e.path == enclave; });
  if (it == policy.end())
    throw GraphError("security: policy " + policy_file + " has no enclave '" + enclave + "'");
  const fs::path dir = enclave_directory(keystore, enclave);
  if (!fs::exists(dir / "cert.pem"))
    throw GraphError("security: no enclave " + enclave + " in " + keystore +
                     " (create_enclave first)");
  // ROS 2 names as DDS topics: rt/ for a topic, rq/ and rr/ for a service's requests and replies
  std::set<std::string> pub{"ros_discovery_info", "rt/rosout", "rt/parameter_events"};
  std::set<std::string> subs{"ros_discovery_info"};
  if (it->clock) subs.insert("rt/clock");
  for (const PolicyNode& n : it->nodes) {
    for (const auto& t : n.publish) pub.insert("rt" + t);
    for (const auto& t : n.subscribe) subs.insert("rt" + t);
    if (n.parameter_services) {
      const std::string fqn = node_fqn(n.ns, n.node);
      subs.insert("rq" + fqn + "/*");
      pub.insert("rr" + fqn + "/*");
    }
  }
  write_file_atomic(dir / "permissions.xml", permissions_xml(enclave, o, {pub.begin(), pub.end()},
                                                             {subs.begin(), subs.end()}));
  sign_with_permissions_ca(keystore, (dir / "permissions.xml").string(),
                           (dir / "permissions.p7s").string());
}

}  // namespace iahrl::graph
