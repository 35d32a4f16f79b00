// Reads one gri-data episode with @mcap/core (indexed reader, zstd chunks) and decodes every
// message with protobufjs from the schema embedded in the file, as Foxglove does.
// Prints a JSON summary: message counts per topic, schemas, metadata names, and decoded fields.
import { McapIndexedReader } from "@mcap/core";
import zstd from "@foxglove/wasm-zstd";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { open } from "node:fs/promises";

const handle = await open(process.argv[2], "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await handle.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};
await zstd.isLoaded;
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (data, size) => zstd.decompress(data, Number(size)) },
});
const decoders = new Map();
for (const schema of reader.schemasById.values()) {
  const set = descriptor.FileDescriptorSet.decode(schema.data);
  const root = protobuf.Root.fromDescriptor(set);
  decoders.set(schema.id, root.lookupType(schema.name));
}
const counts = {};
const steps = [];
const images = [];
for await (const message of reader.readMessages()) {
  const channel = reader.channelsById.get(message.channelId);
  counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
  const type = decoders.get(channel.schemaId);
  const decoded = type.toObject(type.decode(message.data), { defaults: true, longs: Number });
  if (channel.topic === "/step") steps.push({ log_time: Number(message.logTime), ...decoded });
  if (channel.topic.startsWith("/observation/images/")) {
    images.push({ topic: channel.topic, width: decoded.width, height: decoded.height, encoding: decoded.encoding,
                  bytes: decoded.data.length, first: decoded.data[0] });
  }
}
const metadata = [];
for await (const record of reader.readMetadata()) metadata.push({ name: record.name, keys: [...record.metadata.keys()] });
const schemas = [...reader.schemasById.values()].map((s) => ({ name: s.name, encoding: s.encoding }));
console.log(JSON.stringify({ counts, schemas, metadata, steps, images: images.slice(0, 2), library: reader.header.library },
  (_key, value) => (typeof value === "bigint" ? Number(value) : value)));
await handle.close();
