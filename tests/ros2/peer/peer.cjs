// An independent ROS 2 client for the tests (tests/ros2/peer_netns.sh): @foxglove/ros2 over
// @foxglove/rtps, pure TypeScript, no code of nudge's. It subscribes to ROS 2 topics, decodes
// the samples with the message definitions of ROS 2's own .msg files and writes what it got
// as JSON.
//
//   node peer.cjs --domain N --msg-dir DIR[:DIR...] --out FILE --timeout-s S --min-count K
//                 --topic /joint_states=sensor_msgs/msg/JointState [--topic ...]
//                 [--quiet-topic TOPIC --quiet-s Q]
//
// A topic given as /topic=pkg/msg/Type@transient_local:N gets a TRANSIENT_LOCAL reader (for
// /robot_description, /tf_static: a late-joining reader must still get their last sample)
// and is done with N samples instead of K (both suffixes optional); @best_effort instead
// gets a BEST_EFFORT reader (for best-effort writers, which a reliable reader never matches:
// nudge's link streams). Each pkg/msg/Name.msg is taken from the first DIR that has it.
// 64-bit integers beyond 2^53 are written as decimal strings (JSON numbers would round them).
//
// Readers are VOLATILE + RELIABLE, keep last 1, made through the participant's subscribe()
// options: RosNode.subscribe hard-codes TRANSIENT_LOCAL, which by the DDS QoS rules never
// matches the VOLATILE writers of /joint_states and of the controller commands (ROS 2's own
// publishers of those topics are volatile too). Exits when every topic has K samples or after
// S seconds (exit status 0 either way; the caller checks the counts).
"use strict";
const fs = require("fs");
const path = require("path");
const os = require("os");
const { RosNode, Subscription, rosTopicToDds, rosTypeToDds } = require("@foxglove/ros2");
const { UdpSocketNode } = require("@foxglove/ros2/nodejs");
const rtps = require("@foxglove/rtps");
const { parse } = require("@foxglove/rosmsg");

const args = { topic: [] };
for (let i = 2; i + 1 < process.argv.length; i += 2) {
  const k = process.argv[i].replace(/^--/, "");
  const v = process.argv[i + 1];
  if (k === "topic") args.topic.push(v);
  else args[k] = v;
}
const domainId = Number(args.domain ?? 0);
const timeoutS = Number(args["timeout-s"] ?? 10);
const minCount = Number(args["min-count"] ?? 10);
// With --quiet-topic T --quiet-s Q: done only once T has had no sample for Q s (its writer
// stopped), so the last samples kept are the writer's last ones.
const quietTopic = args["quiet-topic"];
const quietS = Number(args["quiet-s"] ?? 0.5);

// The full definition of a type, as ROS 2 tools concatenate it: the type's .msg, then each
// type it uses ("MSG: pkg/Name" sections).
function definition(type) {
  const seen = new Set();
  const parts = [];
  const visit = (t, first) => {
    const [pkg, , name] = t.split("/");
    const key = `${pkg}/${name}`;
    if (seen.has(key)) return;
    seen.add(key);
    const file = args["msg-dir"].split(":").map((d) => path.join(d, pkg, "msg", `${name}.msg`)).find((f) => fs.existsSync(f));
    if (!file) throw new Error(`no ${pkg}/msg/${name}.msg in ${args["msg-dir"]}`);
    const text = fs.readFileSync(file, "utf8");
    parts.push(first ? text : `================================================================================\nMSG: ${pkg}/${name}\n${text}`);
    for (const line of text.split("\n")) {
      const m = line.replace(/#.*/, "").trim().match(/^([A-Za-z_][\w/]*)(\[[^\]]*\])?\s+\w+/);
      if (!m) continue;
      const ft = m[1];
      if (/^(bool|byte|char|u?int(8|16|32|64)|float(32|64)|string|wstring)$/.test(ft)) continue;
      if (ft === "Header") visit("std_msgs/msg/Header", false);
      else if (ft.includes("/")) {
        const [p, n] = ft.split("/");
        visit(`${p}/msg/${n}`, false);
      } else visit(`${pkg}/msg/${ft}`, false);
    }
  };
  visit(type, true);
  return parse(parts.join("\n"), { ros2: true });
}

function ipv4Loopback() {
  for (const list of Object.values(os.networkInterfaces()))
    for (const a of list ?? []) if (a.family === "IPv4" && a.internal) return a.address;
  return "127.0.0.1";
}

async function main() {
  const node = new RosNode({
    name: "nudge_test_peer",
    domainId,
    addresses: [ipv4Loopback()],
    udpSocketCreate: UdpSocketNode.Create,
    log: process.env.NUDGE_PEER_DEBUG ? { debug: (...a) => console.error("debug", ...a), info: (...a) => console.error("info", ...a), warn: (...a) => console.error("warn", ...a), error: (...a) => console.error("error", ...a) } : undefined,
  });
  if (process.env.NUDGE_PEER_DEBUG) {
    node.on("discoveredParticipant", (p) => console.error("participant", p.guidPrefix));
    node.on("discoveredPublication", (e) => console.error("publication", e.topicName, e.typeName, e.durability, e.reliability));
  }
  await node.start();
  const participant = node._participant;  // the rtps Participant (see the header)
  const got = {};
  const subs = [];
  for (const spec of args.topic) {
    const [topic, rest] = spec.split("=");
    const m = rest.match(/^([^@:]+)(@transient_local|@best_effort)?(?::(\d+))?$/);
    const transientLocal = m[2] === "@transient_local", bestEffort = m[2] === "@best_effort";
    const type = m[1];
    const rtpsOpts = {
      topicName: rosTopicToDds(topic),
      typeName: rosTypeToDds(type),
      durability: transientLocal ? rtps.Durability.TransientLocal : rtps.Durability.Volatile,
      reliability: { kind: bestEffort ? rtps.Reliability.BestEffort : rtps.Reliability.Reliable,
                     maxBlockingTime: { sec: 0x7fffffff, nsec: 0xffffffff } },
      history: { kind: rtps.HistoryKind.KeepLast, depth: 1 },
    };
    got[topic] = { type, dds_type: rtpsOpts.typeName, count: 0, first: [], last: [], writer_types: [],
                   durability: transientLocal ? "transient_local" : "volatile", reliability: bestEffort ? "best_effort" : "reliable", min: m[3] !== undefined ? Number(m[3]) : minCount };
    const readerEntityId = participant.subscribe(rtpsOpts);
    const sub = new Subscription({ subscribeOpts: rtpsOpts, readerEntityId, participant, msgDefinition: definition(type) });
    sub.on("publisherConnected", (pub) => got[topic].writer_types.push(pub.typeName));
    sub.on("message", (_t, msg) => {
      const g = got[topic];
      g.count++;
      g.last_at = Date.now();
      const plain = JSON.parse(JSON.stringify(msg, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : typeof v === "bigint" ? (Number.isSafeInteger(Number(v)) ? Number(v) : v.toString()) : v)));
      if (g.first.length < 3) g.first.push(plain);
      g.last.push(plain);
      if (g.last.length > 50) g.last.shift();
    });
    subs.push(sub);
  }
  const t0 = Date.now();
  await new Promise((resolve) => {
    const poll = setInterval(() => {
      const quiet = !quietTopic || (got[quietTopic].count > 0 && Date.now() - got[quietTopic].last_at > quietS * 1000);
      const done = quiet && Object.values(got).every((g) => g.count >= g.min);
      if (done || Date.now() - t0 > timeoutS * 1000) {
        clearInterval(poll);
        resolve();
      }
    }, 20);
  });
  fs.writeFileSync(args.out, JSON.stringify(got, null, 1));
  await node.shutdown();
  process.exit(0);
}

main().catch((e) => {
  console.error("peer:", e);
  process.exit(2);
});
