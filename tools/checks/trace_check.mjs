// Reads an idcfd trace the way the Foxglove app does and checks what a user would see.
//
//     cd tools/checks && npm ci && node trace_check.mjs TRACE.mcap [LAYOUT.json]
//
// - opens it with the MCAP project's TypeScript reader (@mcap/core's indexed reader, the one the
//   app uses, with @mcap/support's zstd), so every chunk, CRC and index is checked;
// - loads every channel as the app's loader does: a `json` channel's `jsonschema` must be in
//   the subset the app's JSON-schema parser reads (the rules of `parseJsonSchema` in the
//   open-source Foxglove Studio / Lichtblick `mcap-support`: one type per field, `oneOf` only of
//   numeric constants, objects with `properties`, arrays with typed `items`, strings plain or
//   base64); a `protobuf` channel's schema must build with @mcap/support's
//   protobufFromBinaryDescriptor (what the app calls) and decode every message; any other
//   encoding is a problem, as it is an error in the app;
// - validates every JSON message with ajv against its schema: for `foxglove.*` the published
//   one from @foxglove/schemas (the embedded copy must equal it up to descriptions), for
//   `idcfd.*` the embedded;
// - decodes every `/idcfd/events` batch (tools/src/trace/events.rs) and counts its events against
//   the `idcfd.result` metadata;
// - checks that each `/scene` and `/scene/paths` message starts with a delete-all, so that the last
//   message before a seek is the whole picture, and that `/tf` rotations are unit quaternions (to the 1e-7 rounding of their components);
// - checks that every Plot path of the layout (default ../../docs/foxglove-layout.json) has
//   numeric data in the trace.
// Exit 0 when nothing is wrong, 1 otherwise; it prints what it counted either way.

import { readFile } from "node:fs/promises";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers, protobufFromBinaryDescriptor } from "@mcap/support";
import { createRequire } from "node:module";
import Ajv from "ajv";

// @foxglove/schemas ships its JSON schemas as CommonJS only.
const published = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");

const here = dirname(fileURLToPath(import.meta.url));
const [tracePath, layoutArg] = process.argv.slice(2);
if (!tracePath) {
  console.error("usage: node trace_check.mjs TRACE.mcap [LAYOUT.json]");
  process.exit(2);
}
const layoutPath = layoutArg ?? join(here, "..", "..", "docs", "foxglove-layout.json");
const problems = [];
const problem = (m) => {
  if (problems.length < 50) problems.push(m);
  else if (problems.length === 50) problems.push("(more problems left out)");
};

/** The app's JSON-schema parser rules: the problems it would throw on, by field path. */
export function appSchemaProblems(schema, path) {
  const out = [];
  if (schema?.type !== "object") {
    out.push(`${path}: expected "type": "object", got ${JSON.stringify(schema?.type)}`);
    return out;
  }
  if (typeof schema.properties !== "object" || schema.properties === null) {
    out.push(`${path}: an object without "properties"`);
    return out;
  }
  for (const [name, field] of Object.entries(schema.properties)) {
    const p = `${path}.${name}`;
    if (Array.isArray(field.oneOf)) {
      if (!field.oneOf.every((a) => typeof a.const === "number")) {
        out.push(`${p}: oneOf alternatives must have number values`);
      }
      continue;
    }
    const plain = (t, where) => {
      if (t.type === "string" && t.contentEncoding !== undefined && t.contentEncoding !== "base64") {
        out.push(`${where}: unsupported contentEncoding ${JSON.stringify(t.contentEncoding)}`);
      }
      return ["boolean", "string", "number", "integer"].includes(t.type);
    };
    if (plain(field, p)) continue;
    if (field.type === "object") {
      out.push(...appSchemaProblems(field, p));
    } else if (field.type === "array") {
      const items = field.items;
      if (typeof items !== "object" || items === null) out.push(`${p}: an array without "items"`);
      else if (plain(items, `${p}[]`)) continue;
      else if (items.type === "object") out.push(...appSchemaProblems(items, `${p}[]`));
      else out.push(`Unsupported type ${JSON.stringify(items.type)} for array items of ${p}`);
    } else {
      out.push(`Unsupported type ${JSON.stringify(field.type)} for ${p}`);
    }
  }
  return out;
}

/** Events in one idcfd.EventBatch's `records` (tools/src/trace/events.rs), or an error. */
function countEvents(records) {
  let at = 0;
  const byte = () => {
    if (at >= records.length) throw new Error("a record cut short");
    return records[at++];
  };
  const varint = () => {
    let v = 0n;
    for (let shift = 0n; shift < 70n; shift += 7n) {
      const x = byte();
      v |= BigInt(x & 0x7f) << shift;
      if ((x & 0x80) === 0) return v;
    }
    throw new Error("a varint longer than 10 bytes");
  };
  let kinds = 0;
  let n = 0;
  while (at < records.length) {
    // The top bit marks a payload kept as its 8-byte digest (`--trace-events digest`).
    const first = byte();
    const k = first & 0x7f;
    if (k === kinds) {
      const len = byte();
      at += len;
      kinds += 1;
    } else if (k > kinds) throw new Error(`kind ${k} used before it is named`);
    varint(); // dt
    byte(); // lane
    varint(); // dseq
    varint(); // target
    const payload = Number(varint());
    at += first & 0x80 ? 8 : payload;
    if (at > records.length) throw new Error("a payload past the batch's end");
    n += 1;
  }
  return n;
}

const bytes = await readFile(tracePath);
const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });

// Load every channel as the app does.
const ajv = new Ajv({ strict: false, allErrors: false });
const loaders = new Map(); // channel id -> { topic, kind, validate | type }
for (const channel of reader.channelsById.values()) {
  const schema = reader.schemasById.get(channel.schemaId);
  const where = `${channel.topic} (${channel.messageEncoding}${schema ? `, ${schema.name}` : ""})`;
  if (channel.messageEncoding === "json") {
    if (!schema) {
      loaders.set(channel.id, { topic: channel.topic, kind: "json" });
      continue;
    }
    if (schema.encoding !== "jsonschema") {
      problem(`${where}: a json channel with a ${schema.encoding} schema`);
      continue;
    }
    const embedded = JSON.parse(new TextDecoder().decode(schema.data));
    const rules = appSchemaProblems(embedded, schema.name);
    if (rules.length > 0) {
      rules.forEach((r) => problem(`${where}: the app drops this topic: ${r}`));
      continue;
    }
    let validating = embedded;
    if (schema.name.startsWith("foxglove.")) {
      const official = published[schema.name.slice("foxglove.".length)];
      if (!official) problem(`${where}: no such schema in @foxglove/schemas`);
      else {
        // The copy may be of another release than the package: the same up to descriptions.
        const strip = (s) => JSON.stringify(s, (k, v) => (k === "$comment" || k === "description" ? undefined : v));
        if (strip(official) !== strip(embedded)) problem(`${where}: the embedded schema differs from @foxglove/schemas`);
        validating = official;
      }
    }
    loaders.set(channel.id, { topic: channel.topic, kind: "json", validate: ajv.compile(validating) });
  } else if (channel.messageEncoding === "protobuf") {
    try {
      const root = protobufFromBinaryDescriptor(schema.data);
      loaders.set(channel.id, { topic: channel.topic, kind: "protobuf", type: root.lookupType(schema.name) });
    } catch (e) {
      problem(`${where}: the app cannot load this protobuf schema: ${e.message}`);
    }
  } else {
    problem(`${where}: unsupported encoding, an error in the app`);
  }
}

// The layout's Plot paths: "/topic.field".
let plotPaths = [];
try {
  const layout = JSON.parse(await readFile(layoutPath, "utf8"));
  for (const [id, config] of Object.entries(layout.configById ?? {})) {
    if (id.startsWith("Plot!")) plotPaths.push(...(config.paths ?? []).map((p) => p.value));
  }
} catch (e) {
  problem(`${layoutPath}: cannot read the layout: ${e.message}`);
}
const plotted = new Map(plotPaths.map((p) => [p, 0]));

const counts = new Map();
let events = 0;
let tilted = 0;
const logNames = new Map();
const text = new TextDecoder();
for await (const m of reader.readMessages()) {
  const l = loaders.get(m.channelId);
  if (!l) continue;
  counts.set(l.topic, (counts.get(l.topic) ?? 0) + 1);
  if (l.kind === "protobuf") {
    try {
      const msg = l.type.toObject(l.type.decode(m.data), { defaults: true });
      events += countEvents(msg.records);
    } catch (e) {
      problem(`${l.topic} at ${m.logTime}: ${e.message}`);
    }
    continue;
  }
  let v;
  try {
    v = JSON.parse(text.decode(m.data));
  } catch (e) {
    problem(`${l.topic} at ${m.logTime}: not JSON: ${e.message}`);
    continue;
  }
  if (l.validate && !l.validate(v)) {
    problem(`${l.topic} at ${m.logTime}: ${ajv.errorsText(l.validate.errors)}`);
  }
  if (l.topic === "/scene" || l.topic === "/scene/paths") {
    if (!(v.deletions?.[0]?.type === 1)) problem(`${l.topic} at ${m.logTime}: does not start with a delete-all`);
  } else if (l.topic === "/tf") {
    for (const t of v.transforms) {
      const q = t.rotation;
      const n = Math.hypot(q.x, q.y, q.z, q.w);
      if (Math.abs(n - 1) > 1e-6) problem(`/tf at ${m.logTime}: ${t.child_frame_id} rotation of norm ${n}`);
      if (Math.abs(q.w) < 0.9999) tilted += 1;
    }
  } else if (l.topic === "/log") {
    logNames.set(v.name, (logNames.get(v.name) ?? 0) + 1);
  }
  for (const p of plotPaths) {
    const dot = p.indexOf(".", p.lastIndexOf("/"));
    if (p.slice(0, dot) === l.topic && typeof v[p.slice(dot + 1)] === "number") plotted.set(p, plotted.get(p) + 1);
  }
}

let recorded;
for await (const m of reader.readMetadata({ name: "idcfd.result" })) recorded = Number(m.metadata.get("events"));
if (recorded !== undefined && recorded !== events) problem(`/idcfd/events: ${events} events decoded, the result says ${recorded}`);
for (const [p, n] of plotted) if (n === 0) problem(`Plot path ${p}: no numeric data`);

console.log(`${tracePath}: ${reader.chunkIndexes.length} chunks, ${[...counts.values()].reduce((a, b) => a + b, 0)} messages, ${events} events (result: ${recorded})`);
console.log("messages by topic:", Object.fromEntries([...counts].sort()));
console.log("/log lines by name:", Object.fromEntries([...logNames].sort()));
console.log(`/tf transforms with a rotation other than identity: ${tilted}`);
console.log("Plot paths with numeric data:", Object.fromEntries(plotted));
console.log(problems.length === 0 ? "problems: none" : `problems:\n  ${problems.join("\n  ")}`);
process.exit(problems.length === 0 ? 0 : 1);
