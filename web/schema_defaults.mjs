// Defaults of the case contract, read from the JSON Schema the server
// publishes (GET /v1/schema/case, schema/case.schema.json), so the form does
// not repeat them by hand. Pure: no DOM, no fetch (form.mjs fetches the
// schema; node's unit tests read the file).

// The schema node a local "$ref" ("#/definitions/x") names.
function deref(schema, node) {
  let current = node;
  for (let hops = 0; current && typeof current.$ref === 'string' && hops < 16; hops += 1) {
    if (!current.$ref.startsWith('#/')) return current;
    const target = current.$ref.slice(2).split('/').reduce((at, key) => (at ? at[key] : undefined), schema);
    if (!target) return current;
    current = target;
  }
  return current;
}

// The alternatives of a node: its oneOf / anyOf branches, or the node alone.
function branches(schema, node) {
  const list = node.oneOf || node.anyOf;
  return Array.isArray(list) ? list.map((b) => deref(schema, b)) : [node];
}

const DEFAULT_NOT_FOUND = undefined;

function resolve(schema, node, segments, doc) {
  if (!node || typeof node !== 'object') return DEFAULT_NOT_FOUND;
  if (segments.length === 0) {
    if ('default' in node) return node.default;
    const target = deref(schema, node);
    return target !== node && target && 'default' in target ? target.default : DEFAULT_NOT_FOUND;
  }
  const [key, ...rest] = segments;
  // A default given for the whole object or array holds its parts'
  // defaults too ({"field": {"default": {"type": "microburst"}}}).
  const from_parent = () => {
    const whole = 'default' in node ? node.default : deref(schema, node).default;
    let value = whole;
    for (const k of segments) {
      if (value === null || typeof value !== 'object' || !(k in value)) return DEFAULT_NOT_FOUND;
      value = value[k];
    }
    return value;
  };
  const target = deref(schema, node);
  // Prefer the branch whose "type" const is the one the document chose;
  // then any branch that knows a default for the rest of the pointer.
  const chosen = doc && typeof doc === 'object' ? doc.type : undefined;
  const alternatives = branches(schema, target).sort((a, b) => {
    const match = (x) => (x.properties && x.properties.type && x.properties.type.const === chosen ? 0 : 1);
    return match(a) - match(b);
  });
  for (const branch of alternatives) {
    const child = branch.properties && branch.properties[key];
    if (!child) continue;
    const value = resolve(schema, child, rest, doc && typeof doc === 'object' ? doc[key] : undefined);
    if (value !== DEFAULT_NOT_FOUND) return value;
  }
  return from_parent();
}

// The default of the case field at JSON pointer `pointer` ("/onset/speed",
// "/airfoil/center/0"), or undefined when the schema gives none. `doc` (a
// partial case, e.g. {onset: {type: 'linear_shear'}}) picks among oneOf
// alternatives that give different defaults.
export function schema_default(schema, pointer, doc = {}) {
  if (!schema || typeof pointer !== 'string' || !pointer.startsWith('/')) return DEFAULT_NOT_FOUND;
  const segments = pointer.slice(1).split('/').map((s) => s.replace(/~1/g, '/').replace(/~0/g, '~'));
  return resolve(schema, { properties: schema.properties }, segments, doc);
}

// A default as the text a form control holds: numbers and strings as they
// are, booleans for check boxes; objects and arrays have no single text.
export function control_value(value) {
  if (typeof value === 'number' && Number.isFinite(value)) return String(value);
  if (typeof value === 'string' || typeof value === 'boolean') return value;
  return undefined;
}
