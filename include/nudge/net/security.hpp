#pragma once
// DDS Security for the master-slave link (docs/security.md): the keys of a lab, made with
// OpenSSL as the OMG DDS Security 1.1 builtin plugins (Cyclone's dds_security_auth,
// dds_security_ac, dds_security_crypto) require.
//
//   DIR/ca/ca_cert.pem, ca_key.pem   the lab's certificate authority (identity CA and
//                                    permissions CA in one); keep ca_key.pem off the nodes
//   DIR/governance.xml               the domain rules (readable copy)
//   DIR/<node>/                      one folder per node, all it needs (`--security DIR/<node>`):
//       ca_cert.pem                  the lab CA
//       identity_cert.pem, identity_key.pem   the node's identity (EC P-256; key mode 0600)
//       governance.p7s               the governance document, signed by the CA (S/MIME)
//       permissions.xml, permissions.p7s      what the node may publish and subscribe, signed
//
// Governance: no unauthenticated participants, join access control, discovery and liveliness
// encrypted, every topic with read and write access control, submessages signed with origin
// authentication (a receiver cannot forge a sender's samples to others) and payloads
// encrypted. Permissions by role: a master publishes commands and reads states; a slave
// publishes states and joint states and reads commands; an observer only reads states and
// joint states. Topics are named by role (role_topics()), from the topic names in
// messages.hpp, so the permissions follow those names.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace nudge::net {

enum class NodeRole { kMaster, kSlave, kObserver };
const char* to_string(NodeRole r) noexcept;
NodeRole parse_role(const std::string& s);  // "master", "slave", "observer"; throws std::invalid_argument

// The topic patterns (DDS Security fnmatch expressions) a role may publish and subscribe to.
struct RoleTopics {
  // The link (rt/nudge/operator_command, rt/nudge/slave_state): in the partitions of
  // LabKeysOptions::partition (the default partition too when it matches the empty name).
  std::vector<std::string> publish_partitioned, subscribe_partitioned;
  std::vector<std::string> publish_default, subscribe_default;          // in the default partition (ROS 2)
};
RoleTopics role_topics(NodeRole r);

// The files of a node folder (--security DIR).
struct SecurityFiles {
  std::filesystem::path ca_cert, identity_cert, identity_key, governance, permissions;
};
inline constexpr const char* kCaCertFile = "ca_cert.pem";
inline constexpr const char* kIdentityCertFile = "identity_cert.pem";
inline constexpr const char* kIdentityKeyFile = "identity_key.pem";
inline constexpr const char* kGovernanceFile = "governance.p7s";
inline constexpr const char* kPermissionsFile = "permissions.p7s";

// The files of `dir` (absolute paths). Throws std::invalid_argument naming the first one
// missing or unreadable, an identity certificate not signed by ca_cert.pem, or one outside
// its validity period.
SecurityFiles security_files(const std::string& dir);

// Subject name of a PEM certificate as DDS Security compares it (RFC 2253, as
// `openssl x509 -noout -subject -nameopt RFC2253` prints it). Throws std::runtime_error.
std::string certificate_subject(const std::filesystem::path& pem);

struct LabNode {
  std::string name;  // [A-Za-z0-9_-]{1,64}: folder name and certificate CN
  NodeRole role = NodeRole::kMaster;
};

struct LabKeysOptions {
  std::filesystem::path dir;
  std::vector<LabNode> nodes;           // e.g. {"master", kMaster}, {"slave", kSlave}
  std::string organisation = "nudge lab";
  int days = 365;                       // validity of the certificates and permissions
  std::uint32_t domain_min = 0, domain_max = 230;  // DDS domains the documents cover (Cyclone: <= 230)
  // The partition(s) the permissions let the link use (fnmatch; the default partition is the
  // empty name, so "*" covers it and every named one).
  std::string partition = "*";
};

struct LabKeysReport {
  bool created_ca = false;                       // false: the CA in DIR/ca was reused
  std::vector<std::filesystem::path> node_dirs;  // one per node, in order
  std::vector<std::string> subjects;             // their certificate subjects
};

// Creates DIR/ca (unless it exists: then its CA signs the new nodes, so a node can be
// added later), DIR/governance.xml and one folder per node. Refuses to overwrite a node
// folder that exists. Throws std::invalid_argument (bad options) or std::runtime_error.
LabKeysReport make_lab_keys(const LabKeysOptions& options);

// The documents (unsigned XML), for tests and for reading.
std::string governance_xml(const LabKeysOptions& options);
std::string permissions_xml(const LabKeysOptions& options, const std::string& subject, NodeRole role,
                            std::int64_t not_before_unix_s, std::int64_t not_after_unix_s);

}  // namespace nudge::net
