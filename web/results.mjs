// One case's result on the page: the coefficients (and a station's, for a
// wind-field station), Cp on both surfaces, the paneled shape, the
// rotational iteration's history, the solved flow (output.field), and for a
// viscous case the boundary layers (Cf and H along each surface, with
// transition and separation marked) and the viscous drag. render_result is
// the entry for any result: sweeps go to sweeps.mjs.
import { $, $$ } from './dom.mjs';
import { api_token, link_href } from './api.mjs';
import { fixed, short_number, svg_element, view_size, clear_svg, nice_ticks, draw_axes, polyline_points,
  draw_legend, finite_runs, run_points } from './plot.mjs';
import { draw_flow_map } from './fields.mjs';
import { boundary_layer_curves } from './curves.mjs';
import { render_sweep, clear_sweep } from './sweeps.mjs';
import { draw_wind_for_case, schedule_form_redraw } from './windfields.mjs';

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


// One boundary-layer quantity along x/c on both surfaces (Cf or H; upper
// and lower in Cp's colours), with a dotted line where each surface's layer
// turns turbulent and a cross where it separates. Returns the number of curves drawn.
function draw_boundary_layer(svg, result, key, y_title) {
  svg.textContent = '';
  const curves = boundary_layer_curves(result, key);
  if (!curves) { clear_svg(svg); return 0; }
  const xs = curves.upper.xs.concat(curves.lower.xs).filter(Number.isFinite);
  const ys = curves.upper.ys.concat(curves.lower.ys).filter(Number.isFinite);
  if (xs.length === 0 || ys.length === 0) { clear_svg(svg, 'No boundary-layer stations.'); return 0; }
  const { width, height } = view_size(svg);
  const frame = {
    left: 60, top: 12, width: width - 60 - 14, height: height - 12 - 46,
    x: nice_ticks(Math.min(0, ...xs), Math.max(1, ...xs), 5),
    y: nice_ticks(Math.min(...ys), Math.max(...ys), 5),
    x_title: 'x/c', y_title,
  };
  const { sx, sy } = draw_axes(svg, frame);
  if (frame.y.lo < 0 && frame.y.hi > 0) {
    svg.append(svg_element('line', { x1: frame.left, x2: frame.left + frame.width, y1: sy(0), y2: sy(0), class: 'zero-line' }));
  }
  let drawn = 0;
  for (const side of ['lower', 'upper']) {
    const curve = curves[side];
    for (const run of finite_runs(curve.xs, curve.ys)) {
      svg.append(svg_element('polyline', { points: run_points(run, sx, sy), class: `series ${side}` }));
      drawn += 1;
    }
    if (curve.transition !== null) {
      const px = sx(curve.transition);
      const line = svg_element('line', { x1: px, x2: px, y1: frame.top, y2: frame.top + frame.height, class: `${side} transition-line` });
      line.dataset.x = String(curve.transition);
      svg.append(line);
    }
    if (curve.separation !== null) {
      // At the layer's value there (the nearest station), a cross.
      let k = 0;
      for (let i = 1; i < curve.xs.length; i += 1) {
        if (Math.abs(curve.xs[i] - curve.separation) < Math.abs(curve.xs[k] - curve.separation)) k = i;
      }
      const px = sx(curve.separation), py = Number.isFinite(curve.ys[k]) ? sy(curve.ys[k]) : frame.top + frame.height / 2;
      const mark = svg_element('path', { d: `M${px - 5},${py - 5}L${px + 5},${py + 5}M${px - 5},${py + 5}L${px + 5},${py - 5}`, class: `${side} separation-mark` });
      mark.dataset.x = String(curve.separation);
      svg.append(mark);
    }
  }
  // No legend box over the curves: the caption names the colours, as Cp's legend does.
  svg.dataset.curves = String(drawn);
  return drawn;
}

const COEFFICIENT_IDS = ['cl', 'cd', 'cm-le', 'cm-c4', 'zero-lift', 'u-upstream', 'converged', 'iterations'];
const STATION_IDS = ['cl-prime', 'cm-le-prime', 'cm-c4-prime', 'flow-angle', 'wind-u', 'wind-w', 'local-speed', 'station-where'];
const VISCOUS_IDS = ['cd-viscous', 'cd-friction', 'cd-pressure', 'transition-upper', 'transition-lower',
  'separation-upper', 'separation-lower', 'coupling-shown'];

let shown_result = null;  // {job_id, result} of the result on the panel (for redraws)

// The result on the panel, or null.
export function shown() {
  return shown_result;
}

// Which result views are visible: kind is "single", "station", "polar",
// "flight", or null (nothing shown yet).
function show_views(kind) {
  const sweep = kind === 'polar' || kind === 'flight';
  $('#coefficients').hidden = sweep;
  $('#single-plots').hidden = sweep;
  $('#station-values').hidden = kind !== 'station';
  if (sweep || !kind) { $('#viscous-values').hidden = true; $('#bl-plots').hidden = true; }
  $('#sweep-section').hidden = !sweep;
  if (kind) $('.result-panel').dataset.kind = kind;
  else delete $('.result-panel').dataset.kind;
}

export function clear_result(message) {
  for (const id of COEFFICIENT_IDS.concat(STATION_IDS, VISCOUS_IDS)) {
    const element = document.getElementById(id);
    element.textContent = '—';
    delete element.dataset.value;
  }
  $('#result-note').textContent = '';
  $('#viscous-note').textContent = '';
  $('#single-links').hidden = true;
  $('#bl-csv').hidden = true;
  bl_probe += 1;
  clear_svg($('#cp-plot'), message);
  clear_svg($('#shape-plot'));
  clear_svg($('#history-plot'));
  clear_svg($('#cf-plot'));
  clear_svg($('#h-plot'));
  clear_svg($('#flow-plot'));
  $('#flow-figure').hidden = true;
  clear_sweep();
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

export function render_result(job_id, result, links) {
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
  offer_boundary_layer_csv(job_id, result, links);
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
  render_viscous(result);
  draw_flow(result);
}

// The boundary layers as CSV (GET /v1/jobs/{id}/bl?format=csv) for a
// viscous case, linked only once the server answers for it: a HEAD request
// first, so a server without the route shows no dead link.
let bl_probe = 0;
function offer_boundary_layer_csv(job_id, result, links) {
  const anchor = $('#bl-csv');
  anchor.hidden = true;
  if (!result.viscous) return;
  const href = link_href(links, 'bl_csv', `/v1/jobs/${encodeURIComponent(job_id)}/bl?format=csv`);
  const probe = ++bl_probe;
  const headers = api_token() ? { Authorization: `Bearer ${api_token()}` } : {};
  fetch(href, { method: 'HEAD', headers, cache: 'no-store' }).then((response) => {
    if (probe !== bl_probe || !response.ok || !shown() || shown().job_id !== job_id) return;
    anchor.href = href;
    anchor.setAttribute('download', `job-${job_id}-bl.csv`);
    anchor.hidden = false;
  }).catch(() => {});
}

// x/c of a transition or separation point, or "none".
const station_text = (x) => (typeof x === 'number' && Number.isFinite(x) ? `x/c ${fixed(x, 3)}` : 'none');

// A viscous case: the drag and its parts, transition and separation on each
// surface, the coupling used, and Cf and H along the surfaces.
function render_viscous(result) {
  const viscous = result.viscous && typeof result.viscous === 'object' ? result.viscous : null;
  $('#viscous-values').hidden = !viscous;
  $('#bl-plots').hidden = !viscous;
  if (!viscous) return;
  // A separated (stalled) layer has no drag number to trust: the result
  // gives null and the page says why.
  const drag = (id, value) => set_value(id, typeof value === 'number' ? fixed(value, 5) : 'not given', value ?? undefined);
  drag('cd-viscous', viscous.cd);
  drag('cd-friction', viscous.cd_friction);
  drag('cd-pressure', viscous.cd_pressure);
  const transition = viscous.transition || {}, separation = viscous.separation || {};
  set_value('transition-upper', station_text(transition.upper), transition.upper ?? undefined);
  set_value('transition-lower', station_text(transition.lower), transition.lower ?? undefined);
  set_value('separation-upper', station_text(separation.upper), separation.upper ?? undefined);
  set_value('separation-lower', station_text(separation.lower), separation.lower ?? undefined);
  set_value('coupling-shown', String(viscous.coupling ?? '—') +
    (Number.isFinite(viscous.coupling_iterations) && viscous.coupling_iterations > 0 ? ` (${viscous.coupling_iterations} passes)` : ''));
  const note = ['Cd above is the inviscid surface-pressure integral; the viscous drag (Squire-Young, friction plus pressure) is Cd viscous.'];
  if (viscous.status && viscous.status !== 'ok') note.push(`Boundary layer: ${viscous.status}.`);
  if (viscous.message) note.push(`${viscous.message}.`.replace(/\.\.$/, '.'));
  const element = $('#viscous-note');
  element.textContent = note.join(' ');
  element.dataset.status = String(viscous.status ?? '');
  draw_boundary_layer($('#cf-plot'), result, 'cf', 'C_f');
  draw_boundary_layer($('#h-plot'), result, 'h', 'H');
}

// The solved flow, when the result carries the grid field.
export function draw_flow(result) {
  const field = result.field;
  const usable = field && Number.isInteger(field.n) && field.n >= 2 && Array.isArray(field.x) &&
    field.x.length === field.n * field.n && Array.isArray(field.u) && Array.isArray(field.vorticity);
  $('#flow-figure').hidden = !usable;
  if (!usable) return;
  const drawn = draw_flow_map($('#flow-plot'), field, result.panels, $('#flow-zoom').value);
  $('#flow-plot').dataset.streamlines = String(drawn.streamlines);
}
