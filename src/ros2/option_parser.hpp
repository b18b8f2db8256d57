#pragma once
// KEY=VALUE options of the ros2 backends (the master device's DeviceConfig::options, the
// object source's --object-option): values parsed whole or refused with a message naming the
// key, the value and why, in the devices module's words (which ros2 cannot depend on).
// Non-real-time; internal to the ros2 module.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "nudge/net/transport.hpp"

namespace nudge::ros2::detail {

struct OptionParser {
  const char* kind;  // "device option", "object option"

  [[noreturn]] void bad(const std::string& key, const std::string& v, const std::string& why) const {
    throw std::invalid_argument(std::string(kind) + " '" + key + "' = '" + v + "': " + why);
  }
  int to_int(const std::string& key, const std::string& s, int lo, int hi) const {
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || p != s.data() + s.size()) bad(key, s, "not an integer");
    if (v < lo || v > hi) bad(key, s, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  double to_double(const std::string& key, const std::string& s) const {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      bad(key, s, "not a number");
    }
    if (used != s.size() || !std::isfinite(v)) bad(key, s, "not a finite number");
    return v;
  }
  bool to_bool(const std::string& key, const std::string& s) const {
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    bad(key, s, "expected true or false");
  }
  // Throws std::invalid_argument naming the first key of `options` not in `known`, and the known ones.
  static void check_known(const std::map<std::string, std::string>& options, const std::set<std::string>& known,
                          const std::string& what) {
    for (const auto& [k, v] : options) {
      if (known.count(k)) continue;
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown option '" + k + "' for " + what + " (known: " + list + ")");
    }
  }
  // The DDS keys every ros2 backend takes (domain, interface, peers, insecure, partition):
  // true when `key` was one of them (and is applied).
  bool dds_option(const std::string& key, const std::string& v, net::DdsOptions& dds, std::string& partition) const {
    if (key == "domain") {
      dds.domain_id = static_cast<std::uint32_t>(to_int(key, v, 0, 232));
    } else if (key == "interface") {
      dds.network_interface = v;
    } else if (key == "peers") {
      dds.peers.clear();
      std::stringstream ss(v);
      for (std::string p; std::getline(ss, p, ',');)
        if (!p.empty()) dds.peers.push_back(p);
    } else if (key == "insecure") {
      dds.insecure = to_bool(key, v);
    } else if (key == "partition") {
      partition = v;
    } else {
      return false;
    }
    return true;
  }
};

}  // namespace nudge::ros2::detail
