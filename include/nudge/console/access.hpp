#pragma once
// Who may connect (Host header, access token, rate-limited attempts) and who may command the
// robot (one commander at a time, pre-empted only by an explicit take-over).
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nudge::console {

// True for loopback addresses (127.0.0.0/8, ::1, "localhost"): the only binds allowed
// without a token.
bool is_loopback_address(std::string_view bind_address);

// DNS rebinding guard: whether a request's Host header (host[:port]) names this server. A
// web page of another site that rebinds its own name to 127.0.0.1 sends that name as Host,
// so only these pass: loopback names and addresses (localhost, 127.0.0.0/8, [::1]); the
// bind address when it is a specific one; any IP literal when bound to every interface
// (0.0.0.0 or ::: an IP literal is not a name an attacker can rebind); and the names given
// in `extra_hosts` (case-insensitive). An empty or malformed Host is refused.
bool host_allowed(std::string_view host_header, std::string_view bind_address,
                  const std::vector<std::string>& extra_hosts = {});

// Access tokens: generated ones have 128 bits (32 hex digits from the kernel's random
// source); a given one must have at least kMinTokenChars characters.
inline constexpr std::size_t kMinTokenChars = 16;
std::string generate_token();

// Rate limit on failed access attempts (a wrong or missing token): a token bucket per
// client address (burst, then one attempt per refill interval) and one for all addresses
// together. While a client's bucket is empty every request from it is refused, a correct
// token included, so that the answer never tells a guess right from wrong. Thread-safe.
class AttemptLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  struct Params {
    double burst = 10, per_s = 1.0;           // per client address
    double global_burst = 100, global_per_s = 10.0;
    std::size_t max_clients = 4096;           // addresses tracked (the fullest buckets are forgotten first)
  };
  AttemptLimiter() : AttemptLimiter(Params{}) {}
  explicit AttemptLimiter(Params p);
  // Whether a request from `client` may be checked now.
  bool allow(const std::string& client, Clock::time_point now);
  // A failed attempt from `client` (consumes from its bucket and the global one).
  void failed(const std::string& client, Clock::time_point now);
  std::uint64_t refused() const;

 private:
  struct Bucket {
    double tokens;
    Clock::time_point t;
  };
  void refill(Bucket& b, double burst, double per_s, Clock::time_point now) const;
  Params p_;
  mutable std::mutex m_;
  std::map<std::string, Bucket> clients_;
  Bucket global_;
  std::uint64_t refused_ = 0;
};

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
  // Explicit take-over: `id` becomes the commander whoever held control. Returns the
  // previous commander (kNobody if none, `id` if it already held it).
  ClientId take(ClientId id);
  // A client left: same as release.
  bool disconnected(ClientId id) { return release(id); }
  bool is_commander(ClientId id) const;
  ClientId commander() const;

 private:
  mutable std::mutex m_;
  ClientId commander_ = kNobody;
};

}  // namespace nudge::console
