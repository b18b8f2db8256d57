#pragma once
// Crash-safe file replacement, for every file nudge writes that a later run reads (study
// folders, trial logs, summaries): a crash leaves the old or the new file, never a torn one.
#include <filesystem>
#include <string>

namespace nudge::util {

// Writes `content` to a temporary file in the same folder (NAME.PID.N.tmp, unique per process
// and call), fsyncs it, renames it over `path` and fsyncs the folder: a crash leaves at most
// such a temporary, never a torn NAME. Throws std::runtime_error naming the path on failure
// (the temporary is removed).
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

}  // namespace nudge::util
