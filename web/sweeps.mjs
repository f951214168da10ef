// A sweep's result on the page. Flights: Cl′ and Cm_le′ along the path, one
// curve per altitude (dashed: the uniform centre wind), stations whose layer
// separated flagged on the curves and the table. α polars: Cl-α, Cm_le-α
// and Cm_c/4-α, and for viscous rows the drag polar Cl-Cd and Cl/Cd-α.
// Then the table with symbol-and-unit headers and the CSV and SVG links.
import { $ } from './dom.mjs';
import { link_href } from './api.mjs';
import { short_number, svg_element, view_size, clear_svg, nice_ticks, draw_axes, finite_runs, run_points } from './plot.mjs';
import { cell_text, column, column_label, polar_curves, separated_rows, STALL_SEPARATION_X } from './curves.mjs';

// Curves on a linear frame: series [{xs, ys, cls, dashed, markers, flags,
// job}], split at
// missing values; a dashed zero line when zero is inside. `flags` (one
// boolean per point) rings the flagged points (separated stations).
// Returns the number of polylines drawn.
export function draw_curves(svg, x_title, y_title, series) {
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
      const line = svg_element('polyline', { points: run_points(run, sx, sy), class: `series ${s.cls}${s.dashed ? ' dashed' : ''}` });
      if (s.job !== undefined) line.dataset.job = String(s.job);
      svg.append(line);
      drawn += 1;
    }
    if (!s.dashed && s.markers !== false) {
      const markers = svg_element('g', { class: `${s.cls} marker` });
      for (let i = 0; i < s.xs.length; i += 1) {
        if (Number.isFinite(s.xs[i]) && Number.isFinite(s.ys[i])) markers.append(svg_element('circle', { cx: sx(s.xs[i]), cy: sy(s.ys[i]), r: 2 }));
      }
      svg.append(markers);
    }
    if (Array.isArray(s.flags)) {
      const flags = svg_element('g', { class: 'separation-flags' });
      for (let i = 0; i < s.xs.length; i += 1) {
        if (s.flags[i] && Number.isFinite(s.xs[i]) && Number.isFinite(s.ys[i])) {
          const ring = svg_element('circle', { cx: sx(s.xs[i]), cy: sy(s.ys[i]), r: 6, class: 'separation-flag' });
          ring.append(svg_element('title', {}, 'boundary layer separated'));
          flags.append(ring);
        }
      }
      svg.append(flags);
    }
  }
  return drawn;
}

export function legend_item(cls, dashed, text) {
  const item = document.createElement('li');
  const swatch = document.createElement('span');
  swatch.className = `swatch ${cls}${dashed ? ' dashed' : ''}`;
  swatch.setAttribute('aria-hidden', 'true');
  item.append(swatch, text);
  return item;
}

export function clear_sweep() {
  for (const id of ['sweep-cl-plot', 'sweep-cm-plot', 'sweep-drag-plot', 'sweep-ld-plot']) clear_svg(document.getElementById(id));
  $('#sweep-drag-pair').hidden = true;
  $('#sweep-table thead').replaceChildren();
  $('#sweep-table tbody').replaceChildren();
  $('#sweep-legend').replaceChildren();
  $('#sweep-viscous-note').textContent = '';
}

function render_flight(table, legend, flags) {
  const units = table.units || {};
  const length = units.x || units.altitude || '';
  const x = column(table, 'x') || [], altitude = column(table, 'altitude') || [];
  const altitudes = [...new Set(altitude.filter(Number.isFinite))];
  const lift = [], moment = [];
  altitudes.forEach((a, k) => {
    const rows = altitude.map((v, i) => (v === a ? i : -1)).filter((i) => i >= 0);
    const pick = (values) => (values ? rows.map((i) => values[i]) : null);
    const xs = pick(x), cls = `series-${k % 6}`;
    const row_flags = flags ? pick(flags) : undefined;
    const label = `${short_number(a)} ${length}`.trim();
    lift.push({ xs, ys: pick(column(table, 'cl_prime')) || [], cls, flags: row_flags });
    moment.push({ xs, ys: pick(column(table, 'cm_le_prime')) || [], cls, flags: row_flags });
    const lift_uniform = pick(column(table, 'cl_prime_uniform')), moment_uniform = pick(column(table, 'cm_le_prime_uniform'));
    if (lift_uniform) lift.push({ xs, ys: lift_uniform, cls, dashed: true });
    if (moment_uniform) moment.push({ xs, ys: moment_uniform, cls, dashed: true });
    legend.push(legend_item(cls, false, `altitude ${label}`));
  });
  if (table.columns.includes('cl_prime_uniform')) legend.push(legend_item('series-neutral', true, 'uniform centre wind (no shear)'));
  if (flags && flags.some(Boolean)) legend.push(legend_item('separation-swatch', false, `layer separated ahead of x/c ${STALL_SEPARATION_X} (ringed)`));
  const x_title = `x (${length})`;
  let curves = draw_curves($('#sweep-cl-plot'), x_title, 'Cl′', lift);
  curves += draw_curves($('#sweep-cm-plot'), x_title, 'Cm_le′', moment);
  $('#sweep-heading').textContent = `Flight: ${altitudes.length} altitude${altitudes.length === 1 ? '' : 's'}, ${table.rows.length} stations in all`;
  $('#sweep-cl-caption').textContent = 'Lift coefficient Cl′ (referenced to V_air) along the path, one curve per altitude.';
  $('#sweep-cm-caption').textContent = 'Leading-edge moment coefficient Cm_le′ (referenced to V_air) along the path.';
  return curves;
}

function render_polar(table, legend, flags, viscous_case) {
  const p = polar_curves(table);
  const lift_title = p.lift_name === 'cl' ? 'Cl' : 'Cl′';
  let curves = draw_curves($('#sweep-cl-plot'), 'α (deg)', lift_title, [{ xs: p.alpha, ys: p.cl, cls: 'series-0', flags }]);
  const moments = [{ xs: p.alpha, ys: p.cm_le, cls: 'series-1' }];
  if (p.cm_c4) moments.push({ xs: p.alpha, ys: p.cm_c4, cls: 'series-2' });
  curves += draw_curves($('#sweep-cm-plot'), 'α (deg)', 'Cm', moments);
  legend.push(legend_item('series-0', false, lift_title), legend_item('series-1', false, 'Cm_le'));
  if (moments.length > 1) legend.push(legend_item('series-2', false, 'Cm_c/4'));
  $('#sweep-drag-pair').hidden = !p.viscous;
  if (p.viscous) {
    curves += draw_curves($('#sweep-drag-plot'), 'Cd', lift_title, [{ xs: p.cd, ys: p.cl, cls: 'series-0', flags }]);
    curves += draw_curves($('#sweep-ld-plot'), 'α (deg)', 'Cl/Cd', [{ xs: p.alpha, ys: p.cl_cd, cls: 'series-3', flags }]);
    legend.push(legend_item('series-3', false, 'Cl/Cd'));
  } else if (viscous_case) {
    $('#sweep-viscous-note').textContent = 'This polar\'s rows carry no viscous drag (no cd_friction or cd_pressure ' +
      'column), so its Cd is the inviscid one and no drag polar is drawn; single viscous cases show their drag.';
  }
  if (flags && flags.some(Boolean)) legend.push(legend_item('separation-swatch', false, `layer separated ahead of x/c ${STALL_SEPARATION_X} (ringed)`));
  $('#sweep-heading').textContent = `α polar: ${table.rows.length} angles`;
  $('#sweep-cl-caption').textContent = 'Lift coefficient against the angle of attack (Cl–α).';
  $('#sweep-cm-caption').textContent = 'Moment coefficients about the leading edge (Cm_le) and the quarter chord (Cm_c/4) against α.';
  return curves;
}

export function render_sweep(job_id, result, kind, links) {
  const table = result.table && Array.isArray(result.table.columns) && Array.isArray(result.table.rows)
    ? result.table : { columns: [], rows: [], units: {} };
  const legend = [];
  const flags = separated_rows(table);
  const viscous_case = Boolean(result.case && result.case.viscous);
  const curves = kind === 'flight' ? render_flight(table, legend, flags) : render_polar(table, legend, flags, viscous_case);
  $('#sweep-legend').replaceChildren(...legend);
  $('#sweep-section').dataset.curves = String(curves);
  render_table(table, flags);
  const base = `/v1/jobs/${encodeURIComponent(job_id)}`;
  $('#table-csv').href = link_href(links, 'table_csv', `${base}/table?format=csv`);
  $('#table-csv').setAttribute('download', `job-${job_id}.csv`);
  $('#plot-svg').href = link_href(links, 'plot_svg', `${base}/plot.svg`);
  const failed = Number.isFinite(result.failed_rows) ? result.failed_rows : 0;
  const notes = [];
  if (result.status === 'canceled') notes.push('The sweep was canceled: the rows solved before that are shown, the rest are marked canceled.');
  else if (result.status && result.status !== 'ok') notes.push(`Status ${result.status}${result.message ? `: ${result.message}` : ''}.`);
  if (failed > 0) notes.push(`${failed} of ${table.rows.length} solves failed; their rows are marked and their numbers left empty.`);
  const separated = flags ? flags.filter(Boolean).length : 0;
  if (separated > 0) notes.push(`${separated} of ${table.rows.length} ${kind === 'flight' ? 'stations' : 'angles'} have a boundary layer separated ahead of x/c ${STALL_SEPARATION_X}, i.e. stalled (ringed on the plot, marked in the table).`);
  $('#result-note').textContent = notes.join(' ');
}

// The table as the API gives it: headers with symbols and units ("α
// (deg)", "Cm_c/4", "x (ft)"), numbers to 5 significant digits (the CSV has
// them all), failed rows and rows with a stalled layer marked.
function render_table(table, flags) {
  const units = table.units || {};
  const head = document.createElement('tr');
  for (const name of table.columns) {
    const cell = document.createElement('th');
    cell.scope = 'col';
    cell.textContent = column_label(name, units[name]);
    cell.dataset.column = name;
    head.append(cell);
  }
  const status_index = table.columns.indexOf('status');
  const rows = table.rows.map((values, i) => {
    const row = document.createElement('tr');
    if (status_index >= 0 && values[status_index] !== 'ok' && values[status_index] !== 'separated') row.classList.add('failed-row');
    if (flags && flags[i]) {
      row.classList.add('separated-row');
      row.title = 'boundary layer separated';
    }
    for (const value of values) {
      const cell = document.createElement('td');
      cell.textContent = cell_text(value);
      row.append(cell);
    }
    return row;
  });
  $('#sweep-table thead').replaceChildren(head);
  $('#sweep-table tbody').replaceChildren(...rows);
}
