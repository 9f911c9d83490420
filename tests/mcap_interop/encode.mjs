// The other direction: writes an MCAP file with @mcap/core's McapWriter (chunked, indexed) and
// CDR payloads from @foxglove/omgidl-serialization's MessageWriter, for mcap_interop_read (C++)
// to read with pivot::mcap::Reader and deserialize with the Fast DDS generated type.
//
// Usage: node encode.mjs ROBOT_IDL OUT.mcap
import { McapWriter } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageWriter } from "@foxglove/omgidl-serialization";
import fs from "node:fs";

const [idlFile, out] = process.argv.slice(2);
if (!out) {
  console.error("usage: node encode.mjs ROBOT_IDL OUT.mcap");
  process.exit(2);
}
const idl = fs.readFileSync(idlFile, "utf8");
const writerCdr = new MessageWriter("pivot::robot::JointCommand", parseIDL(idl));
const fd = fs.openSync(out, "w");
let position = 0n;
const writable = {
  write: async (buffer) => {
    fs.writeSync(fd, buffer);
    position += BigInt(buffer.byteLength);
  },
  position: () => position,
};
const writer = new McapWriter({ writable, useChunks: true, chunkSize: 2048 });
await writer.start({ profile: "", library: "@mcap/core (interop test)" });
const schemaId = await writer.registerSchema({
  name: "pivot::robot::JointCommand",
  encoding: "omgidl",
  data: new TextEncoder().encode(idl),
});
const channelId = await writer.registerChannel({
  topic: "pivot/robot/command",
  schemaId,
  messageEncoding: "cdr",
  metadata: new Map([["origin", "node"]]),
});
await writer.addMetadata({ name: "ts", metadata: new Map([["writer", "@mcap/core"]]) });
for (let k = 0; k < 50; k++) {
  const q = Array.from({ length: 30 }, (_, i) => i * 0.5 + k);
  const data = writerCdr.writeMessage({ step: BigInt(2000 + k), stamp: k * 0.01, q });
  const t = 1_000_000_000n + BigInt(k) * 1_000_000n;
  await writer.addMessage({ channelId, sequence: k, logTime: t, publishTime: t - 7n, data });
}
await writer.end();
fs.closeSync(fd);
console.error(`encode.mjs: wrote ${out} (${position} bytes, 50 JointCommand messages)`);
