// Opens an MCAP recording made by `pivot record` with @mcap/core (indexed reader: summary,
// chunk indexes and CRCs) and decodes the first message of every channel with the channel's
// own omgidl schema through @foxglove/omgidl-parser + omgidl-serialization. Prints one JSON
// line per channel: {topic, schema, messages, first}.
import { McapIndexedReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { open } from "node:fs/promises";

const file = await open(process.argv[2]);
const size = BigInt((await file.stat()).size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const buffer = Buffer.alloc(Number(length));
    await file.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
const firstByChannel = new Map();
const counts = new Map();
for await (const message of reader.readMessages()) {
  counts.set(message.channelId, (counts.get(message.channelId) ?? 0) + 1);
  if (!firstByChannel.has(message.channelId)) firstByChannel.set(message.channelId, message);
}
const bigints = (key, value) => (typeof value === "bigint" ? Number(value) : value);
for (const [id, message] of firstByChannel) {
  const channel = reader.channelsById.get(id);
  const schema = reader.schemasById.get(channel.schemaId);
  if (schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr") {
    throw new Error(`${channel.topic}: expected omgidl/cdr, got ${schema.encoding}/${channel.messageEncoding}`);
  }
  const decoder = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
  const first = decoder.readMessage(message.data);
  console.log(JSON.stringify({ topic: channel.topic, schema: schema.name, messages: counts.get(id), first }, bigints));
}
await file.close();
