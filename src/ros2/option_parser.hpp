#pragma once
// KEY=VALUE options of the ros2 backends (the master device's DeviceConfig::options, the
// object source's --object-option): values parsed whole or refused with a message naming the
// key, the value and why, in the devices module's words (which ros2 cannot depend on).
// Non-real-time; internal to the ros2 module.
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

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
};

}  // namespace nudge::ros2::detail
