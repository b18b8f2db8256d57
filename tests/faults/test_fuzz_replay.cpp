// Replays every committed fuzz input (fuzz/corpus/<target>/ and fuzz/regressions/<target>/)
// through the fuzz targets' own entry functions, compiled here without libFuzzer, so the
// ordinary Release and ASan/UBSan builds keep every crash that fuzzing once found fixed.
// A violated invariant aborts (the test then fails with the target's message).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

int nudge_fuzz_trial_config(const std::uint8_t*, std::size_t);
int nudge_fuzz_control_settings(const std::uint8_t*, std::size_t);
int nudge_fuzz_urdf(const std::uint8_t*, std::size_t);
int nudge_fuzz_stats_trials(const std::uint8_t*, std::size_t);
int nudge_fuzz_stats_likert(const std::uint8_t*, std::size_t);
int nudge_fuzz_stats_preferences(const std::uint8_t*, std::size_t);
int nudge_fuzz_stats_design(const std::uint8_t*, std::size_t);
#ifdef NUDGE_FAULTS_HAVE_NET
int nudge_fuzz_net_link(const std::uint8_t*, std::size_t);
int nudge_fuzz_net_cdr(const std::uint8_t*, std::size_t);
int nudge_fuzz_net_session(const std::uint8_t*, std::size_t);
#endif
#ifdef NUDGE_FAULTS_HAVE_CONSOLE
int nudge_fuzz_console_protocol(const std::uint8_t*, std::size_t);
#endif

namespace fs = std::filesystem;

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

int replay(const std::string& target, Entry fn) {
  int n = 0;
  for (const char* dir : {"corpus", "regressions"}) {
    const fs::path p = fs::path(NUDGE_SOURCE_DIR) / "fuzz" / dir / target;
    if (!fs::is_directory(p)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(f.string());
      fn(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++n;
    }
  }
  return n;
}

}  // namespace

TEST(FuzzReplay, TrialConfig) { EXPECT_GT(replay("trial_config", nudge_fuzz_trial_config), 0); }
TEST(FuzzReplay, ControlSettings) { EXPECT_GT(replay("control_settings", nudge_fuzz_control_settings), 0); }
TEST(FuzzReplay, Urdf) { EXPECT_GT(replay("urdf", nudge_fuzz_urdf), 0); }
TEST(FuzzReplay, StatsTrials) { EXPECT_GT(replay("stats_trials", nudge_fuzz_stats_trials), 0); }
TEST(FuzzReplay, StatsLikert) { EXPECT_GT(replay("stats_likert", nudge_fuzz_stats_likert), 0); }
TEST(FuzzReplay, StatsPreferences) { EXPECT_GT(replay("stats_preferences", nudge_fuzz_stats_preferences), 0); }
TEST(FuzzReplay, StatsDesign) { EXPECT_GT(replay("stats_design", nudge_fuzz_stats_design), 0); }
#ifdef NUDGE_FAULTS_HAVE_NET
TEST(FuzzReplay, NetLink) { EXPECT_GT(replay("net_link", nudge_fuzz_net_link), 0); }
TEST(FuzzReplay, NetCdr) { EXPECT_GT(replay("net_cdr", nudge_fuzz_net_cdr), 0); }
TEST(FuzzReplay, NetSession) { EXPECT_GT(replay("net_session", nudge_fuzz_net_session), 0); }
#endif
#ifdef NUDGE_FAULTS_HAVE_CONSOLE
TEST(FuzzReplay, ConsoleProtocol) { EXPECT_GT(replay("console_protocol", nudge_fuzz_console_protocol), 0); }
#endif
