#include "options.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace nudge::devices::detail {

namespace {
[[noreturn]] void bad(const std::string& key, const std::string& v, const std::string& why) {
  throw std::invalid_argument("device option '" + key + "' = '" + v + "': " + why);
}
}  // namespace

void check_known(const hw::DeviceConfig& cfg, std::string_view backend, const std::set<std::string>& known) {
  for (const auto& [k, v] : cfg.options)
    if (!known.count(k)) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown option '" + k + "' for device '" + std::string(backend) +
                                  "' (known: " + (list.empty() ? "none" : list) + ")");
    }
}

std::string get_string(const hw::DeviceConfig& cfg, const std::string& key, const std::string& def) {
  auto it = cfg.options.find(key);
  return it == cfg.options.end() ? def : it->second;
}

int get_int(const hw::DeviceConfig& cfg, const std::string& key, int def, int lo, int hi) {
  auto it = cfg.options.find(key);
  if (it == cfg.options.end()) return def;
  const std::string& s = it->second;
  int v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size()) bad(key, s, "not an integer");
  if (v < lo || v > hi) bad(key, s, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

double get_double(const hw::DeviceConfig& cfg, const std::string& key, double def, double lo, double hi) {
  auto it = cfg.options.find(key);
  if (it == cfg.options.end()) return def;
  const std::string& s = it->second;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    bad(key, s, "not a number");
  }
  if (used != s.size() || !std::isfinite(v)) bad(key, s, "not a finite number");
  if (v < lo || v > hi) bad(key, s, "out of range");
  return v;
}

bool get_bool(const hw::DeviceConfig& cfg, const std::string& key, bool def) {
  auto it = cfg.options.find(key);
  if (it == cfg.options.end()) return def;
  if (it->second == "true" || it->second == "1") return true;
  if (it->second == "false" || it->second == "0") return false;
  bad(key, it->second, "expected true or false");
}

std::array<int, 6> get_axis_map(const hw::DeviceConfig& cfg, const std::string& key, const std::string& def,
                                int max_index) {
  const std::string s = get_string(cfg, key, def);
  std::array<int, 6> out{};
  std::stringstream ss(s);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 6) bad(key, s, "expected 6 entries");
    int v = 0;
    auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc{} || p != item.data() + item.size()) bad(key, s, "entry '" + item + "' is not an integer");
    if (std::abs(v) > max_index) bad(key, s, "entry " + item + " exceeds the device's " + std::to_string(max_index) + " axes");
    out[static_cast<std::size_t>(n++)] = v;
  }
  if (n != 6) bad(key, s, "expected 6 entries");
  return out;
}

void check_common(const hw::DeviceConfig& cfg) {
  if (!(cfg.period_s > 0.0 && cfg.period_s <= 0.1)) throw std::invalid_argument("device period_s must be in (0, 0.1]");
  if (!cfg.scale.allFinite()) throw std::invalid_argument("device scale must be finite");
  if (!cfg.deadband.allFinite() || (cfg.deadband.array() < 0.0).any())
    throw std::invalid_argument("device deadband must be finite and >= 0");
  if (!(cfg.velocity_filter_hz > 0.0) || !std::isfinite(cfg.velocity_filter_hz))
    throw std::invalid_argument("device velocity_filter_hz must be positive");
}

}  // namespace nudge::devices::detail
