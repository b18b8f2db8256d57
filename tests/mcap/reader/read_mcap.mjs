// Independent MCAP reader for nudge's tests: @mcap/core (Foxglove's TypeScript reader, which
// nudge did not write) opens the file written by nudge's C++ writer, with every CRC checked:
//   - the stream reader parses every record from the first to the last magic byte and checks
//     each chunk's uncompressed CRC;
//   - the data section CRC (DataEnd) is recomputed over the file's bytes;
//   - the indexed reader checks the summary CRC (Footer), reads the summary (Statistics,
//     ChunkIndex, MessageIndex) and seeks by time.
// ROS 2 channels (schema encoding ros2msg, message encoding cdr) are decoded with Foxglove's
// own ROS 2 stack: @foxglove/rosmsg parses the schema text (with its "MSG:" dependencies) and
// @foxglove/rosmsg2-serialization's MessageReader decodes every message; its MessageWriter
// re-encodes the decoded message, and the bytes must equal the recorded ones (no stray
// padding or trailing bytes).
// Metadata and Attachment records are listed from the stream (metadata[name],
// attachments[name] with their text) and again through the summary's MetadataIndex and
// AttachmentIndex (indexedMetadata, indexedAttachments).
// Usage: node read_mcap.mjs FILE.mcap [--decode K [--pick I,J,..]] [SEEK_START_NS SEEK_END_NS]
// (--pick: keep the decoded messages at these per-topic indices instead of the first K.)
// Prints one JSON object: per topic the message count, first/last log time, the largest log
// time step and whether JSON payloads' "tick" fields are consecutive; the seek window's
// per-topic counts; the header, statistics and chunk compressions; with --decode, per cdr
// topic the first K decoded messages (decoded[topic]; int64 as strings, arrays as arrays)
// and the count of decoded messages and of those whose re-encoding differs (cdr[topic]).
import { open, readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { crc32 } from "@foxglove/crc";
import { parse as parseRosmsg } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

const args = process.argv.slice(2);
let decodeKeep = -1;  // -1: do not decode cdr messages
const decodeAt = args.indexOf("--decode");
if (decodeAt >= 0) {
  decodeKeep = Number(args[decodeAt + 1]);
  args.splice(decodeAt, 2);
}
let pick = null;  // --pick i,j,k: keep the messages at these per-topic indices instead of the first K
const pickAt = args.indexOf("--pick");
if (pickAt >= 0) {
  pick = new Set(args[pickAt + 1].split(",").map(Number));
  args.splice(pickAt, 2);
}
const [file, seekStart, seekEnd] = args;
if (!file || !(decodeAt < 0 || decodeKeep >= 0)) {
  console.error("usage: node read_mcap.mjs FILE.mcap [--decode K] [SEEK_START_NS SEEK_END_NS]");
  process.exit(2);
}

// JSON-friendly copy of a decoded ROS 2 message.
const plain = (v) => {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
};
const ros2Codecs = new Map();  // schema id -> { reader, writer }
const decompressHandlers = await loadDecompressHandlers();
const bytes = new Uint8Array(await readFile(file));
const out = { header: null, topics: {}, schemas: {}, chunks: 0, compressions: [], dataEnd: false, decoded: {}, cdr: {}, channels: {},
  metadata: {}, attachments: {} };

// 1. Every record, in file order, CRCs on.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const channels = new Map();
const decoder = new TextDecoder();
let record;
let sawFooter = false;
let dataEndOffset = -1;
let offset = 0;
while ((record = stream.nextRecord())) {
  switch (record.type) {
    case "Header":
      out.header = { profile: record.profile, library: record.library };
      break;
    case "Schema":
      out.schemas[record.id] = { name: record.name, encoding: record.encoding };
      if (decodeKeep >= 0 && record.encoding === "ros2msg") {
        const defs = parseRosmsg(decoder.decode(record.data), { ros2: true });
        ros2Codecs.set(record.id, { reader: new MessageReader(defs), writer: new MessageWriter(defs) });
      }
      break;
    case "Channel":
      channels.set(record.id, record);
      out.channels[record.topic] = {
        schema: out.schemas[record.schemaId]?.name ?? null, encoding: record.messageEncoding,
        metadata: Object.fromEntries(record.metadata),
      };
      break;
    case "Message": {
      const ch = channels.get(record.channelId);
      const t = out.topics[ch.topic] ?? (out.topics[ch.topic] = {
        encoding: ch.messageEncoding, count: 0, first_ns: null, last_ns: null, max_step_ns: 0,
        sequence_ok: true, ticks_consecutive: null, first_tick: null, last_tick: null,
      });
      if (t.last_ns !== null) {
        const step = record.logTime - BigInt(t.last_ns);
        if (step < 0n) t.monotonic = false;
        if (step > BigInt(t.max_step_ns)) t.max_step_ns = step.toString();
      } else {
        t.first_ns = record.logTime.toString();
      }
      if (record.sequence !== t.count) t.sequence_ok = false;
      t.last_ns = record.logTime.toString();
      t.count += 1;
      if (ch.messageEncoding === "cdr" && decodeKeep >= 0) {
        const codec = ros2Codecs.get(ch.schemaId);
        if (!codec) throw new Error(`${ch.topic}: cdr channel without a ros2msg schema`);
        const msg = codec.reader.readMessage(record.data);
        const again = codec.writer.writeMessage(msg);
        const c = out.cdr[ch.topic] ?? (out.cdr[ch.topic] = { decoded: 0, reencoded_differs: 0, first_bytes: null });
        c.decoded += 1;
        if (again.length !== record.data.length || again.some((b, i) => b !== record.data[i])) c.reencoded_differs += 1;
        if (c.first_bytes === null) c.first_bytes = Buffer.from(record.data.subarray(0, 8)).toString("hex");
        const d = out.decoded[ch.topic] ?? (out.decoded[ch.topic] = []);
        if (pick ? pick.has(c.decoded - 1) : d.length < decodeKeep)
          d.push({ index: c.decoded - 1, log_ns: record.logTime.toString(), msg: plain(msg) });
      }
      if (ch.messageEncoding === "json") {
        const msg = JSON.parse(decoder.decode(record.data));
        if (typeof msg.tick === "number") {
          if (t.last_tick === null) { t.first_tick = msg.tick; t.ticks_consecutive = true; }
          else if (msg.tick !== t.last_tick + 1) t.ticks_consecutive = false;
          t.last_tick = msg.tick;
        }
      }
      break;
    }
    case "Metadata":  // name -> key/value pairs
      out.metadata[record.name] = Object.fromEntries(record.metadata);
      break;
    case "Attachment":  // CRC checked by the stream reader (validateCrcs)
      out.attachments[record.name] = { mediaType: record.mediaType, logTime: record.logTime.toString(),
        size: record.data.length, text: decoder.decode(record.data) };
      break;
    case "DataEnd":
      out.dataEnd = true;
      out.dataSectionCrc = record.dataSectionCrc;
      break;
    case "Footer":
      sawFooter = true;
      break;
    default:
      break;
  }
}
if (!stream.done() || !sawFooter) throw new Error("file ends before its footer (incomplete MCAP file)");
for (const t of Object.values(out.topics)) t.max_step_ns = t.max_step_ns.toString();

// 2. The indexed reader: summary CRC, statistics, chunk indexes, seek by time.
const handle = await open(file, "r");
try {
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
  // Data section CRC: bytes from the start of the file to the DataEnd record (13 bytes
  // before the summary, which starts at footer.summaryStart).
  dataEndOffset = Number(reader.footer.summaryStart) - 13;
  const computed = crc32(bytes.subarray(0, dataEndOffset));
  if (reader.dataSectionCrc === undefined || computed !== reader.dataSectionCrc)
    throw new Error(`data section CRC ${computed} != DataEnd ${reader.dataSectionCrc}`);
  const s = reader.statistics;
  out.statistics = {
    messageCount: Number(s.messageCount), chunkCount: s.chunkCount, channelCount: s.channelCount,
    schemaCount: s.schemaCount, start_ns: s.messageStartTime.toString(), end_ns: s.messageEndTime.toString(),
  };
  out.chunks = reader.chunkIndexes.length;
  out.statistics.attachmentCount = s.attachmentCount;
  out.statistics.metadataCount = s.metadataCount;
  // Through the summary's indexes, as a player finds them (offsets checked by reading).
  out.indexedMetadata = {};
  for (const m of reader.metadataIndexes) {
    for await (const rec of reader.readMetadata({ name: m.name }))
      out.indexedMetadata[m.name] = Object.fromEntries(rec.metadata);
  }
  out.indexedAttachments = {};
  for (const a of reader.attachmentIndexes) {
    for await (const rec of reader.readAttachments({ name: a.name, validateCrcs: true }))
      out.indexedAttachments[a.name] = { mediaType: rec.mediaType, size: rec.data.length };
  }
  out.compressions = [...new Set(reader.chunkIndexes.map((c) => c.compression))];
  let indexed = 0;
  for await (const _ of reader.readMessages({ validateCrcs: true })) indexed += 1;
  out.indexedCount = indexed;
  if (seekStart !== undefined) {
    const window = {};
    for await (const m of reader.readMessages({ startTime: BigInt(seekStart), endTime: BigInt(seekEnd), validateCrcs: true })) {
      const topic = reader.channelsById.get(m.channelId).topic;
      const w = window[topic] ?? (window[topic] = { count: 0, first_ns: m.logTime.toString(), last_ns: null });
      w.count += 1;
      w.last_ns = m.logTime.toString();
    }
    out.seek = window;
  }
} finally {
  await handle.close();
}
console.log(JSON.stringify(out));
