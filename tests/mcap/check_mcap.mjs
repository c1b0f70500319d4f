// The independent reader of ffrig-export --mcap's files: Foxglove's own @mcap/core (the reader
// Foxglove Studio uses), zstd by fzstd, JSON Schema by ajv, all pinned by package-lock.json.
//   node check_mcap.mjs FILE.mcap   prints one JSON object (see `report` below); exit 0 if the
//                                   file was read whole, 1 with the reader's error otherwise
// It reads the file twice: indexed (footer, summary, chunk and message indexes: how Foxglove
// seeks) and streamed from the start with every CRC checked (how PlotJuggler and `mcap cat` read),
// and checks the data section's CRC (the streaming reader does not) with Node's zlib.
import { readFileSync } from "node:fs";
import { crc32 } from "node:zlib";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import Ajv from "ajv";
import { decompress } from "fzstd";

const path = process.argv[2];
const bytes = new Uint8Array(readFileSync(path));
const decompressHandlers = { zstd: (buffer) => decompress(buffer) };
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
};

const report = {
  counts: {},         // topic -> messages, indexed read
  stream_counts: {},  // topic -> messages, streamed read
  statistics: {},     // topic -> the Statistics record's count
  encodings: {},      // topic -> [message encoding, schema name, schema encoding]
  schema_errors: [],  // the first messages that fail their channel's JSON Schema
  validated: 0,       // messages validated against their schema
  chunks: 0,
  compression: [],    // the chunks' compression names
  publish_is_log_time: true, // every message's publish time is its log time (the writer's rule)
  data_crc_ok: false,
  last: {},           // topic -> the JSON text of its last message (indexed read order)
  first: {},          // topic -> the JSON text of its first message
  bytes: bytes.length,
};

const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const ajv = new Ajv({ strict: true, allErrors: true });
const validators = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  report.encodings[channel.topic] = [channel.messageEncoding, schema.name, schema.encoding];
  validators.set(id, ajv.compile(JSON.parse(new TextDecoder().decode(schema.data))));
  report.counts[channel.topic] = 0;
  report.stream_counts[channel.topic] = 0;
}
for (const [id, n] of reader.statistics.channelMessageCounts)
  report.statistics[reader.channelsById.get(id).topic] = Number(n);
report.chunks = reader.chunkIndexes.length;
report.compression = [...new Set(reader.chunkIndexes.map((c) => c.compression))];

const decoder = new TextDecoder("utf-8", { fatal: true });
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  const text = decoder.decode(m.data);
  const value = JSON.parse(text);
  const validate = validators.get(m.channelId);
  if (!validate(value) && report.schema_errors.length < 10)
    report.schema_errors.push({ topic, text, errors: validate.errors });
  ++report.validated;
  if (m.logTime !== m.publishTime) report.publish_is_log_time = false;
  report.counts[topic] += 1;
  if (!(topic in report.first)) report.first[topic] = text;
  report.last[topic] = text;
}

const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const topics = new Map();
let dataEnd;
for (let r; (r = stream.nextRecord()); ) {
  if (r.type === "Channel") topics.set(r.id, r.topic);
  if (r.type === "Message") {
    const t = topics.get(r.channelId);
    report.stream_counts[t] += 1;
  }
  if (r.type === "DataEnd") dataEnd = r;
}
if (!stream.done()) throw new Error(`${path}: the stream reader stopped before the end`);
// The Data End record's CRC covers every byte before it (magic, header, data section).
report.data_crc_ok =
  dataEnd !== undefined &&
  crc32(bytes.subarray(0, Number(reader.dataEndOffset))) === dataEnd.dataSectionCrc;
console.log(JSON.stringify(report));
