// An independent reader of the framework's MCAP files: Foxglove's @mcap/core reads FILE twice,
// with the indexed reader (footer, summary, chunk and message indexes: what a viewer seeks with)
// and with the stream reader (every record in order, every CRC checked); each ros2msg schema is
// parsed with @foxglove/rosmsg and each ros2idl schema with @foxglove/ros2idl-parser, and every
// message of a ros2msg channel is decoded with @foxglove/rosmsg2-serialization.
// Prints one JSON object: {profile, library, channels: [{id, topic, schema, encoding,
// schema_encoding, metadata, count, decoded: [first N messages, or all with --all]}], stats,
// chunk_compressions, attachments, metadata, indexed_count}. Exit 1 with the error otherwise.
//
//   node read.mjs FILE [--all] [--limit N]
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse as parseRosmsg } from "@foxglove/rosmsg";
import { parseRos2idl } from "@foxglove/ros2idl-parser";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

import { pathToFileURL } from "node:url";

// JSON with bigints as strings and typed arrays as arrays.
export const plain = (v) =>
  JSON.parse(
    JSON.stringify(v, (_k, x) =>
      typeof x === "bigint" ? x.toString() : ArrayBuffer.isView(x) ? Array.from(x) : x,
    ),
  );

export async function readMcap(file, { all = false, limit = 5 } = {}) {
const bytes = new Uint8Array(await readFile(file));
const decompressHandlers = await loadDecompressHandlers();

// 1. The stream reader: every record, CRCs validated.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, noMagicPrefix: false });
stream.append(bytes);
const schemas = new Map();
const channels = new Map();
const counts = new Map();
const decoded = new Map();
const readers = new Map();
let header;
const attachments = [];
const metadata = [];
let footer = false;
for (let rec; (rec = stream.nextRecord()); ) {
  switch (rec.type) {
    case "Header":
      header = rec;
      break;
    case "Schema":
      schemas.set(rec.id, rec);
      break;
    case "Channel": {
      channels.set(rec.id, rec);
      const s = schemas.get(rec.schemaId);
      if (s && !readers.has(rec.id)) {
        const text = new TextDecoder().decode(s.data);
        if (s.encoding === "ros2msg") {
          const defs = parseRosmsg(text, { ros2: true });
          readers.set(rec.id, new MessageReader(defs));
        } else if (s.encoding === "ros2idl") {
          const defs = parseRos2idl(text);
          if (!defs.some((d) => d.name === s.name))
            throw new Error(`ros2idl schema ${s.name}: no definition of that name parsed`);
          readers.set(rec.id, null);  // parsed; decoding is checked for the ros2msg channels
        } else {
          throw new Error(`channel ${rec.topic}: schema encoding ${s.encoding} is not a ROS 2 one`);
        }
      }
      break;
    }
    case "Message": {
      counts.set(rec.channelId, (counts.get(rec.channelId) ?? 0) + 1);
      const r = readers.get(rec.channelId);
      if (r) {
        const list = decoded.get(rec.channelId) ?? [];
        if (all || list.length < limit)
          list.push({ log_time: rec.logTime, publish_time: rec.publishTime, sequence: rec.sequence,
                      message: r.readMessage(rec.data) });
        decoded.set(rec.channelId, list);
      }
      break;
    }
    case "Attachment":
      attachments.push({ name: rec.name, media_type: rec.mediaType, size: rec.data.length });
      break;
    case "Metadata":
      metadata.push({ name: rec.name, metadata: Object.fromEntries(rec.metadata) });
      break;
    case "Footer":
      footer = true;
      break;
  }
}
if (!stream.done()) throw new Error("the stream reader did not reach the end of the file");
if (!footer) throw new Error("no footer");

// 2. The indexed reader: the summary, then every message through the chunk indexes.
const indexed = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
  decompressHandlers,
});
let indexedCount = 0;
for await (const _m of indexed.readMessages()) indexedCount++;
const stats = indexed.statistics;
const chunkCompressions = {};

for (const ci of indexed.chunkIndexes)
  chunkCompressions[ci.compression] = (chunkCompressions[ci.compression] ?? 0) + 1;
return {
      profile: header.profile,
      library: header.library,
      channels: [...channels.values()].map((c) => ({
        id: c.id,
        topic: c.topic,
        message_encoding: c.messageEncoding,
        schema: schemas.get(c.schemaId)?.name,
        schema_encoding: schemas.get(c.schemaId)?.encoding,
        metadata: Object.fromEntries(c.metadata),
        count: counts.get(c.id) ?? 0,
        decoded: decoded.get(c.id) ?? [],
      })),
      stats: stats && {
        message_count: stats.messageCount,
        channel_count: stats.channelCount,
        chunk_count: stats.chunkCount,
        message_start_time: stats.messageStartTime,
        message_end_time: stats.messageEndTime,
      },
      chunk_indexes: indexed.chunkIndexes.length,
      chunk_compressions: chunkCompressions,
      attachments,
      metadata,
      indexed_count: indexedCount,
    };
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const args = process.argv.slice(2);
  const li = args.indexOf("--limit");
  const out = await readMcap(args[0], {
    all: args.includes("--all"),
    limit: li >= 0 ? Number(args[li + 1]) : 5,
  });
  console.log(JSON.stringify(plain(out)));
}
