// shearfoil's web page: builds a case from the form (the JSON contract of
// schema/case.schema.json), submits it to POST /v1/jobs, polls the job until
// it is terminal, and draws its result as inline SVG (Cp, airfoil shape,
// iteration history). Also keeps a table of recent jobs. Plain JavaScript with
// no dependencies; every value from the server reaches the page through
// textContent or SVG attributes, never as markup.
'use strict';

(() => {
  const SVG_NS = 'http://www.w3.org/2000/svg';
  const TERMINAL = new Set(['succeeded', 'failed', 'canceled']);
  const JOBS_LIMIT = 20;
  const JOBS_REFRESH_MS = 5000;
  const POLL_FIRST_MS = 120;   // first status poll; grows to POLL_MAX_MS
  const POLL_MAX_MS = 1000;
  const FOLLOW_LIMIT_MS = 30 * 60 * 1000;  // stop polling one job after 30 min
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
    };
  }

  function update_visibility() {
    const state = form_state();
    for (const element of $$('[data-show-when]')) {
      const [key, values] = element.dataset.showWhen.split(':');
      element.hidden = !values.split(',').includes(state[key]);
    }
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
    put(doc, 'alpha_deg', read_number('alpha', '/alpha_deg', errors));

    doc.onset = put({ type: state.onset }, 'speed', read_number('onset-speed', '/onset/speed', errors));
    if (state.onset === 'linear_shear') {
      put(doc.onset, 'shear', read_number('onset-shear', '/onset/shear', errors));
    } else if (state.onset === 'gaussian') {
      put(doc.onset, 'amplitude', read_number('onset-amplitude', '/onset/amplitude', errors));
      put(doc.onset, 'width', read_number('onset-width', '/onset/width', errors));
    }

    if (state.draft === 'on') {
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

    if (state.reference === 'fixed') {
      doc.reference = put({}, 'speed', read_number('reference-speed', '/reference/speed', errors));
    } else {
      doc.reference = 'stagnation_streamline';
    }
    return { doc, errors };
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
  // parsed JSON when the answer is JSON. Rejects only on network failure.
  async function api(method, path, body) {
    const headers = { Accept: 'application/json, application/problem+json' };
    const token = $('#api-token').value.trim();
    if (token) headers.Authorization = `Bearer ${token}`;
    const init = { method, headers, cache: 'no-store' };
    if (body !== undefined) {
      headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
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

  function fixed(value, digits) {
    if (typeof value !== 'number' || !Number.isFinite(value)) return '—';
    const text = value.toFixed(digits);
    return /^-0\.?0*$/.test(text) ? text.slice(1) : text;
  }

  function short_number(value) {
    if (typeof value !== 'number' || !Number.isFinite(value)) return '—';
    if (value === 0) return '0';
    const magnitude = Math.abs(value);
    return magnitude >= 1e-3 && magnitude < 1e5 ? String(Number(value.toPrecision(4))) : value.toExponential(2);
  }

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

  function svg_element(tag, attributes = {}, text) {
    const element = document.createElementNS(SVG_NS, tag);
    for (const [name, value] of Object.entries(attributes)) element.setAttribute(name, String(value));
    if (text !== undefined) element.textContent = text;
    return element;
  }

  function view_size(svg) {
    const box = svg.viewBox.baseVal;
    return { width: box.width, height: box.height };
  }

  function clear_svg(svg, message) {
    svg.textContent = '';
    delete svg.dataset.job;
    if (message) {
      const { width, height } = view_size(svg);
      svg.append(svg_element('text', { x: width / 2, y: height / 2, class: 'plot-message', 'text-anchor': 'middle' }, message));
    }
  }

  // Ticks at 1, 2 or 5 times a power of ten covering [lo, hi].
  function nice_ticks(lo, hi, count) {
    if (!(hi > lo)) {
      const pad = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1;
      lo -= pad;
      hi += pad;
    }
    const raw = (hi - lo) / count;
    const power = 10 ** Math.floor(Math.log10(raw));
    const norm = raw / power;
    const step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * power;
    const start = Math.floor(lo / step + 1e-9) * step;
    const end = Math.ceil(hi / step - 1e-9) * step;
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const ticks = [];
    for (let i = 0; start + i * step <= end + step * 1e-6; i += 1) ticks.push(start + i * step);
    return { lo: start, hi: end, ticks, label: (v) => fixed(v, digits) };
  }

  // A plot frame: linear or log scales, grid, ticks, tick labels and axis
  // titles. Returns the mapping functions for data coordinates.
  function draw_axes(svg, frame) {
    const { left, top, width, height, x, y } = frame;
    const sx = (v) => left + ((v - x.lo) / (x.hi - x.lo)) * width;
    const y_of = y.log ? (v) => Math.log10(v) : (v) => v;
    const sy = (v) => top + height - ((y_of(v) - y.lo) / (y.hi - y.lo)) * height;
    const grid = svg_element('g', { class: 'grid' });
    const labels = svg_element('g', { class: 'tick-labels' });
    for (const t of x.ticks) {
      const px = sx(t);
      grid.append(svg_element('line', { x1: px, x2: px, y1: top, y2: top + height }));
      labels.append(svg_element('text', { x: px, y: top + height + 16, 'text-anchor': 'middle' }, x.label(t)));
    }
    for (const t of y.ticks) {
      const py = y.log ? top + height - ((t - y.lo) / (y.hi - y.lo)) * height : sy(t);
      grid.append(svg_element('line', { x1: left, x2: left + width, y1: py, y2: py }));
      const label = svg_element('text', { x: left - 6, y: py + 4, 'text-anchor': 'end' });
      if (y.log) {
        label.textContent = '10';
        label.append(svg_element('tspan', { dy: -6, class: 'exponent' }, String(t).replace('-', '−')));
      } else {
        label.textContent = y.label(t);
      }
      labels.append(label);
    }
    svg.append(grid);
    svg.append(svg_element('rect', { x: left, y: top, width, height, class: 'frame' }));
    svg.append(labels);
    svg.append(svg_element('text', { x: left + width / 2, y: top + height + 36, class: 'axis-title', 'text-anchor': 'middle' }, frame.x_title));
    const ty = top + height / 2;
    const y_title = svg_element('text', { x: 16, y: ty, class: 'axis-title', 'text-anchor': 'middle', transform: `rotate(-90 16 ${ty})` });
    // "name_sub" draws sub as a subscript (−C_p).
    const [name, sub] = frame.y_title.split('_');
    y_title.textContent = name;
    if (sub) y_title.append(svg_element('tspan', { dy: 3, class: 'subscript' }, sub));
    svg.append(y_title);
    return { sx, sy };
  }

  function polyline_points(xs, ys, sx, sy) {
    const points = [];
    for (let i = 0; i < Math.min(xs.length, ys.length); i += 1) {
      if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) points.push(`${sx(xs[i]).toFixed(2)},${sy(ys[i]).toFixed(2)}`);
    }
    return points.join(' ');
  }

  function draw_legend(svg, x, y, entries) {
    const legend = svg_element('g', { class: 'legend', transform: `translate(${x} ${y})` });
    legend.append(svg_element('rect', { x: -8, y: -12, width: 132, height: entries.length * 18 + 8, class: 'legend-box' }));
    entries.forEach((entry, i) => {
      const ly = i * 18;
      legend.append(svg_element('line', { x1: 0, x2: 22, y1: ly - 4, y2: ly - 4, class: entry.cls }));
      legend.append(svg_element('circle', { cx: 11, cy: ly - 4, r: 2.5, class: `${entry.cls} marker` }));
      legend.append(svg_element('text', { x: 30, y: ly }, entry.label));
    });
    svg.append(legend);
  }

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

  function clear_result(message) {
    for (const id of COEFFICIENT_IDS) {
      const element = document.getElementById(id);
      element.textContent = '—';
      delete element.dataset.value;
    }
    $('#result-note').textContent = '';
    clear_svg($('#cp-plot'), message);
    clear_svg($('#shape-plot'));
    clear_svg($('#history-plot'));
    delete $('.result-panel').dataset.job;
  }

  function set_value(id, text, value) {
    const element = document.getElementById(id);
    element.textContent = text;
    if (value !== undefined) element.dataset.value = String(value);
  }

  function render_result(job_id, result) {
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
    if (reference.kind === 'fixed' || reference.kind === 'speed') {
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
    for (const svg of $$('.result-panel svg')) svg.dataset.job = String(job_id);
    $('.result-panel').dataset.job = String(job_id);
  }

  // ------------------------------------------------------------ following a job

  let follow_token = 0;   // raised whenever a newer job takes over the result panel
  let max_iterations = null;

  function render_status(job) {
    const status = String(job.status || 'unknown');
    const words = [`Job ${job.id}: ${status}`];
    const progress = job.progress || null;
    const bar = $('#progress');
    if (status === 'running' && progress && Number.isFinite(progress.iteration)) {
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
    if (job.status !== 'succeeded') {
      clear_result(job.status === 'failed' ? 'The job failed: no result.' : 'The job was canceled: no result.');
      return;
    }
    result_path = link_href(job.links, 'result', result_path);
    const response = await api('GET', result_path);
    if (token !== follow_token) return;
    if (response.status !== 200 || typeof response.body !== 'object') {
      show_problem(response, `Reading the result of job ${job_id}`);
      return;
    }
    render_result(job_id, response.body);
    mark_selected_row(job_id);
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
      if (name) {
        const label = document.createElement('span');
        label.className = 'job-name';
        label.textContent = String(name);
        id_cell.append(' ', label);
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
    form.addEventListener('input', (event) => clear_field_error(event.target));
    form.addEventListener('change', (event) => {
      if (event.target.id === 'airfoil-kind') apply_joukowski_preset();
      update_visibility();
    });
    $('#reset-defaults').addEventListener('click', () => {
      form.reset();
      clear_errors();
      update_visibility();
    });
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
    setInterval(() => { if (document.visibilityState === 'visible') refresh_jobs(); }, JOBS_REFRESH_MS);
  }

  init();
})();
