// shearfoil's web page: builds a case from the form (the JSON contract of
// schema/case.schema.json), submits it to POST /v1/jobs, polls the job until
// it is terminal, and draws its result as inline SVG: for one case Cp, the
// airfoil shape, the iteration history and (output.field) the solved flow;
// for sweeps the Cl and Cm curves and the table. Wind-field cases also draw
// the field with the flight path; stored wind fields are listed from and
// uploaded to /v1/windfields. Also keeps a table of recent jobs. Plain
// JavaScript with no dependencies (plot.js and fields.js are the page's
// drawing helpers); every value from the server reaches the page through
// textContent or SVG attributes, never as markup.
'use strict';

(() => {
  const { fixed, short_number, svg_element, view_size, clear_svg, nice_ticks, draw_axes, polyline_points,
    draw_legend, finite_runs, run_points } = window.shearfoil_plot;
  const fields = window.shearfoil_fields;
  const TERMINAL = new Set(['succeeded', 'failed', 'canceled']);
  const JOBS_LIMIT = 20;
  const JOBS_REFRESH_MS = 5000;
  const POLL_FIRST_MS = 120;   // first status poll; grows to POLL_MAX_MS
  const POLL_MAX_MS = 1000;
  const FOLLOW_LIMIT_MS = 30 * 60 * 1000;  // stop polling one job after 30 min
  const WINDFIELDS_LIMIT = 50;
  const REDRAW_MS = 150;       // form edits are drawn after this quiet time
  const SOLVER_DEFAULT_SIZE = '10';     // domain size (chords) of the contract's default
  const WIND_FIELD_DEFAULT_SIZE = '50'; // ... and with a wind-field onset (the seed's square)
  const DEFAULT_CHORD_M = 3.048;        // 10 ft, the contract's default chord
  const JOUKOWSKI_PRESETS = {  // the seed's defaults (centre x, centre y, radius)
    'joukowski-symmetric': [-0.092376, 0, 1.092376],
    'joukowski-cambered': [-0.05, 0.05, 0.5],
  };

  const $ = (selector, root = document) => root.querySelector(selector);
  const $$ = (selector, root = document) => Array.from(root.querySelectorAll(selector));
  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

  // ------------------------------------------------------------ form state

  // The values that decide which parameter fields are shown; matched against
  // data-show-when="key:value1,value2" on the field containers.
  function form_state() {
    return {
      airfoil: $('#airfoil-kind').value,
      onset: $('#onset-type').value,
      draft: $('#draft-on').checked ? 'on' : 'off',
      'draft-type': $('#draft-type').value,
      reference: $('#reference-kind').value,
      'wind-source': $('#wind-source').value,
      sweep: $('#sweep-type').value,
    };
  }

  function update_visibility() {
    // A flight needs a wind field: offer it only then.
    const flight = $('#sweep-type option[value="flight"]');
    flight.disabled = $('#onset-type').value !== 'wind_field';
    if (flight.disabled && $('#sweep-type').value === 'flight') $('#sweep-type').value = 'none';
    const state = form_state();
    for (const element of $$('[data-show-when]')) {
      const [key, values] = element.dataset.showWhen.split(':');
      element.hidden = !values.split(',').includes(state[key]);
    }
    update_unit_labels();
  }

  // ------------------------------------------------------------ wind-field units

  // The unit names shown in labels, and the greyed defaults of the empty
  // microburst inputs, follow the chosen units.
  function update_unit_labels() {
    const units = { length: $('#wind-length').value, speed: $('#wind-speed').value };
    for (const span of $$('[data-unit]')) span.textContent = units[span.dataset.unit];
    for (const input of $$('input[data-default-si]')) {
      const factor = input.dataset.unitKind === 'speed' ? fields.speed_factor(units.speed) : fields.length_factor(units.length);
      input.placeholder = String(Number((Number(input.dataset.defaultSi) / factor).toPrecision(6)));
    }
  }

  // Changing a unit converts the values already entered, so the physical
  // case stays the same (6 significant digits).
  function convert_units(kind, from, to) {
    const factor_of = kind === 'speed' ? fields.speed_factor : fields.length_factor;
    const factor = factor_of(from) / factor_of(to);
    if (!(factor > 0) || factor === 1) return;
    const convert = (text) => {
      const value = Number(text.trim());
      return text.trim() === '' || !Number.isFinite(value) ? text : String(Number((value * factor).toPrecision(6)));
    };
    for (const input of $$(`input[data-unit-kind="${kind}"]`)) input.value = convert(input.value);
    if (kind === 'length') {
      for (const input of $$('input[data-unit-kind="length-list"]')) {
        input.value = input.value.split(',').map((part) => convert(part)).join(', ');
      }
    }
  }

  // The seed's 50-chord square is the default domain with a wind field; swap
  // the size when the onset type changes and the size is still the default.
  function apply_domain_default(onset_type) {
    const size = $('#domain-size');
    if (onset_type === 'wind_field' && size.value === SOLVER_DEFAULT_SIZE) size.value = WIND_FIELD_DEFAULT_SIZE;
    if (onset_type !== 'wind_field' && size.value === WIND_FIELD_DEFAULT_SIZE) size.value = SOLVER_DEFAULT_SIZE;
  }

  function apply_joukowski_preset() {
    const preset = JOUKOWSKI_PRESETS[$('#airfoil-kind').value];
    if (!preset) return;
    $('#jk-center-x').value = String(preset[0]);
    $('#jk-center-y').value = String(preset[1]);
    $('#jk-radius').value = String(preset[2]);
  }

  // Reads a number input. Empty means "not given" (the server fills its
  // default or says the field is required); text the browser cannot parse as
  // a number is reported on the field before anything is sent.
  function read_number(id, pointer, errors) {
    const input = document.getElementById(id);
    if (input.validity && input.validity.badInput) {
      errors.push({ pointer, message: 'must be a number' });
      return undefined;
    }
    const text = input.value.trim();
    if (text === '') return undefined;
    const value = Number(text);
    if (!Number.isFinite(value)) {
      errors.push({ pointer, message: 'must be a number' });
      return undefined;
    }
    return value;
  }

  // Sets object[key] = value unless value is undefined.
  function put(object, key, value) {
    if (value !== undefined) object[key] = value;
    return object;
  }

  // The case document for the current form, and any errors found on the way.
  function build_case() {
    const errors = [];
    const state = form_state();
    const doc = {};
    const name = $('#case-name').value.trim();
    if (name) doc.name = name;

    if (state.airfoil === 'naca4') {
      doc.airfoil = { type: 'naca4', code: $('#naca-code').value.trim() };
      if ($('#naca-te').value !== 'standard_closed') doc.airfoil.trailing_edge = $('#naca-te').value;
    } else if (state.airfoil === 'coordinates') {
      doc.airfoil = { type: 'coordinates', dat: $('#dat-text').value };
    } else {
      const cx = read_number('jk-center-x', '/airfoil/center/0', errors);
      const cy = read_number('jk-center-y', '/airfoil/center/1', errors);
      doc.airfoil = put({ type: 'joukowski' }, 'radius', read_number('jk-radius', '/airfoil/radius', errors));
      if (cx !== undefined || cy !== undefined) doc.airfoil.center = [cx ?? 0, cy ?? 0];
    }

    put(doc, 'panels', read_number('panels', '/panels', errors));
    put(doc, 'control_point', read_number('control-point', '/control_point', errors));
    if (state.sweep !== 'polar') put(doc, 'alpha_deg', read_number('alpha', '/alpha_deg', errors));

    if (state.onset === 'wind_field') {
      doc.onset = build_wind_onset(state, errors);
    } else {
      doc.onset = put({ type: state.onset }, 'speed', read_number('onset-speed', '/onset/speed', errors));
    }
    if (state.onset === 'linear_shear') {
      put(doc.onset, 'shear', read_number('onset-shear', '/onset/shear', errors));
    } else if (state.onset === 'gaussian') {
      put(doc.onset, 'amplitude', read_number('onset-amplitude', '/onset/amplitude', errors));
      put(doc.onset, 'width', read_number('onset-width', '/onset/width', errors));
    }

    if (state.draft === 'on' && state.onset !== 'wind_field') {
      const type = state['draft-type'];
      doc.draft = { type, direction: $('#draft-direction').value };
      put(doc.draft, 'speed', read_number('draft-speed', '/draft/speed', errors));
      if (type === 'linear') put(doc.draft, 'shear', read_number('draft-shear', '/draft/shear', errors));
      if (type === 'gaussian') {
        put(doc.draft, 'amplitude', read_number('draft-amplitude', '/draft/amplitude', errors));
        put(doc.draft, 'width', read_number('draft-width', '/draft/width', errors));
      }
    }

    const domain = {};
    put(domain, 'size', read_number('domain-size', '/domain/size', errors));
    put(domain, 'grid', read_number('domain-grid', '/domain/grid', errors));
    if (Object.keys(domain).length) doc.domain = domain;

    const iteration = {};
    put(iteration, 'max', read_number('iteration-max', '/iteration/max', errors));
    put(iteration, 'tolerance', read_number('iteration-tolerance', '/iteration/tolerance', errors));
    if (Object.keys(iteration).length) doc.iteration = iteration;

    // Station solves reference Cl' to V_air and Cl to the local speed: the
    // reference setting does not apply to wind fields.
    if (state.onset !== 'wind_field') {
      if (state.reference === 'fixed') {
        doc.reference = put({}, 'speed', read_number('reference-speed', '/reference/speed', errors));
      } else {
        doc.reference = 'stagnation_streamline';
      }
    }

    if (state.sweep === 'polar') {
      const range = {};
      put(range, 'from', read_number('polar-from', '/sweep/alpha_deg/from', errors));
      put(range, 'to', read_number('polar-to', '/sweep/alpha_deg/to', errors));
      put(range, 'step', read_number('polar-step', '/sweep/alpha_deg/step', errors));
      doc.sweep = { type: 'polar', alpha_deg: range };
    } else if (state.sweep === 'flight') {
      const x = {};
      put(x, 'from', read_number('flight-from', '/sweep/x/from', errors));
      put(x, 'to', read_number('flight-to', '/sweep/x/to', errors));
      put(x, 'count', read_number('flight-count', '/sweep/x/count', errors));
      doc.sweep = { type: 'flight', x, altitudes: read_list('flight-altitudes', '/sweep/altitudes', errors),
        compare_uniform: $('#flight-compare').checked };
    } else if ($('#output-field').checked) {
      doc.output = { field: true };
    }
    return { doc, errors };
  }

  // The wind_field onset: the field (built-in microburst, or a stored one by
  // id), units, airspeed, chord, station (not for flights: the sweep names the
  // stations), direction, interpolation and station model.
  function build_wind_onset(state, errors) {
    const onset = { type: 'wind_field' };
    if (state['wind-source'] === 'stored') {
      const id = $('#windfield-id').value;
      if (!id) errors.push({ pointer: '/onset/field/id', message: 'choose a stored wind field, or upload one' });
      onset.field = { type: 'stored', id };
    } else {
      onset.field = { type: 'microburst' };
      put(onset.field, 'radius', read_number('mb-radius', '/onset/field/radius', errors));
      put(onset.field, 'max_outflow', read_number('mb-max-outflow', '/onset/field/max_outflow', errors));
      put(onset.field, 'max_outflow_altitude', read_number('mb-max-altitude', '/onset/field/max_outflow_altitude', errors));
      put(onset.field, 'outflow_depth', read_number('mb-depth', '/onset/field/outflow_depth', errors));
      put(onset.field, 'x_center', read_number('mb-center', '/onset/field/x_center', errors));
    }
    onset.units = { length: $('#wind-length').value, speed: $('#wind-speed').value };
    put(onset, 'airspeed', read_number('airspeed', '/onset/airspeed', errors));
    put(onset, 'chord', read_number('chord', '/onset/chord', errors));
    if (state.sweep !== 'flight') {
      const station = {};
      put(station, 'x', read_number('station-x', '/onset/station/x', errors));
      put(station, 'altitude', read_number('station-altitude', '/onset/station/altitude', errors));
      if (Object.keys(station).length) onset.station = station;
    }
    onset.direction = $('#direction').value;
    onset.interpolation = $('#interpolation').value;
    onset.model = $('#station-model').value;
    return onset;
  }

  // A comma- (or space-) separated list of numbers; an entry that is not a
  // number is reported at its index (pointer/k).
  function read_list(id, pointer, errors) {
    const parts = document.getElementById(id).value.split(/[\s,;]+/).filter((part) => part !== '');
    return parts.map((part, k) => {
      const value = Number(part);
      if (!Number.isFinite(value)) errors.push({ pointer: `${pointer}/${k}`, message: `"${part}" is not a number` });
      return Number.isFinite(value) ? value : part;
    });
  }

  // ------------------------------------------------------------ errors

  function clear_errors() {
    for (const element of $$('.field-error')) {
      element.hidden = true;
      element.textContent = '';
    }
    for (const input of $$('[aria-invalid="true"]')) input.removeAttribute('aria-invalid');
    const general = $('#general-error');
    general.hidden = true;
    general.textContent = '';
  }

  function clear_field_error(input) {
    const pointer = input.dataset.pointer;
    if (pointer === undefined) return;
    input.removeAttribute('aria-invalid');
    for (const element of $$('.field-error')) {
      if (element.dataset.pointer === pointer) {
        element.hidden = true;
        element.textContent = '';
      }
    }
  }

  // The visible error element for a JSON pointer: the one with exactly that
  // pointer, or else the nearest ancestor pointer that has one
  // ("/airfoil/points/3" lands on "/airfoil/points" or "/airfoil").
  function error_element_for(pointer) {
    let candidate = pointer;
    while (candidate !== '') {
      const element = $$('.field-error').find((e) => e.dataset.pointer === candidate &&
        e.parentElement && !e.parentElement.closest('[hidden]'));
      if (element) return { element, matched: candidate };
      candidate = candidate.slice(0, candidate.lastIndexOf('/'));
    }
    return null;
  }

  function normalise_pointer(pointer) {
    let p = String(pointer ?? '');
    if (p.startsWith('#')) p = p.slice(1);
    if (p === '/') p = '';
    if (p !== '' && !p.startsWith('/')) p = '/' + p;
    return p;
  }

  // Puts each {pointer, message} next to its field; returns those that fit
  // no field, for the general error area.
  function show_field_errors(errors) {
    const unplaced = [];
    let first_input = null;
    for (const error of errors) {
      const pointer = normalise_pointer(error.pointer);
      const message = String(error.message ?? error.detail ?? 'is invalid');
      const target = pointer === '' ? null : error_element_for(pointer);
      if (!target) {
        unplaced.push(pointer ? `${pointer}: ${message}` : message);
        continue;
      }
      const rest = pointer.slice(target.matched.length + 1);
      const line = document.createElement('span');
      line.textContent = rest ? `${rest}: ${message}` : message;
      if (target.element.childNodes.length) target.element.append(document.createElement('br'));
      target.element.append(line);
      target.element.hidden = false;
      const input = $$('[data-pointer]:not(.field-error)').find((e) => e.dataset.pointer === target.matched);
      if (input) {
        input.setAttribute('aria-invalid', 'true');
        first_input = first_input || input;
      }
    }
    if (first_input) first_input.focus({ preventScroll: false });
    return unplaced;
  }

  function show_general_error(title, lines = []) {
    const general = $('#general-error');
    general.textContent = '';
    const heading = document.createElement('strong');
    heading.textContent = title;
    general.append(heading);
    if (lines.length) {
      const list = document.createElement('ul');
      for (const text of lines) {
        const item = document.createElement('li');
        item.textContent = text;
        list.append(item);
      }
      general.append(list);
    }
    general.hidden = false;
  }

  // Shows an unsuccessful API answer: field errors of a problem+json body
  // beside their inputs, everything else in the general area.
  function show_problem(response, what) {
    const body = response.body && typeof response.body === 'object' ? response.body : {};
    const field_errors = Array.isArray(body.errors) ? body.errors : [];
    const unplaced = show_field_errors(field_errors);
    if (response.status === 401) {
      show_general_error('This server needs an API token: enter it under "Connection".', unplaced);
      return;
    }
    if (unplaced.length || field_errors.length === 0) {
      const title = body.title || `${what} failed (HTTP ${response.status})`;
      const lines = [];
      if (body.detail) lines.push(String(body.detail));
      else if (typeof response.body === 'string' && response.body.trim()) lines.push(response.body.trim().slice(0, 300));
      show_general_error(title, lines.concat(unplaced));
    }
  }

  // ------------------------------------------------------------ HTTP

  // One request to the API; resolves to {status, headers, body} where body is
  // parsed JSON when the answer is JSON. A body is sent as JSON, unless
  // content_type is given: then it is sent as it is (an uploaded file).
  // Rejects only on network failure.
  async function api(method, path, body, content_type) {
    const headers = { Accept: 'application/json, application/problem+json' };
    const token = $('#api-token').value.trim();
    if (token) headers.Authorization = `Bearer ${token}`;
    const init = { method, headers, cache: 'no-store' };
    if (body !== undefined) {
      headers['Content-Type'] = content_type || 'application/json';
      init.body = content_type ? body : JSON.stringify(body);
    }
    const response = await fetch(path, init);
    const text = await response.text();
    let parsed = text;
    const type = response.headers.get('Content-Type') || '';
    if (type.includes('json') && text) {
      try { parsed = JSON.parse(text); } catch { parsed = text; }
    }
    return { status: response.status, headers: response.headers, body: parsed };
  }

  function link_href(links, name, fallback) {
    const link = links && links[name];
    if (typeof link === 'string') return link;
    if (link && typeof link.href === 'string') return link.href;
    return fallback;
  }

  // ------------------------------------------------------------ formatting


  function format_time(value) {
    if (value === undefined || value === null || value === '') return '';
    let date;
    if (typeof value === 'number') date = new Date(value < 1e12 ? value * 1000 : value);
    else date = new Date(value);
    if (Number.isNaN(date.getTime())) return String(value);
    const today = new Date().toDateString() === date.toDateString();
    return today ? date.toLocaleTimeString() : date.toLocaleString();
  }

  function error_text(error) {
    if (!error) return '';
    if (typeof error === 'string') return error;
    return String(error.message || error.detail || error.title || JSON.stringify(error));
  }

  // ------------------------------------------------------------ SVG drawing

  // Cp along the chord for both surfaces, -Cp upward.
  function draw_cp(svg, surface) {
    svg.textContent = '';
    const upper = surface && surface.upper;
    const lower = surface && surface.lower;
    if (!upper || !lower) { clear_svg(svg, 'No surface data in the result.'); return; }
    const minus_cp = (cp) => cp.map((v) => -v);
    const values = minus_cp(upper.cp).concat(minus_cp(lower.cp)).filter(Number.isFinite);
    const xs = upper.x.concat(lower.x).filter(Number.isFinite);
    const { width, height } = view_size(svg);
    const frame = {
      left: 58, top: 14, width: width - 58 - 16, height: height - 14 - 46,
      x: nice_ticks(Math.min(0, ...xs), Math.max(1, ...xs), 10),
      y: nice_ticks(Math.min(...values), Math.max(...values), 6),
      x_title: 'x/c', y_title: '−C_p',
    };
    const { sx, sy } = draw_axes(svg, frame);
    if (frame.y.lo < 0 && frame.y.hi > 0) {
      svg.append(svg_element('line', { x1: frame.left, x2: frame.left + frame.width, y1: sy(0), y2: sy(0), class: 'zero-line' }));
    }
    const series = [
      { data: lower, cls: 'lower', label: 'Lower surface' },
      { data: upper, cls: 'upper', label: 'Upper surface' },
    ];
    for (const s of series) {
      const ys = minus_cp(s.data.cp);
      svg.append(svg_element('polyline', { points: polyline_points(s.data.x, ys, sx, sy), class: `series ${s.cls}` }));
      const markers = svg_element('g', { class: `${s.cls} marker` });
      const stride = Math.max(1, Math.ceil(s.data.x.length / 60));
      for (let i = 0; i < s.data.x.length; i += stride) {
        if (Number.isFinite(s.data.x[i]) && Number.isFinite(ys[i])) markers.append(svg_element('circle', { cx: sx(s.data.x[i]), cy: sy(ys[i]), r: 2 }));
      }
      svg.append(markers);
    }
    draw_legend(svg, frame.left + frame.width - 132, frame.top + 20,
      [{ cls: 'upper', label: 'Upper surface' }, { cls: 'lower', label: 'Lower surface' }]);
  }

  // The paneled airfoil, drawn to equal scale in x and y.
  function draw_shape(svg, panels) {
    svg.textContent = '';
    const xs = panels && panels.nodes_x;
    const ys = panels && panels.nodes_y;
    if (!Array.isArray(xs) || !Array.isArray(ys) || xs.length < 3) { clear_svg(svg, 'No panel nodes in the result.'); return; }
    const { width, height } = view_size(svg);
    const left = 48, right = 12, top = 12, bottom = 40;
    const plot_w = width - left - right, plot_h = height - top - bottom;
    const x_lo = Math.min(...xs), x_hi = Math.max(...xs), y_lo = Math.min(...ys), y_hi = Math.max(...ys);
    const x_ticks = nice_ticks(Math.min(0, x_lo), Math.max(1, x_hi), 5);
    const scale = plot_w / (x_ticks.hi - x_ticks.lo);  // pixels per chord, both axes
    const y_mid = (y_lo + y_hi) / 2, half = plot_h / scale / 2;
    const step = x_ticks.ticks[1] - x_ticks.ticks[0];
    const y_ticks = [];
    for (let t = Math.ceil((y_mid - half) / step) * step; t <= y_mid + half + 1e-9; t += step) y_ticks.push(t);
    const frame = {
      left, top, width: plot_w, height: plot_h,
      x: x_ticks,
      y: { lo: y_mid - half, hi: y_mid + half, ticks: y_ticks, label: x_ticks.label },
      x_title: 'x/c', y_title: 'y/c',
    };
    const { sx, sy } = draw_axes(svg, frame);
    svg.append(svg_element('line', { x1: sx(0), x2: sx(1), y1: sy(0), y2: sy(0), class: 'chord-line' }));
    svg.append(svg_element('polygon', { points: polyline_points(xs, ys, sx, sy), class: 'airfoil' }));
    const nodes = svg_element('g', { class: 'nodes' });
    for (let i = 0; i < xs.length; i += 1) nodes.append(svg_element('circle', { cx: sx(xs[i]), cy: sy(ys[i]), r: 1.3 }));
    svg.append(nodes);
    svg.append(svg_element('text', { x: left + plot_w - 4, y: top + 16, 'text-anchor': 'end', class: 'plot-note' },
      `${xs.length - 1} panels`));
  }

  // Residual of the rotational iteration per iteration, log scale.
  function draw_history(svg, history, tolerance) {
    svg.textContent = '';
    const points = (Array.isArray(history) ? history : []).map((r, i) => [i + 1, r]).filter(([, r]) => Number.isFinite(r) && r > 0);
    if (points.length === 0) {
      clear_svg(svg, 'No iteration: constant onset vorticity needs none.');
      return;
    }
    const { width, height } = view_size(svg);
    const logs = points.map(([, r]) => Math.log10(r));
    if (Number.isFinite(tolerance) && tolerance > 0) logs.push(Math.log10(tolerance));
    let lo = Math.floor(Math.min(...logs)), hi = Math.ceil(Math.max(...logs));
    if (hi === lo) hi = lo + 1;
    const decade_step = Math.max(1, Math.ceil((hi - lo) / 6));
    const y_ticks = [];
    for (let d = lo; d <= hi; d += decade_step) y_ticks.push(d);
    const frame = {
      left: 56, top: 12, width: width - 56 - 14, height: height - 12 - 42,
      x: nice_ticks(1, Math.max(2, points.length), Math.min(6, Math.max(1, points.length - 1))),
      y: { lo, hi, ticks: y_ticks, log: true },
      x_title: 'iteration', y_title: 'max |Δγ|',
    };
    frame.x.label = (v) => String(Math.round(v));
    const { sx, sy } = draw_axes(svg, frame);
    if (Number.isFinite(tolerance) && tolerance > 0) {
      svg.append(svg_element('line', { x1: frame.left, x2: frame.left + frame.width, y1: sy(tolerance), y2: sy(tolerance), class: 'tolerance-line' }));
      svg.append(svg_element('text', { x: frame.left + frame.width - 4, y: sy(tolerance) - 4, 'text-anchor': 'end', class: 'plot-note' }, 'tolerance'));
    }
    svg.append(svg_element('polyline', { points: polyline_points(points.map((p) => p[0]), points.map((p) => p[1]), sx, sy), class: 'series residual' }));
    const markers = svg_element('g', { class: 'residual marker' });
    for (const [i, r] of points) markers.append(svg_element('circle', { cx: sx(i), cy: sy(r), r: 2.2 }));
    svg.append(markers);
  }

  // ------------------------------------------------------------ results

  const COEFFICIENT_IDS = ['cl', 'cd', 'cm-le', 'cm-c4', 'zero-lift', 'u-upstream', 'converged', 'iterations'];
  const STATION_IDS = ['cl-prime', 'cm-le-prime', 'cm-c4-prime', 'flow-angle', 'wind-u', 'wind-w', 'local-speed', 'station-where'];

  let shown_result = null;  // {job_id, result} of the result on the panel (for redraws)

  // Which result views are visible: kind is "single", "station", "polar",
  // "flight", or null (nothing shown yet).
  function show_views(kind) {
    const sweep = kind === 'polar' || kind === 'flight';
    $('#coefficients').hidden = sweep;
    $('#single-plots').hidden = sweep;
    $('#station-values').hidden = kind !== 'station';
    $('#sweep-section').hidden = !sweep;
    if (kind) $('.result-panel').dataset.kind = kind;
    else delete $('.result-panel').dataset.kind;
  }

  function clear_result(message) {
    for (const id of COEFFICIENT_IDS.concat(STATION_IDS)) {
      const element = document.getElementById(id);
      element.textContent = '—';
      delete element.dataset.value;
    }
    $('#result-note').textContent = '';
    $('#single-links').hidden = true;
    clear_svg($('#cp-plot'), message);
    clear_svg($('#shape-plot'));
    clear_svg($('#history-plot'));
    clear_svg($('#sweep-cl-plot'));
    clear_svg($('#sweep-cm-plot'));
    clear_svg($('#flow-plot'));
    $('#flow-figure').hidden = true;
    $('#sweep-table thead').replaceChildren();
    $('#sweep-table tbody').replaceChildren();
    $('#sweep-legend').replaceChildren();
    show_views(null);
    shown_result = null;
    delete $('.result-panel').dataset.job;
  }

  function set_value(id, text, value) {
    const element = document.getElementById(id);
    element.textContent = text;
    if (value !== undefined) element.dataset.value = String(value);
  }

  function result_kind(result) {
    if (result.kind === 'polar' || result.kind === 'flight') return result.kind;
    return result.station ? 'station' : 'single';
  }

  function render_result(job_id, result, links) {
    const kind = result_kind(result);
    show_views(kind);
    shown_result = { job_id, result };
    if (kind === 'polar' || kind === 'flight') render_sweep(job_id, result, kind, links);
    else render_single(job_id, result, kind, links);
    const onset = result.case && result.case.onset;
    if (onset && onset.type === 'wind_field') draw_wind_for_case(result.case, `Drawn for job ${job_id}.`);
    else schedule_form_redraw();
    for (const svg of $$('.result-panel svg')) svg.dataset.job = String(job_id);
    $('.result-panel').dataset.job = String(job_id);
  }

  function render_single(job_id, result, kind, links) {
    const base = `/v1/jobs/${encodeURIComponent(job_id)}`;
    $('#cp-csv').href = link_href(links, 'cp_csv', `${base}/cp?format=csv`);
    $('#cp-csv').setAttribute('download', `job-${job_id}-cp.csv`);
    $('#cp-svg').href = link_href(links, 'cp_svg', `${base}/cp.svg`);
    $('#shape-dat').href = link_href(links, 'shape_dat', `${base}/shape.dat`);
    $('#shape-dat').setAttribute('download', `job-${job_id}.dat`);
    $('#single-links').hidden = false;
    set_value('cl', fixed(result.cl, 4), result.cl);
    set_value('cd', fixed(result.cd, 4), result.cd);
    set_value('cm-le', fixed(result.cm_le, 4), result.cm_le);
    set_value('cm-c4', fixed(result.cm_c4, 4), result.cm_c4);
    set_value('zero-lift', `${fixed(result.zero_lift_angle_deg, 3)}°`, result.zero_lift_angle_deg);
    const reference = result.reference || {};
    set_value('u-upstream', short_number(reference.u_upstream), reference.u_upstream);
    set_value('converged', result.converged === true ? 'yes' : result.converged === false ? 'no' : '—');
    set_value('iterations', Number.isFinite(result.iterations) ? String(result.iterations) : '—', result.iterations);
    const parts = [];
    if (kind === 'station') {
      const station = result.station;
      const units = (result.case && result.case.onset && result.case.onset.units) || {};
      const speed = units.speed || 'm/s', length = units.length || 'm';
      set_value('cl-prime', fixed(station.cl_prime, 4), station.cl_prime);
      set_value('cm-le-prime', fixed(station.cm_le_prime, 4), station.cm_le_prime);
      set_value('cm-c4-prime', fixed(station.cm_c4_prime, 4), station.cm_c4_prime);
      set_value('flow-angle', `${fixed(station.flow_angle_deg, 3)}°`, station.flow_angle_deg);
      set_value('wind-u', `${short_number(station.wind_u)} ${speed}`, station.wind_u);
      set_value('wind-w', `${short_number(station.wind_w)} ${speed}`, station.wind_w);
      set_value('local-speed', fixed(station.local_speed, 4), station.local_speed);
      set_value('station-where', `x ${short_number(station.x)}, z ${short_number(station.altitude)} ${length}`);
      parts.push('Cl′ and Cm′ are referenced to the airspeed V_air (normal to the path); Cl, Cd and Cm to the local speed at the square\'s centre (normal to the local wind).');
    } else if (reference.kind === 'fixed' || reference.kind === 'speed') {
      parts.push(`Cp referred to the fixed speed ${short_number(reference.speed)}.`);
    } else if (reference.speed !== undefined) {
      parts.push(`Cp referred to U(y∞) = ${short_number(reference.speed)} on the stagnation streamline` +
        (Number.isFinite(reference.y_upstream) ? `, y∞ = ${short_number(reference.y_upstream)} chords.` : '.'));
    }
    if (result.converged === false) parts.push('The iteration did not converge: the coefficients are those of the last iterate.');
    if (result.status && result.status !== 'ok' && result.status !== 'not_converged') {
      parts.push(`Solver status ${result.status}${result.message ? `: ${result.message}` : ''}.`);
    }
    $('#result-note').textContent = parts.join(' ');

    const tolerance = result.case && result.case.iteration ? result.case.iteration.tolerance : undefined;
    draw_cp($('#cp-plot'), result.surface);
    draw_shape($('#shape-plot'), result.panels);
    draw_history($('#history-plot'), result.residual_history, tolerance);
    draw_flow(result);
  }

  // The solved flow, when the result carries the grid field.
  function draw_flow(result) {
    const field = result.field;
    const usable = field && Number.isInteger(field.n) && field.n >= 2 && Array.isArray(field.x) &&
      field.x.length === field.n * field.n && Array.isArray(field.u) && Array.isArray(field.vorticity);
    $('#flow-figure').hidden = !usable;
    if (!usable) return;
    const drawn = fields.draw_flow_map($('#flow-plot'), field, result.panels, $('#flow-zoom').value);
    $('#flow-plot').dataset.streamlines = String(drawn.streamlines);
  }

  // ------------------------------------------------------------ sweeps

  // The table's column `name` as numbers (null -> NaN), or null when absent.
  function column(table, name) {
    const index = table.columns.indexOf(name);
    if (index < 0) return null;
    return table.rows.map((row) => (typeof row[index] === 'number' ? row[index] : Number.NaN));
  }

  // Curves on a linear frame: series [{xs, ys, cls, dashed}], split at
  // missing values; a dashed zero line when zero is inside.
  function draw_curves(svg, x_title, y_title, series) {
    svg.textContent = '';
    const xs = series.flatMap((s) => s.xs).filter(Number.isFinite);
    const ys = series.flatMap((s) => s.ys).filter(Number.isFinite);
    if (xs.length === 0 || ys.length === 0) { clear_svg(svg, 'No solved rows to plot.'); return 0; }
    const { width, height } = view_size(svg);
    const frame = {
      left: 60, top: 12, width: width - 60 - 14, height: height - 12 - 46,
      x: nice_ticks(Math.min(...xs), Math.max(...xs), 6), y: nice_ticks(Math.min(...ys), Math.max(...ys), 5),
      x_title, y_title,
    };
    const { sx, sy } = draw_axes(svg, frame);
    if (frame.y.lo < 0 && frame.y.hi > 0) {
      svg.append(svg_element('line', { x1: frame.left, x2: frame.left + frame.width, y1: sy(0), y2: sy(0), class: 'zero-line' }));
    }
    let drawn = 0;
    for (const s of series) {
      for (const run of finite_runs(s.xs, s.ys)) {
        svg.append(svg_element('polyline', { points: run_points(run, sx, sy), class: `series ${s.cls}${s.dashed ? ' dashed' : ''}` }));
        drawn += 1;
      }
      if (!s.dashed) {
        const markers = svg_element('g', { class: `${s.cls} marker` });
        for (let i = 0; i < s.xs.length; i += 1) {
          if (Number.isFinite(s.xs[i]) && Number.isFinite(s.ys[i])) markers.append(svg_element('circle', { cx: sx(s.xs[i]), cy: sy(s.ys[i]), r: 2 }));
        }
        svg.append(markers);
      }
    }
    return drawn;
  }

  function legend_item(cls, dashed, text) {
    const item = document.createElement('li');
    const swatch = document.createElement('span');
    swatch.className = `swatch ${cls}${dashed ? ' dashed' : ''}`;
    swatch.setAttribute('aria-hidden', 'true');
    item.append(swatch, text);
    return item;
  }

  function render_sweep(job_id, result, kind, links) {
    const table = result.table && Array.isArray(result.table.columns) && Array.isArray(result.table.rows)
      ? result.table : { columns: [], rows: [], units: {} };
    const units = table.units || {};
    const legend = [];
    let curves = 0;
    if (kind === 'flight') {
      const length = units.x || units.altitude || '';
      const x = column(table, 'x') || [], altitude = column(table, 'altitude') || [];
      const altitudes = [...new Set(altitude.filter(Number.isFinite))];
      const lift = [], moment = [];
      altitudes.forEach((a, k) => {
        const rows = altitude.map((v, i) => (v === a ? i : -1)).filter((i) => i >= 0);
        const pick = (values) => (values ? rows.map((i) => values[i]) : null);
        const xs = pick(x), cls = `series-${k % 6}`;
        const label = `${short_number(a)} ${length}`.trim();
        lift.push({ xs, ys: pick(column(table, 'cl_prime')) || [], cls });
        moment.push({ xs, ys: pick(column(table, 'cm_le_prime')) || [], cls });
        const lift_uniform = pick(column(table, 'cl_prime_uniform')), moment_uniform = pick(column(table, 'cm_le_prime_uniform'));
        if (lift_uniform) lift.push({ xs, ys: lift_uniform, cls, dashed: true });
        if (moment_uniform) moment.push({ xs, ys: moment_uniform, cls, dashed: true });
        legend.push(legend_item(cls, false, `altitude ${label}`));
      });
      if (table.columns.includes('cl_prime_uniform')) legend.push(legend_item('series-neutral', true, 'uniform centre wind (no shear)'));
      const x_title = `x (${length})`;
      curves += draw_curves($('#sweep-cl-plot'), x_title, 'Cl′', lift);
      curves += draw_curves($('#sweep-cm-plot'), x_title, 'Cm,le′', moment);
      $('#sweep-heading').textContent = `Flight: ${altitudes.length} altitude${altitudes.length === 1 ? '' : 's'}, ${table.rows.length} stations in all`;
      $('#sweep-cl-caption').textContent = 'Lift coefficient Cl′ (referenced to V_air) along the path, one curve per altitude.';
      $('#sweep-cm-caption').textContent = 'Leading-edge moment coefficient Cm,le′ (referenced to V_air) along the path.';
    } else {
      const alpha = column(table, 'alpha_deg') || [];
      const lift_name = table.columns.includes('cl') ? 'cl' : 'cl_prime';
      curves += draw_curves($('#sweep-cl-plot'), 'α (degrees)', 'Cl', [{ xs: alpha, ys: column(table, lift_name) || [], cls: 'series-0' }]);
      const moments = [{ xs: alpha, ys: column(table, 'cm_le') || [], cls: 'series-1' }];
      if (table.columns.includes('cm_c4')) moments.push({ xs: alpha, ys: column(table, 'cm_c4'), cls: 'series-2' });
      curves += draw_curves($('#sweep-cm-plot'), 'α (degrees)', 'Cm', moments);
      legend.push(legend_item('series-0', false, 'Cl'), legend_item('series-1', false, 'Cm,le'));
      if (moments.length > 1) legend.push(legend_item('series-2', false, 'Cm,c/4'));
      $('#sweep-heading').textContent = `α polar: ${table.rows.length} angles`;
      $('#sweep-cl-caption').textContent = 'Lift coefficient against the angle of attack (Cl–α).';
      $('#sweep-cm-caption').textContent = 'Moment coefficients about the leading edge and the quarter chord (Cm–α).';
    }
    $('#sweep-legend').replaceChildren(...legend);
    $('#sweep-section').dataset.curves = String(curves);
    render_table(table);
    const base = `/v1/jobs/${encodeURIComponent(job_id)}`;
    $('#table-csv').href = link_href(links, 'table_csv', `${base}/table?format=csv`);
    $('#table-csv').setAttribute('download', `job-${job_id}.csv`);
    $('#plot-svg').href = link_href(links, 'plot_svg', `${base}/plot.svg`);
    const failed = Number.isFinite(result.failed_rows) ? result.failed_rows : 0;
    const notes = [];
    if (result.status === 'canceled') notes.push('The sweep was canceled: the rows solved before that are shown, the rest are marked canceled.');
    else if (result.status && result.status !== 'ok') notes.push(`Status ${result.status}${result.message ? `: ${result.message}` : ''}.`);
    if (failed > 0) notes.push(`${failed} of ${table.rows.length} solves failed; their rows are marked and their numbers left empty.`);
    $('#result-note').textContent = notes.join(' ');
  }

  // The table as the API gives it: header "name (unit)", numbers to 5
  // significant digits (the CSV has them all), failed rows marked.
  function render_table(table) {
    const units = table.units || {};
    const head = document.createElement('tr');
    for (const name of table.columns) {
      const cell = document.createElement('th');
      cell.scope = 'col';
      const unit = units[name];
      cell.textContent = unit && unit !== '1' && unit !== 'count' ? `${name} (${unit})` : name;
      head.append(cell);
    }
    const status_index = table.columns.indexOf('status');
    const rows = table.rows.map((values) => {
      const row = document.createElement('tr');
      if (status_index >= 0 && values[status_index] !== 'ok') row.className = 'failed-row';
      for (const value of values) {
        const cell = document.createElement('td');
        if (typeof value === 'number') cell.textContent = Number.isInteger(value) ? String(value) : String(Number(value.toPrecision(5)));
        else if (typeof value === 'boolean') cell.textContent = value ? 'yes' : 'no';
        else if (value === null || value === undefined) cell.textContent = '—';
        else cell.textContent = String(value);
        row.append(cell);
      }
      return row;
    });
    $('#sweep-table thead').replaceChildren(head);
    $('#sweep-table tbody').replaceChildren(...rows);
  }

  // Links to the API need the token when the server has one: fetch with it
  // and hand the browser the bytes; without a token the link works as is.
  async function open_api_link(event) {
    const token = $('#api-token').value.trim();
    const anchor = event.currentTarget;
    if (!token || anchor.getAttribute('href') === '#') return;
    event.preventDefault();
    const response = await fetch(anchor.href, { headers: { Authorization: `Bearer ${token}` }, cache: 'no-store' });
    if (!response.ok) {
      show_general_error(`Reading ${anchor.textContent} failed (HTTP ${response.status})`);
      return;
    }
    const url = URL.createObjectURL(await response.blob());
    const temporary = document.createElement('a');
    temporary.href = url;
    if (anchor.hasAttribute('download')) temporary.download = anchor.getAttribute('download');
    else temporary.target = '_blank';
    temporary.click();
    setTimeout(() => URL.revokeObjectURL(url), 60000);
  }

  // ------------------------------------------------------------ wind fields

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
  async function draw_wind_for_case(doc, source_note) {
    const token = ++wind_draw_token;
    const figure = $('#wind-figure');
    const onset = doc && doc.onset;
    if (!onset || onset.type !== 'wind_field') { figure.hidden = true; return; }
    const units = { length: (onset.units && onset.units.length) || 'm', speed: (onset.units && onset.units.speed) || 'm/s' };
    const L = fields.length_factor(units.length), S = fields.speed_factor(units.speed);
    const field = onset.field || { type: 'microburst' };
    const svg = $('#wind-plot');
    let made;
    let note = source_note || '';
    try {
      if (field.type === 'stored') {
        if (!field.id) { figure.hidden = false; clear_svg(svg, 'Choose a stored wind field, or upload one.'); return; }
        const stored = await stored_field(field.id);
        if (token !== wind_draw_token) return;
        made = fields.gridded_wind(stored);
        note = `Stored field “${stored.name || field.id}” (${stored.nx} × ${stored.nz} nodes; dashed box: its extent, ` +
          `outside which the edge's wind holds). ${note}`;
      } else if (field.type === 'grid') {
        made = fields.gridded_wind({ ...field, units });
        note = `Gridded field given in the case (dashed box: its extent). ${note}`;
      } else {
        const targets = {};
        for (const [key, factor] of [['radius', L], ['max_outflow', S], ['max_outflow_altitude', L], ['outflow_depth', L], ['x_center', L]]) {
          if (Number.isFinite(field[key])) targets[key] = field[key] * factor;
        }
        made = fields.make_microburst(targets);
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
    const drawn = fields.draw_wind_map(svg, spec);
    svg.dataset.arrows = String(drawn.arrows);
    svg.dataset.paths = String(drawn.paths);
    $('#wind-plot-source').textContent = note.trim();
  }

  let redraw_timer = null;

  // Redraws what follows the form (the wind field and the JSON preview) once
  // the edits pause.
  function schedule_form_redraw() {
    clearTimeout(redraw_timer);
    redraw_timer = setTimeout(() => {
      const { doc } = build_case();
      $('#case-json').textContent = JSON.stringify(doc, null, 2);
      draw_wind_for_case(doc).catch(() => {});
    }, REDRAW_MS);
  }

  // Fills the stored-field list (newest first), keeping the selection, or
  // selecting `select_id` when given.
  async function refresh_windfields(select_id) {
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
  async function upload_windfield() {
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
        const query = new URLSearchParams({ length: $('#upload-length').value, speed: $('#upload-speed').value,
          name: name || file.name.replace(/\.[^.]*$/, '') });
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

  // ------------------------------------------------------------ following a job

  let follow_token = 0;   // raised whenever a newer job takes over the result panel
  let max_iterations = null;

  function render_status(job) {
    const status = String(job.status || 'unknown');
    const words = [`Job ${job.id}: ${status}`];
    const progress = job.progress || null;
    const bar = $('#progress');
    if (status === 'running' && progress && Number.isFinite(progress.done) && Number.isFinite(progress.total)) {
      // A sweep: stations or angles done of all.
      words.push(`${progress.done} of ${progress.total} ${progress.unit || 'solves'} done`);
      if (progress.total > 0) {
        bar.max = progress.total;
        bar.value = Math.min(progress.done, progress.total);
      } else {
        bar.removeAttribute('value');
      }
      bar.hidden = false;
      bar.dataset.done = String(progress.done);
      bar.dataset.total = String(progress.total);
    } else if (status === 'running' && progress && Number.isFinite(progress.iteration)) {
      let text = `iteration ${progress.iteration}`;
      if (Number.isFinite(progress.residual)) text += `, max |Δγ| ${progress.residual.toExponential(2)}`;
      words.push(text);
      const max = Number.isFinite(progress.max_iterations) ? progress.max_iterations : max_iterations;
      if (Number.isFinite(max) && max > 0) {
        bar.max = max;
        bar.value = Math.min(progress.iteration, max);
      } else {
        bar.removeAttribute('value');
      }
      bar.hidden = false;
    } else if (status === 'running' || status === 'queued') {
      bar.removeAttribute('value');
      bar.hidden = false;
    } else {
      bar.hidden = true;
    }
    if (status === 'failed' && job.error) words.push(error_text(job.error));
    if (job.cancel_requested && !TERMINAL.has(status)) words.push('cancel requested');
    const cancel = $('#cancel');
    cancel.hidden = TERMINAL.has(status);
    cancel.disabled = Boolean(job.cancel_requested);
    cancel.dataset.href = link_href(job.links, 'cancel', `/v1/jobs/${encodeURIComponent(job.id)}/cancel`);
    if (Number.isFinite(job.attempts) && job.attempts > 1) words.push(`attempt ${job.attempts}`);
    const element = $('#status');
    element.textContent = words.join(' — ');
    element.dataset.state = status;
  }

  // Polls one job until it is terminal (or a newer job takes over), then
  // shows its result or its error.
  async function follow(job_id, links) {
    const token = ++follow_token;
    const status_path = link_href(links, 'self', `/v1/jobs/${encodeURIComponent(job_id)}`);
    let result_path = link_href(links, 'result', `/v1/jobs/${encodeURIComponent(job_id)}/result`);
    const deadline = Date.now() + FOLLOW_LIMIT_MS;
    let delay = POLL_FIRST_MS;
    let job = null;
    let last_status = null;
    for (;;) {
      const response = await api('GET', status_path);
      if (token !== follow_token) return;
      if (response.status !== 200 || typeof response.body !== 'object') {
        show_problem(response, `Reading job ${job_id}`);
        $('#progress').hidden = true;
        $('#cancel').hidden = true;
        return;
      }
      job = response.body;
      render_status(job);
      if (job.status !== last_status) {
        if (last_status !== null) refresh_jobs();
        last_status = job.status;
      }
      if (TERMINAL.has(job.status)) break;
      if (Date.now() > deadline) {
        show_general_error(`Stopped following job ${job_id} after 30 minutes; choose it in "Recent jobs" to look again.`);
        return;
      }
      await sleep(delay);
      if (token !== follow_token) return;
      delay = Math.min(POLL_MAX_MS, delay * 1.5);
    }
    refresh_jobs();
    $('#cancel').hidden = true;
    if (job.status === 'failed') {
      clear_result('The job failed: no result.');
      return;
    }
    result_path = link_href(job.links, 'result', result_path);
    const response = await api('GET', result_path);
    if (token !== follow_token) return;
    if (job.status === 'canceled' && (response.status !== 200 || typeof response.body !== 'object')) {
      // A canceled single case has no result; a canceled sweep keeps its rows.
      clear_result('The job was canceled: no result.');
      return;
    }
    if (response.status !== 200 || typeof response.body !== 'object') {
      show_problem(response, `Reading the result of job ${job_id}`);
      return;
    }
    render_result(job_id, response.body, job.links);
    mark_selected_row(job_id);
  }

  // Asks the server to cancel the job being followed; the poll shows when it
  // has stopped (between stations or angles for a sweep).
  async function cancel_job() {
    const button = $('#cancel');
    const href = button.dataset.href;
    if (!href) return;
    button.disabled = true;
    const response = await api('POST', href);
    if (response.status !== 200 && response.status !== 202) {
      button.disabled = false;
      show_problem(response, 'Canceling the job');
    }
  }

  async function submit_case(event) {
    event.preventDefault();
    clear_errors();
    const { doc, errors } = build_case();
    if (errors.length) {
      const unplaced = show_field_errors(errors);
      if (unplaced.length) show_general_error('Some values are not valid.', unplaced);
      return;
    }
    max_iterations = doc.iteration ? doc.iteration.max : null;
    const button = $('#submit');
    button.disabled = true;
    follow_token += 1;  // stop following any earlier job
    clear_result('Solving…');
    $('#cancel').hidden = true;
    $('#status').textContent = 'Submitting…';
    $('#status').dataset.state = 'submitting';
    try {
      const response = await api('POST', '/v1/jobs', doc);
      if (response.status !== 202 && response.status !== 200 && response.status !== 201) {
        $('#status').textContent = response.status === 422
          ? 'The case was not accepted: see the marked fields.'
          : `The case was not accepted (HTTP ${response.status}).`;
        $('#status').dataset.state = 'rejected';
        clear_result(response.status === 422 ? 'Not solved: correct the marked fields.' : 'Not solved.');
        show_problem(response, 'Submitting the case');
        return;
      }
      const job = response.body || {};
      button.disabled = false;
      refresh_jobs();
      await follow(job.id, job.links);
    } catch (error) {
      $('#status').textContent = 'The server could not be reached.';
      show_general_error('Network error', [String(error && error.message ? error.message : error)]);
    } finally {
      button.disabled = false;
    }
  }

  // ------------------------------------------------------------ recent jobs

  let jobs_in_flight = false;
  let shown_job = null;

  function mark_selected_row(job_id) {
    shown_job = job_id === null ? null : String(job_id);
    for (const row of $$('#jobs tbody tr')) {
      const selected = row.dataset.id === shown_job;
      row.classList.toggle('selected', selected);
      if (selected) row.setAttribute('aria-current', 'true');
      else row.removeAttribute('aria-current');
    }
  }

  function render_jobs(jobs) {
    const body = $('#jobs tbody');
    const rows = [];
    for (const job of jobs) {
      const row = document.createElement('tr');
      row.dataset.id = String(job.id);
      row.dataset.status = String(job.status);
      const id_cell = document.createElement('td');
      id_cell.className = 'job-id';
      const id_text = String(job.id);
      id_cell.textContent = id_text.length > 12 ? `${id_text.slice(0, 8)}…` : id_text;
      id_cell.title = id_text;
      const name = job.name ?? (job.case && job.case.name);
      if (job.kind === 'polar' || job.kind === 'flight') {
        const kind = document.createElement('span');
        kind.className = 'job-kind';
        kind.textContent = job.kind;
        id_cell.append(' ', kind);
      }
      if (name) {
        const label = document.createElement('span');
        label.className = 'job-name';
        label.textContent = String(name);
        id_cell.append(' ', label);
      }
      if (job.description) {
        const line = document.createElement('span');
        line.className = 'job-description';
        line.textContent = String(job.description);
        id_cell.append(' ', line);
      }
      const status_cell = document.createElement('td');
      const badge = document.createElement('span');
      badge.className = `badge ${String(job.status)}`;
      badge.textContent = String(job.status);
      status_cell.append(badge);
      const time_cell = document.createElement('td');
      time_cell.textContent = format_time(job.created_at ?? job.created ?? job.submitted_at);
      const action_cell = document.createElement('td');
      const button = document.createElement('button');
      button.type = 'button';
      button.className = 'link-button';
      button.textContent = job.status === 'succeeded' ? 'Show result' : TERMINAL.has(job.status) ? 'Show' : 'Follow';
      button.setAttribute('aria-label', `${button.textContent}: job ${id_text}`);
      button.addEventListener('click', () => show_job(job.id));
      action_cell.append(button);
      row.append(id_cell, status_cell, time_cell, action_cell);
      rows.push(row);
    }
    if (rows.length === 0) {
      const row = document.createElement('tr');
      const cell = document.createElement('td');
      cell.colSpan = 4;
      cell.className = 'empty';
      cell.textContent = 'No jobs yet.';
      row.append(cell);
      rows.push(row);
    }
    body.replaceChildren(...rows);
    mark_selected_row(shown_job);
  }

  async function refresh_jobs() {
    if (jobs_in_flight) return;
    jobs_in_flight = true;
    try {
      const response = await api('GET', `/v1/jobs?limit=${JOBS_LIMIT}`);
      if (response.status === 200 && response.body && Array.isArray(response.body.jobs)) {
        render_jobs(response.body.jobs);
        $('#jobs').dataset.loaded = 'true';
      }
    } catch {
      // The table keeps its last contents; the next refresh tries again.
    } finally {
      jobs_in_flight = false;
    }
  }

  function show_job(job_id) {
    clear_errors();
    clear_result('Loading…');
    $('#status').textContent = `Job ${job_id}: loading…`;
    $('#status').dataset.state = 'loading';
    max_iterations = null;
    mark_selected_row(job_id);
    follow(job_id, null).catch((error) => show_general_error('Network error', [String(error)]));
  }

  // ------------------------------------------------------------ wiring

  function init() {
    const form = $('#case-form');
    form.addEventListener('submit', submit_case);
    form.addEventListener('input', (event) => {
      clear_field_error(event.target);
      schedule_form_redraw();
    });
    form.addEventListener('change', (event) => {
      const target = event.target;
      if (target.id === 'airfoil-kind') apply_joukowski_preset();
      if (target.id === 'onset-type') {
        apply_domain_default(target.value);
        // The shown job solved another onset: its plots would sit under the new preview.
        if (shown_result) clear_result();
      }
      if (target.id === 'wind-length' || target.id === 'wind-speed') {
        convert_units(target.id === 'wind-length' ? 'length' : 'speed', target.dataset.previous, target.value);
        target.dataset.previous = target.value;
      }
      if (target.id === 'wind-source' && target.value === 'stored' && !$('#windfield-id').dataset.loaded) {
        refresh_windfields().catch(() => {});
      }
      update_visibility();
      schedule_form_redraw();
    });
    const remember_units = () => {
      for (const select of [$('#wind-length'), $('#wind-speed')]) select.dataset.previous = select.value;
    };
    $('#reset-defaults').addEventListener('click', () => {
      form.reset();
      remember_units();
      clear_errors();
      update_visibility();
      schedule_form_redraw();
    });
    remember_units();
    $('#refresh-windfields').addEventListener('click', () => refresh_windfields().catch(() => {}));
    $('#windfield-upload').addEventListener('click', upload_windfield);
    $('#cancel').addEventListener('click', () => cancel_job().catch((error) => show_general_error('Network error', [String(error)])));
    $('#flow-zoom').addEventListener('change', () => { if (shown_result) draw_flow(shown_result.result); });
    for (const anchor of [$('#table-csv'), $('#plot-svg')]) {
      anchor.addEventListener('click', (event) => open_api_link(event).catch((error) => show_general_error('Network error', [String(error)])));
    }
    $('#dat-file').addEventListener('change', async (event) => {
      const file = event.target.files && event.target.files[0];
      if (!file) return;
      $('#dat-text').value = await file.text();
      clear_field_error($('#dat-text'));
    });
    $('#refresh-jobs').addEventListener('click', refresh_jobs);
    update_visibility();
    clear_result('Submit a case to see its pressure distribution.');
    refresh_jobs();
    refresh_windfields().catch(() => {});
    schedule_form_redraw();
    setInterval(() => { if (document.visibilityState === 'visible') refresh_jobs(); }, JOBS_REFRESH_MS);
  }

  init();
})();
