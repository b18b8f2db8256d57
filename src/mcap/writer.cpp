#include "nudge/mcap/writer.hpp"

#include <fcntl.h>
#include <lz4frame.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace nudge::mcap {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
constexpr std::size_t kFileBufferBytes = 1u << 16;

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

// Little-endian primitives of the specification.
void put_u8(std::vector<std::uint8_t>& o, std::uint8_t v) { o.push_back(v); }
template <typename T>
void put_le(std::vector<std::uint8_t>& o, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    o.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
}
void put_u16(std::vector<std::uint8_t>& o, std::uint16_t v) { put_le(o, v); }
void put_u32(std::vector<std::uint8_t>& o, std::uint32_t v) { put_le(o, v); }
void put_u64(std::vector<std::uint8_t>& o, std::uint64_t v) { put_le(o, v); }
void put_string(std::vector<std::uint8_t>& o, std::string_view s) {  // String: uint32 length + UTF-8
  if (s.size() > UINT32_MAX) throw std::invalid_argument("mcap: string longer than 4 GiB");
  put_u32(o, static_cast<std::uint32_t>(s.size()));
  o.insert(o.end(), s.begin(), s.end());
}
void patch_u32(std::vector<std::uint8_t>& o, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) o[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t previous) noexcept {
  std::uint32_t c = ~previous;
  for (std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return ~c;
}

std::string_view compression_name(Compression c) noexcept {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: break;
  }
  return "";
}

Compression parse_compression(std::string_view name) {
  if (name.empty() || name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("mcap: unknown compression '" + std::string(name) + "' (none, zstd or lz4)");
}

Writer::Writer(const std::filesystem::path& path, WriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0) throw std::invalid_argument("mcap: chunk_size_bytes must be > 0");
  if (options_.zstd_level < 1 || options_.zstd_level > ZSTD_maxCLevel())
    throw std::invalid_argument("mcap: zstd_level must be in 1.." + std::to_string(ZSTD_maxCLevel()));
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    failed_ = true;
    throw WriteError("mcap: cannot create " + path_.string() + ": " + std::strerror(err));
  }
  file_buffer_.reserve(kFileBufferBytes);
  chunk_.reserve(options_.chunk_size_bytes + 4096);
  write_raw(kMagic.data(), kMagic.size());
  std::vector<std::uint8_t> h;
  put_string(h, options_.profile);
  put_string(h, options_.library);
  emit(kHeader, h);
  flush_file_buffer();  // an unwritable target (a full disk) fails here, at setup
}

Writer::~Writer() {
  if (fd_ >= 0 && !closed_ && !failed_) {
    try {
      close();
    } catch (...) {
    }
  }
  if (fd_ >= 0) ::close(fd_);
}

void Writer::fail(const std::string& what, int err) {
  failed_ = true;
  throw WriteError("mcap: " + what + " " + path_.string() + " failed: " + std::strerror(err) +
                   " (the file is incomplete)");
}

void Writer::check_usable(const char* what) const {
  if (closed_) throw std::logic_error(std::string("mcap: ") + what + " after close() of " + path_.string());
  if (failed_) throw WriteError(std::string("mcap: ") + what + ": an earlier write to " + path_.string() + " failed");
}

void Writer::flush_file_buffer() {
  std::size_t done = 0;
  while (done < file_buffer_.size()) {
    const ssize_t n = ::write(fd_, file_buffer_.data() + done, file_buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write to", errno);
    }
    if (n == 0) fail("write to", EIO);
    done += static_cast<std::size_t>(n);
  }
  file_buffer_.clear();
}

void Writer::write_raw(const std::uint8_t* p, std::size_t n) {
  crc_ = crc32(std::span(p, n), crc_);
  position_ += n;
  while (n > 0) {
    const std::size_t take = std::min(n, kFileBufferBytes - file_buffer_.size());
    file_buffer_.insert(file_buffer_.end(), p, p + take);
    p += take;
    n -= take;
    if (file_buffer_.size() >= kFileBufferBytes) flush_file_buffer();
  }
}

void Writer::emit(std::uint8_t opcode, const std::vector<std::uint8_t>& content) {
  std::array<std::uint8_t, 9> head{};
  head[0] = opcode;
  const std::uint64_t len = content.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(len >> (8 * i));
  write_raw(head.data(), head.size());
  write_raw(content.data(), content.size());
}

void Writer::schema_record(std::uint16_t id, std::vector<std::uint8_t>& o) const {
  const SchemaInfo& s = schemas_[id - 1];
  o.clear();
  put_u16(o, id);
  put_string(o, s.name);
  put_string(o, s.encoding);
  put_string(o, s.data);  // uint32 length-prefixed bytes: the same layout as a String
}

void Writer::channel_record(std::uint16_t id, std::vector<std::uint8_t>& o) const {
  const ChannelInfo& c = channels_[id - 1];
  o.clear();
  put_u16(o, id);
  put_u16(o, c.schema_id);
  put_string(o, c.topic);
  put_string(o, c.encoding);
  const std::size_t len_at = o.size();
  put_u32(o, 0);
  for (const auto& [k, v] : c.metadata) {
    put_string(o, k);
    put_string(o, v);
  }
  patch_u32(o, len_at, static_cast<std::uint32_t>(o.size() - len_at - 4));
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  check_usable("add_schema");
  if (name.empty()) throw std::invalid_argument("mcap: a schema needs a name");
  if (schemas_.size() >= 0xFFFEu) throw std::invalid_argument("mcap: too many schemas");
  schemas_.push_back({std::string(name), std::string(encoding), std::string(data)});
  const auto id = static_cast<std::uint16_t>(schemas_.size());
  schema_record(id, scratch_);
  emit(kSchema, scratch_);
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  check_usable("add_channel");
  if (schema_id > schemas_.size())
    throw std::invalid_argument("mcap: channel " + std::string(topic) + " names unknown schema " +
                                std::to_string(schema_id));
  if (topic.empty()) throw std::invalid_argument("mcap: a channel needs a topic");
  if (message_encoding.empty())
    throw std::invalid_argument("mcap: channel " + std::string(topic) + " needs a message encoding");
  if (channels_.size() >= 0xFFFEu) throw std::invalid_argument("mcap: too many channels");
  ChannelInfo c;
  c.schema_id = schema_id;
  c.topic = topic;
  c.encoding = message_encoding;
  c.metadata = metadata;
  channels_.push_back(std::move(c));
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channel_record(id, scratch_);
  emit(kChannel, scratch_);
  return id;
}

void Writer::write_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                           std::span<const std::uint8_t> data) {
  check_usable("write_message");
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::invalid_argument("mcap: write_message on unknown channel " + std::to_string(channel_id));
  ChannelInfo& c = channels_[channel_id - 1];
  if (chunk_messages_ == 0) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  c.index.emplace_back(log_time_ns, chunk_.size());
  const std::uint64_t len = 2 + 4 + 8 + 8 + data.size();
  put_u8(chunk_, kMessage);
  put_u64(chunk_, len);
  put_u16(chunk_, channel_id);
  put_u32(chunk_, c.sequence++);
  put_u64(chunk_, log_time_ns);
  put_u64(chunk_, publish_time_ns);
  chunk_.insert(chunk_.end(), data.begin(), data.end());
  ++chunk_messages_;
  if (stats_.message_count == 0) stats_.message_start_time_ns = stats_.message_end_time_ns = log_time_ns;
  stats_.message_start_time_ns = std::min(stats_.message_start_time_ns, log_time_ns);
  stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) flush_chunk();
}

void Writer::add_metadata(std::string_view name, const std::map<std::string, std::string>& metadata) {
  check_usable("add_metadata");
  std::vector<std::uint8_t> o;
  put_string(o, name);
  const std::size_t len_at = o.size();
  put_u32(o, 0);
  for (const auto& [k, v] : metadata) {
    put_string(o, k);
    put_string(o, v);
  }
  patch_u32(o, len_at, static_cast<std::uint32_t>(o.size() - len_at - 4));
  const std::uint64_t offset = position_;
  emit(kMetadata, o);  // outside the open chunk, which is still in memory
  metadata_indexes_.push_back({offset, position_ - offset, std::string(name)});
}

void Writer::add_attachment(std::string_view name, std::string_view media_type, std::uint64_t log_time_ns,
                            std::uint64_t create_time_ns, std::string_view data) {
  check_usable("add_attachment");
  std::vector<std::uint8_t> o;
  put_u64(o, log_time_ns);
  put_u64(o, create_time_ns);
  put_string(o, name);
  put_string(o, media_type);
  put_u64(o, data.size());
  o.insert(o.end(), data.begin(), data.end());
  put_u32(o, crc32(std::span<const std::uint8_t>(o)));  // CRC of the record's preceding fields
  const std::uint64_t offset = position_;
  emit(kAttachment, o);
  attachment_indexes_.push_back(
      {offset, position_ - offset, log_time_ns, create_time_ns, data.size(), std::string(name), std::string(media_type)});
}

void Writer::flush_chunk() {
  check_usable("flush_chunk");
  if (chunk_messages_ == 0) return;
  const std::span<const std::uint8_t> records(chunk_);
  const std::uint32_t ucrc = crc32(records);
  std::span<const std::uint8_t> payload = records;
  switch (options_.compression) {
    case Compression::kZstd: {
      compressed_.resize(ZSTD_compressBound(chunk_.size()));
      const std::size_t n =
          ZSTD_compress(compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
      if (ZSTD_isError(n)) failed_ = true;
      if (ZSTD_isError(n)) throw WriteError(std::string("mcap: zstd compression failed: ") + ZSTD_getErrorName(n));
      payload = std::span<const std::uint8_t>(compressed_.data(), n);
      break;
    }
    case Compression::kLz4: {
      compressed_.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
      const std::size_t n =
          LZ4F_compressFrame(compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(), nullptr);
      if (LZ4F_isError(n)) failed_ = true;
      if (LZ4F_isError(n)) throw WriteError(std::string("mcap: lz4 compression failed: ") + LZ4F_getErrorName(n));
      payload = std::span<const std::uint8_t>(compressed_.data(), n);
      break;
    }
    case Compression::kNone: break;
  }
  ChunkIndexEntry e{};
  e.start_ns = chunk_start_ns_;
  e.end_ns = chunk_end_ns_;
  e.chunk_offset = position_;
  e.compressed_size = payload.size();
  e.uncompressed_size = chunk_.size();
  // Chunk: start, end, uncompressed size, uncompressed crc, compression, uint64-prefixed records.
  std::vector<std::uint8_t>& h = scratch_;
  h.clear();
  put_u64(h, chunk_start_ns_);
  put_u64(h, chunk_end_ns_);
  put_u64(h, chunk_.size());
  put_u32(h, ucrc);
  put_string(h, compression_name(options_.compression));
  put_u64(h, payload.size());
  std::array<std::uint8_t, 9> head{};
  head[0] = kChunk;
  const std::uint64_t len = h.size() + payload.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(len >> (8 * i));
  write_raw(head.data(), head.size());
  write_raw(h.data(), h.size());
  write_raw(payload.data(), payload.size());
  e.chunk_length = position_ - e.chunk_offset;
  // One MessageIndex per channel with messages in this chunk, sorted by log time.
  const std::uint64_t index_start = position_;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    auto& idx = channels_[i].index;
    if (idx.empty()) continue;
    // Offsets increase within a chunk, so sorting the pairs orders by log time and keeps
    // equal times in write order (no temporary buffer, unlike std::stable_sort).
    if (!std::is_sorted(idx.begin(), idx.end())) std::sort(idx.begin(), idx.end());
    const auto id = static_cast<std::uint16_t>(i + 1);
    e.index_offsets[id] = position_;
    h.clear();
    put_u16(h, id);
    put_u32(h, static_cast<std::uint32_t>(idx.size() * 16));
    for (const auto& [t, off] : idx) {
      put_u64(h, t);
      put_u64(h, off);
    }
    emit(kMessageIndex, h);
    idx.clear();
  }
  e.index_length = position_ - index_start;
  chunk_indexes_.push_back(std::move(e));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_messages_ = 0;
}

WriterStats Writer::close() {
  check_usable("close");
  flush_chunk();
  // DataEnd: CRC of everything from the first magic byte to here.
  std::vector<std::uint8_t> o;
  put_u32(o, crc_);
  emit(kDataEnd, o);

  const std::uint64_t summary_start = position_;
  crc_ = 0;  // the summary CRC starts at the summary section
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, auto&& body) {
    const std::uint64_t start = position_;
    body();
    if (position_ > start) groups.push_back({op, start, position_ - start});
  };
  group(kSchema, [&] {
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      schema_record(static_cast<std::uint16_t>(i + 1), o);
      emit(kSchema, o);
    }
  });
  group(kChannel, [&] {
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      channel_record(static_cast<std::uint16_t>(i + 1), o);
      emit(kChannel, o);
    }
  });
  group(kStatistics, [&] {
    o.clear();
    put_u64(o, stats_.message_count);
    put_u16(o, static_cast<std::uint16_t>(schemas_.size()));
    put_u32(o, static_cast<std::uint32_t>(channels_.size()));
    put_u32(o, static_cast<std::uint32_t>(attachment_indexes_.size()));
    put_u32(o, static_cast<std::uint32_t>(metadata_indexes_.size()));
    put_u32(o, static_cast<std::uint32_t>(chunk_indexes_.size()));
    put_u64(o, stats_.message_start_time_ns);
    put_u64(o, stats_.message_end_time_ns);
    put_u32(o, static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [id, n] : stats_.channel_message_counts) {
      put_u16(o, id);
      put_u64(o, n);
    }
    emit(kStatistics, o);
  });
  group(kChunkIndex, [&] {
    for (const auto& e : chunk_indexes_) {
      o.clear();
      put_u64(o, e.start_ns);
      put_u64(o, e.end_ns);
      put_u64(o, e.chunk_offset);
      put_u64(o, e.chunk_length);
      put_u32(o, static_cast<std::uint32_t>(e.index_offsets.size() * 10));
      for (const auto& [id, off] : e.index_offsets) {
        put_u16(o, id);
        put_u64(o, off);
      }
      put_u64(o, e.index_length);
      put_string(o, compression_name(options_.compression));
      put_u64(o, e.compressed_size);
      put_u64(o, e.uncompressed_size);
      emit(kChunkIndex, o);
    }
  });
  group(kAttachmentIndex, [&] {
    for (const auto& a : attachment_indexes_) {
      o.clear();
      put_u64(o, a.offset);
      put_u64(o, a.length);
      put_u64(o, a.log_time_ns);
      put_u64(o, a.create_time_ns);
      put_u64(o, a.data_size);
      put_string(o, a.name);
      put_string(o, a.media_type);
      emit(kAttachmentIndex, o);
    }
  });
  group(kMetadataIndex, [&] {
    for (const auto& m : metadata_indexes_) {
      o.clear();
      put_u64(o, m.offset);
      put_u64(o, m.length);
      put_string(o, m.name);
      emit(kMetadataIndex, o);
    }
  });
  const std::uint64_t summary_offset_start = position_;
  for (const auto& g : groups) {
    o.clear();
    put_u8(o, g.opcode);
    put_u64(o, g.start);
    put_u64(o, g.length);
    emit(kSummaryOffset, o);
  }
  // Footer: the summary CRC covers the summary, the summary offsets and the footer up to
  // (not including) the CRC field itself.
  std::array<std::uint8_t, 1 + 8 + 16> prefix{};
  prefix[0] = kFooter;
  const std::uint64_t footer_len = 8 + 8 + 4;
  for (int i = 0; i < 8; ++i) {
    prefix[1 + i] = static_cast<std::uint8_t>(footer_len >> (8 * i));
    prefix[9 + i] = static_cast<std::uint8_t>(summary_start >> (8 * i));
    prefix[17 + i] = static_cast<std::uint8_t>(summary_offset_start >> (8 * i));
  }
  write_raw(prefix.data(), prefix.size());
  const std::uint32_t summary_crc = crc_;
  std::array<std::uint8_t, 4> crc_bytes{};
  for (int i = 0; i < 4; ++i) crc_bytes[i] = static_cast<std::uint8_t>(summary_crc >> (8 * i));
  write_raw(crc_bytes.data(), crc_bytes.size());
  write_raw(kMagic.data(), kMagic.size());
  flush_file_buffer();
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) fail("fsync of", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close of", errno);
  closed_ = true;
  stats_.bytes_written = position_;
  return stats_;
}

}  // namespace nudge::mcap
