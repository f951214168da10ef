// Drawing helpers shared by the page's plots: number
// formatting, SVG elements, axes with "nice" ticks, legends, a diverging
// colour scale with its colour bar, and raster colour maps embedded in SVG as
// a small canvas image (one pixel per sample, smoothed by the browser when
// scaled). An ES module with no
// imports; the number and tick helpers touch no DOM (node's unit tests import
// them). No markup is built from strings.

const SVG_NS = 'http://www.w3.org/2000/svg';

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

// A boxed legend at (x, y): entries {cls, label, dashed?, marker?}; the
// box is `width` wide (132 unless given).
function draw_legend(svg, x, y, entries, width = 132) {
  const legend = svg_element('g', { class: 'legend', transform: `translate(${x} ${y})` });
  legend.append(svg_element('rect', { x: -8, y: -12, width, height: entries.length * 18 + 8, class: 'legend-box' }));
  entries.forEach((entry, i) => {
    const ly = i * 18;
    legend.append(svg_element('line', { x1: 0, x2: 22, y1: ly - 4, y2: ly - 4, class: `${entry.cls}${entry.dashed ? ' dashed' : ''}` }));
    if (entry.marker !== false) legend.append(svg_element('circle', { cx: 11, cy: ly - 4, r: 2.5, class: `${entry.cls} marker` }));
    legend.append(svg_element('text', { x: 30, y: ly }, entry.label));
  });
  svg.append(legend);
}

// Splits a series at non-finite values: [[x, y], ...] runs to draw as
// separate polylines, so a failed row leaves a gap instead of a false line.
function finite_runs(xs, ys) {
  const runs = [];
  let run = [];
  for (let i = 0; i < Math.min(xs.length, ys.length); i += 1) {
    if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) run.push([xs[i], ys[i]]);
    else if (run.length) { runs.push(run); run = []; }
  }
  if (run.length) runs.push(run);
  return runs;
}

function run_points(run, sx, sy) {
  return run.map(([x, y]) => `${sx(x).toFixed(2)},${sy(y).toFixed(2)}`).join(' ');
}

// Diverging colour scale (ColorBrewer RdBu): t = -1 blue, 0 near white,
// +1 red. Returns [r, g, b] in 0..255.
const DIVERGING = [[33, 102, 172], [103, 169, 207], [209, 229, 240], [247, 247, 247],
  [253, 219, 199], [239, 138, 98], [178, 24, 43]];
function diverging(t) {
  const s = (Math.max(-1, Math.min(1, Number.isFinite(t) ? t : 0)) + 1) / 2 * (DIVERGING.length - 1);
  const k = Math.min(DIVERGING.length - 2, Math.floor(s));
  const f = s - k;
  return DIVERGING[k].map((c, i) => Math.round(c + (DIVERGING[k + 1][i] - c) * f));
}

// A raster of nx x ny samples as an SVG <image> covering (x, y, width,
// height) in user units. colour(i, j) gives [r, g, b, a] (a in 0..255) for
// column i (left to right) and row j (bottom to top, as data axes go).
function raster_image(nx, ny, colour, box, cls) {
  const canvas = document.createElement('canvas');
  canvas.width = nx;
  canvas.height = ny;
  const context = canvas.getContext('2d');
  const image = context.createImageData(nx, ny);
  for (let j = 0; j < ny; j += 1) {
    for (let i = 0; i < nx; i += 1) {
      const [r, g, b, a] = colour(i, j);
      const k = ((ny - 1 - j) * nx + i) * 4;
      image.data[k] = r; image.data[k + 1] = g; image.data[k + 2] = b; image.data[k + 3] = a;
    }
  }
  context.putImageData(image, 0, 0);
  const element = svg_element('image', {
    x: box.x, y: box.y, width: box.width, height: box.height,
    preserveAspectRatio: 'none', class: cls || 'colour-map',
  });
  element.setAttribute('href', canvas.toDataURL('image/png'));
  element.dataset.samples = `${nx}x${ny}`;
  return element;
}

// A vertical colour bar for the diverging scale over [-limit, limit], with
// ticks and a title (e.g. "w (m/s)") above it.
function colour_bar(svg, box, limit, title) {
  const group = svg_element('g', { class: 'colour-bar' });
  const steps = 64;
  group.append(raster_image(1, steps, (i, j) => [...diverging((j / (steps - 1)) * 2 - 1), 255],
    box, 'colour-bar-image'));
  group.append(svg_element('rect', { x: box.x, y: box.y, width: box.width, height: box.height, class: 'frame' }));
  const ticks = nice_ticks(-limit, limit, 4);
  for (const t of ticks.ticks) {
    if (Math.abs(t) > limit * (1 + 1e-9)) continue;
    const py = box.y + box.height * (1 - (t + limit) / (2 * limit));
    group.append(svg_element('line', { x1: box.x + box.width, x2: box.x + box.width + 4, y1: py, y2: py, class: 'tick' }));
    group.append(svg_element('text', { x: box.x + box.width + 6, y: py + 4 }, ticks.label(t)));
  }
  group.append(svg_element('text', { x: box.x + box.width / 2, y: box.y - 8, 'text-anchor': 'middle', class: 'axis-title' }, title));
  svg.append(group);
}

export {
  SVG_NS, fixed, short_number, svg_element, view_size, clear_svg, nice_ticks, draw_axes,
  polyline_points, draw_legend, finite_runs, run_points, diverging, raster_image, colour_bar,
};
