// Independent check of an astrodeck recording with the MCAP project's own reader
// (@mcap/core, zstd from @mcap/support) and Foxglove's OMG IDL parser and CDR deserializer:
// nothing here shares code with astrodeck's writer.
//
//   node tools/mcap-check/check.js FILE.mcap [EXPECT.json]
//
// Checks: the magic, every record (McapStreamReader, CRCs on), the summary and its CRC
// (McapIndexedReader), every chunk's CRC again through the index, every schema parses as
// omgidl, every message decodes with its channel's schema. Prints one JSON object: counts per
// topic and the decoded ShipAttitude headings per source. EXPECT.json (optional) holds
// {"min_messages": {"topic": n, ...}, "ship_attitude": [{"source_id": 1, "utc_unix_ns": "...",
// "heading_deg": x}, ...], "tolerance_deg": 1e-9}: every listed ShipAttitude must be in the
// file with that heading. Exit 0 when everything holds, 1 with the reason on stderr.
"use strict";

const fs = require("node:fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

function fail(message) {
  process.stderr.write(`mcap-check: ${message}\n`);
  process.exit(1);
}

class FileReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.fileSize = size;
  }
  async size() {
    return BigInt(this.fileSize);
  }
  async read(offset, length) {
    const buffer = new Uint8Array(Number(length));
    const { bytesRead } = await this.handle.read(buffer, 0, buffer.length, Number(offset));
    if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}`);
    return buffer;
  }
}

async function main() {
  const [path, expectPath] = process.argv.slice(2);
  if (!path) fail("usage: node check.js FILE.mcap [EXPECT.json]");
  const expect = expectPath ? JSON.parse(fs.readFileSync(expectPath, "utf8")) : {};
  const decompressHandlers = await loadDecompressHandlers();

  // 1. The whole file, record by record, CRCs validated.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(fs.readFileSync(path));
  let streamMessages = 0;
  let footer = false;
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Message") streamMessages++;
    if (record.type === "Footer") footer = true;
  }
  if (!stream.done() || !footer) fail(`${path}: the stream reader did not reach the footer`);

  // 2. The summary (its CRC checked on Initialize) and every message through the index.
  const handle = await fs.promises.open(path, "r");
  const reader = await McapIndexedReader.Initialize({
    readable: new FileReadable(handle, fs.statSync(path).size),
    decompressHandlers,
  });
  if (!reader.statistics) fail(`${path}: no statistics record in the summary`);
  const readers = new Map();
  for (const [id, schema] of reader.schemasById) {
    if (schema.encoding !== "omgidl") fail(`schema ${id} (${schema.name}): encoding '${schema.encoding}', not omgidl`);
    const text = new TextDecoder().decode(schema.data);
    if (/^\s*#/m.test(text)) fail(`schema ${schema.name} has a preprocessor line (not self-contained)`);
    let definitions;
    try {
      definitions = parseIDL(text);
    } catch (error) {
      fail(`schema ${schema.name} does not parse as OMG IDL: ${error.message}`);
    }
    readers.set(id, new MessageReader(schema.name, definitions));
  }
  const counts = {};
  const headings = [];
  let messages = 0;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(message.channelId);
    if (channel.messageEncoding !== "cdr") fail(`channel ${channel.topic}: encoding ${channel.messageEncoding}`);
    const decoder = readers.get(channel.schemaId);
    let value;
    try {
      value = decoder.readMessage(message.data);
    } catch (error) {
      fail(`${channel.topic} message ${message.sequence} does not decode: ${error.message}`);
    }
    counts[channel.topic] = (counts[channel.topic] || 0) + 1;
    messages++;
    if (channel.topic === "astrodeck/ship_attitude") {
      headings.push({
        source_id: value.source_id,
        utc_unix_ns: String(value.utc_unix_ns),
        heading_deg: value.heading_deg,
        pitch_deg: value.pitch_deg,
        roll_deg: value.roll_deg,
      });
    }
  }
  await handle.close();
  if (BigInt(messages) !== reader.statistics.messageCount) {
    fail(`statistics say ${reader.statistics.messageCount} messages, the index gave ${messages}`);
  }
  if (messages !== streamMessages) fail(`the stream reader saw ${streamMessages} messages, the index ${messages}`);

  for (const [topic, n] of Object.entries(expect.min_messages || {})) {
    if ((counts[topic] || 0) < n) fail(`${topic}: ${counts[topic] || 0} messages, expected at least ${n}`);
  }
  const tolerance = expect.tolerance_deg ?? 1e-9;
  for (const want of expect.ship_attitude || []) {
    const got = headings.find((h) => h.source_id === want.source_id && h.utc_unix_ns === String(want.utc_unix_ns));
    if (!got) fail(`no ShipAttitude from source ${want.source_id} at ${want.utc_unix_ns}`);
    if (Math.abs(got.heading_deg - want.heading_deg) > tolerance) {
      fail(`ShipAttitude ${want.source_id} at ${want.utc_unix_ns}: heading ${got.heading_deg}, published ${want.heading_deg}`);
    }
  }
  const channels = [...reader.channelsById.values()].map((c) => ({ topic: c.topic, metadata: Object.fromEntries(c.metadata) }));
  process.stdout.write(
    JSON.stringify({ ok: true, messages, chunks: reader.chunkIndexes.length, counts, channels, ship_attitude: headings.length }) + "\n",
  );
}

main().catch((error) => fail(error.stack || String(error)));
