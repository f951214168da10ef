// Wind fields on the page: the stored fields (listed from, fetched from and
// uploaded to /v1/windfields), the wind map of a case (the form's, redrawn
// as it is edited, or a result's) with its flight paths or station, and the
// JSON preview of the case the form would send.
import { $ } from './dom.mjs';
import { api } from './api.mjs';
import { clear_svg } from './plot.mjs';
import { length_factor, speed_factor, make_microburst, gridded_wind, draw_wind_map } from './fields.mjs';
import { build_case, update_visibility, WIND_FIELD_DEFAULT_SIZE } from './form.mjs';
import { clear_field_error } from './errors.mjs';

const WINDFIELDS_LIMIT = 50;
const REDRAW_MS = 150;          // form edits are drawn after this quiet time
const DEFAULT_CHORD_M = 3.048;  // 10 ft, the contract's default chord (schema text)

const stored_fields = new Map();  // id -> full wind-field document (GET /v1/windfields/{id})

async function stored_field(id) {
  if (stored_fields.has(id)) return stored_fields.get(id);
  const response = await api('GET', `/v1/windfields/${encodeURIComponent(id)}`);
  if (response.status !== 200 || typeof response.body !== 'object') {
    throw new Error(response.body && response.body.detail ? response.body.detail : `HTTP ${response.status}`);
  }
  stored_fields.set(id, response.body);
  return response.body;
}

// Evenly spaced stations of a flight sweep's x: a list, or {from, to, count}.
function sweep_stations(x) {
  if (Array.isArray(x)) return x.filter(Number.isFinite);
  if (!x || !Number.isFinite(x.from) || !Number.isFinite(x.to)) return [];
  const count = Math.min(2000, Math.max(1, Math.round(Number.isFinite(x.count) ? x.count : 2)));
  if (count === 1) return [x.from];
  return Array.from({ length: count }, (_, k) => x.from + ((x.to - x.from) * k) / (count - 1));
}

let wind_draw_token = 0;

// Draws the wind field of a case document (the form's, or a result's
// normalized case): the microburst sampled here, a grid given inline, or a
// stored field fetched by id; with the flight paths or the station.
export async function draw_wind_for_case(doc, source_note) {
  const token = ++wind_draw_token;
  const figure = $('#wind-figure');
  const onset = doc && doc.onset;
  if (!onset || onset.type !== 'wind_field') { figure.hidden = true; return; }
  const units = { length: (onset.units && onset.units.length) || 'm', speed: (onset.units && onset.units.speed) || 'm/s' };
  const L = length_factor(units.length), S = speed_factor(units.speed);
  const field = onset.field || { type: 'microburst' };
  const svg = $('#wind-plot');
  let made;
  let note = source_note || '';
  try {
    if (field.type === 'stored') {
      if (!field.id) { figure.hidden = false; clear_svg(svg, 'Choose a stored wind field, or upload one.'); return; }
      const stored = await stored_field(field.id);
      if (token !== wind_draw_token) return;
      made = gridded_wind(stored);
      note = `Stored field “${stored.name || field.id}” (${stored.nx} × ${stored.nz} nodes; dashed box: its extent, ` +
        `outside which the edge's wind holds). ${note}`;
    } else if (field.type === 'grid') {
      made = gridded_wind({ ...field, units });
      note = `Gridded field given in the case (dashed box: its extent). ${note}`;
    } else {
      const targets = {};
      for (const [key, factor] of [['radius', L], ['max_outflow', S], ['max_outflow_altitude', L], ['outflow_depth', L], ['x_center', L]]) {
        if (Number.isFinite(field[key])) targets[key] = field[key] * factor;
      }
      made = make_microburst(targets);
      note = `Oseguera–Bowles microburst, sampled in the browser. ${note}`;
    }
  } catch (error) {
    if (token !== wind_draw_token) return;
    figure.hidden = false;
    clear_svg(svg, `The wind field could not be read: ${error.message || error}`);
    return;
  }
  figure.hidden = false;
  if (made.error) { clear_svg(svg, `Not drawn: ${made.error}`); $('#wind-plot-source').textContent = ''; return; }
  const spec = { model: made.model, units, direction: onset.direction === '-x' ? -1 : 1 };
  const sweep = doc.sweep;
  if (sweep && sweep.type === 'flight') {
    const xs = sweep_stations(sweep.x);
    const altitudes = Array.isArray(sweep.altitudes) ? sweep.altitudes.filter(Number.isFinite) : [];
    if (xs.length) spec.paths = altitudes.map((altitude) => ({ altitude, xs }));
  } else {
    const station = onset.station || {};
    const chord = Number.isFinite(onset.chord) ? onset.chord : DEFAULT_CHORD_M / L;
    const size = doc.domain && Number.isFinite(doc.domain.size) ? doc.domain.size : Number(WIND_FIELD_DEFAULT_SIZE);
    spec.station = {
      x: Number.isFinite(station.x) ? station.x : 0,
      altitude: Number.isFinite(station.altitude) ? station.altitude : (250 * 0.3048) / L,
      square: size * chord,
    };
  }
  const drawn = draw_wind_map(svg, spec);
  svg.dataset.arrows = String(drawn.arrows);
  svg.dataset.paths = String(drawn.paths);
  $('#wind-plot-source').textContent = note.trim();
}

let redraw_timer = null;

// Redraws what follows the form (the wind field and the JSON preview) once
// the edits pause.
export function schedule_form_redraw() {
  clearTimeout(redraw_timer);
  redraw_timer = setTimeout(() => {
    const { doc } = build_case();
    $('#case-json').textContent = JSON.stringify(doc, null, 2);
    draw_wind_for_case(doc).catch(() => {});
  }, REDRAW_MS);
}

// Fills the stored-field list (newest first), keeping the selection, or
// selecting `select_id` when given.
export async function refresh_windfields(select_id) {
  const select = $('#windfield-id');
  const response = await api('GET', `/v1/windfields?limit=${WINDFIELDS_LIMIT}`);
  if (response.status !== 200 || !response.body || !Array.isArray(response.body.items)) {
    select.replaceChildren(new Option(`(the list could not be read: HTTP ${response.status})`, ''));
    return;
  }
  const keep = select_id || select.value;
  const options = response.body.items.map((item) => {
    const units = item.units || {};
    const label = `${item.name || item.id} — ${item.nx} × ${item.nz}, ${units.length || 'm'}, ${units.speed || 'm/s'}`;
    return new Option(label, String(item.id));
  });
  if (options.length === 0) options.push(new Option('(none stored yet: upload one below)', ''));
  select.replaceChildren(...options);
  if (keep && options.some((option) => option.value === keep)) select.value = keep;
  select.dataset.loaded = 'true';
}

// Sends the chosen file to POST /v1/windfields: JSON as it is (a name
// typed here replaces the file's), CSV with its units and name in the
// query. On success the new field is listed and selected.
export async function upload_windfield() {
  const error = $('#err-windfield-upload');
  const status = $('#upload-status');
  error.hidden = true;
  error.textContent = '';
  const input = $('#windfield-file');
  const file = input.files && input.files[0];
  if (!file) {
    error.textContent = 'Choose a CSV or JSON file first.';
    error.hidden = false;
    input.focus();
    return;
  }
  const button = $('#windfield-upload');
  button.disabled = true;
  status.textContent = `Uploading ${file.name}…`;
  try {
    let text = await file.text();
    const name = $('#upload-name').value.trim();
    const is_json = /\.json$/i.test(file.name) || file.type.includes('json') || text.trimStart().startsWith('{');
    let response;
    if (is_json) {
      if (name) {
        try { text = JSON.stringify({ ...JSON.parse(text), name }); } catch { /* the server reports the syntax */ }
      }
      response = await api('POST', '/v1/windfields', text, 'application/json');
    } else {
      // Units the user picked; none by default, so the server reads the CSV's
      // own "# units:" comment and otherwise uses its default (m, m/s), the
      // same rule as the API and `shearfoil windfield`.
      const query = new URLSearchParams({ name: name || file.name.replace(/\.[^.]*$/, '') });
      if ($('#upload-length').value) query.set('length', $('#upload-length').value);
      if ($('#upload-speed').value) query.set('speed', $('#upload-speed').value);
      response = await api('POST', `/v1/windfields?${query}`, text, 'text/csv');
    }
    if (response.status !== 201 && response.status !== 200) {
      status.textContent = '';
      const body = response.body && typeof response.body === 'object' ? response.body : {};
      const lines = (Array.isArray(body.errors) ? body.errors : []).map((e) => {
        const pointer = String(e.pointer ?? '');
        const line = /^\/csv\/line\/(\d+)/.exec(pointer);
        return `${line ? `line ${line[1]}` : pointer || 'file'}: ${e.message ?? 'is invalid'}`;
      });
      if (lines.length === 0) lines.push(body.detail || body.title || `HTTP ${response.status}`);
      error.textContent = '';
      lines.slice(0, 8).forEach((text_line, k) => {
        if (k) error.append(document.createElement('br'));
        error.append(text_line);
      });
      error.prepend(`${body.title || `The file was not accepted (HTTP ${response.status})`}: `);
      error.hidden = false;
      input.setAttribute('aria-invalid', 'true');
      return;
    }
    input.removeAttribute('aria-invalid');
    const stored = response.body || {};
    status.textContent = `Stored “${stored.name || stored.id}” (${stored.nx} × ${stored.nz} nodes) as ${stored.id}.`;
    $('#wind-source').value = 'stored';
    update_visibility();
    await refresh_windfields(String(stored.id));
    clear_field_error($('#windfield-id'));
    schedule_form_redraw();
  } catch (failure) {
    status.textContent = '';
    error.textContent = `Upload failed: ${failure && failure.message ? failure.message : failure}`;
    error.hidden = false;
  } finally {
    button.disabled = false;
  }
}
