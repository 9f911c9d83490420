// Opens an MCAP file written by pivot_mcap with readers this project did not write
// (@mcap/core McapIndexedReader and McapStreamReader, CRCs validated), decodes every CDR message
// with its omgidl schema (@foxglove/omgidl-parser + @foxglove/omgidl-serialization), prints
// the first message of each topic as JSON and compares all of them with EXPECTED.json.
//
// Usage: node decode.mjs FILE.mcap [EXPECTED.json [prefix]]     exit 0 = all checks passed
// With "prefix" the file may hold fewer messages per topic than EXPECTED (a recovered file),
// but at least one, and those it holds must match the first expected ones.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import fs from "node:fs";

const [file, expectedFile, mode] = process.argv.slice(2);
const prefix = mode === "prefix";
if (!file) {
  console.error("usage: node decode.mjs FILE.mcap [EXPECTED.json]");
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
let failures = 0;
function check(cond, what) {
  if (!cond) {
    failures++;
    console.error(`FAIL: ${what}`);
  }
}
// Plain JSON: bigint (uint64) as number, typed arrays (fixed-size IDL arrays) as arrays.
const jsonable = (v) =>
  JSON.parse(
    JSON.stringify(v, (_k, x) =>
      typeof x === "bigint" ? Number(x) : ArrayBuffer.isView(x) ? Array.from(x, (e) => (typeof e === "bigint" ? Number(e) : e)) : x,
    ),
  );

// 1. Indexed reader: footer, summary (its CRC), chunk indexes, chunk CRCs.
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
};
const indexed = await McapIndexedReader.Initialize({ readable });
const readers = new Map();
for (const [id, channel] of indexed.channelsById) {
  const schema = indexed.schemasById.get(channel.schemaId);
  check(channel.messageEncoding === "cdr", `channel ${channel.topic} encoding ${channel.messageEncoding}`);
  check(schema?.encoding === "omgidl", `schema of ${channel.topic} encoding ${schema?.encoding}`);
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  readers.set(id, { topic: channel.topic, type: schema.name, reader: new MessageReader(schema.name, definitions) });
}
const decoded = new Map();
let lastLogTime = -1n;
for await (const message of indexed.readMessages()) {
  check(message.logTime >= lastLogTime, "messages in log-time order");
  lastLogTime = message.logTime;
  const r = readers.get(message.channelId);
  const value = r.reader.readMessage(message.data);
  if (!decoded.has(r.topic)) decoded.set(r.topic, []);
  decoded.get(r.topic).push(value);
}
const stats = indexed.statistics;
const metadata = [];
for await (const m of indexed.readMetadata()) metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });

// 2. Streaming reader over the whole file: every record, chunk CRCs validated; recompute the
// data-section CRC (bytes before DataEnd) and compare with the DataEnd record.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
let streamMessages = 0;
let dataEnd;
let offset = 0;
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Message") streamMessages++;
  if (record.type === "DataEnd") dataEnd = record;
}
check(stream.done(), "stream reader reached the end magic");
check(dataEnd !== undefined, "DataEnd record present");
const footerStart = bytes.length - 8 - 29;
const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
const summaryStart = Number(view.getBigUint64(footerStart + 9, true));
offset = summaryStart - 13;
check(bytes[offset] === 0x0f, "DataEnd right before the summary");
check(crc32(bytes.subarray(0, offset)) === dataEnd?.dataSectionCrc, "data section CRC matches DataEnd");

const summary = {
  profile: indexed.header.profile,
  library: indexed.header.library,
  message_count: Number(stats?.messageCount ?? -1),
  chunk_count: stats?.chunkCount,
  stream_reader_messages: streamMessages,
  metadata,
  channels: [...readers.values()].map(({ topic, type }) => ({ topic, type })),
  first_message: Object.fromEntries([...decoded].map(([t, v]) => [t, jsonable(v[0])])),

};
console.log(JSON.stringify(summary));
check(streamMessages === summary.message_count, "stream and indexed readers count the same messages");

// 3. Compare decoded values with what the C++ side serialized.
function near(a, b, path) {
  if (typeof b === "number") {
    check(typeof a === "number" && Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(b)), `${path}: ${a} != ${b}`);
  } else if (typeof b === "boolean" || typeof b === "string") {
    check(a === b, `${path}: ${a} != ${b}`);
  } else if (Array.isArray(b)) {
    check(Array.isArray(a) && a.length === b.length, `${path}: length ${a?.length} != ${b.length}`);
    b.forEach((x, i) => near(a?.[i], x, `${path}[${i}]`));
  }
}
if (expectedFile) {
  const expected = JSON.parse(fs.readFileSync(expectedFile, "utf8"));
  for (const [topic, list] of Object.entries(expected)) {
    const got = (decoded.get(topic) ?? []).map(jsonable);
    if (prefix) {
      check(got.length >= 1 && got.length <= list.length, `${topic}: ${got.length} messages, expected 1..${list.length}`);
    } else {
      check(got.length === list.length, `${topic}: ${got.length} messages, expected ${list.length}`);
    }
    list.slice(0, prefix ? got.length : list.length).forEach((want, k) => {
      const g = got[k] ?? {};
      for (const [field, value] of Object.entries(want)) {
        if (field === "ft") {
          value.forEach((w, j) => {
            const f = g.ft?.[j];
            near([f?.force?.x, f?.force?.y, f?.force?.z], w.force, `${topic}[${k}].ft[${j}].force`);
            near([f?.torque?.x, f?.torque?.y, f?.torque?.z], w.torque, `${topic}[${k}].ft[${j}].torque`);
          });
        } else if (field === "imu_acc_z") {
          near(g.imu?.linear_acceleration?.z, value, `${topic}[${k}].imu.linear_acceleration.z`);
        } else {
          near(g[field], value, `${topic}[${k}].${field}`);
        }
      }
    });
  }
  check(metadata.length === 1 && metadata[0].metadata.version !== undefined, "metadata record readable");
}
if (failures > 0) {
  console.error(`${failures} check(s) failed`);
  process.exit(1);
}
console.error("interop OK: @mcap/core read the file and @foxglove/omgidl-serialization decoded every message");
