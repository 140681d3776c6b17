// Open a placebench recording's MCAP the way Foxglove does -- @mcap/core's
// indexed reader (summary, chunk indexes, CRCs) and @foxglove/rosmsg2-
// serialization's CDR decoder driven by the ros2msg schema text in the file --
// and check every message against the plain dataset folder written beside it.
//
//   npm install && node check.mjs RECORDING.mcap DATASET_DIR
//
// Exit status 0 when every check holds; each failure is printed.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { open, readFile } from "node:fs/promises";

const [mcapPath, dir] = process.argv.slice(2);
if (!mcapPath || !dir) {
  console.error("usage: node check.mjs RECORDING.mcap DATASET_DIR");
  process.exit(2);
}
let failures = 0;
const fail = (msg) => {
  failures++;
  console.error(`FAIL: ${msg}`);
};

// 1. The whole file through the streaming reader: every record, CRCs checked.
const bytes = await readFile(mcapPath);
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
let records = 0;
for (let r; (r = stream.nextRecord()); ) records++;
if (!stream.done()) fail("the stream reader did not reach the footer");

// 2. The indexed reader, as Foxglove opens a local file.
const handle = await open(mcapPath, "r");
const { size } = await handle.stat();
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    await handle.read(buf, 0, Number(length), Number(offset));
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
const readers = new Map();
for (const [id, schema] of reader.schemasById) {
  if (schema.encoding !== "ros2msg") fail(`schema ${schema.name} is ${schema.encoding}`);
  const defs = parse(new TextDecoder().decode(schema.data), { ros2: true });
  readers.set(id, new MessageReader(defs));
}

// The folder's ground truth and odometry, one row per frame.
const csv = (await readFile(`${dir}/frames.csv`, "utf8")).trim().split("\n");
const head = csv[0].split(",");
const rows = csv.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [head[i], v])));
// Ranges per frame from sonar.csv and laser.csv (an empty range is no echo).
async function rangesByFrame(file) {
  const lines = (await readFile(`${dir}/${file}`, "utf8")).trim().split("\n");
  const cols = lines[0].split(",");
  const [f, r] = [cols.indexOf("frame"), cols.indexOf("range")];
  const out = [];
  for (const line of lines.slice(1)) {
    const v = line.split(",");
    (out[Number(v[f])] ??= []).push(v[r] === "" ? null : Number(v[r]));
  }
  return out;
}
const csvRanges = { "/sonar": await rangesByFrame("sonar.csv"), "/laser": await rangesByFrame("laser.csv") };

const counts = {};
const lastTime = {};
for await (const m of reader.readMessages()) {
  const channel = reader.channelsById.get(m.channelId);
  const topic = channel.topic;
  const msg = readers.get(channel.schemaId).readMessage(m.data);
  const n = (counts[topic] = (counts[topic] ?? 0) + 1) - 1;
  const row = rows[n];
  const stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9;
  if (lastTime[topic] !== undefined && stamp < lastTime[topic]) fail(`${topic} message ${n}: time goes back`);
  lastTime[topic] = stamp;
  if (!row) { fail(`${topic}: message ${n} has no frame in frames.csv`); continue; }
  if (Math.abs(stamp - Number(row.time)) > 1e-6) fail(`${topic} message ${n}: stamp ${stamp} vs frames.csv time ${row.time}`);
  if (topic === "/ring" || topic === "/donut") {
    const channels = { rgb8: 3, rgba8: 4 }[msg.encoding];
    if (!channels) fail(`${topic} message ${n}: encoding ${msg.encoding}`);
    if (msg.step !== msg.width * channels) fail(`${topic} message ${n}: step ${msg.step} for width ${msg.width}`);
    if (msg.data.length !== msg.step * msg.height) fail(`${topic} message ${n}: ${msg.data.length} bytes for ${msg.height} rows of ${msg.step}`);
  } else if (topic === "/sonar" || topic === "/laser") {
    const beams = Math.round((msg.angle_max - msg.angle_min) / msg.angle_increment) + 1;
    if (beams !== msg.ranges.length) fail(`${topic} message ${n}: ${msg.ranges.length} ranges for ${beams} beams`);
    const want = csvRanges[topic][n] ?? [];
    if (want.length !== msg.ranges.length) fail(`${topic} message ${n}: ${msg.ranges.length} ranges, the CSV has ${want.length}`);
    msg.ranges.forEach((r, i) => {
      const w = want[i];
      const same = w === null ? !Number.isFinite(r) || r > msg.range_max : Math.abs(r - Math.fround(w)) <= 1e-6 * Math.max(1, w);
      if (!same) fail(`${topic} message ${n} beam ${i}: ${r} vs ${w} in the CSV`);
    });
    for (const r of msg.ranges) {
      if (Number.isFinite(r) && (r < msg.range_min - 1e-6 || r > msg.range_max + 1e-6)) fail(`${topic} message ${n}: range ${r} outside [${msg.range_min}, ${msg.range_max}]`);
    }
  } else if (topic === "/ground_truth" || topic === "/odometry") {
    const [x, y, h] = topic === "/ground_truth" ? [row.x, row.y, row.heading] : [row.odom_x, row.odom_y, row.odom_heading];
    const q = msg.pose.orientation;
    const yaw = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
    const dyaw = Math.atan2(Math.sin(yaw - Number(h)), Math.cos(yaw - Number(h)));
    if (Math.abs(msg.pose.position.x - Number(x)) > 1e-9 || Math.abs(msg.pose.position.y - Number(y)) > 1e-9 || Math.abs(dyaw) > 1e-9) {
      fail(`${topic} message ${n}: pose (${msg.pose.position.x}, ${msg.pose.position.y}, ${yaw}) vs frames.csv (${x}, ${y}, ${h})`);
    }
  } else {
    fail(`unexpected topic ${topic}`);
  }
}
for (const topic of ["/ring", "/donut", "/sonar", "/ground_truth", "/odometry"]) {
  if ((counts[topic] ?? 0) !== rows.length) fail(`${topic}: ${counts[topic] ?? 0} messages for ${rows.length} frames`);
}
await handle.close();
console.log(`${mcapPath}: ${records} records, CRCs valid; ${reader.schemasById.size} ros2msg schemas; messages per topic ${JSON.stringify(counts)}; ${rows.length} frames in ${dir}`);
if (failures) {
  console.error(`${failures} check(s) failed`);
  process.exit(1);
}
console.log("every message decodes and matches the folder");
