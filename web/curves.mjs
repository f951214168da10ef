// The data behind the page's plots and tables, taken out of results: Cp
// curves, boundary-layer curves (Cf, H), a sweep table's columns, the polar
// views a table supports (Cl-α, Cm-α, drag polar Cl-Cd, Cl/Cd-α), stations
// with separated layers, column headers with symbols and units, and the
// curves of several jobs overlaid. Pure: no DOM (node's unit tests import
// it); drawing is in results.mjs, sweeps.mjs and compare.mjs.

// The table's column `name` as numbers (anything else -> NaN), or null
// when the table has no such column.
export function column(table, name) {
  const index = table && Array.isArray(table.columns) ? table.columns.indexOf(name) : -1;
  if (index < 0) return null;
  return table.rows.map((row) => (typeof row[index] === 'number' ? row[index] : Number.NaN));
}

// The raw values of a column (null when absent).
function raw_column(table, name) {
  const index = table && Array.isArray(table.columns) ? table.columns.indexOf(name) : -1;
  return index < 0 ? null : table.rows.map((row) => row[index]);
}

// -Cp against x/c on each surface: {upper: {xs, ys}, lower: {xs, ys}}, or
// null when the result has no surface data.
export function cp_curves(result) {
  const surface = result && result.surface;
  if (!surface || !surface.upper || !surface.lower) return null;
  const side = (s) => ({ xs: s.x.slice(), ys: s.cp.map((v) => (typeof v === 'number' ? -v : Number.NaN)) });
  return { upper: side(surface.upper), lower: side(surface.lower) };
}

// One boundary-layer quantity ("cf", "h", "dstar", "theta", "n", "ue")
// against x/c on each surface of a viscous result, with where the layer
// turns turbulent and where it separates: {upper: {xs, ys, transition,
// separation}, lower: ...}, or null for an inviscid result.
export function boundary_layer_curves(result, key) {
  const viscous = result && result.viscous;
  if (!viscous || typeof viscous !== 'object') return null;
  const out = {};
  for (const side of ['upper', 'lower']) {
    const layer = viscous[side];
    if (!layer || !Array.isArray(layer.x) || !Array.isArray(layer[key])) return null;
    const finite_or_null = (v) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
    out[side] = {
      xs: layer.x.slice(),
      ys: layer[key].map((v) => (typeof v === 'number' ? v : Number.NaN)),
      transition: finite_or_null(layer.transition_x ?? (viscous.transition || {})[side]),
      separation: finite_or_null(layer.separation_x ?? (viscous.separation || {})[side]),
    };
  }
  return out;
}

// Whether a sweep table's rows carry viscous drag: the viscous solve adds
// cd_friction and cd_pressure beside cd; without them cd is the inviscid
// pressure drag (about 0), which makes no drag polar.
export function has_viscous_drag(table) {
  return Boolean(table && Array.isArray(table.columns) &&
    (table.columns.includes('cd_friction') || table.columns.includes('cd_pressure')));
}

// The curves of an α polar's table: lift, moments and (when the rows carry
// viscous drag) the drag polar Cl-Cd and the lift-to-drag ratio Cl/Cd
// against α (only where Cd > 0).
export function polar_curves(table) {
  const alpha = column(table, 'alpha_deg') || [];
  const lift_name = table.columns.includes('cl') ? 'cl' : 'cl_prime';
  const cl = column(table, lift_name) || [];
  const out = {
    alpha, cl, lift_name,
    cm_le: column(table, 'cm_le') || column(table, 'cm_le_prime') || [],
    cm_c4: column(table, 'cm_c4') || column(table, 'cm_c4_prime'),
    viscous: has_viscous_drag(table),
  };
  if (out.viscous) {
    // The viscous drag: cd_viscous when the rows name it so (then cd is
    // the inviscid one), else cd.
    const cd = column(table, 'cd_viscous') || column(table, 'cd') || [];
    out.cd = cd;
    out.cl_cd = cl.map((v, i) => (Number.isFinite(v) && cd[i] > 0 ? v / cd[i] : Number.NaN));
  }
  return out;
}

// Separation at or behind this x/c is trailing-edge separation, reported
// but not stall (schema/result.schema.json, viscous.status "separated":
// "a surface separates ahead of x/c = 0.9").
export const STALL_SEPARATION_X = 0.9;

// Whether a table value says "the layer separated ahead of the trailing
// edge": an x/c below STALL_SEPARATION_X, true, a text naming such an x/c
// or saying "separated", or an object or list holding one ({upper, lower}).
function separated_value(value) {
  if (value === null || value === undefined || value === false) return false;
  if (value === true) return true;
  if (typeof value === 'number') return Number.isFinite(value) && value < STALL_SEPARATION_X;
  if (typeof value === 'string') {
    if (/\bseparated\b|\bstall/i.test(value)) return true;
    return (value.match(/-?\d+(?:\.\d+)?(?:e-?\d+)?/gi) || []).map(Number).some((x) => x < STALL_SEPARATION_X);
  }
  if (Array.isArray(value)) return value.some(separated_value);
  if (typeof value === 'object') return Object.values(value).some(separated_value);
  return false;
}

// Which rows of a sweep table have a layer separated ahead of the trailing
// edge (stall): a boolean column "separated" when the table has one (the
// solver's verdict); otherwise any column named "separation" or
// "separation_*" whose value says so; and a row status "separated". An array of booleans, one per row, or null when the table
// carries no separation information at all.
export function separated_rows(table) {
  if (!table || !Array.isArray(table.columns)) return null;
  const names = table.columns.filter((name) => name === 'separation' || name.startsWith('separation_'));
  const status = raw_column(table, 'status');
  const statuses_say = status && status.some((s) => s === 'separated');
  // A boolean "separated" column is the solver's own verdict: it wins.
  const verdict = raw_column(table, 'separated');
  if (verdict) return verdict.map((v, i) => v === true || Boolean(status && status[i] === 'separated'));
  if (names.length === 0 && !statuses_say) return null;
  const columns = names.map((name) => raw_column(table, name));
  return table.rows.map((_, i) => columns.some((values) => separated_value(values[i])) ||
    Boolean(status && status[i] === 'separated'));
}

// Below this magnitude a table value is zero to round-off (Cl at 0° of a
// symmetric section is ~1e-15): printed as 0. No coefficient, position or
// wind the page shows is meaningful that small.
const ROUND_OFF = 1e-12;

// A table cell's text: numbers to 5 significant digits (round-off as 0),
// booleans yes/no, missing values a dash, {upper, lower} objects as "upper
// 0.93, lower —".
export function cell_text(value) {
  if (typeof value === 'number' && Math.abs(value) < ROUND_OFF) return '0';
  if (typeof value === 'number') return Number.isInteger(value) ? String(value) : String(Number(value.toPrecision(5)));
  if (typeof value === 'boolean') return value ? 'yes' : 'no';
  if (value === null || value === undefined) return '—';
  if (Array.isArray(value)) return value.map(cell_text).join(', ');
  if (typeof value === 'object') return Object.entries(value).map(([k, v]) => `${k} ${cell_text(v)}`).join(', ');
  return String(value);
}

// Column headers with symbols and units, as airfoil tables print them.
const SYMBOLS = {
  alpha_deg: 'α (deg)', cl: 'Cl', cd: 'Cd', cm_le: 'Cm_le', cm_c4: 'Cm_c/4',
  cl_prime: 'Cl′', cm_le_prime: 'Cm_le′', cm_c4_prime: 'Cm_c/4′',
  cl_prime_uniform: 'Cl′ uniform', cm_le_prime_uniform: 'Cm_le′ uniform', cm_c4_prime_uniform: 'Cm_c/4′ uniform',
  cd_friction: 'Cd_f', cd_pressure: 'Cd_p', cd_inviscid: 'Cd inviscid',
  transition: 'x_tr/c', transition_upper: 'x_tr/c upper', transition_lower: 'x_tr/c lower',
  separation: 'x_sep/c', separation_upper: 'x_sep/c upper', separation_lower: 'x_sep/c lower', separated: 'stalled',
  cd_viscous: 'Cd viscous', viscous_status: 'layer', coupling: 'coupling',
  flow_angle_deg: 'flow angle (deg)', local_speed: 'q/V_air',
  wind_u: 'u', wind_w: 'w', x: 'x', altitude: 'altitude', station: 'station',
  converged: 'converged', iterations: 'iterations', status: 'status', message: 'message',
};
const UNITLESS = new Set(['1', 'count', 'index', 'deg', 'V_air', 'x/c', '']);

export function column_label(name, unit) {
  const symbol = SYMBOLS[name] ?? name;
  if (/\(/.test(symbol) || unit === undefined || UNITLESS.has(unit)) return symbol;
  return `${symbol} (${unit})`;
}

// Several jobs' results on one picture. entries: [{id, label, result}].
// Single results give Cp curves; polars give their polar curves. Returns
// {cp: [{id, label, upper, lower}], polar: [{id, label, ...polar_curves}],
// skipped: [{id, label, reason}]}.
export function overlay_series(entries) {
  const out = { cp: [], polar: [], skipped: [] };
  for (const { id, label, result } of entries) {
    if (!result || typeof result !== 'object') {
      out.skipped.push({ id, label, reason: 'no result' });
    } else if (result.kind === 'polar' && result.table) {
      out.polar.push({ id, label, ...polar_curves(result.table) });
    } else if (result.kind === 'flight') {
      out.skipped.push({ id, label, reason: 'a flight sweep (compare its table instead)' });
    } else {
      const cp = cp_curves(result);
      if (cp) out.cp.push({ id, label, ...cp });
      else out.skipped.push({ id, label, reason: 'no surface data' });
    }
  }
  return out;
}
