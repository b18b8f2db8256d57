// DDS Security of the link (docs/security.md): the keys `nudge keys` makes, checked with the
// openssl command-line tool (an independent implementation of X.509 and S/MIME); the
// checks of a node folder; the refusal of an unprotected network; CYCLONEDDS_URI combined
// with nudge's own settings, checked in Cyclone's own configuration trace; and Cyclone's
// plugins at work: a secured pair exchanges data, while an unauthenticated participant, one
// with a certificate of another lab's CA, one whose permissions do not allow commands and
// one of another cell get nothing and move nothing.
//
// Cyclone gives a process one security identity per domain, so the peers run as separate
// processes (tools/ddspeer), started with posix_spawn and always reaped.
#include <dds/dds.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nudge/net/security.hpp"
#include "nudge/net/transport.hpp"

extern char** environ;

using namespace nudge;
using namespace nudge::net;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/nudge_security_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command, returns its stdout (and the exit code).
std::string sh(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const int status = pclose(f);
  if (rc) *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// S/MIME text is canonical with CRLF line ends (RFC 5751); the documents have LF.
std::string lf(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\r'), s.end());
  return s;
}

bool have_openssl() {
  int rc = 1;
  sh("openssl version >/dev/null 2>&1", &rc);
  return rc == 0;
}

LabKeysOptions lab(const fs::path& dir) {
  LabKeysOptions o;
  o.dir = dir;
  o.nodes = {{"master", NodeRole::kMaster}, {"slave", NodeRole::kSlave}, {"watch", NodeRole::kObserver}};
  o.days = 2;
  return o;
}

// Sets an environment variable for the scope of a test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (had_) setenv(name_, old_.c_str(), 1);
    else unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

// A child process (tools/ddspeer), killed and reaped when it goes out of scope.
class Peer {
 public:
  Peer(std::vector<std::string> args, const fs::path& json, const std::vector<std::string>& env_extra = {}) : json_(json) {
    args.insert(args.begin(), NUDGE_DDSPEER);
    args.push_back("--json");
    args.push_back(json.string());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_store;
    for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
    for (const auto& e : env_extra) env_store.push_back(e);
    std::vector<char*> envp;
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    const std::string err = json.string() + ".err";
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Peer() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // Waits for the peer to exit (its --duration) within timeout_s; returns its JSON report.
  nlohmann::json result(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (pid_ > 0 && !reaped_) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        reaped_ = true;
        return nullptr;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return nlohmann::json::parse(read(json_), nullptr, false);
  }
  std::string stderr_text() const { return read(json_.string() + ".err"); }

 private:
  fs::path json_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

std::vector<std::string> link_args(const DdsOptions& o) {
  std::vector<std::string> a = {"--domain", std::to_string(o.domain_id), "--iface", "lo", "--peer", "127.0.0.1"};
  if (!o.partition.empty()) a.insert(a.end(), {"--partition", o.partition});  // none: the default partition
  return a;
}

DdsOptions loopback(const std::string& name) {
  DdsOptions o;
  o.domain_id = 100 + static_cast<std::uint32_t>(getpid() % 100);
  o.partition = name + "_" + std::to_string(getpid());
  o.network_interface = "lo";
  o.peers = {"127.0.0.1"};
  o.joint_states_decimation = 0;
  return o;
}

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

// ------------------------------------------------------------------------------ the keys

TEST(LabKeys, CertificatesAndSignedDocumentsVerifyWithOpenssl) {
  if (!have_openssl()) GTEST_SKIP() << "no openssl command";
  TempDir t;
  const LabKeysReport r = make_lab_keys(lab(t.path));
  ASSERT_TRUE(r.created_ca);
  ASSERT_EQ(r.node_dirs.size(), 3u);
  const std::string ca = (t.path / "ca" / "ca_cert.pem").string();
  EXPECT_EQ(fs::status(t.path / "ca" / "ca_key.pem").permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  for (std::size_t i = 0; i < r.node_dirs.size(); ++i) {
    const fs::path d = r.node_dirs[i];
    SCOPED_TRACE(d.string());
    int rc = 1;
    EXPECT_THAT(sh("openssl verify -CAfile " + ca + " " + (d / "identity_cert.pem").string() + " 2>&1", &rc), HasSubstr(": OK"));
    EXPECT_EQ(rc, 0);
    // The subject as DDS Security compares it, in the certificate and in the permissions.
    std::string subject = sh("openssl x509 -noout -subject -nameopt RFC2253 -in " + (d / "identity_cert.pem").string());
    ASSERT_EQ(subject.rfind("subject=", 0), 0u) << subject;
    subject = subject.substr(8, subject.find_last_not_of("\n") - 7);
    EXPECT_EQ(subject, r.subjects[i]);
    EXPECT_EQ(subject, certificate_subject(d / "identity_cert.pem"));
    EXPECT_THAT(read(d / "permissions.xml"), HasSubstr("<subject_name>" + subject + "</subject_name>"));
    // The S/MIME documents verify against the lab CA and carry exactly the XML.
    const std::string perm = sh("openssl smime -verify -text -CAfile " + ca + " -in " + (d / "permissions.p7s").string() +
                                " 2>/dev/null", &rc);
    EXPECT_EQ(rc, 0);
    EXPECT_EQ(lf(perm), read(d / "permissions.xml"));
    const std::string gov = sh("openssl smime -verify -text -CAfile " + ca + " -in " + (d / "governance.p7s").string() +
                               " 2>/dev/null", &rc);
    EXPECT_EQ(rc, 0);
    EXPECT_EQ(lf(gov), read(t.path / "governance.xml"));
    // EC P-256 (Cyclone accepts RSA-2048 or P-256), private key 0600.
    EXPECT_THAT(sh("openssl pkey -noout -text -in " + (d / "identity_key.pem").string()), HasSubstr("prime256v1"));
    EXPECT_EQ(fs::status(d / "identity_key.pem").permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
    EXPECT_NO_THROW(security_files(d.string()));
  }
  const std::string gov = read(t.path / "governance.xml");
  EXPECT_THAT(gov, HasSubstr("<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"));
  EXPECT_THAT(gov, HasSubstr("<data_protection_kind>ENCRYPT</data_protection_kind>"));
  EXPECT_THAT(gov, HasSubstr("<metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>"));
  // Roles: the master publishes commands only, the slave states and joint states, the observer nothing.
  const std::string m = read(r.node_dirs[0] / "permissions.xml"), s = read(r.node_dirs[1] / "permissions.xml"),
                    w = read(r.node_dirs[2] / "permissions.xml");
  EXPECT_THAT(m, HasSubstr("<publish>\n          <topics><topic>rt/nudge/operator_command</topic></topics>"));
  EXPECT_THAT(s, HasSubstr("<publish>\n          <topics><topic>rt/nudge/slave_state</topic></topics>"));
  EXPECT_THAT(s, HasSubstr("<topic>rt/joint_states</topic><topic>rt/*/joint_states</topic>"));
  EXPECT_EQ(w.find("<publish>"), std::string::npos);
  // The partition expression "*" (the default) matches the default partition's empty name:
  // the link's topics are allowed there too (nudge's default, no --partition), in the rule
  // without <partitions>; an expression naming a partition allows only that one.
  const std::string any_rule = "<allow_rule>", link = "<topic>rt/nudge/operator_command</topic>";
  const auto rules_with = [&](const std::string& xml) {
    int n = 0;
    for (std::size_t at = xml.find(link); at != std::string::npos; at = xml.find(link, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(rules_with(m), 2) << "the partitioned rule and the default partition's rule";
  EXPECT_THAT(m, HasSubstr("<partitions><partition>*</partition></partitions>"));
  TempDir t2;
  LabKeysOptions cell = lab(t2.path);
  cell.nodes = {{"cell4", NodeRole::kMaster}};
  cell.partition = "cell4";
  const LabKeysReport rc = make_lab_keys(cell);
  const std::string c4 = read(rc.node_dirs[0] / "permissions.xml");
  EXPECT_EQ(rules_with(c4), 1) << "only in partition cell4";
  EXPECT_THAT(c4, HasSubstr("<partitions><partition>cell4</partition></partitions>"));
  EXPECT_EQ(c4.find(any_rule, c4.find(any_rule) + 1), std::string::npos) << "a master has no default-partition topics";
}

TEST(LabKeys, ANodeAddedLaterUsesTheSameCaAndNothingIsOverwritten) {
  TempDir t;
  LabKeysOptions o = lab(t.path);
  make_lab_keys(o);
  const std::string ca = read(t.path / "ca" / "ca_cert.pem");
  LabKeysOptions more = o;
  more.nodes = {{"station2", NodeRole::kMaster}};
  const LabKeysReport r = make_lab_keys(more);
  EXPECT_FALSE(r.created_ca);
  EXPECT_EQ(read(r.node_dirs[0] / "ca_cert.pem"), ca);
  EXPECT_EQ(read(r.node_dirs[0] / "governance.p7s").empty(), false);
  EXPECT_THROW(make_lab_keys(more), std::runtime_error) << "an existing node folder is never overwritten";
  LabKeysOptions bad = o;
  bad.nodes = {{"x", NodeRole::kMaster}};
  bad.domain_max = 231;
  EXPECT_THROW(make_lab_keys(bad), std::invalid_argument) << "Cyclone's governance parser stops at 230";
  bad = o;
  bad.nodes = {{"../up", NodeRole::kMaster}};
  EXPECT_THROW(make_lab_keys(bad), std::invalid_argument);
  bad = o;
  bad.nodes = {{"a", NodeRole::kMaster}, {"a", NodeRole::kSlave}};
  EXPECT_THROW(make_lab_keys(bad), std::invalid_argument);
}

TEST(SecurityFiles, MissingForeignOrExposedFilesAreClearErrors) {
  TempDir t;
  make_lab_keys(lab(t.path / "a"));
  LabKeysOptions other = lab(t.path / "b");
  other.nodes = {{"master", NodeRole::kMaster}};
  make_lab_keys(other);
  const fs::path a = t.path / "a" / "master";
  EXPECT_NO_THROW(security_files(a.string()));
  // An identity of another lab in this node's folder.
  const fs::path mixed = t.path / "mixed";
  fs::create_directory(mixed);
  for (const char* f : {"ca_cert.pem", "governance.p7s", "permissions.p7s"}) fs::copy_file(a / f, mixed / f);
  for (const char* f : {"identity_cert.pem", "identity_key.pem"}) fs::copy_file(t.path / "b" / "master" / f, mixed / f);
  fs::permissions(mixed / "identity_key.pem", fs::perms::owner_read | fs::perms::owner_write);
  try {
    security_files(mixed.string());
    FAIL() << "a foreign identity passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("does not verify against"));
  }
  fs::permissions(a / "identity_key.pem", fs::perms::others_read, fs::perm_options::add);
  EXPECT_THROW(security_files(a.string()), std::invalid_argument);
  fs::remove(t.path / "a" / "slave" / "permissions.p7s");
  try {
    security_files((t.path / "a" / "slave").string());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("permissions.p7s is missing"));
  }
  EXPECT_THROW(security_files((t.path / "nowhere").string()), std::invalid_argument);
}

// --------------------------------------------------------------------- options and refusal

TEST(DdsOptionsSecurity, ANetworkWithoutSecurityIsRefusedUnlessInsecure) {
  TempDir t;
  make_lab_keys(lab(t.path));
  DdsOptions o;
  o.network_interface = "eth0";
  try {
    o.validate();
    FAIL() << "eth0 without security accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("--security DIR"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("--insecure"));
  }
  o.network_interface.clear();  // Cyclone's own choice of interface is a network too
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.insecure = true;
  EXPECT_NO_THROW(o.validate());
  o = DdsOptions{};
  o.network_interface = "lo";
  EXPECT_NO_THROW(o.validate());
  o.network_interface = "127.0.0.1";
  EXPECT_NO_THROW(o.validate());
  o.network_interface = "10.200.0.1";
  o.security_dir = (t.path / "master").string();
  EXPECT_NO_THROW(o.validate());
  EXPECT_TRUE(o.secured());
  const std::string x = o.cyclone_config();
  EXPECT_THAT(x, HasSubstr("<IdentityCertificate>file:" + (t.path / "master" / "identity_cert.pem").string()));
  EXPECT_THAT(x, HasSubstr("<NetworkInterface address=\"10.200.0.1\"/>"));
  EXPECT_THAT(o.describe(), HasSubstr("DDS Security (CN=master,O=nudge lab)"));
  o.insecure = true;
  EXPECT_THROW(o.validate(), std::invalid_argument) << "--security and --insecure together";
  o.insecure = false;
  o.domain_id = 231;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// Issue 17: a DDS Security configuration given in CYCLONEDDS_URI was silently ignored as soon
// as --iface or --peer was given (nudge passed its own XML to dds_create_domain). Now both
// apply; what both would set is refused. Checked in Cyclone's own trace of its configuration.
TEST(DdsOptionsSecurity, CycloneddsUriIsCombinedWithTheOptionsNeverDropped) {
  TempDir t;
  make_lab_keys(lab(t.path));
  const fs::path trace = t.path / "trace.log";
  const std::string env = "<CycloneDDS><Domain Id=\"any\"><Tracing><Verbosity>config</Verbosity><OutputFile>" +
                          trace.string() + "</OutputFile></Tracing><General><MaxMessageSize>8000B</MaxMessageSize>"
                          "</General></Domain></CycloneDDS>";
  {
    ScopedEnv e("CYCLONEDDS_URI", env);
    DdsOptions o = loopback("uri");
    const std::string x = o.cyclone_config();
    EXPECT_EQ(x.rfind(env + ",", 0), 0u) << "the environment's configuration comes first: " << x;
    const dds_entity_t d = dds_create_domain(o.domain_id + 1, x.c_str());
    ASSERT_GT(d, 0);
    const dds_entity_t pp = dds_create_participant(o.domain_id + 1, nullptr, nullptr);
    ASSERT_GT(pp, 0);
    dds_delete(pp);
    dds_delete(d);
    const std::string tr = read(trace);
    EXPECT_THAT(tr, HasSubstr("Domain/General/MaxMessageSize/#text: 8000 B {0}")) << "the environment's setting applies";
    EXPECT_THAT(tr, HasSubstr("Domain/General/Interfaces/NetworkInterface[@name]: lo {1}")) << "and nudge's";
    EXPECT_THAT(tr, HasSubstr("Domain/Discovery/Peers/Peer[@Address]: 127.0.0.1 {1}"));
  }
  const std::string sec_env = "<CycloneDDS><Domain Id=\"any\"><Security><Authentication><IdentityCA>file:" +
                              (t.path / "slave" / "ca_cert.pem").string() + "</IdentityCA></Authentication></Security>"
                              "</Domain></CycloneDDS>";
  {
    ScopedEnv e("CYCLONEDDS_URI", sec_env);
    DdsOptions o = loopback("uri");
    o.network_interface = "10.200.0.1";
    EXPECT_TRUE(o.secured()) << "security from the environment counts";
    EXPECT_NO_THROW(o.validate()) << "a secured environment may use a network";
    o.security_dir = (t.path / "master").string();
    EXPECT_THROW(o.validate(), std::invalid_argument) << "two security configurations: one would hide the other";
  }
  {
    ScopedEnv e("CYCLONEDDS_URI", "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
                                  "</General></Domain></CycloneDDS>");
    DdsOptions o = loopback("uri");
    EXPECT_THROW(o.validate(), std::invalid_argument) << "both select the interface";
    o.network_interface.clear();
    o.insecure = true;
    EXPECT_NO_THROW(o.validate());
  }
  {
    ScopedEnv e("CYCLONEDDS_URI", "file://" + (t.path / "absent.xml").string());
    DdsOptions o = loopback("uri");
    EXPECT_THROW(o.validate(), std::invalid_argument) << "a file that cannot be read is said so";
  }
}

// ------------------------------------------------------------------ Cyclone's plugins at work

// The secured pair exchanges commands and states (the slave is a separate process), and the
// outsiders running at the same time get nothing from it and give nothing to it:
//   - an unauthenticated participant (no credentials at all),
//   - a master whose certificate comes from another lab's CA,
//   - a participant whose permissions do not allow commands (an observer: states only),
//   - a master of another cell (permissions for another partition).
TEST(DdsSecurity, TheSecuredPairTalksAndOutsidersGetNothingAndMoveNothing) {
  TempDir t;
  make_lab_keys(lab(t.path / "lab"));
  LabKeysOptions other = lab(t.path / "other_lab");
  other.nodes = {{"master", NodeRole::kMaster}};
  make_lab_keys(other);
  LabKeysOptions cell = lab(t.path / "lab");  // same CA, permissions for another partition
  cell.nodes = {{"cell4", NodeRole::kMaster}};
  cell.partition = "cell4";
  make_lab_keys(cell);

  DdsOptions o = loopback("sec");
  const std::vector<std::string> net = link_args(o);
  auto with = [&](std::vector<std::string> a, std::vector<std::string> b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::string dur = "6";
  Peer slave(with({"echo-slave", "--security", (t.path / "lab" / "slave").string(), "--duration", dur}, net),
             t.path / "slave.json");
  Peer unauth_cmd(with({"command", "--insecure", "--duration", "5"}, net), t.path / "unauth_cmd.json");
  Peer unauth_listen(with({"listen", "--insecure", "--duration", "5"}, net), t.path / "unauth_listen.json");
  Peer foreign(with({"command", "--security", (t.path / "other_lab" / "master").string(), "--duration", "5"}, net),
               t.path / "foreign.json");
  Peer observer(with({"command", "--security", (t.path / "lab" / "watch").string(), "--duration", "5"}, net),
                t.path / "observer.json");
  Peer other_cell(with({"command", "--security", (t.path / "lab" / "cell4").string(), "--duration", "5"}, net),
                  t.path / "cell.json");

  o.security_dir = (t.path / "lab" / "master").string();
  const std::uint64_t session = 0x5ec0de;
  const auto t0 = std::chrono::steady_clock::now();
  MasterEndpoint master(o, LinkParams{}, session);
  ASSERT_TRUE(master.wait_for_peer(15.0)) << slave.stderr_text();
  const double match_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ secure  ] secured pair matched after %.0f ms (participant creation included)\n", match_ms);
  CommandMsg c;
  c.session = session;
  Received<StateMsg> rs;
  std::uint64_t acked = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < end) {
    ++c.sequence;
    c.stamp_ns = steady_now_ns();
    master.publish(c);
    if (master.latest(rs) && rs.msg.commander_session == session) ++acked;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const EndpointStatus ms = master.status();
  EXPECT_TRUE(ms.secured);
  // Over 3 s; the rate itself is measured by netns_latency and BM_DdsRoundTrip* (docs/security.md):
  // here, on a loaded machine beside seven other participants, only that the exchange runs.
  EXPECT_GT(acked, 300u) << "the secured pair exchanges commands and acknowledged states";
  EXPECT_EQ(ms.incoming.foreign, 0u) << "no state from anyone else reached the master";
  EXPECT_EQ(ms.incoming.sessions, 1u);

  const nlohmann::json s = slave.result(20.0);
  ASSERT_TRUE(s.is_object()) << slave.stderr_text();
  EXPECT_GT(s["accepted"].get<double>(), 300.0);
  EXPECT_EQ(s["foreign"].get<double>(), 0.0) << "0 commands of the outsiders arrived, so none could be accepted";
  EXPECT_EQ(s["matched_writers"].get<double>(), 1.0) << "only the master's writer matched";

  const nlohmann::json ul = unauth_listen.result(20.0), uc = unauth_cmd.result(20.0);
  ASSERT_TRUE(ul.is_object() && uc.is_object());
  for (const nlohmann::json* j : {&ul, &uc}) {
    for (const auto& seen : (*j)["sessions_seen"]) EXPECT_NE(seen.get<std::string>(), hex(session)) << "an outsider read a command";
    EXPECT_EQ((*j)["states_received"].get<double>(), 0.0) << "an outsider read a state";
    EXPECT_EQ((*j)["joint_states_received"].get<double>(), 0.0);
  }
  EXPECT_GT(uc["published"].get<double>(), 1000.0) << "the unauthenticated commander did try";

  const nlohmann::json f = foreign.result(20.0), w = observer.result(20.0), cl = other_cell.result(20.0);
  ASSERT_TRUE(f.is_object() && w.is_object() && cl.is_object());
  EXPECT_EQ(f["commands_received"].get<double>() + f["states_received"].get<double>(), 0.0) << "foreign CA";
  EXPECT_EQ(f["matched_readers"].get<double>(), 0.0);
  EXPECT_THAT(foreign.stderr_text(), HasSubstr("ertificate")) << "Cyclone says why: the certificate does not verify";
  EXPECT_THAT(w["errors"].get<std::string>(), HasSubstr("command writer")) << "an observer may not publish commands";
  EXPECT_EQ(w["commands_received"].get<double>(), 0.0);
  EXPECT_EQ(w["published"].get<double>(), 0.0);
  EXPECT_EQ(cl["commands_received"].get<double>() + cl["states_received"].get<double>(), 0.0) << "another cell";
  EXPECT_EQ(cl["published"].get<double>(), 0.0);
  EXPECT_THAT(cl["errors"].get<std::string>(), HasSubstr("command writer"));
}

// Issue 17's combination through a real pair: the slave gets DDS Security only from
// CYCLONEDDS_URI and its interface and peer from the options, in the default partition
// (permitted by the lab's default partition expression "*"); a secured master matches it
// (with the old behaviour its security was dropped, and a secured master never matches an
// unauthenticated slave).
TEST(DdsSecurity, SecurityFromCycloneddsUriWithIfaceAndPeerStillApplies) {
  TempDir t;
  make_lab_keys(lab(t.path));
  const fs::path sl = t.path / "slave";
  const std::string sec = "<CycloneDDS><Domain Id=\"any\"><Security>"
                          "<Authentication><Library path=\"dds_security_auth\"/><IdentityCA>file:" +
                          (sl / "ca_cert.pem").string() + "</IdentityCA><IdentityCertificate>file:" +
                          (sl / "identity_cert.pem").string() + "</IdentityCertificate><PrivateKey>file:" +
                          (sl / "identity_key.pem").string() + "</PrivateKey></Authentication>"
                          "<Cryptographic><Library path=\"dds_security_crypto\"/></Cryptographic>"
                          "<AccessControl><Library path=\"dds_security_ac\"/><PermissionsCA>file:" +
                          (sl / "ca_cert.pem").string() + "</PermissionsCA><Governance>file:" +
                          (sl / "governance.p7s").string() + "</Governance><Permissions>file:" +
                          (sl / "permissions.p7s").string() + "</Permissions></AccessControl>"
                          "</Security></Domain></CycloneDDS>";
  std::ofstream(t.path / "secure.xml") << sec;
  DdsOptions o = loopback("env");
  o.partition.clear();  // and the link in the default partition, nudge's default ("*" permits it)
  std::vector<std::string> args = {"echo-slave", "--duration", "5"};
  for (const auto& a : link_args(o)) args.push_back(a);
  Peer slave(args, t.path / "slave.json", {"CYCLONEDDS_URI=file://" + (t.path / "secure.xml").string()});
  o.security_dir = (t.path / "master").string();
  MasterEndpoint master(o);
  EXPECT_TRUE(master.wait_for_peer(15.0)) << slave.stderr_text();
  CommandMsg c;
  c.session = 9;
  for (int i = 1; i <= 300; ++i) {
    c.sequence = static_cast<std::uint64_t>(i);
    master.publish(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const nlohmann::json s = slave.result(20.0);
  ASSERT_TRUE(s.is_object()) << slave.stderr_text();
  EXPECT_EQ(s["secured"].get<double>(), 1.0);
  EXPECT_GT(s["accepted"].get<double>(), 0.0);
}
