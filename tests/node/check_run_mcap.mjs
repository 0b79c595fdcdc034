// SPDX-License-Identifier: Apache-2.0
// node check_run_mcap.mjs RUN_FOLDER
// Reads RUN_FOLDER/run.mcap with readers that are not shoal's and checks it
// against the same run's telemetry.csv and summary.json: a channel per topic
// and drone, one GroundTruth, Measurement, ThrustCommand and DroneTelemetry
// message per step (and drone), the recorded values bit-equal to the CSV's,
// the attachments and metadata, the view channels, and a file smaller than
// the CSV. An in-process run (shoal-sim: summary "mode" in-process) has no
// topics: its file holds the view channels alone, and every drone of every
// view frame is where the CSV has it at that step, bit for bit.
// Prints a JSON line of figures; exits 1 naming the first mismatch.
import { readFileSync, statSync } from "node:fs";
import { join } from "node:path";
import { openMcap, decoders } from "./mcap_file.mjs";
import { problem, foxgloveSchema } from "./foxglove_schema.mjs";

const dir = process.argv[2];
if (!dir) {
  console.error("usage: node check_run_mcap.mjs RUN_FOLDER");
  process.exit(2);
}
function fail(msg) {
  console.error(`check_run_mcap: ${msg}`);
  process.exit(1);
}
function check(cond, msg) {
  if (!cond) fail(msg);
}

const summary = JSON.parse(readFileSync(join(dir, "summary.json"), "utf8"));
const csvText = readFileSync(join(dir, "telemetry.csv"), "utf8");
const lines = csvText.split("\n").filter((l) => l.length > 0);
const header = lines[0].split(",");
const col = Object.fromEntries(header.map((h, i) => [h, i]));
const rows = lines.slice(1).map((l) => l.split(","));

const { reader, close } = await openMcap(join(dir, "run.mcap"));
const decode = decoders(reader);
const topics = new Map([...reader.channelsById].map(([id, c]) => [c.topic, id]));
const ids = [...new Set(rows.map((r) => Number(r[col.id])))].sort((a, b) => a - b);
const steps = summary.steps;
check(Number.isInteger(steps) && steps > 0, `summary.json has no steps`);
const inProcess = summary.mode === "in-process";
// A per-step channel may hold fewer messages than steps only when the
// summary names it, with exactly the count the file holds.
const named = summary.mcap?.short_channels ?? {};
const expected = (topic) => (topic in named ? named[topic] : steps);
const VIEW = ["/shoal/view/scene", "/shoal/view/frame", "/shoal/events", "/foxglove/scene",
              "/foxglove/tf"];

if (inProcess) {
  check(JSON.stringify([...topics.keys()].sort()) === JSON.stringify([...VIEW].sort()),
        `an in-process run.mcap with channels ${[...topics.keys()].join(", ")}, not the view's`);
} else {
  for (const t of ["/shoal/GroundTruth", "/shoal/PlantStatus", "/shoal/RunControl", ...VIEW])
    check(topics.has(t), `no channel ${t}`);
  for (const id of ids)
    for (const t of ["Measurement", "ThrustCommand", "DroneTelemetry", "DroneStatus"])
      check(topics.has(`/shoal/drone/${id}/${t}`), `no channel /shoal/drone/${id}/${t}`);
}

// Message counts from the summary's statistics.
const stats = reader.statistics;
check(stats, "no Statistics record");
const count = (topic) => Number(stats.channelMessageCounts.get(topics.get(topic)) ?? 0n);
if (!inProcess) {
  check(count("/shoal/GroundTruth") === expected("/shoal/GroundTruth"),
        `GroundTruth: ${count("/shoal/GroundTruth")} messages for ${steps} steps ` +
        `(the summary names ${expected("/shoal/GroundTruth")})`);
  for (const id of ids) {
    for (const t of ["Measurement", "ThrustCommand", "DroneTelemetry"]) {
      const topic = `/shoal/drone/${id}/${t}`, n = count(topic);
      check(n === expected(topic),
            `drone ${id} ${t}: ${n} messages for ${steps} steps (the summary names ${expected(topic)})`);
    }
  }
}
let total = 0;
for (const n of stats.channelMessageCounts.values()) total += Number(n);
check(total === Number(stats.messageCount), "per-channel counts do not add up to messageCount");

// Every recorded value against the CSV: truth and telemetry by (step, id).
const truth = new Map(), tel = new Map();
const gtId = topics.get("/shoal/GroundTruth");
const telIds = new Map(ids.map((id) => [topics.get(`/shoal/drone/${id}/DroneTelemetry`), id]));
let frames = 0, foxgloveChecked = 0;
const frameDrones = [];
const foxglove = new Map();
for (const [id, ch] of reader.channelsById) {
  const sc = reader.schemasById.get(ch.schemaId);
  if (sc?.name.startsWith("foxglove.")) foxglove.set(id, { schema: foxgloveSchema(sc.name), topic: ch.topic });
}
check(foxglove.size === 3, `${foxglove.size} channels of Foxglove types, not 3 (scene, tf, events)`);
for await (const m of reader.readMessages()) {
  if (m.channelId === gtId) {
    const g = decode.get(gtId)(m.data);
    check(m.logTime === BigInt(g.stamp_ns), `GroundTruth step ${g.step}: log_time ${m.logTime} is not its stamp ${g.stamp_ns}`);
    for (const v of g.vehicles) truth.set(`${g.step}/${v.id}`, v);
  } else if (telIds.has(m.channelId)) {
    const t = decode.get(m.channelId)(m.data);
    tel.set(`${t.step}/${t.drone_id}`, t);
  } else if (foxglove.has(m.channelId)) {
    // Foxglove's own types: each message against @foxglove/schemas.
    const { schema, topic } = foxglove.get(m.channelId);
    const p = problem(decode.get(m.channelId)(m.data), schema);
    check(p === null, `${topic}: not a ${schema.title}: ${p}`);
    ++foxgloveChecked;
  } else if (m.channelId === topics.get("/shoal/view/frame")) {
    const f = decode.get(m.channelId)(m.data);
    check(Array.isArray(f.drones) && typeof f.step === "number", "a view frame without drones or step");
    if (inProcess) frameDrones.push(...f.drones.map((d) => ({ step: f.step, ...d })));
    ++frames;
  }
}
const same = (csv, v) => Number(csv) === v;
let compared = 0, short = 0;
if (inProcess) {
  const byKey = new Map(rows.map((r) => [`${r[col.step]}/${r[col.id]}`, r]));
  for (const d of frameDrones) {
    const key = `${d.step}/${d.id}`, r = byKey.get(key);
    check(r, `a view frame's drone at step/id ${key}, which telemetry.csv does not have`);
    for (const f of ["x", "y", "z", "psi"])
      check(same(r[col[f]], d[f]), `view frame step/id ${key} ${f}: csv ${r[col[f]]} mcap ${d[f]}`);
    ++compared;
  }
  check(compared >= ids.length * Math.floor(steps / 10), `${compared} frame drones compared`);
}
for (const r of inProcess ? [] : rows) {
  const key = `${r[col.step]}/${r[col.id]}`;
  const g = truth.get(key), t = tel.get(key);
  if ((!g && "/shoal/GroundTruth" in named) ||
      (!t && `/shoal/drone/${r[col.id]}/DroneTelemetry` in named)) {
    ++short;  // a step the summary says the record lacks
    continue;
  }
  check(g, `no GroundTruth for step/id ${key}`);
  check(t, `no DroneTelemetry for step/id ${key}`);
  for (const f of ["x", "y", "psi", "u", "v", "r", "z", "phi", "theta", "w"])
    check(same(r[col[f]], g[f]), `step/id ${key} ${f}: csv ${r[col[f]]} mcap ${g[f]}`);
  const vec = { tau: "tau", u_c: "u_c", u_nn: "u_nn", u_r: "u_r", u_ca: "u_ca" };
  for (const [name, field] of Object.entries(vec))
    ["x", "y", "n"].forEach((axis, k) =>
      check(same(r[col[`${name}_${axis}`]], t[field][k]),
            `step/id ${key} ${name}_${axis}: csv ${r[col[`${name}_${axis}`]]} mcap ${t[field][k]}`));
  for (const [c, v] of [["c", t.c], ["w_norm", t.w_norm], ["s", t.s_robust],
                        ["formation_scale", t.formation_scale], ["delta_x", t.delta[0]],
                        ["delta_y", t.delta[1]], ["mode", t.mode]])
    check(same(r[col[c]], v), `step/id ${key} ${c}: csv ${r[col[c]]} mcap ${v}`);
  ++compared;
}
check(frames >= Math.floor(steps / 10), `${frames} view frames for ${steps} steps`);
check(foxgloveChecked >= 2 * frames, `${foxgloveChecked} Foxglove messages checked for ${frames} frames`);

const names = reader.attachmentIndexes.map((a) => a.name);
for (const a of ["summary.json", "scene.json", "scenario.yaml"])
  check(names.includes(a), `no attachment ${a} (has ${names.join(", ")})`);
const meta = reader.metadataIndexes.map((m) => m.name);
check(meta.includes("shoal.run") && meta.includes("shoal.scenario"), `metadata: ${meta.join(", ")}`);

const mcapBytes = statSync(join(dir, "run.mcap")).size, csvBytes = statSync(join(dir, "telemetry.csv")).size;
check(mcapBytes < csvBytes, `run.mcap (${mcapBytes} B) is not smaller than telemetry.csv (${csvBytes} B)`);
await close();
console.log(JSON.stringify({ steps, drones: ids.length, messages: Number(stats.messageCount),
                             rows_compared: compared, rows_short: short,
                             short_channels: named, view_frames: frames, foxglove_messages: foxgloveChecked, mcap_bytes: mcapBytes,
                             csv_bytes: csvBytes, chunks: reader.chunkIndexes.length }));
