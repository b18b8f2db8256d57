#pragma once
// Parsing of DeviceConfig::options shared by the backends (non-real-time).
#include <array>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "nudge/hw/master_device.hpp"

namespace nudge::devices::detail {

// Throws std::invalid_argument naming the first key not in `known`.
void check_known(const hw::DeviceConfig& cfg, std::string_view backend, const std::set<std::string>& known);
std::string get_string(const hw::DeviceConfig& cfg, const std::string& key, const std::string& def);
int get_int(const hw::DeviceConfig& cfg, const std::string& key, int def, int lo, int hi);
double get_double(const hw::DeviceConfig& cfg, const std::string& key, double def, double lo, double hi);
bool get_bool(const hw::DeviceConfig& cfg, const std::string& key, bool def);
// "a,b,c,d,e,f": six signed 1-based source indices (0 = unused) with |v| <= max_index.
std::array<int, 6> get_axis_map(const hw::DeviceConfig& cfg, const std::string& key, const std::string& def,
                                int max_index);
void check_common(const hw::DeviceConfig& cfg);  // scale/deadband finite, deadband >= 0, period > 0

}  // namespace nudge::devices::detail
