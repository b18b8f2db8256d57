// `nudge keys`: the DDS Security keys of a lab (docs/security.md): a lab CA, one folder per
// node with its identity, the signed governance and its signed permissions by role.
#include <iostream>

#include "command.hpp"

#if NUDGE_HAVE_NET
#include <memory>
#include <string>
#include <vector>

#include "nudge/net/security.hpp"

namespace {

struct KeysOptions {
  std::string dir;
  std::vector<std::string> masters, slaves, observers;
  std::string organisation = "nudge lab", partition = "*";
  int days = 365;
  std::vector<std::uint32_t> domains;  // min max
};

int run_keys(const KeysOptions& o) {
  using namespace nudge::net;
  LabKeysOptions k;
  k.dir = o.dir;
  for (const auto& n : o.masters) k.nodes.push_back({n, NodeRole::kMaster});
  for (const auto& n : o.slaves) k.nodes.push_back({n, NodeRole::kSlave});
  for (const auto& n : o.observers) k.nodes.push_back({n, NodeRole::kObserver});
  if (k.nodes.empty()) k.nodes = {{"master", NodeRole::kMaster}, {"slave", NodeRole::kSlave}};
  k.organisation = o.organisation;
  k.partition = o.partition;
  k.days = o.days;
  if (o.domains.size() == 1) k.domain_min = k.domain_max = o.domains[0];
  if (o.domains.size() == 2) {
    k.domain_min = o.domains[0];
    k.domain_max = o.domains[1];
  }
  const LabKeysReport r = make_lab_keys(k);
  std::cout << (r.created_ca ? "created the lab CA in " : "used the lab CA in ") << (k.dir / "ca").string()
            << " (keep ca/ca_key.pem off the nodes: whoever has it can make identities)\n";
  for (std::size_t i = 0; i < r.node_dirs.size(); ++i) {
    std::cout << "  " << to_string(k.nodes[i].role) << " " << r.subjects[i] << ": " << r.node_dirs[i].string();
    if (k.nodes[i].role == NodeRole::kObserver)
      std::cout << "  (reads states and joint states only: for recorders and monitoring tools)\n";
    else
      std::cout << "  -> nudge " << (k.nodes[i].role == NodeRole::kSlave ? "slave" : "master") << " --security "
                << r.node_dirs[i].string() << "\n";
  }
  std::cout << "copy each node folder to its host only (identity_key.pem is that node's secret)\n";
  return 0;
}

}  // namespace

static nudge::app::Registrar reg{
    "keys", "DDS Security keys of a lab: CA, per-node identities, signed governance and permissions",
    [](CLI::App& sub) -> nudge::app::Runner {
      auto o = std::make_shared<KeysOptions>();
      sub.add_option("dir", o->dir, "Folder of the lab's keys (ca/ is reused when it exists)")->required();
      sub.add_option("--master", o->masters, "A master node (may publish commands, read states); repeatable");
      sub.add_option("--slave", o->slaves, "A slave node (may publish states and joint states, read commands); repeatable");
      sub.add_option("--observer", o->observers, "A node that may only read states and joint states; repeatable");
      sub.add_option("--organisation", o->organisation, "O= of the certificates")->capture_default_str();
      sub.add_option("--partition", o->partition, "Partition expression (fnmatch) the link may use; * includes the default partition")->capture_default_str();
      sub.add_option("--days", o->days, "Validity of certificates and permissions")->check(CLI::Range(1, 36500))
          ->capture_default_str();
      sub.add_option("--domain", o->domains, "Domain id, or MIN MAX")
          ->expected(1, 2)
          ->check(CLI::Range(0, 230))
          ->default_str("0 230");
      return [o]() { return run_keys(*o); };
    }};

#else
static nudge::app::Registrar reg{"keys", "DDS Security keys (not built: needs Cyclone DDS)",
                                 [](CLI::App&) -> nudge::app::Runner {
                                   return []() {
                                     std::cerr << "nudge keys: built without the net module\n";
                                     return 1;
                                   };
                                 }};
#endif
