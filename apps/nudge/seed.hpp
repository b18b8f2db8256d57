#pragma once
// The one check for every `--...seed` option of the nudge CLI. Seeds are unsigned 64-bit;
// CLI11 would wrap "-1" to 2^64 - 1 (and saturate larger numbers) without a word, so the
// text is checked first: decimal digits only, in range.
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <string>
#include <system_error>

namespace nudge::app {

inline CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || text.front() == '-' || ec == std::errc::invalid_argument || ptr != end)
          return "a seed is a non-negative integer (0 to 18446744073709551615), got '" + text + "'";
        if (ec == std::errc::result_out_of_range)
          return "seed '" + text + "' is out of range (largest 18446744073709551615)";
        return {};
      },
      "UINT64");
}

}  // namespace nudge::app
