// The MCAP writer against the specification (https://mcap.dev/spec): the CRC against its
// check value, the record framing parsed back byte by byte, the chunk threshold, error
// paths; and the files read by an independent reader (@mcap/core, npm) with CRCs checked.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <map>

#include "mcap_test_util.hpp"
#include "nudge/mcap/writer.hpp"

using namespace nudge::mcap;
using mcap_test::Cursor;

TEST(McapCrc32, MatchesTheCheckValueAndIsIncremental) {
  // The CRC-32/ISO-HDLC check value (the CRC of the ASCII digits 1..9).
  EXPECT_EQ(crc32(std::string_view("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(std::string_view("")), 0u);
  // zlib's crc32("The quick brown fox jumps over the lazy dog") = 0x414FA339.
  EXPECT_EQ(crc32(std::string_view("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
  EXPECT_EQ(crc32(std::string_view("56789"), crc32(std::string_view("1234"))), 0xCBF43926u);
}

TEST(McapCompression, NamesParse) {
  EXPECT_EQ(parse_compression("zstd"), Compression::kZstd);
  EXPECT_EQ(parse_compression("lz4"), Compression::kLz4);
  EXPECT_EQ(parse_compression("none"), Compression::kNone);
  EXPECT_EQ(compression_name(Compression::kNone), "");
  EXPECT_THROW(parse_compression("gzip"), std::invalid_argument);
}

namespace {

struct Rec {
  std::uint8_t op;
  std::uint64_t offset;  // of the opcode byte
  std::vector<std::uint8_t> body;
};

// Splits a record sequence (file or chunk contents) into records.
std::vector<Rec> split(const std::uint8_t* p, std::size_t n, std::uint64_t base) {
  std::vector<Rec> out;
  Cursor c{p, n};
  while (!c.done()) {
    const std::uint64_t at = c.at;
    const std::uint8_t op = c.u8();
    const std::uint64_t len = c.u64();
    c.need(len);
    out.push_back({op, base + at, std::vector<std::uint8_t>(p + c.at, p + c.at + len)});
    c.at += len;
  }
  return out;
}

std::vector<std::uint8_t> payload(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 7);
  return v;
}

}  // namespace

// Every record of an uncompressed file parsed back with the layouts of the specification.
TEST(McapWriter, FramingFollowsTheSpecification) {
  const auto dir = mcap_test::scratch_dir("framing");
  const auto file = dir / "f.mcap";
  WriterOptions o;
  o.compression = Compression::kNone;
  o.chunk_size_bytes = 400;
  o.library = "nudge-test";
  std::uint16_t ch1 = 0, ch2 = 0, s1 = 0;
  {
    Writer w(file, o);
    s1 = w.add_schema("pkg/msg/A", "ros2msg", "float64 x\n");
    ch1 = w.add_channel(s1, "/a", "cdr", {{"offered_qos_profiles", "x"}});
    ch2 = w.add_channel(0, "/b", "json");
    for (int i = 0; i < 10; ++i) {
      const auto d = payload(50, static_cast<std::uint8_t>(i));
      w.write_message(i % 2 ? ch2 : ch1, 1000 + 10 * i, 2000 + i, d);
    }
    const WriterStats st = w.close();
    EXPECT_EQ(st.message_count, 10u);
    EXPECT_EQ(st.bytes_written, std::filesystem::file_size(file));
  }
  EXPECT_EQ(s1, 1);
  EXPECT_EQ(ch1, 1);
  EXPECT_EQ(ch2, 2);
  const auto bytes = mcap_test::read_all(file);
  ASSERT_GT(bytes.size(), 16u);
  const std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  ASSERT_TRUE(std::equal(magic, magic + 8, bytes.begin()));
  ASSERT_TRUE(std::equal(magic, magic + 8, bytes.end() - 8));
  const auto recs = split(bytes.data() + 8, bytes.size() - 16, 8);
  ASSERT_GE(recs.size(), 4u);

  // Header.
  ASSERT_EQ(recs[0].op, 0x01);
  {
    Cursor c{recs[0].body.data(), recs[0].body.size()};
    EXPECT_EQ(c.str(), "ros2");
    EXPECT_EQ(c.str(), "nudge-test");
    EXPECT_TRUE(c.done());
  }
  // Footer: last record; its offsets point at the summary and the summary offsets; its CRC
  // covers everything from the summary start to the CRC field.
  const Rec& footer = recs.back();
  ASSERT_EQ(footer.op, 0x02);
  Cursor fc{footer.body.data(), footer.body.size()};
  const std::uint64_t summary_start = fc.u64(), summary_offset_start = fc.u64();
  const std::uint32_t summary_crc = fc.u32();
  EXPECT_TRUE(fc.done());
  EXPECT_EQ(summary_crc, crc32(std::span(bytes.data() + summary_start, footer.offset + 1 + 8 + 16 - summary_start)));

  std::map<std::uint8_t, int> ops;
  std::uint64_t data_end_offset = 0;
  std::vector<std::uint64_t> chunk_offsets;
  int messages = 0;
  std::uint64_t last_log_time = 0;
  for (const Rec& r : recs) {
    ++ops[r.op];
    if (r.op == 0x0F) {  // DataEnd: CRC of all bytes before it
      data_end_offset = r.offset;
      Cursor c{r.body.data(), r.body.size()};
      EXPECT_EQ(c.u32(), crc32(std::span(bytes.data(), r.offset)));
      EXPECT_EQ(r.offset + 9 + 4, summary_start);
    }
    if (r.op == 0x06 && r.offset < summary_start) {  // Chunk
      chunk_offsets.push_back(r.offset);
      Cursor c{r.body.data(), r.body.size()};
      const std::uint64_t start = c.u64(), end = c.u64(), usize = c.u64();
      const std::uint32_t ucrc = c.u32();
      EXPECT_EQ(c.str(), "");
      const std::uint64_t rlen = c.u64();
      ASSERT_EQ(rlen, usize);
      ASSERT_EQ(c.at + rlen, r.body.size());
      const std::uint8_t* records = r.body.data() + c.at;
      EXPECT_EQ(ucrc, crc32(std::span(records, rlen)));
      // Messages inside; sizes: the threshold (400) plus at most one message (81 bytes).
      EXPECT_LE(usize, 400u + 81u);
      for (const Rec& m : split(records, rlen, 0)) {
        ASSERT_EQ(m.op, 0x05);
        Cursor mc{m.body.data(), m.body.size()};
        const std::uint16_t ch = mc.u16();
        const std::uint32_t seq = mc.u32();
        const std::uint64_t log_t = mc.u64(), pub_t = mc.u64();
        EXPECT_EQ(ch, messages % 2 ? ch2 : ch1);
        EXPECT_EQ(seq, static_cast<std::uint32_t>(messages / 2));
        EXPECT_EQ(log_t, 1000u + 10u * messages);
        EXPECT_EQ(pub_t, 2000u + messages);
        EXPECT_GE(log_t, start);
        EXPECT_LE(log_t, end);
        const auto d = payload(50, static_cast<std::uint8_t>(messages));
        EXPECT_TRUE(std::equal(d.begin(), d.end(), m.body.begin() + mc.at));
        EXPECT_EQ(m.body.size() - mc.at, 50u);
        last_log_time = log_t;
        ++messages;
      }
    }
  }
  EXPECT_EQ(messages, 10);
  EXPECT_EQ(last_log_time, 1090u);
  EXPECT_GT(data_end_offset, 0u);
  // Data section: Schema and Channel once each; summary: once more each.
  EXPECT_EQ(ops[0x03], 2);
  EXPECT_EQ(ops[0x04], 4);
  EXPECT_EQ(ops[0x0B], 1);  // Statistics
  EXPECT_EQ(ops[0x06], static_cast<int>(chunk_offsets.size()));
  EXPECT_EQ(ops[0x08], static_cast<int>(chunk_offsets.size()));  // ChunkIndex per chunk
  EXPECT_EQ(ops[0x0E], 4);                                       // SummaryOffset per group
  EXPECT_GE(chunk_offsets.size(), 2u);

  // ChunkIndex records point at the chunks and at MessageIndex records whose offsets
  // point at Message records with the right log time.
  std::map<std::uint64_t, const Rec*> by_offset;
  for (const Rec& r : recs) by_offset[r.offset] = &r;
  std::size_t ci = 0;
  for (const Rec& r : recs) {
    if (r.op == 0x0E) {  // SummaryOffset: group_start points at a record of that opcode
      Cursor c{r.body.data(), r.body.size()};
      const std::uint8_t group = c.u8();
      const std::uint64_t gstart = c.u64(), glen = c.u64();
      ASSERT_TRUE(by_offset.count(gstart));
      EXPECT_EQ(by_offset[gstart]->op, group);
      EXPECT_LE(gstart + glen, summary_offset_start);
      EXPECT_GE(gstart, summary_start);
    }
    if (r.op != 0x08) continue;
    Cursor c{r.body.data(), r.body.size()};
    const std::uint64_t start = c.u64(), end = c.u64(), off = c.u64(), len = c.u64();
    ASSERT_LT(ci, chunk_offsets.size());
    EXPECT_EQ(off, chunk_offsets[ci++]);
    ASSERT_TRUE(by_offset.count(off));
    EXPECT_EQ(by_offset[off]->op, 0x06);
    EXPECT_EQ(len, 9 + by_offset[off]->body.size());
    const std::uint32_t map_len = c.u32();
    std::uint64_t index_total = 0;
    const Rec* chunk = by_offset[off];
    Cursor cc{chunk->body.data(), chunk->body.size()};
    cc.at = 8 + 8 + 8 + 4;
    cc.str();
    cc.u64();
    const std::uint8_t* records = chunk->body.data() + cc.at;
    for (std::uint32_t k = 0; k < map_len / 10; ++k) {
      const std::uint16_t ch = c.u16();
      const std::uint64_t mi = c.u64();
      ASSERT_TRUE(by_offset.count(mi));
      const Rec* idx = by_offset[mi];
      ASSERT_EQ(idx->op, 0x07);
      index_total += 9 + idx->body.size();
      Cursor ic{idx->body.data(), idx->body.size()};
      EXPECT_EQ(ic.u16(), ch);
      const std::uint32_t entries = ic.u32() / 16;
      EXPECT_GT(entries, 0u);
      for (std::uint32_t e = 0; e < entries; ++e) {
        const std::uint64_t t = ic.u64(), moff = ic.u64();
        Cursor mc{records + moff, 1 + 8 + 2 + 4 + 8};
        EXPECT_EQ(mc.u8(), 0x05);
        mc.u64();
        EXPECT_EQ(mc.u16(), ch);
        mc.u32();
        EXPECT_EQ(mc.u64(), t);
        EXPECT_GE(t, start);
        EXPECT_LE(t, end);
      }
    }
    EXPECT_EQ(c.u64(), index_total);  // message_index_length
    EXPECT_EQ(c.str(), "");
    c.u64();
    c.u64();
    EXPECT_TRUE(c.done());
  }
  std::filesystem::remove_all(dir);
}

TEST(McapWriter, ChunksAreFlushedAtTheSizeThreshold) {
  const auto dir = mcap_test::scratch_dir("threshold");
  WriterOptions o;
  o.compression = Compression::kZstd;
  o.chunk_size_bytes = 1000;
  Writer w(dir / "t.mcap", o);
  const auto ch = w.add_channel(0, "/x", "json");
  const auto d = payload(100, 1);  // a Message record is 9 + 22 + 100 = 131 bytes
  for (int i = 0; i < 80; ++i) {
    w.write_message(ch, i, i, d);
    // 8 records reach 1048 >= 1000 bytes: a chunk is written after every 8th message.
    EXPECT_EQ(w.stats().chunk_count, static_cast<std::uint64_t>((i + 1) / 8)) << i;
  }
  const auto st = w.close();
  EXPECT_EQ(st.chunk_count, 10u);
  EXPECT_EQ(st.message_count, 80u);
  std::filesystem::remove_all(dir);
}

TEST(McapWriter, EmptyRecordingIsAValidFile) {
  const auto dir = mcap_test::scratch_dir("empty");
  Writer w(dir / "e.mcap");
  w.add_channel(0, "/x", "json");
  const auto st = w.close();
  EXPECT_EQ(st.message_count, 0u);
  EXPECT_EQ(st.chunk_count, 0u);
  if (mcap_test::have_reader()) {
    const auto j = mcap_test::read_with_mcap_core(dir / "e.mcap");
    EXPECT_EQ(j["statistics"]["messageCount"], 0);
    EXPECT_EQ(j["chunks"], 0);
  }
  std::filesystem::remove_all(dir);
}

TEST(McapWriter, SetupErrorsThrowClearly) {
  try {
    Writer w("/nonexistent-nudge-dir/x.mcap");
    FAIL() << "no error";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-nudge-dir/x.mcap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  // /dev/full: every write fails with ENOSPC, like a full disk.
  try {
    Writer w("/dev/full");
    FAIL() << "no error";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
  }
  const auto dir = mcap_test::scratch_dir("setup");
  WriterOptions bad;
  bad.chunk_size_bytes = 0;
  EXPECT_THROW(Writer(dir / "a.mcap", bad), std::invalid_argument);
  bad = {};
  bad.zstd_level = 99;
  EXPECT_THROW(Writer(dir / "a.mcap", bad), std::invalid_argument);
  Writer w(dir / "b.mcap");
  EXPECT_THROW(w.add_channel(7, "/x", "cdr"), std::invalid_argument);  // unknown schema
  EXPECT_THROW(w.add_channel(0, "", "cdr"), std::invalid_argument);
  EXPECT_THROW(w.add_channel(0, "/x", ""), std::invalid_argument);
  EXPECT_THROW(w.write_message(3, 0, 0, std::string_view("x")), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(McapWriter, AClosedWriterRefusesEverything) {
  const auto dir = mcap_test::scratch_dir("closed");
  Writer w(dir / "c.mcap");
  const auto ch = w.add_channel(0, "/x", "json");
  w.write_message(ch, 1, 1, std::string_view("{}"));
  w.close();
  EXPECT_FALSE(w.is_open());
  EXPECT_THROW(w.write_message(ch, 2, 2, std::string_view("{}")), std::logic_error);
  EXPECT_THROW(w.add_channel(0, "/y", "json"), std::logic_error);
  EXPECT_THROW(w.close(), std::logic_error);
  std::filesystem::remove_all(dir);
}

// The disk fills during the recording (RLIMIT_FSIZE: writes past 64 KiB fail with EFBIG):
// write_message or close throws, later calls throw, and the file is not a valid MCAP file.
TEST(McapWriter, AWriteFailureMidRecordingIsReportedNeverHidden) {
  const auto dir = mcap_test::scratch_dir("full");
  const auto file = dir / "full.mcap";
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit lim = old;
  lim.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  std::string error;
  {
    WriterOptions o;
    o.compression = Compression::kNone;
    o.chunk_size_bytes = 8 * 1024;
    Writer w(file, o);
    const auto ch = w.add_channel(0, "/x", "json");
    const auto d = payload(200, 3);
    try {
      for (int i = 0; i < 2000; ++i) w.write_message(ch, i, i, d);
      w.close();
    } catch (const WriteError& e) {
      error = e.what();
    }
    EXPECT_FALSE(w.is_open());
    EXPECT_THROW(w.write_message(ch, 1, 1, d), WriteError);
    EXPECT_THROW(w.close(), WriteError);
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("File too large"), std::string::npos) << error;
  EXPECT_NE(error.find("incomplete"), std::string::npos) << error;
  if (mcap_test::have_reader()) {
    EXPECT_THROW(mcap_test::read_with_mcap_core(file), std::runtime_error);
  }
  std::filesystem::remove_all(dir);
}

// The independent reader: every compression, CRCs checked, summary and seek.
class McapWriterReadBack : public ::testing::TestWithParam<Compression> {};

TEST_P(McapWriterReadBack, McapCoreReadsWhatWasWritten) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("readback");
  const auto file = dir / "r.mcap";
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size_bytes = 4096;
  {
    Writer w(file, o);
    const auto s = w.add_schema("nudge_test/Tick", "jsonschema", R"({"type":"object"})");
    const auto a = w.add_channel(s, "/a", "json");
    const auto b = w.add_channel(s, "/b", "json");
    for (std::uint64_t i = 0; i < 3000; ++i) {
      const std::string m = "{\"tick\":" + std::to_string(i) + "}";
      w.write_message(a, 1'000'000 * i, 1'000'000 * i, m);
      if (i % 10 == 0) w.write_message(b, 1'000'000 * i, 1'000'000 * i, m);
    }
    w.close();
  }
  const auto j = mcap_test::read_with_mcap_core(file, "1000000000 1999999999");
  EXPECT_EQ(j["header"]["profile"], "ros2");
  EXPECT_EQ(j["topics"]["/a"]["count"], 3000);
  EXPECT_EQ(j["topics"]["/b"]["count"], 300);
  EXPECT_EQ(j["topics"]["/a"]["ticks_consecutive"], true);
  EXPECT_EQ(j["topics"]["/a"]["sequence_ok"], true);
  EXPECT_EQ(j["topics"]["/a"]["max_step_ns"], "1000000");
  EXPECT_EQ(j["topics"]["/a"]["last_ns"], "2999000000");
  EXPECT_EQ(j["statistics"]["messageCount"], 3300);
  EXPECT_EQ(j["indexedCount"], 3300);
  EXPECT_GT(j["chunks"].get<int>(), 10);
  ASSERT_EQ(j["compressions"].size(), 1u);
  EXPECT_EQ(j["compressions"][0], std::string(compression_name(GetParam())));
  // Seek: messages with 1 s <= log time <= 1.999999999 s.
  EXPECT_EQ(j["seek"]["/a"]["count"], 1000);
  EXPECT_EQ(j["seek"]["/a"]["first_ns"], "1000000000");
  EXPECT_EQ(j["seek"]["/a"]["last_ns"], "1999000000");
  EXPECT_EQ(j["seek"]["/b"]["count"], 100);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Compressions, McapWriterReadBack, ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
    [](const ::testing::TestParamInfo<Compression>& p) {
      return std::string(p.param == Compression::kNone ? "none" : p.param == Compression::kZstd ? "zstd" : "lz4");
    });

// A corrupted byte inside a chunk is caught by the independent reader's CRC check (so the
// read-back tests above can fail).
TEST(McapWriterReadBack, ACorruptedChunkFailsTheCrcCheck) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("corrupt");
  const auto file = dir / "c.mcap";
  WriterOptions o;
  o.compression = Compression::kNone;
  {
    Writer w(file, o);
    const auto a = w.add_channel(0, "/a", "json");
    for (int i = 0; i < 100; ++i) w.write_message(a, i, i, std::string_view("{\"v\":12345678}"));
    w.close();
  }
  auto bytes = mcap_test::read_all(file);
  // Flip a digit of one payload (inside the chunk's records).
  const std::string needle = "12345678";
  auto it = std::search(bytes.begin() + 200, bytes.end(), needle.begin(), needle.end());
  ASSERT_NE(it, bytes.end());
  *it = '9';
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  try {
    mcap_test::read_with_mcap_core(file);
    FAIL() << "the corrupted file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Log times out of order within a chunk (a late message): the MessageIndex lists them in
// time order, each entry still pointing at its own Message record.
TEST(McapWriter, MessageIndexIsSortedByLogTime) {
  const auto dir = mcap_test::scratch_dir("order");
  const auto file = dir / "o.mcap";
  WriterOptions o;
  o.compression = Compression::kNone;
  {
    Writer w(file, o);
    const auto ch = w.add_channel(0, "/x", "json");
    for (std::uint64_t t : {50u, 30u, 40u, 30u, 10u}) w.write_message(ch, t, t, std::string_view("{}"));
    w.close();
  }
  const auto bytes = mcap_test::read_all(file);
  const auto recs = split(bytes.data() + 8, bytes.size() - 16, 8);
  std::uint64_t records_at = 0;
  std::vector<std::uint64_t> times;
  for (const Rec& r : recs) {
    if (r.op == 0x06 && records_at == 0) {
      Cursor c{r.body.data(), r.body.size()};
      EXPECT_EQ(c.u64(), 10u);  // message_start_time: the earliest, not the first
      EXPECT_EQ(c.u64(), 50u);
      c.u64();
      c.u32();
      c.str();
      c.u64();
      records_at = r.offset + 9 + c.at;
    }
    if (r.op != 0x07) continue;
    Cursor c{r.body.data(), r.body.size()};
    c.u16();
    const std::uint32_t n = c.u32() / 16;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint64_t t = c.u64(), off = c.u64();
      times.push_back(t);
      Cursor mc{bytes.data() + records_at + off + 9 + 2 + 4, 8};
      EXPECT_EQ(mc.u64(), t);
    }
  }
  EXPECT_EQ(times, (std::vector<std::uint64_t>{10, 30, 30, 40, 50}));
  std::filesystem::remove_all(dir);
}

// Metadata and Attachment records (a study's protocol carried along): read back by the
// independent reader from the stream (the attachment's CRC checked) and again through the
// summary's MetadataIndex and AttachmentIndex, with the Statistics counts.
TEST(McapWriterReadBack, MetadataAndAttachmentsAreIndexed) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("meta");
  const auto file = dir / "m.mcap";
  const std::string protocol = "{\"seed\": 7, \"subjects\": []}\n";
  {
    Writer w(file);
    const auto a = w.add_channel(0, "/a", "json");
    w.write_message(a, 5, 5, std::string_view("{\"v\":1}"));
    w.add_metadata("nudge_trial", {{"stem", "S01_t01_S+PV_r1"}, {"subject", "S01"}});
    w.add_attachment("protocol.json", "application/json", 3, 4, protocol);
    w.write_message(a, 6, 6, std::string_view("{\"v\":2}"));
    w.add_metadata("empty", {});
    w.close();
  }
  const auto j = mcap_test::read_with_mcap_core(file);
  EXPECT_EQ(j["statistics"]["messageCount"], 2);
  EXPECT_EQ(j["statistics"]["metadataCount"], 2);
  EXPECT_EQ(j["statistics"]["attachmentCount"], 1);
  const nlohmann::json trial = {{"stem", "S01_t01_S+PV_r1"}, {"subject", "S01"}};
  EXPECT_EQ(j["metadata"]["nudge_trial"], trial);
  EXPECT_EQ(j["metadata"]["empty"], nlohmann::json::object());
  EXPECT_EQ(j["indexedMetadata"]["nudge_trial"], trial);
  EXPECT_EQ(j["indexedMetadata"]["empty"], nlohmann::json::object());
  EXPECT_EQ(j["attachments"]["protocol.json"]["text"], protocol);
  EXPECT_EQ(j["attachments"]["protocol.json"]["mediaType"], "application/json");
  EXPECT_EQ(j["attachments"]["protocol.json"]["logTime"], "3");
  EXPECT_EQ(j["indexedAttachments"]["protocol.json"]["size"], protocol.size());
  // A flipped byte of the attachment's data fails its CRC.
  auto bytes = mcap_test::read_all(file);
  const std::string needle = "\"seed\": 7";
  auto it = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
  ASSERT_NE(it, bytes.end());
  *(it + 8) = '8';
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  EXPECT_THROW(mcap_test::read_with_mcap_core(file), std::runtime_error);
  std::filesystem::remove_all(dir);
}
