// Unit tests of the web page's pure modules, in node without a browser:
// the case builder (form values -> case document), the schema defaults the
// form reads, and the plot helpers (number formatting, ticks, runs, Cp and
// boundary-layer curves, polar views, separated rows, column headers,
// overlays). With SHEARFOIL_BIN set, a real viscous result from
// `shearfoil solve` feeds the boundary-layer curves.
// Run: node --test unit.test.mjs   (SHEARFOIL_BIN=build/server/shearfoil optional)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '..', '..');
const web = (name) => import(path.join(ROOT, 'web', name));
const { build_case, form_state, read_list } = await web('case_builder.mjs');
const { schema_default, control_value } = await web('schema_defaults.mjs');
const { fixed, short_number, nice_ticks, finite_runs, polyline_points } = await web('plot.mjs');
const curves = await web('curves.mjs');
const schema = JSON.parse(fs.readFileSync(path.join(ROOT, 'schema', 'case.schema.json'), 'utf8'));
const index_html = fs.readFileSync(path.join(ROOT, 'web', 'index.html'), 'utf8');

// The form's values as the page reads them when it opens (index.html's
// example case plus the schema's defaults).
function opening_values(extra = {}) {
  return {
    'airfoil-kind': 'naca4', 'naca-code': '2412', 'naca-te': 'standard_closed',
    panels: '100', 'control-point': '0.6', alpha: '4',
    'onset-type': 'uniform', 'onset-speed': '1', 'onset-shear': '0.5', 'onset-amplitude': '0.5', 'onset-width': '1',
    'draft-on': false, 'draft-type': 'uniform', 'draft-direction': 'down', 'draft-speed': '0.1',
    'domain-size': '10', 'domain-grid': '41', 'iteration-max': '100', 'iteration-tolerance': '0.0001',
    'reference-kind': 'stagnation_streamline', 'output-field': true,
    'sweep-type': 'none', 'viscous-on': false, reynolds: '1000000', ncrit: '9', coupling: 'displacement',
    'wind-source': 'microburst', 'wind-length': 'ft', 'wind-speed': 'm/s', airspeed: '100', chord: '10',
    'station-x': '0', 'station-altitude': '250', direction: '+x', interpolation: 'bilinear', 'station-model': 'rotational',
    'flight-from': '-6000', 'flight-to': '6000', 'flight-count': '25', 'flight-altitudes': '250, 750', 'flight-compare': true,
    'polar-from': '-4', 'polar-to': '12', 'polar-step': '1',
    ...extra,
  };
}
const DEFAULTS = { 'naca-te': 'standard_closed' };

// ------------------------------------------------------------ case builder

test('the opening form builds NACA 2412 at 4° in uniform flow with the field output', () => {
  const { doc, errors } = build_case(opening_values(), DEFAULTS);
  assert.deepEqual(errors, []);
  assert.deepEqual(doc, {
    airfoil: { type: 'naca4', code: '2412' }, panels: 100, control_point: 0.6, alpha_deg: 4,
    onset: { type: 'uniform', speed: 1 }, domain: { size: 10, grid: 41 }, iteration: { max: 100, tolerance: 0.0001 },
    reference: 'stagnation_streamline', output: { field: true },
  });
});

test('a trailing edge other than the default is sent; the default one is not', () => {
  assert.equal(build_case(opening_values({ 'naca-te': 'closed_form' }), DEFAULTS).doc.airfoil.trailing_edge, 'closed_form');
  assert.equal(build_case(opening_values(), DEFAULTS).doc.airfoil.trailing_edge, undefined);
  // Without the schema's defaults (it could not be read) the choice is sent as it is.
  assert.equal(build_case(opening_values(), {}).doc.airfoil.trailing_edge, 'standard_closed');
});

test('empty number fields are left out for the server\'s default; text that is no number is an error at its pointer', () => {
  const { doc, errors } = build_case(opening_values({ panels: '', 'control-point': 'abc', 'onset-speed': ' ' }), DEFAULTS);
  assert.equal(doc.panels, undefined);
  assert.equal(doc.control_point, undefined);
  assert.deepEqual(doc.onset, { type: 'uniform' });
  assert.deepEqual(errors, [{ pointer: '/control_point', message: 'must be a number' }]);
  const bad = build_case(opening_values({ bad_input: new Set(['alpha']) }), DEFAULTS);
  assert.deepEqual(bad.errors, [{ pointer: '/alpha_deg', message: 'must be a number' }]);
});

test('shear, jet and draft parameters go with their types only', () => {
  const shear = build_case(opening_values({ 'onset-type': 'linear_shear' }), DEFAULTS).doc;
  assert.deepEqual(shear.onset, { type: 'linear_shear', speed: 1, shear: 0.5 });
  const jet = build_case(opening_values({ 'onset-type': 'gaussian', 'draft-on': true, 'draft-type': 'gaussian',
    'draft-amplitude': '0.2', 'draft-width': '2' }), DEFAULTS).doc;
  assert.deepEqual(jet.onset, { type: 'gaussian', speed: 1, amplitude: 0.5, width: 1 });
  assert.deepEqual(jet.draft, { type: 'gaussian', direction: 'down', speed: 0.1, amplitude: 0.2, width: 2 });
});

test('a Joukowski section sends its circle; a missing centre coordinate is 0', () => {
  const { doc } = build_case(opening_values({ 'airfoil-kind': 'joukowski-cambered', 'jk-center-x': '-0.05', 'jk-center-y': '', 'jk-radius': '0.5' }), DEFAULTS);
  assert.deepEqual(doc.airfoil, { type: 'joukowski', radius: 0.5, center: [-0.05, 0] });
});

test('the viscous section builds `viscous` with trips only when given', () => {
  const free = build_case(opening_values({ 'viscous-on': true }), DEFAULTS).doc;
  assert.deepEqual(free.viscous, { reynolds: 1e6, ncrit: 9, coupling: 'displacement' });
  const tripped = build_case(opening_values({ 'viscous-on': true, 'xtr-upper': '0.05', 'xtr-lower': '0.1', coupling: 'none', reynolds: '3e6' }), DEFAULTS).doc;
  assert.deepEqual(tripped.viscous, { reynolds: 3e6, ncrit: 9, xtr_upper: 0.05, xtr_lower: 0.1, coupling: 'none' });
  const bad = build_case(opening_values({ 'viscous-on': true, reynolds: '1e6x' }), DEFAULTS);
  assert.deepEqual(bad.errors, [{ pointer: '/viscous/reynolds', message: 'must be a number' }]);
  assert.equal(build_case(opening_values(), DEFAULTS).doc.viscous, undefined, 'no viscous block unless asked');
});

test('a polar replaces alpha by its range; a flight sends its stations and needs no station or reference', () => {
  const polar = build_case(opening_values({ 'sweep-type': 'polar' }), DEFAULTS).doc;
  assert.equal(polar.alpha_deg, undefined);
  assert.deepEqual(polar.sweep, { type: 'polar', alpha_deg: { from: -4, to: 12, step: 1 } });
  assert.equal(polar.output, undefined, 'a sweep reports no field');
  const flight = build_case(opening_values({ 'onset-type': 'wind_field', 'sweep-type': 'flight' }), DEFAULTS).doc;
  assert.deepEqual(flight.onset, { type: 'wind_field', field: { type: 'microburst' }, units: { length: 'ft', speed: 'm/s' },
    airspeed: 100, chord: 10, direction: '+x', interpolation: 'bilinear', model: 'rotational' });
  assert.deepEqual(flight.sweep, { type: 'flight', x: { from: -6000, to: 6000, count: 25 }, altitudes: [250, 750], compare_uniform: true });
  assert.equal(flight.reference, undefined);
  assert.equal(flight.alpha_deg, 4);
});

test('a stored wind field without a choice, and a bad altitude, are errors at their pointers', () => {
  const { doc, errors } = build_case(opening_values({ 'onset-type': 'wind_field', 'wind-source': 'stored', 'windfield-id': '',
    'sweep-type': 'flight', 'flight-altitudes': '250, x1, 900' }), DEFAULTS);
  assert.deepEqual(doc.onset.field, { type: 'stored', id: '' });
  assert.deepEqual(errors.map((e) => e.pointer), ['/onset/field/id', '/sweep/altitudes/1']);
  assert.deepEqual(read_list({ a: '1 2;3,,4' }, 'a', '/a', []), [1, 2, 3, 4]);
});

test('form_state names what the form shows', () => {
  assert.deepEqual(form_state(opening_values({ 'viscous-on': true, 'draft-on': true })), {
    airfoil: 'naca4', onset: 'uniform', draft: 'on', 'draft-type': 'uniform', reference: 'stagnation_streamline',
    'wind-source': 'microburst', sweep: 'none', viscous: 'on',
  });
});

// ------------------------------------------------------------ schema defaults

test('schema_default reads the case schema\'s defaults through $ref, oneOf and defaults of whole objects', () => {
  const d = schema.definitions;
  assert.equal(schema_default(schema, '/panels'), schema.properties.panels.default);
  assert.equal(schema_default(schema, '/iteration/tolerance'), schema.properties.iteration.properties.tolerance.default);
  assert.equal(schema_default(schema, '/onset/speed'), d.speed.default);
  assert.equal(schema_default(schema, '/onset/speed', { onset: { type: 'gaussian' } }), d.speed.default);
  assert.equal(schema_default(schema, '/draft/direction'), d.draft_direction.default);
  assert.equal(schema_default(schema, '/airfoil/center/1'), d.joukowski.properties.center.default[1]);
  assert.equal(schema_default(schema, '/onset/field/type'), d.onset_wind_field.properties.field.default.type);
  assert.equal(schema_default(schema, '/onset/units/speed'), d.wind_units.properties.speed.default);
  assert.equal(schema_default(schema, '/viscous/coupling'), schema.properties.viscous.properties.coupling.default);
  assert.equal(schema_default(schema, '/viscous/reynolds'), undefined, 'a required field has no default');
  assert.equal(schema_default(schema, '/onset/shear'), undefined);
  assert.equal(schema_default(schema, '/no/such/field'), undefined);
  assert.equal(control_value(0.0001), '0.0001');
  assert.equal(control_value([0, 0]), undefined);
});

test('every control index.html marks data-default="schema" has a default in the schema, and repeats no value', () => {
  const tags = [...index_html.matchAll(/<(input|select)\b[^>]*data-default="schema"[^>]*>/g)].map((m) => m[0]);
  assert.ok(tags.length >= 20, `${tags.length} controls take the schema's default`);
  for (const tag of tags) {
    const pointer = /data-pointer="([^"]+)"/.exec(tag)[1];
    const value = control_value(schema_default(schema, pointer));
    assert.notEqual(value, undefined, `${pointer} has no default in the schema: ${tag}`);
    assert.doesNotMatch(tag, /\svalue="/, `${pointer} repeats a value by hand: ${tag}`);
  }
  // The selects taking a default have an option for it.
  for (const match of index_html.matchAll(/<select id="([^"]+)"[^>]*data-default="schema"[^>]*data-pointer="([^"]+)"[\s\S]*?<\/select>/g)) {
    const value = schema_default(schema, match[2]);
    assert.match(match[0], new RegExp(`<option value="${value.replace(/[+]/g, '\\+')}"`), `${match[1]} has no option "${value}"`);
    assert.doesNotMatch(match[0], / selected>/, `${match[1]} preselects an option by hand`);
  }
});

// ------------------------------------------------------------ plot helpers

test('fixed and short_number print what a reader expects', () => {
  assert.equal(fixed(-0.00001, 4), '0.0000');
  assert.equal(fixed(0.71234, 4), '0.7123');
  assert.equal(fixed(Number.NaN, 4), '—');
  assert.equal(short_number(0), '0');
  assert.equal(short_number(1234.5678), '1235');
  assert.equal(short_number(2.5e-5), '2.50e-5');
});

test('nice_ticks covers the range with 1, 2 or 5 times a power of ten', () => {
  for (const [lo, hi, count] of [[0, 1, 10], [-1.37, 2.91, 6], [0.0021, 0.0093, 5], [-6000, 6000, 6], [3, 3, 5]]) {
    const t = nice_ticks(lo, hi, count);
    assert.ok(t.lo <= lo && t.hi >= hi, `[${t.lo}, ${t.hi}] covers [${lo}, ${hi}]`);
    const step = t.ticks[1] - t.ticks[0];
    const mantissa = step / 10 ** Math.floor(Math.log10(step) + 1e-12);
    assert.ok([1, 2, 5, 10].some((m) => Math.abs(mantissa - m) < 1e-9), `step ${step}`);
    for (let i = 1; i < t.ticks.length; i += 1) assert.ok(Math.abs(t.ticks[i] - t.ticks[i - 1] - step) < step * 1e-9);
    assert.ok(t.ticks.length <= 2 * count + 2, `${t.ticks.length} ticks for ${count} asked`);
  }
  assert.deepEqual(nice_ticks(0, 1, 10).ticks.map(nice_ticks(0, 1, 10).label).slice(0, 3), ['0.0', '0.1', '0.2']);
});

test('finite_runs splits a series at missing values; polyline_points skips them', () => {
  assert.deepEqual(finite_runs([0, 1, 2, 3, 4], [1, Number.NaN, 3, 4, 5]), [[[0, 1]], [[2, 3], [3, 4], [4, 5]]]);
  assert.deepEqual(finite_runs([], []), []);
  assert.equal(polyline_points([0, 1, 2], [0, Number.NaN, 2], (x) => x * 10, (y) => -y), '0.00,0.00 20.00,-2.00');
});

test('cp_curves gives -Cp on each surface', () => {
  const result = { surface: { upper: { x: [0, 0.5, 1], cp: [1, -0.8, 0.1] }, lower: { x: [0, 1], cp: [1, 0.2] } } };
  const c = curves.cp_curves(result);
  assert.deepEqual(c.upper, { xs: [0, 0.5, 1], ys: [-1, 0.8, -0.1] });
  assert.deepEqual(c.lower, { xs: [0, 1], ys: [-1, -0.2] });
  assert.equal(curves.cp_curves({}), null);
});

test('the polar views: Cl-α and moments always, the drag polar and Cl/Cd only with viscous drag columns', () => {
  const inviscid = { columns: ['alpha_deg', 'cl', 'cd', 'cm_le', 'cm_c4', 'status'], rows: [[0, 0.25, 0.001, -0.06, -0.05, 'ok'], [4, 0.73, 0.002, -0.18, -0.05, 'ok']] };
  const p = curves.polar_curves(inviscid);
  assert.equal(p.viscous, false);
  assert.deepEqual(p.alpha, [0, 4]);
  assert.deepEqual(p.cm_c4, [-0.05, -0.05]);
  assert.equal(p.cl_cd, undefined);
  const viscous = { columns: ['alpha_deg', 'cl', 'cd', 'cd_friction', 'cd_pressure', 'cm_le', 'cm_c4', 'status'],
    rows: [[0, 0.24, 0.0060, 0.0050, 0.0010, -0.06, -0.05, 'ok'], [4, 0.70, 0.0070, 0.0052, 0.0018, -0.18, -0.05, 'ok'], [14, null, null, null, null, null, null, 'separated']] };
  const v = curves.polar_curves(viscous);
  assert.equal(v.viscous, true);
  assert.deepEqual(v.cd.slice(0, 2), [0.006, 0.007]);
  assert.ok(Math.abs(v.cl_cd[0] - 40) < 1e-12 && Math.abs(v.cl_cd[1] - 100) < 1e-12);
  assert.ok(Number.isNaN(v.cl_cd[2]), 'no Cl/Cd without a drag number');
  // Rows that name the viscous drag cd_viscous keep cd for the inviscid one.
  const named = { columns: ['alpha_deg', 'cl', 'cd', 'cd_viscous', 'cd_friction'], rows: [[0, 0.24, 0.0001, 0.006, 0.005]] };
  assert.deepEqual(curves.polar_curves(named).cd, [0.006]);
});

test('separated_rows flags rows whose layer separates ahead of x/c 0.9 (stall), not trailing-edge separation', () => {
  assert.equal(curves.STALL_SEPARATION_X, 0.9);
  assert.equal(curves.separated_rows({ columns: ['x', 'cl_prime', 'status'], rows: [[0, 1, 'ok']] }), null);
  const by_column = { columns: ['x', 'separation', 'status'], rows: [[0, null, 'ok'], [1, 0.93, 'ok'], [2, 0.41, 'ok'], [3, 0.8999, 'ok'], [4, 0.9, 'ok']] };
  assert.deepEqual(curves.separated_rows(by_column), [false, false, true, true, false]);
  const by_side = { columns: ['alpha_deg', 'separation_upper', 'separation_lower'], rows: [[0, 0.99, 1], [12, 0.6, null], [-8, null, 0.7]] };
  assert.deepEqual(curves.separated_rows(by_side), [false, true, true]);
  const as_object = { columns: ['x', 'separation'], rows: [[0, { upper: 0.998, lower: null }], [1, { upper: 0.35, lower: 0.999 }]] };
  assert.deepEqual(curves.separated_rows(as_object), [false, true]);
  const as_text = { columns: ['x', 'separation'], rows: [[0, ''], [1, 'upper 0.42'], [2, 'upper 0.97'], [3, true]] };
  assert.deepEqual(curves.separated_rows(as_text), [false, true, false, true]);
  const by_status = { columns: ['x', 'status'], rows: [[0, 'ok'], [1, 'separated']] };
  assert.deepEqual(curves.separated_rows(by_status), [false, true]);
  // The solver's boolean verdict wins over the x/c rule.
  const verdict = { columns: ['x', 'separation_upper', 'separated'], rows: [[0, 0.5, false], [1, 0.95, true], [2, null, null]] };
  assert.deepEqual(curves.separated_rows(verdict), [false, true, false]);
});

test('table cells print numbers to 5 digits, round-off as 0, and {upper, lower} pairs by side', () => {
  assert.equal(curves.cell_text(0.123456789), '0.12346');
  assert.equal(curves.cell_text(-1.1323407489438608e-15), '0', 'zero to round-off');
  assert.equal(curves.cell_text(0.00030754), '0.00030754');
  assert.equal(curves.cell_text(12), '12');
  assert.equal(curves.cell_text(null), '—');
  assert.equal(curves.cell_text(false), 'no');
  assert.equal(curves.cell_text({ upper: 0.2039303, lower: null }), 'upper 0.20393, lower —');
});

test('column headers carry symbols and units', () => {
  const units = { alpha_deg: 'deg', cl: '1', x: 'ft', wind_u: 'kt', iterations: 'count', local_speed: 'V_air', cd_friction: '1' };
  const labels = ['alpha_deg', 'cl', 'cd', 'cm_le', 'cm_c4', 'cl_prime', 'x', 'wind_u', 'iterations', 'local_speed', 'cd_friction', 'separation', 'something_new']
    .map((name) => curves.column_label(name, units[name]));
  assert.deepEqual(labels, ['α (deg)', 'Cl', 'Cd', 'Cm_le', 'Cm_c/4', 'Cl′', 'x (ft)', 'u (kt)', 'iterations', 'q/V_air', 'Cd_f', 'x_sep/c', 'something_new']);
});

test('overlay_series: Cp of single cases, polar curves of polars, flights left out with a reason', () => {
  const single = { surface: { upper: { x: [0, 1], cp: [1, 0] }, lower: { x: [0, 1], cp: [1, 0] } } };
  const polar = { kind: 'polar', table: { columns: ['alpha_deg', 'cl', 'cm_le'], rows: [[0, 0.2, -0.05]] } };
  const out = curves.overlay_series([{ id: '1', label: 'a', result: single }, { id: '2', label: 'b', result: polar },
    { id: '3', label: 'c', result: { kind: 'flight', table: {} } }, { id: '4', label: 'd', result: null }]);
  assert.deepEqual(out.cp.map((s) => s.id), ['1']);
  assert.deepEqual(out.polar.map((s) => s.id), ['2']);
  assert.deepEqual(out.skipped.map((s) => s.id), ['3', '4']);
});

test('boundary_layer_curves of a real viscous result: Cf and H on both surfaces, transition and separation', (t) => {
  const binary = process.env.SHEARFOIL_BIN;
  if (!binary || !fs.existsSync(binary)) {
    t.skip('SHEARFOIL_BIN is not set: no real viscous result to read');
    return;
  }
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'shearfoil-unit-'));
  try {
    const file = path.join(dir, 'case.json');
    fs.writeFileSync(file, JSON.stringify({ airfoil: { type: 'naca4', code: '0012' }, panels: 160, alpha_deg: 2,
      onset: { type: 'uniform' }, viscous: { reynolds: 1e6 } }));
    const result = JSON.parse(execFileSync(binary, ['solve', file], { encoding: 'utf8' }));
    const cf = curves.boundary_layer_curves(result, 'cf');
    const h = curves.boundary_layer_curves(result, 'h');
    for (const side of ['upper', 'lower']) {
      const layer = result.viscous[side];
      assert.deepEqual(cf[side].xs, layer.x);
      assert.deepEqual(cf[side].ys, layer.cf.map((v) => (typeof v === 'number' ? v : Number.NaN)));
      assert.deepEqual(h[side].ys, layer.h.map((v) => (typeof v === 'number' ? v : Number.NaN)));
      assert.equal(cf[side].transition, result.viscous.transition[side]);
      assert.equal(cf[side].separation, result.viscous.separation[side] ?? null);
      // What the curves show is a boundary layer: the shape factor's median
      // is about 2.2-2.6 where the layer is laminar and 1.3-1.8 where it is
      // turbulent (ahead of the trailing edge's rise).
      const median = (values) => { const v = values.slice().sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
      const laminar = layer.h.filter((v, k) => layer.state[k] === 'laminar' && layer.x[k] > 0.02);
      const turbulent = layer.h.filter((v, k) => layer.state[k] === 'turbulent' && layer.x[k] < 0.9);
      assert.ok(laminar.length > 5, `${laminar.length} laminar stations on the ${side} surface`);
      assert.ok(median(laminar) > 2.0 && median(laminar) < 3.0, `${side} laminar H median ${median(laminar)}`);
      if (turbulent.length > 5) assert.ok(median(turbulent) > 1.2 && median(turbulent) < 2.0, `${side} turbulent H median ${median(turbulent)}`);
    }
    assert.equal(curves.boundary_layer_curves({ surface: {} }, 'cf'), null, 'an inviscid result has no layer');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
