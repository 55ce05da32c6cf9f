#pragma once
// DDS Security for iahrl's participants, with the keystores of ROS 2's SROS2 (`ros2 security`).
//
// A keystore is a directory:
//   public/   ca.cert.pem, identity_ca.cert.pem and permissions_ca.cert.pem (the last two links
//             to the first: one CA signs identities and permissions, as SROS2 makes it)
//   private/  ca.key.pem, identity_ca.key.pem and permissions_ca.key.pem (links likewise)
//   enclaves/ governance.xml and governance.p7s (signed by the permissions CA), and per enclave
//             (a ROS 2 enclave name such as /sim, a directory enclaves/sim) cert.pem and key.pem
//             (the enclave's identity, signed by the identity CA), identity_ca.cert.pem,
//             permissions_ca.cert.pem and governance.p7s (links), permissions.xml and
//             permissions.p7s.
// Keys are ECDSA P-256, certificates X.509 v3 signed with SHA-256, governance and permissions
// S/MIME (PKCS#7, detached, text), all through OpenSSL's library.
//
// A participant runs secure when ROS_SECURITY_ENABLE is "true": its enclave's files (the
// enclave from ROS_SECURITY_ENCLAVE_OVERRIDE if set, else the container's) under
// ROS_SECURITY_KEYSTORE configure Fast DDS's builtin plugins (PKI-DH authentication,
// Access-Permissions access control, AES-GCM-GMAC cryptography). ROS_SECURITY_STRATEGY=Enforce
// makes a missing file an error; otherwise (Permissive, ROS 2's default) such a participant
// runs without security.

#include <optional>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace iahrl::graph {

struct Bringup;

struct SecurityOptions {
  bool enabled = false;
  std::string keystore;
  std::string enclave = "/";  // the enclave whose files the participant uses
  bool enforce = false;       // Enforce: missing files are an error; Permissive: run without
};

// The four ROS_SECURITY_* variables, for a participant whose own enclave is `enclave`.
SecurityOptions security_from_env(const std::string& enclave = "/");

// What is wrong with an enclave name, empty when nothing: it is absolute ("/", "/sim",
// "/robot/sim") without an empty, "." or ".." part.
std::string enclave_name_problem(const std::string& enclave);

// The directory of an enclave in a keystore. Throws GraphError for a name with a problem.
std::string enclave_directory(const std::string& keystore, const std::string& enclave);

// With security on: what the enclave lacks ("ROS_SECURITY_KEYSTORE (...)" or the first missing
// file's path); empty when nothing is missing or security is off. Throws GraphError for a bad
// enclave name.
std::string missing_security_file(const SecurityOptions& s);

// Sets the security plugins' properties on `qos` from the enclave's files and returns true; with
// security off returns false. A missing file throws GraphError (Enforce) naming it, or returns
// false (Permissive).
bool apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityOptions& s);

// A participant as ROS 2 makes one for the enclave it runs as, `s.enclave` (as rcl: the
// override's when ROS_SECURITY_ENCLAVE_OVERRIDE is set): USER_DATA "enclave=E;" and the
// participant's name, then apply_security. Returns whether the participant runs secure.
bool set_ros_participant(eprosima::fastdds::dds::DomainParticipantQos& qos,
                         const SecurityOptions& s);

// `iahrl security ...`. Each throws GraphError naming what failed.
struct KeystoreOptions {
  int valid_days = 3650;  // of every certificate and permission grant
  int domain_min = 0;     // the domains governance and permissions cover
  int domain_max = 232;
  std::string ca_name = "iahrl keystore CA";
};
// Creates the keystore's CA, its public/ and private/ files and the signed governance. An
// existing keystore (its CA files present) is left as it is.
void create_keystore(const std::string& keystore, const KeystoreOptions& o = {});
// Creates an enclave's key, certificate and links, and permissions granting it every topic on
// the keystore's domains (signed). An existing enclave is left as it is.
void create_enclave(const std::string& keystore, const std::string& enclave,
                    const KeystoreOptions& o = {});
// The enclaves of a keystore (every directory under enclaves/ holding a cert.pem), sorted.
std::vector<std::string> list_enclaves(const std::string& keystore);
// Least privilege. A policy in SROS2's policy format (version 0.2.0): per enclave, per node
// (profile), the topics it publishes and subscribes, as ROS names (relative ones resolve against
// the profile's namespace).
struct PolicyNode {
  std::string ns = "/";
  std::string node;
  std::vector<std::string> publish, subscribe;
  bool parameter_services = true;  // the node serves its parameters (rq/ and rr/ of its name)
};
struct PolicyEnclave {
  std::string path;
  std::vector<PolicyNode> nodes;
  bool clock = false;  // its container follows /clock (use_sim_time)
};
// The policy of a bringup: each container's enclave gets exactly the topics its components
// publish and subscribe (the endpoints load_bringup described), containers sharing an enclave
// merged.
std::vector<PolicyEnclave> policy_of(const Bringup& bringup);
std::string policy_xml(const std::vector<PolicyEnclave>& policy);
// Reads a policy file; GraphError naming the file and what is wrong.
std::vector<PolicyEnclave> read_policy(const std::string& file);
// Replaces an enclave's permissions (permissions.xml, permissions.p7s) by the policy's grant for
// that enclave: its nodes' topics, plus what a ROS 2 node needs to be seen (ros_discovery_info,
// /rosout, /parameter_events, its parameter services, /clock when it follows it); everything
// else denied. GraphError when the policy has no such enclave.
void create_permission(const std::string& keystore, const std::string& enclave,
                       const std::string& policy_file, const KeystoreOptions& o = {});

// Signs `xml_file` as S/MIME with the keystore's permissions CA into `p7s_file`.
void sign_with_permissions_ca(const std::string& keystore, const std::string& xml_file,
                              const std::string& p7s_file);

}  // namespace iahrl::graph
