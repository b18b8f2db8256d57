// `nudge export --mcap STUDY_DIR [--out DIR] [--compression zstd|lz4|none]`: a study's
// per-trial logs (logs/<stem>.csv) as MCAP files of ROS 2 messages, one per trial
// (DIR/<stem>.mcap, default STUDY_DIR/mcap), for Foxglove and `ros2 bag` (docs/recording.md,
// "Exporting a study"). Prints one line per file; exit 1 with the file (and line) on a
// missing folder, a study without logs or a malformed log.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "nudge/mcap/writer.hpp"
#include "nudge/study/mcap_export.hpp"

namespace {

struct ExportOptions {
  std::string study, out, compression = "zstd";
};

int run_export(const ExportOptions& o) {
  if (o.out.size() > 5 && o.out.ends_with(".mcap"))
    throw nudge::app::UsageError("--out " + o.out +
                                 ": names a folder (one MCAP file per trial, named after its log), not a file");
  nudge::study::McapExportOptions eo;
  eo.out_dir = o.out;
  eo.compression = nudge::mcap::parse_compression(o.compression);
  const nudge::study::McapExportResult r = nudge::study::export_study_mcap(o.study, eo);
  std::uint64_t rows = 0, bytes = 0;
  for (const auto& f : r.files) {
    if (!nudge::app::quiet())
      std::cout << f.mcap.string() << ": " << f.rows << " rows, " << f.messages << " messages, " << f.bytes
                << " bytes\n";
    rows += f.rows;
    bytes += f.bytes;
  }
  for (const auto& w : r.warnings) nudge::app::print_warning(w);
  std::cout << "nudge export: " << r.files.size() << " trial logs -> " << r.out_dir.string() << " (" << rows
            << " rows, " << bytes << " bytes, " << o.compression << ")\n";
  return 0;
}

nudge::app::Registrar reg{
    "export", "Export a study's per-trial logs as MCAP files of ROS 2 messages (Foxglove, ros2 bag)",
    [](CLI::App& sub) {
      auto o = std::make_shared<ExportOptions>();
      sub.add_option("--mcap", o->study, "Study folder whose logs/*.csv to export (one .mcap per trial)")
          ->required();
      sub.add_option("--out", o->out, "Output folder (created; default STUDY_DIR/mcap)");
      sub.add_option("--compression", o->compression, "Chunk compression: zstd, lz4 or none")
          ->check(CLI::IsMember({"zstd", "lz4", "none"}))
          ->capture_default_str();
      return [o]() -> int { return run_export(*o); };
    }};

}  // namespace
