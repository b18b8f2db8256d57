#include "nudge/console/access.hpp"

namespace nudge::console {

bool is_loopback_address(std::string_view a) {
  if (a == "localhost" || a == "::1" || a == "[::1]") return true;
  // 127.x.y.z
  if (a.size() >= 4 && a.substr(0, 4) == "127.") return true;
  return false;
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

bool ControlArbiter::is_commander(ClientId id) const {
  std::lock_guard lock(m_);
  return id != kNobody && commander_ == id;
}

ControlArbiter::ClientId ControlArbiter::commander() const {
  std::lock_guard lock(m_);
  return commander_;
}

}  // namespace nudge::console
