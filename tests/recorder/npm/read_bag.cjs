// Reads an iahrl bag with readers no one here wrote (@mcap/core, @foxglove/rosmsg,
// @foxglove/rosmsg2-serialization), decodes every message from the schemas in the file, and
// checks what the recording of the demo graph must hold.
//
// usage: node read_bag.cjs FILE.mcap indexed|stream MIN_PER_TOPIC
//   indexed: the summary, chunk indexes and statistics must be intact;
//   stream:  read records in order, as for a recording cut short.
// Prints one line per check and "N passed, M failed"; exits 1 on any failure.
"use strict";
const fs = require("node:fs/promises");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { loadDecompressHandlers } = require("@mcap/support");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

let passed = 0;
let failed = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  ok ? passed++ : failed++;
}

async function readIndexed(file, decompressHandlers) {
  const handle = await fs.open(file, "r");
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers,
  });
  const out = { profile: reader.header.profile, schemas: reader.schemasById,
                channels: reader.channelsById, messages: [],
                statistics: reader.statistics, chunks: reader.chunkIndexes.length };
  for await (const m of reader.readMessages()) out.messages.push(m);
  await handle.close();
  return out;
}

async function readStream(file, decompressHandlers) {
  const data = await fs.readFile(file);
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  const out = { profile: "", schemas: new Map(), channels: new Map(), messages: [] };
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === "Header") out.profile = r.profile;
    if (r.type === "Schema") out.schemas.set(r.id, r);
    if (r.type === "Channel") out.channels.set(r.id, r);
    if (r.type === "Message") out.messages.push(r);
  }
  return out;
}

async function main() {
  const [file, mode, minText] = process.argv.slice(2);
  const min = Number(minText ?? "1");
  const decompressHandlers = await loadDecompressHandlers();
  const bag = mode === "stream" ? await readStream(file, decompressHandlers)
                                : await readIndexed(file, decompressHandlers);
  check(bag.profile === "ros2", `profile is ros2 (${bag.profile})`);

  const decoders = new Map();
  for (const [id, s] of bag.schemas) {
    check(s.encoding === "ros2msg", `schema ${s.name} is ros2msg`);
    const text = new TextDecoder().decode(s.data);
    decoders.set(id, new MessageReader(parse(text, { ros2: true })));
  }
  for (const [, c] of bag.channels) {
    check(c.messageEncoding === "cdr", `channel ${c.topic} is cdr`);
    check(typeof c.metadata.get("offered_qos_profiles") === "string",
          `channel ${c.topic} has offered_qos_profiles`);
  }

  const byTopic = new Map();
  let undecodable = 0;
  for (const m of bag.messages) {
    const ch = bag.channels.get(m.channelId);
    try {
      const value = decoders.get(ch.schemaId).readMessage(m.data);
      if (!byTopic.has(ch.topic)) byTopic.set(ch.topic, []);
      byTopic.get(ch.topic).push(value);
    } catch (e) {
      undecodable++;
    }
  }
  check(undecodable === 0, `every one of ${bag.messages.length} messages decodes (${undecodable} did not)`);

  const chatter = byTopic.get("/chatter") ?? [];
  const ping = byTopic.get("/ping") ?? [];
  check(chatter.length >= min, `/chatter holds ${chatter.length} messages (>= ${min})`);
  check(ping.length >= min, `/ping holds ${ping.length} messages (>= ${min})`);
  const nums = chatter.map((m) => Number(/^hello world: (\d+)$/.exec(m.data)?.[1] ?? NaN));
  check(nums.every((n, i) => i === 0 || n === nums[i - 1] + 1),
        `/chatter data counts up without a gap (${nums[0]}..${nums[nums.length - 1]})`);
  const seqs = ping.map((m) => Number(m.seq));
  check(seqs.every((n, i) => i === 0 || n === seqs[i - 1] + 1),
        `/ping seq counts up without a gap (${seqs[0]}..${seqs[seqs.length - 1]})`);
  check(ping.every((m) => Number(m.stamp.step) === Number(m.seq) && Number(m.sent_steady_ns) > 0),
        "/ping fields decode to the values published (stamp.step == seq, sent_steady_ns > 0)");
  if (mode !== "stream") {
    check(Number(bag.statistics.messageCount) === bag.messages.length,
          `statistics count ${bag.statistics.messageCount} equals the messages read`);
    check(bag.chunks > 0, `${bag.chunks} chunks indexed`);
  }
  console.log(`${passed} passed, ${failed} failed`);
  console.log(`messages: ${bag.messages.length}`);
  process.exit(failed === 0 ? 0 : 1);
}

main().catch((e) => {
  console.log(`FAIL ${e.stack ?? e}`);
  console.log(`${passed} passed, ${failed + 1} failed`);
  process.exit(1);
});
