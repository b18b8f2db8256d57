// The keys of a lab for DDS Security (security.hpp), with OpenSSL 3: EC P-256 keys, X.509
// certificates signed with ECDSA-SHA256, governance and permissions documents signed as
// S/MIME (multipart/signed, detached, text), as `openssl smime -sign -text` writes them.
#include <fcntl.h>
#include <fnmatch.h>
#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "nudge/net/messages.hpp"
#include "nudge/net/security.hpp"

namespace nudge::net {

namespace fs = std::filesystem;

const char* to_string(NodeRole r) noexcept {
  switch (r) {
    case NodeRole::kMaster: return "master";
    case NodeRole::kSlave: return "slave";
    case NodeRole::kObserver: return "observer";
  }
  return "?";
}

NodeRole parse_role(const std::string& s) {
  if (s == "master") return NodeRole::kMaster;
  if (s == "slave") return NodeRole::kSlave;
  if (s == "observer") return NodeRole::kObserver;
  throw std::invalid_argument("unknown node role '" + s + "' (master, slave or observer)");
}

RoleTopics role_topics(NodeRole r) {
  // Joint states: rt/joint_states or rt/<namespace>/joint_states, in the default partition;
  // so are the slave's other ROS 2 topics (docs/ros2.md).
  const std::string js = kJointStateTopic, js_ns = "rt/*/joint_states";
  const std::vector<std::string> ros = {"rt/tf", "rt/tf_static", "rt/nudge/guidance", "rt/robot_description",
                                        "rt/*/robot_description"};
  RoleTopics t;
  switch (r) {
    case NodeRole::kMaster:
      t.publish_partitioned = {kCommandTopic};
      t.subscribe_partitioned = {kStateTopic};
      break;
    case NodeRole::kSlave:
      t.publish_partitioned = {kStateTopic};
      t.subscribe_partitioned = {kCommandTopic};
      t.publish_default = {js, js_ns};
      t.publish_default.insert(t.publish_default.end(), ros.begin(), ros.end());
      break;
    case NodeRole::kObserver:
      t.subscribe_partitioned = {kStateTopic};
      t.subscribe_default = {js, js_ns};
      t.subscribe_default.insert(t.subscribe_default.end(), ros.begin(), ros.end());
      break;
  }
  return t;
}

namespace {

// ------------------------------------------------------------------- OpenSSL helpers

[[noreturn]] void ssl_fail(const std::string& what) {
  std::string detail;
  unsigned long e;
  while ((e = ERR_get_error()) != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    detail += std::string(detail.empty() ? "" : "; ") + buf;
  }
  throw std::runtime_error("keys: " + what + (detail.empty() ? "" : ": " + detail));
}

struct Free {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(BIO* p) const { BIO_free_all(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
  void operator()(BIGNUM* p) const { BN_free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Free>;
using Cert = std::unique_ptr<X509, Free>;
using Bio = std::unique_ptr<BIO, Free>;

std::string bio_string(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("keys: cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes a new file (never overwrites) with the given mode.
void write_new(const fs::path& p, const std::string& text, mode_t mode) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw std::runtime_error("keys: cannot create " + p.string() + " (it may exist already)");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("keys: cannot write " + p.string());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error("keys: cannot write " + p.string());
}

Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) ssl_fail("cannot generate an EC P-256 key");
  return k;
}

std::string key_pem(EVP_PKEY* k) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr) != 1) ssl_fail("cannot write a key");
  return bio_string(b.get());
}

std::string cert_pem(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_X509(b.get(), c) != 1) ssl_fail("cannot write a certificate");
  return bio_string(b.get());
}

Key read_key(const fs::path& p) {
  const std::string t = read_text(p);
  Bio b(BIO_new_mem_buf(t.data(), static_cast<int>(t.size())));
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) ssl_fail("cannot read the private key " + p.string());
  return k;
}

Cert read_cert(const fs::path& p) {
  const std::string t = read_text(p);
  Bio b(BIO_new_mem_buf(t.data(), static_cast<int>(t.size())));
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) ssl_fail("cannot read the certificate " + p.string());
  return c;
}

std::string subject_of(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b || X509_NAME_print_ex(b.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253) < 0)
    ssl_fail("cannot print a subject name");
  return bio_string(b.get());
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr || X509_add_ext(cert, ext, -1) != 1) {
    X509_EXTENSION_free(ext);
    ssl_fail(std::string("cannot add the extension ") + value);
  }
  X509_EXTENSION_free(ext);
}

// A certificate for `key` named CN=cn,O=org; self-signed when issuer is null.
Cert make_cert(EVP_PKEY* key, const std::string& cn, const std::string& org, int days, X509* issuer,
               EVP_PKEY* issuer_key) {
  Cert c(X509_new());
  if (!c) ssl_fail("X509_new");
  X509_set_version(c.get(), 2);  // v3
  std::unique_ptr<BIGNUM, Free> serial(BN_new());
  if (!serial || BN_rand(serial.get(), 64, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get())) == nullptr)
    ssl_fail("cannot make a serial number");
  // An hour of slack for clocks that are a little behind.
  if (X509_gmtime_adj(X509_getm_notBefore(c.get()), -3600) == nullptr ||
      X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(days) * 86400L) == nullptr)
    ssl_fail("cannot set the validity");
  X509_NAME* name = X509_get_subject_name(c.get());
  if (X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(org.c_str()), -1, -1,
                                 0) != 1 ||
      X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1,
                                 0) != 1)
    ssl_fail("cannot set the subject name");
  X509* signer = issuer ? issuer : c.get();
  if (X509_set_issuer_name(c.get(), X509_get_subject_name(signer)) != 1 || X509_set_pubkey(c.get(), key) != 1)
    ssl_fail("cannot set issuer or key");
  if (issuer == nullptr) {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    add_ext(c.get(), signer, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_ext(c.get(), signer, NID_subject_key_identifier, "hash");
  if (X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256()) == 0) ssl_fail("cannot sign a certificate");
  return c;
}

// S/MIME signature of a document, as `openssl smime -sign -text` (detached, multipart/signed).
std::string smime_sign(const std::string& doc, X509* cert, EVP_PKEY* key) {
  Bio in(BIO_new_mem_buf(doc.data(), static_cast<int>(doc.size())));
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  std::unique_ptr<PKCS7, Free> p7(PKCS7_sign(cert, key, nullptr, in.get(), flags));
  if (!p7) ssl_fail("cannot sign a document");
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) ssl_fail("cannot write S/MIME");
  return bio_string(out.get());
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string domains_xml(const LabKeysOptions& o, const std::string& indent) {
  if (o.domain_min == o.domain_max) return indent + "<domains><id>" + std::to_string(o.domain_min) + "</id></domains>\n";
  return indent + "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" +
         std::to_string(o.domain_max) + "</max></id_range></domains>\n";
}

std::string utc(std::int64_t unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

void check_options(const LabKeysOptions& o) {
  if (o.dir.empty()) throw std::invalid_argument("keys: no folder given");
  if (o.nodes.empty()) throw std::invalid_argument("keys: no node given");
  for (const auto& n : o.nodes)
    if (!valid_name(n.name))
      throw std::invalid_argument("keys: node name '" + n.name + "' must be 1-64 characters of [A-Za-z0-9_-]");
  for (std::size_t i = 0; i < o.nodes.size(); ++i)
    for (std::size_t j = i + 1; j < o.nodes.size(); ++j)
      if (o.nodes[i].name == o.nodes[j].name) throw std::invalid_argument("keys: node '" + o.nodes[i].name + "' given twice");
  if (o.days < 1 || o.days > 36500) throw std::invalid_argument("keys: days must be in [1, 36500]");
  if (o.domain_min > o.domain_max || o.domain_max > 230)
    throw std::invalid_argument("keys: the domain range must be within [0, 230] (Cyclone's limit for DDS Security)");
  if (o.partition.empty() || o.partition.size() > 256 || o.partition.find_first_of("<>&\"',") != std::string::npos)
    throw std::invalid_argument("keys: partition expression '" + o.partition + "' is empty or has characters <>&\"',");
  if (o.organisation.empty() || o.organisation.size() > 64 || o.organisation.find_first_of(",+=\\<>;\"#") != std::string::npos)
    throw std::invalid_argument("keys: organisation must be 1-64 characters without ,+=\\<>;\"#");
}

}  // namespace

std::string governance_xml(const LabKeysOptions& o) {
  std::string x =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!-- nudge: DDS Security governance (docs/security.md). Signed by the lab CA as governance.p7s. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n";
  x += domains_xml(o, "      ");
  x += "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x;
}

std::string permissions_xml(const LabKeysOptions& o, const std::string& subject, NodeRole role,
                            std::int64_t not_before_unix_s, std::int64_t not_after_unix_s) {
  const RoleTopics t = role_topics(role);
  auto topics = [](const std::vector<std::string>& v, const std::string& ind) {
    std::string s = ind + "<topics>";
    for (const auto& p : v) s += "<topic>" + xml_escape(p) + "</topic>";
    return s + "</topics>\n";
  };
  auto section = [&](const char* tag, const std::vector<std::string>& v, bool partitioned) {
    if (v.empty()) return std::string();
    std::string s = std::string("        <") + tag + ">\n" + topics(v, "          ");
    // Without <partitions> a rule covers only the default partition (ROS 2's: the joint
    // states, /tf, ... and, without --partition, the link); the link's rule names the
    // partitions its expression allows.
    if (partitioned) s += "          <partitions><partition>" + xml_escape(o.partition) + "</partition></partitions>\n";
    return s + "        </" + tag + ">\n";
  };
  std::string x =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!-- nudge: DDS Security permissions of one node, role " + std::string(to_string(role)) +
      " (docs/security.md). Signed by the lab CA as permissions.p7s. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" + xml_escape(std::string(to_string(role))) + "\">\n"
      "      <subject_name>" + xml_escape(subject) + "</subject_name>\n"
      "      <validity><not_before>" + utc(not_before_unix_s) + "</not_before><not_after>" + utc(not_after_unix_s) +
      "</not_after></validity>\n";
  const std::string partitioned = section("publish", t.publish_partitioned, true) +
                                  section("subscribe", t.subscribe_partitioned, true);
  // The default partition has the empty name: an expression that matches it ("*", the
  // default) lets the link run there too (nudge's default, without --partition).
  std::vector<std::string> pub_default = t.publish_default, sub_default = t.subscribe_default;
  if (fnmatch(o.partition.c_str(), "", 0) == 0) {
    pub_default.insert(pub_default.begin(), t.publish_partitioned.begin(), t.publish_partitioned.end());
    sub_default.insert(sub_default.begin(), t.subscribe_partitioned.begin(), t.subscribe_partitioned.end());
  }
  const std::string defaults = section("publish", pub_default, false) + section("subscribe", sub_default, false);
  for (const std::string* rule : {&partitioned, &defaults}) {
    if (rule->empty()) continue;
    x += "      <allow_rule>\n" + domains_xml(o, "        ") + *rule + "      </allow_rule>\n";
  }
  x += "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x;
}

std::string certificate_subject(const fs::path& pem) { return subject_of(read_cert(pem).get()); }

SecurityFiles security_files(const std::string& dir) {
  if (dir.empty()) throw std::invalid_argument("security: no folder given");
  std::error_code ec;
  const fs::path d = fs::absolute(fs::path(dir), ec);
  if (ec || !fs::is_directory(d, ec))
    throw std::invalid_argument("security: " + dir + " is not a folder (make one with `nudge keys`)");
  if (d.string().find_first_of(",<>&\"'") != std::string::npos)
    throw std::invalid_argument("security: the folder path " + d.string() + " must not contain , < > & \" '");
  SecurityFiles f{d / kCaCertFile, d / kIdentityCertFile, d / kIdentityKeyFile, d / kGovernanceFile,
                  d / kPermissionsFile};
  for (const fs::path* p : {&f.ca_cert, &f.identity_cert, &f.identity_key, &f.governance, &f.permissions}) {
    if (::access(p->c_str(), R_OK) != 0)
      throw std::invalid_argument("security: " + p->string() + " is missing or unreadable (a node folder of `nudge keys` has " +
                                  kCaCertFile + ", " + kIdentityCertFile + ", " + kIdentityKeyFile + ", " + kGovernanceFile +
                                  ", " + kPermissionsFile + ")");
  }
  // The identity must be signed by the CA and valid now: Cyclone's own error for these
  // is a terse log line.
  Cert ca, id;
  try {
    ca = read_cert(f.ca_cert);
    id = read_cert(f.identity_cert);
    read_key(f.identity_key);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(std::string("security: ") + e.what());
  }
  std::unique_ptr<X509_STORE, Free> store(X509_STORE_new());
  std::unique_ptr<X509_STORE_CTX, Free> ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca.get()) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), id.get(), nullptr) != 1)
    ssl_fail("cannot check the identity certificate");
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    throw std::invalid_argument("security: " + f.identity_cert.string() + " does not verify against " + f.ca_cert.string() +
                                ": " + X509_verify_cert_error_string(err));
  }
  struct stat st{};
  if (::stat(f.identity_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0)
    throw std::invalid_argument("security: " + f.identity_key.string() +
                                " is readable by other users (chmod 600 it: it is this node's identity)");
  return f;
}

LabKeysReport make_lab_keys(const LabKeysOptions& o) {
  check_options(o);
  LabKeysReport rep;
  std::error_code ec;
  fs::create_directories(o.dir, ec);
  if (ec) throw std::runtime_error("keys: cannot create " + o.dir.string() + ": " + ec.message());
  const fs::path ca_dir = o.dir / "ca";
  for (const auto& n : o.nodes)
    if (fs::exists(o.dir / n.name)) throw std::runtime_error("keys: " + (o.dir / n.name).string() + " exists already");

  Key ca_key;
  Cert ca;
  if (fs::exists(ca_dir / "ca_key.pem")) {
    ca_key = read_key(ca_dir / "ca_key.pem");
    ca = read_cert(ca_dir / kCaCertFile);
  } else {
    fs::create_directories(ca_dir, ec);
    if (ec) throw std::runtime_error("keys: cannot create " + ca_dir.string());
    ::chmod(ca_dir.c_str(), 0700);
    ca_key = new_key();
    ca = make_cert(ca_key.get(), o.organisation + " CA", o.organisation, o.days, nullptr, nullptr);
    write_new(ca_dir / "ca_key.pem", key_pem(ca_key.get()), 0600);
    write_new(ca_dir / kCaCertFile, cert_pem(ca.get()), 0644);
    rep.created_ca = true;
  }
  // One governance document for the whole lab (participants must agree on it).
  const fs::path gov_path = o.dir / "governance.xml";
  std::string gov;
  if (fs::exists(gov_path)) {
    gov = read_text(gov_path);
  } else {
    gov = governance_xml(o);
    write_new(gov_path, gov, 0644);
  }
  const std::string gov_signed = smime_sign(gov, ca.get(), ca_key.get());
  const std::string ca_pem = cert_pem(ca.get());
  const std::int64_t now = static_cast<std::int64_t>(std::time(nullptr));
  for (const auto& n : o.nodes) {
    const fs::path d = o.dir / n.name;
    if (!fs::create_directory(d, ec) || ec) throw std::runtime_error("keys: cannot create " + d.string());
    ::chmod(d.c_str(), 0700);
    Key k = new_key();
    Cert c = make_cert(k.get(), n.name, o.organisation, o.days, ca.get(), ca_key.get());
    const std::string subject = subject_of(c.get());
    const std::string perm = permissions_xml(o, subject, n.role, now - 3600, now + static_cast<std::int64_t>(o.days) * 86400);
    write_new(d / kIdentityKeyFile, key_pem(k.get()), 0600);
    write_new(d / kIdentityCertFile, cert_pem(c.get()), 0644);
    write_new(d / kCaCertFile, ca_pem, 0644);
    write_new(d / kGovernanceFile, gov_signed, 0644);
    write_new(d / "permissions.xml", perm, 0644);
    write_new(d / kPermissionsFile, smime_sign(perm, ca.get(), ca_key.get()), 0644);
    write_new(d / "role", std::string(to_string(n.role)) + "\n", 0644);
    rep.node_dirs.push_back(d);
    rep.subjects.push_back(subject);
  }
  return rep;
}

}  // namespace nudge::net
