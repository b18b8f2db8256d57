#pragma once
// An MCAP writer (https://mcap.dev/spec, major version 0), written from the specification.
//
// File layout: Magic, Header, data section (Schema and Channel records, then Chunks of
// Message records, each Chunk followed by one MessageIndex record per channel it holds),
// DataEnd (CRC-32 of the whole data section), summary section (Schema, Channel, Statistics,
// ChunkIndex groups), SummaryOffset records (one per group), Footer (CRC-32 of summary,
// summary offsets and the footer's own prefix), Magic. Players (Foxglove, `ros2 bag`,
// `mcap` CLI) seek through the ChunkIndex and MessageIndex records.
//
// Bounded memory: messages are buffered in the open chunk until its uncompressed size
// reaches WriterOptions::chunk_size_bytes; the chunk is then compressed (zstd, lz4 frame
// format, or none), written, and its buffer reused. Only the summary (one ChunkIndex per
// chunk, ~100 bytes) grows with the recording.
//
// Errors: setup (a bad option, an unwritable path) throws WriteError / std::invalid_argument;
// a failed write (disk full, I/O error) throws WriteError with the path and the system's
// reason, and the writer is then failed: every later call throws too, and close() never
// reports a truncated file as good. Not thread-safe (one writer thread; see Recorder for
// the real-time side).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace nudge::mcap {

// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), as the
// MCAP specification uses it. crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t previous = 0) noexcept;
inline std::uint32_t crc32(std::string_view s, std::uint32_t previous = 0) noexcept {
  return crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), previous);
}

class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
// "", "zstd", "lz4": the names the specification gives the chunk's compression field.
std::string_view compression_name(Compression c) noexcept;
// Parses "none"/""/"zstd"/"lz4"; throws std::invalid_argument otherwise.
Compression parse_compression(std::string_view name);

struct WriterOptions {
  std::string profile = "ros2";  // Header.profile ("ros2": ros2msg schemas, cdr messages)
  std::string library = "nudge";
  Compression compression = Compression::kZstd;
  std::size_t chunk_size_bytes = 1u << 20;  // uncompressed size at which a chunk is flushed
  int zstd_level = 3;                       // 1..19 (ZSTD_maxCLevel)
};

struct WriterStats {
  std::uint64_t message_count = 0;
  std::uint64_t chunk_count = 0;
  std::uint64_t bytes_written = 0;  // file size after close()
  std::uint64_t message_start_time_ns = 0, message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class Writer {
 public:
  // Creates (truncates) path and writes Magic + Header. Throws WriteError when the file
  // cannot be created or written, std::invalid_argument on bad options.
  explicit Writer(const std::filesystem::path& path, WriterOptions options = {});
  ~Writer();  // closes if still open; errors are swallowed here: call close() to see them
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Schema ids start at 1 (0 means "no schema" in a Channel). encoding: "ros2msg",
  // "jsonschema", ... data: the schema text.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  // Channel ids start at 1. schema_id: 0 or one add_schema returned. message_encoding:
  // "cdr", "json", ...
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  // One Message record into the open chunk (flushed when it reaches chunk_size_bytes).
  // sequence: per-channel counter, filled in by the writer. Throws WriteError on a failed
  // write, std::invalid_argument on an unknown channel.
  void write_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::span<const std::uint8_t> data);
  void write_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data) {
    write_message(channel_id, log_time_ns, publish_time_ns,
                  std::span(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
  }
  // A Metadata record (name, key-value pairs) in the data section, outside any chunk, indexed
  // by a MetadataIndex in the summary (Foxglove shows it; `mcap get metadata`). Throws like
  // write_message.
  void add_metadata(std::string_view name, const std::map<std::string, std::string>& metadata);
  // An Attachment record (a file carried along: a protocol, a configuration) in the data
  // section, with its CRC, indexed by an AttachmentIndex in the summary.
  void add_attachment(std::string_view name, std::string_view media_type, std::uint64_t log_time_ns,
                      std::uint64_t create_time_ns, std::string_view data);
  // Writes the open chunk now (no-op when empty).
  void flush_chunk();
  // Flushes the chunk, writes DataEnd, summary, summary offsets, Footer, Magic; fsyncs and
  // closes. Throws WriteError on any failure (the file is then not a complete MCAP file).
  // A second call, or any call after close, throws std::logic_error.
  WriterStats close();

  bool is_open() const noexcept { return fd_ >= 0 && !failed_; }
  const WriterStats& stats() const noexcept { return stats_; }
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_ns, end_ns, chunk_offset, chunk_length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };
  struct ChannelInfo {
    std::uint16_t schema_id = 0;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    std::uint32_t sequence = 0;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> index;  // (log time, offset in chunk)
  };
  struct SchemaInfo {
    std::string name, encoding, data;
  };
  struct AttachmentIndexEntry {
    std::uint64_t offset, length, log_time_ns, create_time_ns, data_size;
    std::string name, media_type;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset, length;
    std::string name;
  };

  void check_usable(const char* what) const;
  void emit(std::uint8_t opcode, const std::vector<std::uint8_t>& content);
  void write_raw(const std::uint8_t* p, std::size_t n);
  void flush_file_buffer();
  [[noreturn]] void fail(const std::string& what, int err);
  void schema_record(std::uint16_t id, std::vector<std::uint8_t>& out) const;
  void channel_record(std::uint16_t id, std::vector<std::uint8_t>& out) const;

  std::filesystem::path path_;
  WriterOptions options_;
  int fd_ = -1;
  bool failed_ = false, closed_ = false;
  std::uint64_t position_ = 0;  // bytes handed to write_raw (file offset of the next byte)
  std::uint32_t crc_ = 0;       // running CRC of what write_raw saw since the last reset
  std::vector<std::uint8_t> file_buffer_;
  std::vector<std::uint8_t> chunk_, compressed_, scratch_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::uint64_t chunk_messages_ = 0;
  std::vector<SchemaInfo> schemas_;    // id = index + 1
  std::vector<ChannelInfo> channels_;  // id = index + 1
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<AttachmentIndexEntry> attachment_indexes_;
  std::vector<MetadataIndexEntry> metadata_indexes_;
  WriterStats stats_;
};

}  // namespace nudge::mcap
