#pragma once
// Helpers of the MCAP tests: a scratch folder, a little-endian reader for the specification's
// framing, JSON test channels, and the independent reader (node + @mcap/core).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "nudge/mcap/recorder.hpp"

namespace mcap_test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("nudge_mcap_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::vector<std::uint8_t> read_all(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Little-endian cursor over a byte range, per the specification's primitive types.
struct Cursor {
  const std::uint8_t* p;
  std::size_t n, at = 0;
  void need(std::size_t k) const {
    if (at + k > n) throw std::runtime_error("truncated at " + std::to_string(at));
  }
  std::uint64_t le(int bytes) {
    need(bytes);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= std::uint64_t(p[at + i]) << (8 * i);
    at += bytes;
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t k = u32();
    need(k);
    std::string s(reinterpret_cast<const char*>(p + at), k);
    at += k;
    return s;
  }
  bool done() const { return at == n; }
};

// A JSON channel for tests: {"tick":..,"t_ns":..,"q":[..]} with a jsonschema schema.
inline nudge::mcap::RecordChannel json_tick_channel(const std::string& topic) {
  nudge::mcap::RecordChannel c;
  c.topic = topic;
  c.message_encoding = "json";
  c.schema_name = "nudge_test/Tick";
  c.schema_encoding = "jsonschema";
  c.schema_data = R"({"type":"object","properties":{"tick":{"type":"integer"},"t_ns":{"type":"integer"},)"
                  R"("q":{"type":"array","items":{"type":"number"}},"H":{"type":"number"}}})";
  c.encode = [](const nudge::mcap::TickRecord& r, std::vector<std::uint8_t>& out) {
    nlohmann::json j;
    j["tick"] = r.tick;
    j["t_ns"] = r.t_ns;
    j["q"] = std::vector<double>(r.q_rad.begin(), r.q_rad.begin() + r.n_joints);
    j["H"] = r.cost_H;
    const std::string s = j.dump();
    out.assign(s.begin(), s.end());
    return true;
  };
  return c;
}

inline nudge::mcap::TickRecord make_record(std::uint64_t tick, std::int64_t t0_ns = 1'000'000'000) {
  nudge::mcap::TickRecord r;
  r.tick = tick;
  r.t_ns = t0_ns + static_cast<std::int64_t>(tick) * 1'000'000;  // 1 kHz, fake clock
  r.period_ns = 1'000'000;
  r.n_joints = 6;
  for (int i = 0; i < 6; ++i) r.q_rad[i] = 0.001 * static_cast<double>(tick) + i;
  r.cost_H = 1.0 / (1.0 + static_cast<double>(tick));
  return r;
}

#ifdef NUDGE_MCAP_READER
inline bool have_reader() { return true; }
// Runs the independent reader; throws if it fails (a CRC mismatch, a malformed file).
inline nlohmann::json read_with_mcap_core(const std::filesystem::path& file, const std::string& extra = "") {
  // Bounded: a reader that hangs fails the test with its output instead of its timeout.
  const std::string cmd = std::string("timeout -k 5 180 '") + NUDGE_NODE_EXECUTABLE + "' '" + NUDGE_MCAP_READER + "' '" + file.string() +
                          "' " + extra + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::string out;
  char buf[4096];
  while (std::size_t k = std::fread(buf, 1, sizeof buf, p)) out.append(buf, k);
  const int rc = ::pclose(p);
  if (rc != 0) throw std::runtime_error("@mcap/core reader failed (" + std::to_string(rc) + "): " + out);
  return nlohmann::json::parse(out);
}
#else
inline bool have_reader() { return false; }
inline nlohmann::json read_with_mcap_core(const std::filesystem::path&, const std::string& = "") {
  throw std::runtime_error("built without the @mcap/core reader");
}
#endif

}  // namespace mcap_test
