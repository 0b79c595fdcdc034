// SPDX-License-Identifier: Apache-2.0
// Checks a JSON message against a Foxglove schema from @foxglove/schemas
// (Foxglove's own JSON Schemas: type, properties, items, enum, minimum,
// maximum — the subset those schemas use). Every property the schema names
// must be present, with the right type. Returns the first problem as
// "path: what", or null.
import schemasPkg from "@foxglove/schemas/jsonschema.js";

const TYPES = {
  object: (v) => v !== null && typeof v === "object" && !Array.isArray(v),
  array: Array.isArray,
  string: (v) => typeof v === "string",
  number: (v) => typeof v === "number" && Number.isFinite(v),
  integer: Number.isInteger,
  boolean: (v) => typeof v === "boolean",
};

export function problem(value, schema, path = "$") {
  if (schema.enum && !schema.enum.includes(value)) return `${path}: ${value} not in ${schema.enum}`;
  if (schema.oneOf) {
    return schema.oneOf.some((s) => problem(value, s, path) === null) ? null
      : `${path}: matches none of ${schema.oneOf.length} alternatives`;
  }
  if (schema.type) {
    const types = Array.isArray(schema.type) ? schema.type : [schema.type];
    if (!types.some((t) => (TYPES[t] ?? (() => true))(value)))
      return `${path}: ${JSON.stringify(value)?.slice(0, 40)} is not ${types.join("|")}`;
  }
  if (typeof value === "number") {
    if (schema.minimum !== undefined && value < schema.minimum) return `${path}: ${value} < ${schema.minimum}`;
    if (schema.maximum !== undefined && value > schema.maximum) return `${path}: ${value} > ${schema.maximum}`;
  }
  if (schema.properties && TYPES.object(value)) {
    for (const [k, s] of Object.entries(schema.properties)) {
      if (!(k in value)) return `${path}.${k}: missing`;
      const p = problem(value[k], s, `${path}.${k}`);
      if (p) return p;
    }
  }
  if (schema.items && Array.isArray(value)) {
    for (let i = 0; i < value.length; ++i) {
      const p = problem(value[i], schema.items, `${path}[${i}]`);
      if (p) return p;
    }
  }
  return null;
}

/** Foxglove's schema of a schema name like "foxglove.SceneUpdate". */
export function foxgloveSchema(name) {
  const s = (schemasPkg.default ?? schemasPkg)[name.replace(/^foxglove\./, "")];
  if (!s) throw new Error(`@foxglove/schemas has no ${name}`);
  return s;
}
