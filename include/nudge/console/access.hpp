#pragma once
// Who may connect (access token) and who may command the robot (one commander at a time).
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace nudge::console {

// True for loopback addresses (127.0.0.0/8, ::1, "localhost"): the only binds allowed
// without a token.
bool is_loopback_address(std::string_view bind_address);

// Value of `key` in the query string of a request target such as "/ws?token=abc&x=1"
// (percent-decoding applied); nullopt when absent or malformed.
std::optional<std::string> query_parameter(std::string_view target, std::string_view key);

// The path part of a request target ("/a/b?x" -> "/a/b").
std::string_view target_path(std::string_view target);

class TokenCheck {
 public:
  TokenCheck() = default;  // no token: every request is allowed (loopback only)
  explicit TokenCheck(std::string token) : token_(std::move(token)) {}
  bool required() const noexcept { return !token_.empty(); }
  // Compares in time independent of where the strings differ.
  bool allows(std::string_view presented) const noexcept;
  // Checks `?token=` of a request target.
  bool allows_target(std::string_view target) const;

 private:
  std::string token_;
};

// Single-commander rule: the first client that asks gets control; others are watchers
// until the commander releases it or disconnects. Thread-safe.
class ControlArbiter {
 public:
  using ClientId = std::uint64_t;
  static constexpr ClientId kNobody = 0;

  // Returns true when `id` is (now) the commander.
  bool request(ClientId id);
  // Releases control if `id` holds it; returns whether it did.
  bool release(ClientId id);
  // A client left: same as release.
  bool disconnected(ClientId id) { return release(id); }
  bool is_commander(ClientId id) const;
  ClientId commander() const;

 private:
  mutable std::mutex m_;
  ClientId commander_ = kNobody;
};

}  // namespace nudge::console
