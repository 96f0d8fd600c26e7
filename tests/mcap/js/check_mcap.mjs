// Independence check: reads vacgrasp MCAP files with the reference
// TypeScript reader (@mcap/core, indexed and streaming, CRCs validated) and
// decodes every message with @foxglove/omgidl-serialization against the
// omgidl schema stored in the file. Exits non-zero on any mismatch.
//   node check_mcap.mjs EXPECTED.json FILE.mcap...
import { readFileSync, openSync, readSync, fstatSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const decompressHandlers = {
  zstd: (buffer, size) => zstdDecompress(buffer, new Uint8Array(Number(size))),
  lz4: (buffer, size) => new Uint8Array(lz4.decompress(buffer, Number(size))),
};

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

class FileReadable {
  constructor(path) {
    this.fd = openSync(path, "r");
    this.fileSize = BigInt(fstatSync(this.fd).size);
  }
  async size() {
    return this.fileSize;
  }
  async read(offset, size) {
    const buffer = new Uint8Array(Number(size));
    readSync(this.fd, buffer, 0, Number(size), Number(offset));
    return buffer;
  }
}

function check(name, condition, detail) {
  if (!condition) fail(`${name}: ${detail}`);
  return condition;
}

async function checkFile(path, expected) {
  const reader = await McapIndexedReader.Initialize({ readable: new FileReadable(path), decompressHandlers });
  const decoders = new Map();
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    check(path, schema && schema.encoding === "omgidl", `channel ${channel.topic}: schema encoding ${schema?.encoding}`);
    check(path, channel.messageEncoding === "cdr", `channel ${channel.topic}: message encoding ${channel.messageEncoding}`);
    const text = new TextDecoder().decode(schema.data);
    decoders.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, parseIDL(text)) });
  }
  const counts = {};
  let total = 0;
  let lastTime = -1n;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const decoder = decoders.get(message.channelId);
    const decoded = decoder.reader.readMessage(message.data);
    counts[decoder.topic] = (counts[decoder.topic] ?? 0) + 1;
    total += 1;
    check(path, message.logTime >= lastTime, `messages not in log-time order at ${message.logTime}`);
    lastTime = message.logTime;
    // The fixture sets header.seq = MCAP sequence, and stamp.sec = 100 + seq for clouds.
    check(path, BigInt(decoded.header.seq) === BigInt(message.sequence),
          `${decoder.topic}: decoded header.seq ${decoded.header.seq} != sequence ${message.sequence}`);
    if (decoder.topic === "/camera/cloud") {
      check(path, decoded.xyz.length === decoded.width * decoded.height * 3, `xyz length ${decoded.xyz.length}`);
      check(path, decoded.header.frame_id === "ccs", `frame_id ${decoded.header.frame_id}`);
      check(path, Math.abs(decoded.xyz[1] - 0.001 * (1 + message.sequence)) < 1e-6, `xyz[1] ${decoded.xyz[1]}`);
      check(path, decoded.intrinsics.cx === 319.5, `intrinsics.cx ${decoded.intrinsics.cx}`);
    }
    if (decoder.topic === "/grasp/command") {
      check(path, decoded.grasps.length === 1 && decoded.grasps[0].cup_centers_rcs[1].y === -0.0125 &&
                  decoded.grasps[0].vacuum_level.name === "medium" && decoded.pick_order === "highest_first",
            `grasp command ${JSON.stringify(decoded.grasps[0])}`);
    }
    if (decoder.topic === "/perception/objects") {
      check(path, decoded.objects.length === 1 && decoded.objects[0].top_surface_points_scs.length === 3 &&
                  decoded.objects[0].top_surface_points_scs[1] === 0.25, `objects ${JSON.stringify(decoded.objects)}`);
    }
    if (decoder.topic === "/gripper/status") {
      check(path, decoded.cup_pressure_bar.length === 2 && decoded.seal_ok[0] === true && decoded.seal_ok[1] === false,
            `arrays ${JSON.stringify(decoded.cup_pressure_bar)} ${JSON.stringify(decoded.seal_ok)}`);
      check(path, decoded.fault_text === (decoded.fault_code ? "leak" : ""), `fault_text ${decoded.fault_text}`);
    }
  }
  const sorted = (o) => JSON.stringify(Object.keys(o).sort().map((k) => [k, o[k]]));
  check(path, sorted(counts) === sorted(expected.counts),
        `counts ${JSON.stringify(counts)} != expected ${JSON.stringify(expected.counts)}`);
  check(path, reader.statistics && Number(reader.statistics.messageCount) === total,
        `statistics messageCount ${reader.statistics?.messageCount} != ${total}`);
  let attachments = 0;
  for await (const attachment of reader.readAttachments()) {
    attachments += 1;
    check(path, attachment.name === "graph.yaml", `attachment name ${attachment.name}`);
  }
  check(path, attachments === 1, `attachments ${attachments}`);

  // Streaming reader over the whole file: every record parses, CRCs check.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(readFileSync(path));
  let streamed = 0;
  let sawFooter = false;
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Message") streamed += 1;
    if (record.type === "Footer") sawFooter = true;
  }
  check(path, stream.done(), "stream reader did not reach the end magic");
  check(path, sawFooter && streamed === total, `stream reader saw ${streamed} messages, footer ${sawFooter}`);
  console.log(`${path}: ${total} messages decoded by @mcap/core + @foxglove/omgidl-serialization`);
}

const [expectedPath, ...files] = process.argv.slice(2);
if (!expectedPath || files.length === 0) {
  console.error("usage: node check_mcap.mjs EXPECTED.json FILE.mcap...");
  process.exit(2);
}
const expected = JSON.parse(readFileSync(expectedPath, "utf8"));
for (const file of files) {
  try {
    await checkFile(file, expected);
  } catch (error) {
    fail(`${file}: ${error.stack ?? error}`);
  }
}
if (process.exitCode) console.error("reference check FAILED");
else console.log(`${files.length} passed, 0 failed`);
