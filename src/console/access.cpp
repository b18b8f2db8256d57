#include "nudge/console/access.hpp"

#include <sys/random.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace nudge::console {

bool is_loopback_address(std::string_view a) {
  if (a == "localhost" || a == "::1" || a == "[::1]") return true;
  // 127.x.y.z
  if (a.size() >= 4 && a.substr(0, 4) == "127.") return true;
  return false;
}

namespace {

bool is_ipv4_literal(std::string_view s) {
  int parts = 0, digits = 0;
  for (char c : s) {
    if (c == '.') {
      if (digits == 0) return false;
      ++parts;
      digits = 0;
    } else if (c >= '0' && c <= '9') {
      if (++digits > 3) return false;
    } else {
      return false;
    }
  }
  return parts == 3 && digits > 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

bool host_allowed(std::string_view host, std::string_view bind, const std::vector<std::string>& extra_hosts) {
  if (host.empty() || host.size() > 255) return false;
  // host[:port] or [v6]:port
  std::string_view name = host;
  bool v6 = false;
  if (name.front() == '[') {
    const auto close = name.find(']');
    if (close == std::string_view::npos) return false;
    const std::string_view rest = name.substr(close + 1);
    if (!rest.empty() && (rest.front() != ':' || rest.size() < 2)) return false;
    name = name.substr(1, close - 1);
    v6 = true;
  } else if (const auto colon = name.find(':'); colon != std::string_view::npos) {
    const std::string_view port = name.substr(colon + 1);
    if (port.empty() || port.find_first_not_of("0123456789") != std::string_view::npos) return false;
    name = name.substr(0, colon);
  }
  if (name.empty()) return false;
  const std::string n = lower(name);
  if (n == "localhost" || (v6 && n == "::1") || (is_ipv4_literal(n) && n.rfind("127.", 0) == 0)) return true;
  const std::string b = lower(bind);
  if (n == b || (v6 && "[" + n + "]" == b)) return true;
  const bool any = b == "0.0.0.0" || b == "::" || b == "[::]";
  if (any && (is_ipv4_literal(n) || v6)) return true;
  for (const auto& h : extra_hosts)
    if (lower(h) == n) return true;
  return false;
}

std::string generate_token() {
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n <= 0) throw std::runtime_error("console: no random source for the access token");
    got += static_cast<std::size_t>(n);
  }
  static const char* kHex = "0123456789abcdef";
  std::string t;
  for (unsigned char b : bytes) {
    t += kHex[b >> 4];
    t += kHex[b & 15];
  }
  return t;
}

AttemptLimiter::AttemptLimiter(Params p) : p_(p), global_{p.global_burst, Clock::time_point{}} {}

void AttemptLimiter::refill(Bucket& b, double burst, double per_s, Clock::time_point now) const {
  if (b.t == Clock::time_point{}) b.t = now;
  const double dt = std::chrono::duration<double>(now - b.t).count();
  if (dt > 0) b.tokens = std::min(burst, b.tokens + dt * per_s);
  b.t = now;
}

bool AttemptLimiter::allow(const std::string& client, Clock::time_point now) {
  std::lock_guard l(m_);
  refill(global_, p_.global_burst, p_.global_per_s, now);
  bool ok = global_.tokens >= 1.0;
  if (auto it = clients_.find(client); it != clients_.end()) {
    refill(it->second, p_.burst, p_.per_s, now);
    ok = ok && it->second.tokens >= 1.0;
  }
  if (!ok) ++refused_;
  return ok;
}

void AttemptLimiter::failed(const std::string& client, Clock::time_point now) {
  std::lock_guard l(m_);
  refill(global_, p_.global_burst, p_.global_per_s, now);
  global_.tokens = std::max(0.0, global_.tokens - 1.0);
  auto it = clients_.find(client);
  if (it == clients_.end()) {
    if (clients_.size() >= p_.max_clients) {
      // Forget the fullest bucket (the client that failed least recently, relatively).
      auto fullest = clients_.begin();
      for (auto i = clients_.begin(); i != clients_.end(); ++i) {
        refill(i->second, p_.burst, p_.per_s, now);
        if (i->second.tokens > fullest->second.tokens) fullest = i;
      }
      clients_.erase(fullest);
    }
    it = clients_.emplace(client, Bucket{p_.burst, now}).first;
  }
  refill(it->second, p_.burst, p_.per_s, now);
  it->second.tokens = std::max(0.0, it->second.tokens - 1.0);
}

std::uint64_t AttemptLimiter::refused() const {
  std::lock_guard l(m_);
  return refused_;
}

std::string_view target_path(std::string_view target) {
  const auto q = target.find('?');
  return q == std::string_view::npos ? target : target.substr(0, q);
}

namespace {
int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
std::optional<std::string> percent_decode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (s[i] == '+') {
      out.push_back(' ');
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}
}  // namespace

std::optional<std::string> query_parameter(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  const auto hash = rest.find('#');
  if (hash != std::string_view::npos) rest = rest.substr(0, hash);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    const std::string_view k = pair.substr(0, eq);
    if (k == key) {
      if (eq == std::string_view::npos) return std::string{};
      return percent_decode(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

bool TokenCheck::allows(std::string_view presented) const noexcept {
  if (token_.empty()) return true;
  // Constant-time in the content: always walk the expected token's length.
  unsigned diff = static_cast<unsigned>(presented.size() ^ token_.size());
  for (std::size_t i = 0; i < token_.size(); ++i) {
    const char p = i < presented.size() ? presented[i] : '\0';
    diff |= static_cast<unsigned char>(p ^ token_[i]);
  }
  return diff == 0;
}

bool TokenCheck::allows_target(std::string_view target) const {
  if (token_.empty()) return true;
  const auto t = query_parameter(target, "token");
  return t && allows(*t);
}

bool ControlArbiter::request(ClientId id) {
  std::lock_guard lock(m_);
  if (id == kNobody) return false;
  if (commander_ == kNobody) commander_ = id;
  return commander_ == id;
}

bool ControlArbiter::release(ClientId id) {
  std::lock_guard lock(m_);
  if (id != kNobody && commander_ == id) {
    commander_ = kNobody;
    return true;
  }
  return false;
}

ControlArbiter::ClientId ControlArbiter::take(ClientId id) {
  std::lock_guard lock(m_);
  const ClientId prev = commander_;
  if (id != kNobody) commander_ = id;
  return prev;
}

bool ControlArbiter::is_commander(ClientId id) const {
  std::lock_guard lock(m_);
  return id != kNobody && commander_ == id;
}

ControlArbiter::ClientId ControlArbiter::commander() const {
  std::lock_guard lock(m_);
  return commander_;
}

}  // namespace nudge::console
