// DdsOptions: validation and the Cyclone configuration (network interface, peers, DDS
// Security), combined with the environment's CYCLONEDDS_URI.
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "nudge/net/security.hpp"
#include "nudge/net/transport.hpp"

namespace nudge::net {

namespace {

bool looks_like_address(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789.:abcdefABCDEF") == std::string::npos &&
         s.find_first_of(".:") != std::string::npos;
}

bool is_loopback_interface(const std::string& s) {
  return s == "lo" || s == "localhost" || s == "::1" || s.rfind("127.", 0) == 0;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

const char* env_uri() {
  const char* e = std::getenv("CYCLONEDDS_URI");
  return e != nullptr && *e != '\0' ? e : nullptr;
}

bool mentions(const std::string& text, const char* element_regex) {
  return std::regex_search(text, std::regex(std::string("<\\s*(") + element_regex + ")[\\s/>]"));
}

std::string security_xml(const SecurityFiles& f) {
  auto file = [](const std::filesystem::path& p) { return "file:" + xml_escape(p.string()); };
  return "<Security>"
         "<Authentication><Library path=\"dds_security_auth\" initFunction=\"init_authentication\" "
         "finalizeFunction=\"finalize_authentication\"/>"
         "<IdentityCA>" + file(f.ca_cert) + "</IdentityCA>"
         "<IdentityCertificate>" + file(f.identity_cert) + "</IdentityCertificate>"
         "<PrivateKey>" + file(f.identity_key) + "</PrivateKey></Authentication>"
         "<Cryptographic><Library path=\"dds_security_crypto\" initFunction=\"init_crypto\" "
         "finalizeFunction=\"finalize_crypto\"/></Cryptographic>"
         "<AccessControl><Library path=\"dds_security_ac\" initFunction=\"init_access_control\" "
         "finalizeFunction=\"finalize_access_control\"/>"
         "<PermissionsCA>" + file(f.ca_cert) + "</PermissionsCA>"
         "<Governance>" + file(f.governance) + "</Governance>"
         "<Permissions>" + file(f.permissions) + "</Permissions></AccessControl>"
         "</Security>";
}

}  // namespace

std::string environment_cyclone_config_text() {
  const char* e = env_uri();
  if (e == nullptr) return "";
  // CYCLONEDDS_URI: a comma-separated list of files (file://PATH or PATH) and XML fragments.
  const std::string uri(e);
  std::string text;
  std::stringstream ss(uri);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    if (item.find_first_of("<>") != std::string::npos) {
      text += item + "\n";
      continue;
    }
    std::string path = item.rfind("file://", 0) == 0 ? item.substr(7) : item;
    std::ifstream in(path);
    if (!in)
      throw std::invalid_argument("dds: CYCLONEDDS_URI names '" + item + "', which cannot be read");
    std::stringstream f;
    f << in.rdbuf();
    text += f.str() + "\n";
  }
  return text;
}

bool DdsOptions::secured() const {
  if (!security_dir.empty()) return true;
  const std::string env = environment_cyclone_config_text();
  return !env.empty() && mentions(env, "Security|DDSSecurity");
}

void DdsOptions::validate() const {
  if (domain_id > 232) throw std::invalid_argument("dds: domain id must be in [0, 232], got " + std::to_string(domain_id));
  if (partition.find_first_of("*?[]\\") != std::string::npos)
    throw std::invalid_argument("dds: partition '" + partition + "' must not contain wildcards");
  if (joint_states_decimation < 0) throw std::invalid_argument("dds: joint_states_decimation must be >= 0");
  if (tf_decimation < 0) throw std::invalid_argument("dds: tf_decimation must be >= 0");
  for (const auto& p : peers)
    if (p.empty()) throw std::invalid_argument("dds: empty peer address");
  if (!ros_namespace.empty() &&
      ros_namespace.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/") !=
          std::string::npos)
    throw std::invalid_argument("dds: ros_namespace '" + ros_namespace + "' has characters ROS 2 does not allow");
  // CYCLONEDDS_URI and these options are combined (its settings first, then ours), so a
  // setting both make would be applied twice or one would hide the other: refuse that.
  const std::string env = environment_cyclone_config_text();
  if (!security_dir.empty()) {
    if (insecure) throw std::invalid_argument("dds: --security and --insecure contradict each other");
    if (domain_id > 230)
      throw std::invalid_argument("dds: with DDS Security the domain id must be in [0, 230] (Cyclone's limit), got " +
                                  std::to_string(domain_id));
    if (mentions(env, "Security|DDSSecurity"))
      throw std::invalid_argument("dds: CYCLONEDDS_URI configures DDS Security and --security is given too: use one of them");
    security_files(security_dir);  // complete, and the identity verifies
  }
  if (!network_interface.empty() && mentions(env, "Interfaces|NetworkInterfaceAddress"))
    throw std::invalid_argument("dds: CYCLONEDDS_URI selects a network interface and --iface is given too: use one of them");
  const bool secure = !security_dir.empty() || mentions(env, "Security|DDSSecurity");
  const bool loopback = is_loopback_interface(network_interface);
  if (!secure && !insecure && !loopback)
    throw std::invalid_argument(
        "dds: refusing to run without DDS Security on " +
        (network_interface.empty() ? std::string("Cyclone's default network interface") : "interface " + network_interface) +
        ": anyone on that network could command the robot or fake its state. Give --security DIR (make the keys with "
        "`nudge keys`, docs/security.md), or --iface lo for master and slave on one host, or --insecure to accept the risk");
}

std::string DdsOptions::cyclone_config() const {
  if (network_interface.empty() && peers.empty() && security_dir.empty()) return "";
  std::string x = "<CycloneDDS><Domain Id=\"any\">";
  if (!network_interface.empty() || !peers.empty()) {
    x += "<General>";
    if (!network_interface.empty()) {
      x += "<Interfaces><NetworkInterface ";
      x += looks_like_address(network_interface) ? "address=\"" : "name=\"";
      x += xml_escape(network_interface) + "\"/></Interfaces>";
    }
    if (!peers.empty()) x += "<AllowMulticast>false</AllowMulticast>";
    x += "</General>";
  }
  if (!peers.empty()) {
    // Unicast discovery: every participant needs a well-known port (participant index).
    x += "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers>";
    for (const auto& p : peers) x += "<Peer address=\"" + xml_escape(p) + "\"/>";
    x += "</Peers></Discovery>";
  }
  if (!security_dir.empty()) x += security_xml(security_files(security_dir));
  x += "</Domain></CycloneDDS>";
  // Both apply: Cyclone reads the list in order, later single settings override earlier ones
  // and lists (peers) add up; validate() refuses the settings both would make.
  if (const char* e = env_uri()) return std::string(e) + "," + x;
  return x;
}

std::string DdsOptions::describe() const {
  std::string s = "domain " + std::to_string(domain_id) +
                  (partition.empty() ? std::string(", default partition") : ", partition '" + partition + "'");
  s += network_interface.empty() ? ", Cyclone's default interface" : ", interface " + network_interface;
  if (!peers.empty()) {
    s += ", peers";
    for (const auto& p : peers) s += " " + p;
  }
  if (!security_dir.empty()) {
    std::string who;
    try {
      who = certificate_subject(security_files(security_dir).identity_cert);
    } catch (const std::exception&) {
      who = "?";
    }
    s += ", DDS Security (" + who + ")";
  } else if (secured()) {
    s += ", DDS Security from CYCLONEDDS_URI";
  } else {
    s += insecure ? ", NO DDS Security (--insecure)" : ", no DDS Security (loopback)";
  }
  if (env_uri() != nullptr) s += ", combined with CYCLONEDDS_URI";
  return s;
}

}  // namespace nudge::net
