// Fields on the page: the wind a flight crosses, and the solved flow around
// the airfoil.
//  - Wind fields in the earth frame (x horizontal, z altitude; u along +x, w
//    upward): the built-in microburst, sampled here with the Oseguera & Bowles
//    (1988, NASA TM-100632) formulas and the same parameter fitting as the
//    solver (solver/include/shearfoil/solver/wind_field.hpp, make_microburst in
//    solver/src/wind_field.cpp), or a gridded field (a stored wind-field
//    document) interpolated bilinearly and clamped at its edges as the solver
//    does. Drawn as a colour map of w with arrows of (u, w) and the flight
//    path(s) on top.
//  - The result's grid field (output.field): a vorticity colour map with
//    streamlines integrated through the grid velocity (u, v) and the airfoil
//    outline.
// Models work in SI (m, m/s); drawings convert to the case's units at the
// edge. An ES module (imports plot.mjs); nothing is put on window.

import * as P from './plot.mjs';

const { svg_element, view_size, nice_ticks, draw_axes, diverging, raster_image, colour_bar } = P;

// Factors to SI, as solver::to_metres / to_metres_per_second.
const METRES = { m: 1, ft: 0.3048 };
const METRES_PER_SECOND = { 'm/s': 1, 'ft/s': 0.3048, kt: 1852 / 3600 };
const length_factor = (unit) => METRES[unit] ?? 1;
const speed_factor = (unit) => METRES_PER_SECOND[unit] ?? 1;

// solver::microburst_targets{}, in SI.
const MICROBURST_DEFAULTS = { radius: 1000, max_outflow: 10, max_outflow_altitude: 60, outflow_depth: 200, x_center: 0 };

// ---------------------------------------------------------------- microburst

// (1 - exp(-x^2)) / x: the radial shape of the outflow, u = lambda R/2 *
// shape(r/R) * h(z).
const outflow_shape = (x) => (x === 0 ? 0 : -Math.expm1(-x * x) / x);

// x_p = r/R of the peak outflow: the root of (1 + 2x^2) exp(-x^2) = 1.
function peak_radius_ratio() {
  let lo = 0.5, hi = 2.0;
  for (let it = 0; it < 200; it += 1) {
    const mid = 0.5 * (lo + hi);
    if ((1 + 2 * mid * mid) * Math.exp(-mid * mid) - 1 > 0) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}
const PEAK_FACTOR = 0.5 * outflow_shape(peak_radius_ratio());  // 0.319...

// z_m = argmax h(z), h = exp(-z/z*) - exp(-z/eps).
const peak_altitude = (z_star, eps) => Math.log(z_star / eps) * z_star * eps / (z_star - eps);

// The microburst with the given targets (SI; missing ones take the
// defaults), fitted as make_microburst does: eps by bisection so h peaks at
// max_outflow_altitude, then lambda so the peak outflow is max_outflow.
// Returns {model} or {error: "field: rule"} naming the target.
function make_microburst(targets) {
  const t = { ...MICROBURST_DEFAULTS, ...targets };
  if (!(t.radius > 0)) return { error: 'radius: must be > 0' };
  if (!(t.max_outflow > 0)) return { error: 'max_outflow: must be > 0' };
  if (!(t.outflow_depth > 0)) return { error: 'outflow_depth: must be > 0' };
  if (!(t.max_outflow_altitude > 0 && t.max_outflow_altitude < t.outflow_depth)) {
    return { error: 'max_outflow_altitude: must be between 0 and outflow_depth' };
  }
  if (!Number.isFinite(t.x_center)) return { error: 'x_center: must be finite' };
  const z_star = t.outflow_depth;
  let lo = 1e-12, hi = 1 - 1e-12;
  for (let it = 0; it < 200; it += 1) {
    const mid = 0.5 * (lo + hi);
    if (peak_altitude(z_star, mid * z_star) < t.max_outflow_altitude) lo = mid; else hi = mid;
  }
  const eps = 0.5 * (lo + hi) * z_star;
  const zm = t.max_outflow_altitude;
  const lambda = t.max_outflow / (PEAK_FACTOR * t.radius * (Math.exp(-zm / z_star) - Math.exp(-zm / eps)));
  const R = t.radius, xc = t.x_center;
  return {
    model: {
      kind: 'microburst', radius: R, x_center: xc, z_star, epsilon: eps, lambda, max_outflow_altitude: zm,
      // The slice through the axis: u_x = sign(x - x_c) u(|x - x_c|, z), w = w(|x - x_c|, z).
      at(x, z) {
        const d = x - xc, r = Math.abs(d), q = r / R;
        const h = Math.exp(-z / z_star) - Math.exp(-z / eps);
        const u = 0.5 * lambda * R * outflow_shape(q) * h;
        const g = eps * Math.expm1(-z / eps) - z_star * Math.expm1(-z / z_star);
        return [d < 0 ? -u : u, -lambda * Math.exp(-q * q) * g];
      },
    },
  };
}

// ---------------------------------------------------------------- gridded

// A stored wind-field document ({units, x0, z0, dx, dz, nx, nz, u, w}, in
// its own units) as a model in SI: bilinear inside, clamped outside.
function gridded_wind(doc) {
  const units = doc.units || {};
  const L = length_factor(units.length), S = speed_factor(units.speed);
  const nx = doc.nx, nz = doc.nz;
  if (!(nx >= 2 && nz >= 2) || !Array.isArray(doc.u) || !Array.isArray(doc.w) ||
      doc.u.length !== nx * nz || doc.w.length !== nx * nz) {
    return { error: 'the stored field is not a complete grid' };
  }
  const x0 = doc.x0 * L, z0 = doc.z0 * L, dx = doc.dx * L, dz = doc.dz * L;
  return {
    model: {
      kind: 'grid', x0, z0, x1: x0 + (nx - 1) * dx, z1: z0 + (nz - 1) * dz, nx, nz, name: doc.name,
      at(x, z) {
        const fx = Math.min(nx - 1, Math.max(0, (x - x0) / dx));
        const fz = Math.min(nz - 1, Math.max(0, (z - z0) / dz));
        const i = Math.min(nx - 2, Math.floor(fx)), j = Math.min(nz - 2, Math.floor(fz));
        const s = fx - i, t = fz - j;
        const k = j * nx + i;
        const mix = (a) => ((1 - s) * (1 - t) * a[k] + s * (1 - t) * a[k + 1] +
          (1 - s) * t * a[k + nx] + s * t * a[k + nx + 1]) * S;
        return [mix(doc.u), mix(doc.w)];
      },
    },
  };
}

// ---------------------------------------------------------------- wind map

// Draws the wind field and the path(s) on `svg`.
// spec: {model (SI, from make_microburst or gridded_wind), units {length,
//   speed}, paths: [{altitude, xs (the stations' x)}] and station {x,
//   altitude, square} (the computational square's side), all in the case's
//   units; either may be missing}.
// Returns {limit (max |w| drawn, case speed unit), arrows, paths}.
function draw_wind_map(svg, spec) {
  svg.textContent = '';
  const { width, height } = view_size(svg);
  const L = length_factor(spec.units.length), S = speed_factor(spec.units.speed);
  const model = spec.model;
  const paths = spec.paths || [];
  const station = spec.station || null;

  // Extent, in the case's length unit: the field (or 2.5 R either side of a
  // microburst's axis) together with everything drawn on it.
  let x_lo, x_hi, z_lo, z_hi;
  if (model.kind === 'grid') {
    x_lo = model.x0 / L; x_hi = model.x1 / L; z_lo = model.z0 / L; z_hi = model.z1 / L;
  } else {
    x_lo = (model.x_center - 2.5 * model.radius) / L; x_hi = (model.x_center + 2.5 * model.radius) / L;
    z_lo = 0; z_hi = 3 * model.max_outflow_altitude / L;
  }
  const tops = paths.map((p) => p.altitude);
  for (const p of paths) { x_lo = Math.min(x_lo, ...p.xs); x_hi = Math.max(x_hi, ...p.xs); }
  if (station) {
    const half = (station.square || 0) / 2;
    x_lo = Math.min(x_lo, station.x - half); x_hi = Math.max(x_hi, station.x + half);
    tops.push(station.altitude + half);
  }
  if (model.kind !== 'grid' && tops.length) z_hi = Math.max(z_hi, 1.15 * Math.max(...tops));
  else if (tops.length) z_hi = Math.max(z_hi, Math.max(...tops));
  z_lo = Math.min(z_lo, ...paths.map((p) => p.altitude), station ? station.altitude - (station.square || 0) / 2 : z_lo);

  const frame = {
    left: 64, top: 14, width: width - 64 - 104, height: height - 14 - 46,
    x: nice_ticks(x_lo, x_hi, 8), y: nice_ticks(z_lo, z_hi, 5),
    x_title: `x (${spec.units.length})`, y_title: `altitude (${spec.units.length})`,
  };
  // Keep the ticks but draw exactly the field's extent when it is a grid.
  if (model.kind === 'grid') { frame.x.lo = Math.min(frame.x.lo, x_lo); frame.y.lo = Math.min(frame.y.lo, z_lo); }
  const data_x = (px) => frame.x.lo + (px / frame.width) * (frame.x.hi - frame.x.lo);
  const data_z = (py) => frame.y.lo + (py / frame.height) * (frame.y.hi - frame.y.lo);

  // The colour map of w, one sample per 5 px.
  const nx = Math.max(8, Math.round(frame.width / 5)), nz = Math.max(4, Math.round(frame.height / 5));
  const w = new Float64Array(nx * nz);
  let limit = 0;
  for (let j = 0; j < nz; j += 1) {
    for (let i = 0; i < nx; i += 1) {
      const x = data_x(((i + 0.5) / nx) * frame.width) * L, z = data_z(((j + 0.5) / nz) * frame.height) * L;
      const value = model.at(x, z)[1] / S;
      w[j * nx + i] = value;
      if (Number.isFinite(value)) limit = Math.max(limit, Math.abs(value));
    }
  }
  const scale = limit > 0 ? limit : 1;
  svg.append(raster_image(nx, nz, (i, j) => [...diverging(w[j * nx + i] / scale), 255],
    { x: frame.left, y: frame.top, width: frame.width, height: frame.height }, 'colour-map'));
  const { sx, sy } = draw_axes(svg, frame);
  // draw_axes puts its grid over the map; lighten it there.
  svg.querySelector('g.grid').classList.add('over-map');

  // Arrows of (u, w) on a coarse grid, one speed scale for both components.
  const ax = 20, az = Math.max(4, Math.round(ax * frame.height / frame.width));
  const samples = [];
  let v_max = 0;
  for (let j = 0; j < az; j += 1) {
    for (let i = 0; i < ax; i += 1) {
      const px = ((i + 0.5) / ax) * frame.width, py = ((j + 0.5) / az) * frame.height;
      const [u, wz] = model.at(data_x(px) * L, data_z(py) * L).map((v) => v / S);
      samples.push([frame.left + px, frame.top + frame.height - py, u, wz]);
      v_max = Math.max(v_max, Math.hypot(u, wz));
    }
  }
  const cell = Math.min(frame.width / ax, frame.height / az);
  const px_per_speed = v_max > 0 ? (0.9 * cell) / v_max : 0;
  // Arrows near the frame's edge would poke out of it: clip them to it.
  const clip_id = `${svg.id || 'wind'}-clip`;
  const clip = svg_element('clipPath', { id: clip_id });
  clip.append(svg_element('rect', { x: frame.left, y: frame.top, width: frame.width, height: frame.height }));
  svg.append(clip);
  const arrows = svg_element('g', { class: 'arrows', 'clip-path': `url(#${clip_id})` });
  for (const [x, y, u, wz] of samples) {
    const d = arrow_path(x, y, u * px_per_speed, -wz * px_per_speed);
    if (d) arrows.append(svg_element('path', { d }));
  }
  svg.append(arrows);

  // A grid's extent: outside it the wind is the edge's (clamped).
  if (model.kind === 'grid') {
    svg.append(svg_element('rect', {
      x: sx(model.x0 / L), y: sy(model.z1 / L), width: sx(model.x1 / L) - sx(model.x0 / L),
      height: sy(model.z0 / L) - sy(model.z1 / L), class: 'grid-extent',
    }));
  }

  // The flight paths and the station.
  const path_group = svg_element('g', { class: 'paths' });
  paths.forEach((p, k) => {
    const cls = `series-${k % 6}`;
    const x_from = Math.min(...p.xs), x_to = Math.max(...p.xs);
    path_group.append(svg_element('line', { x1: sx(x_from), x2: sx(x_to), y1: sy(p.altitude), y2: sy(p.altitude), class: `flight-path ${cls}` }));
    for (const x of p.xs) path_group.append(svg_element('circle', { cx: sx(x), cy: sy(p.altitude), r: 2.4, class: `station-dot ${cls}` }));
    path_group.append(svg_element('text', { x: sx(x_from) + 4, y: sy(p.altitude) - 5, class: 'path-label' },
      `${P.short_number(p.altitude)} ${spec.units.length}`));
    // The flying direction: an arrowhead at the end the airfoil flies to.
    path_group.append(direction_head(spec.direction === -1 ? sx(x_from) : sx(x_to), sy(p.altitude), spec.direction, cls));
  });
  if (station) {
    if (station.square > 0) {
      const half = station.square / 2;
      path_group.append(svg_element('rect', {
        x: sx(station.x - half), y: sy(station.altitude + half),
        width: Math.max(1, sx(station.x + half) - sx(station.x - half)),
        height: Math.max(1, sy(station.altitude - half) - sy(station.altitude + half)), class: 'station-square',
      }));
    }
    path_group.append(svg_element('circle', { cx: sx(station.x), cy: sy(station.altitude), r: 3.5, class: 'station-dot station' }));
    path_group.append(direction_head(sx(station.x) + (spec.direction === -1 ? -14 : 14), sy(station.altitude), spec.direction, 'station'));
  }
  svg.append(path_group);

  // Legend: the colour bar of w and the arrow scale.
  const bar = { x: frame.left + frame.width + 22, y: frame.top + 22, width: 14, height: frame.height - 96 };
  colour_bar(svg, bar, scale, `w (${spec.units.speed})`);
  svg.append(svg_element('text', { x: bar.x - 8, y: bar.y + bar.height + 16, class: 'plot-note' }, 'negative: down'));
  if (v_max > 0) {
    const reference = nice_ticks(0, v_max, 2).ticks.find((t) => t > 0) || v_max;
    const length = reference * px_per_speed;
    const y = bar.y + bar.height + 40;
    svg.append(svg_element('path', { d: arrow_path(bar.x - 8, y, length, 0), class: 'arrow-key' }));
    svg.append(svg_element('text', { x: bar.x - 8, y: y + 16, class: 'plot-note' }, `${P.short_number(reference)} ${spec.units.speed}`));
  }
  svg.dataset.limit = String(scale);
  return { limit: scale, arrows: arrows.childElementCount, paths: paths.length };
}

// A filled arrowhead at (x, y) pointing along +x (direction 1) or -x (-1),
// with a title for assistive technology.
function direction_head(x, y, direction, cls) {
  const d = direction === -1 ? -1 : 1;
  const head = svg_element('path', {
    d: `M${x + 7 * d},${y} L${x - 3 * d},${y - 5} L${x - 3 * d},${y + 5} Z`,
    class: `flight-direction ${cls}`,
  });
  head.append(svg_element('title', {}, d === 1 ? 'flying toward +x' : 'flying toward -x'));
  return head;
}

// An arrow from (x, y) by (dx, dy) pixels as path data; '' when too short.
function arrow_path(x, y, dx, dy) {
  const length = Math.hypot(dx, dy);
  if (!(length > 0.8)) return '';
  const head = Math.min(4, 0.4 * length);
  const ux = dx / length, uy = dy / length;
  const tx = x + dx, ty = y + dy;
  const f = (v) => v.toFixed(1);
  return `M${f(x)},${f(y)}L${f(tx)},${f(ty)}` +
    `M${f(tx - head * (ux - 0.5 * uy))},${f(ty - head * (uy + 0.5 * ux))}L${f(tx)},${f(ty)}` +
    `L${f(tx - head * (ux + 0.5 * uy))},${f(ty - head * (uy - 0.5 * ux))}`;
}

// ---------------------------------------------------------------- flow map

// Ray-casting test against the closed polygon (xs, ys).
function inside_polygon(xs, ys, x, y) {
  let inside = false;
  for (let i = 0, j = xs.length - 1; i < xs.length; j = i, i += 1) {
    if ((ys[i] > y) !== (ys[j] > y) && x < ((xs[j] - xs[i]) * (y - ys[i])) / (ys[j] - ys[i]) + xs[i]) inside = !inside;
  }
  return inside;
}

// Bilinear interpolation of the node values `a` at (x, y), leaving out
// nodes inside the airfoil (their values are not flow values). null when
// every corner is inside or the point is off the grid.
function grid_sampler(field) {
  const n = field.n;
  const x0 = field.x[0], y0 = field.y[0];
  const h = field.x[1] - field.x[0];
  const inside = field.inside || [];
  return (a, x, y) => {
    const fx = (x - x0) / h, fy = (y - y0) / h;
    if (!(fx >= 0 && fy >= 0 && fx <= n - 1 && fy <= n - 1)) return null;
    const i = Math.min(n - 2, Math.floor(fx)), j = Math.min(n - 2, Math.floor(fy));
    const s = fx - i, t = fy - j;
    let sum = 0, weight = 0;
    for (const [di, dj, wgt] of [[0, 0, (1 - s) * (1 - t)], [1, 0, s * (1 - t)], [0, 1, (1 - s) * t], [1, 1, s * t]]) {
      const k = (j + dj) * n + i + di;
      if (inside[k] || !Number.isFinite(a[k])) continue;
      sum += wgt * a[k];
      weight += wgt;
    }
    return weight > 1e-9 ? sum / weight : null;
  };
}

// Streamlines through the grid velocity: seeded evenly along the upstream
// edge of the window, integrated with second-order Runge-Kutta in arc
// length, stopped at the window's edge, at the airfoil, or where the speed
// vanishes. Returns polylines [[x, y], ...] in chords.
function streamlines(field, airfoil, window, count) {
  const sample = grid_sampler(field);
  const velocity = (x, y) => {
    const u = sample(field.u, x, y), v = sample(field.v, x, y);
    return u === null || v === null ? null : [u, v];
  };
  const span = window.x_hi - window.x_lo;
  const ds = span / 300;
  let mean_u = 0;
  for (let k = 0; k < 5; k += 1) {
    const vel = velocity(window.x_lo + span * (k + 0.5) / 5, window.y_lo + 0.02 * (window.y_hi - window.y_lo));
    if (vel) mean_u += vel[0];
  }
  const sign = mean_u < 0 ? -1 : 1;
  const x_seed = sign > 0 ? window.x_lo + 1e-6 * span : window.x_hi - 1e-6 * span;
  const within = (x, y) => x >= window.x_lo && x <= window.x_hi && y >= window.y_lo && y <= window.y_hi;
  const blocked = (x, y) => airfoil && inside_polygon(airfoil.xs, airfoil.ys, x, y);
  const lines = [];
  for (let k = 0; k < count; k += 1) {
    let x = x_seed, y = window.y_lo + ((k + 0.5) / count) * (window.y_hi - window.y_lo);
    const line = [[x, y]];
    for (let step = 0; step < 3000; step += 1) {
      const v1 = velocity(x, y);
      if (!v1) break;
      const q1 = Math.hypot(v1[0], v1[1]);
      if (!(q1 > 1e-9)) break;
      const xm = x + 0.5 * ds * sign * v1[0] / q1, ym = y + 0.5 * ds * sign * v1[1] / q1;
      const v2 = velocity(xm, ym);
      if (!v2) break;
      const q2 = Math.hypot(v2[0], v2[1]);
      if (!(q2 > 1e-9)) break;
      x += ds * sign * v2[0] / q2;
      y += ds * sign * v2[1] / q2;
      if (!within(x, y) || blocked(x, y)) break;
      line.push([x, y]);
    }
    if (line.length > 2) lines.push(line);
  }
  return lines;
}

// Draws the result's grid field: vorticity colour map, streamlines and the
// airfoil outline, in chords with equal scales. zoom "airfoil" shows the
// 2.5-chord square around the airfoil, anything else the whole grid.
// Returns {limit, streamlines}.
function draw_flow_map(svg, field, panels, zoom) {
  svg.textContent = '';
  const { width, height } = view_size(svg);
  const n = field.n;
  const grid_lo = field.x[0], grid_hi = field.x[n - 1];
  const grid_ylo = field.y[0], grid_yhi = field.y[n * (n - 1)];
  let window = { x_lo: grid_lo, x_hi: grid_hi, y_lo: grid_ylo, y_hi: grid_yhi };
  if (zoom === 'airfoil') {
    const clamp_x = (v) => Math.min(grid_hi, Math.max(grid_lo, v));
    const clamp_y = (v) => Math.min(grid_yhi, Math.max(grid_ylo, v));
    window = { x_lo: clamp_x(-0.75), x_hi: clamp_x(1.75), y_lo: clamp_y(-1.25), y_hi: clamp_y(1.25) };
  }
  const side = Math.min(height - 14 - 46, width - 56 - 110);
  const aspect = (window.y_hi - window.y_lo) / (window.x_hi - window.x_lo);
  const frame = {
    left: 56, top: 14,
    width: aspect >= 1 ? side / aspect : side, height: aspect >= 1 ? side : side * aspect,
    x: { lo: window.x_lo, hi: window.x_hi }, y: { lo: window.y_lo, hi: window.y_hi },
    x_title: 'x/c', y_title: 'y/c',
  };
  const x_ticks = nice_ticks(window.x_lo, window.x_hi, 5), y_ticks = nice_ticks(window.y_lo, window.y_hi, 5);
  frame.x.ticks = x_ticks.ticks.filter((t) => t >= window.x_lo - 1e-9 && t <= window.x_hi + 1e-9);
  frame.y.ticks = y_ticks.ticks.filter((t) => t >= window.y_lo - 1e-9 && t <= window.y_hi + 1e-9);
  frame.x.label = x_ticks.label;
  frame.y.label = y_ticks.label;

  const sample = grid_sampler(field);
  const airfoil = panels && Array.isArray(panels.nodes_x) && panels.nodes_x.length > 2
    ? { xs: panels.nodes_x, ys: panels.nodes_y } : null;
  const nx = Math.max(8, Math.round(frame.width / 3)), ny = Math.max(8, Math.round(frame.height / 3));
  const omega = new Float64Array(nx * ny).fill(Number.NaN);
  let limit = 0;
  for (let j = 0; j < ny; j += 1) {
    for (let i = 0; i < nx; i += 1) {
      const x = window.x_lo + ((i + 0.5) / nx) * (window.x_hi - window.x_lo);
      const y = window.y_lo + ((j + 0.5) / ny) * (window.y_hi - window.y_lo);
      const value = sample(field.vorticity, x, y);
      if (value === null) continue;
      omega[j * nx + i] = value;
      limit = Math.max(limit, Math.abs(value));
    }
  }
  const scale = limit > 1e-12 ? limit : 1;
  svg.append(raster_image(nx, ny, (i, j) => {
    const value = omega[j * nx + i];
    return Number.isFinite(value) ? [...diverging(value / scale), 255] : [0, 0, 0, 0];
  }, { x: frame.left, y: frame.top, width: frame.width, height: frame.height }, 'colour-map'));
  const { sx, sy } = draw_axes(svg, frame);
  svg.querySelector('g.grid').classList.add('over-map');

  const lines = streamlines(field, airfoil, window, 26);
  const group = svg_element('g', { class: 'streamlines' });
  for (const line of lines) {
    group.append(svg_element('polyline', { points: P.run_points(line, sx, sy), class: 'streamline' }));
  }
  svg.append(group);
  if (airfoil) svg.append(svg_element('polygon', { points: P.polyline_points(airfoil.xs, airfoil.ys, sx, sy), class: 'airfoil' }));

  const bar = { x: frame.left + frame.width + 26, y: frame.top + 22, width: 14, height: frame.height - 60 };
  colour_bar(svg, bar, scale, 'ω');
  svg.append(svg_element('text', { x: bar.x - 10, y: bar.y + bar.height + 18, class: 'plot-note' }, 'speed/chord'));
  if (!(limit > 1e-12)) {
    svg.append(svg_element('text', { x: frame.left + 8, y: frame.top + 18, class: 'plot-note map-note' }, 'ω = 0 everywhere (irrotational onset)'));
  }
  svg.dataset.limit = String(scale);
  return { limit: scale, streamlines: lines.length };
}

export {
  length_factor, speed_factor, MICROBURST_DEFAULTS, make_microburst, gridded_wind,
  draw_wind_map, draw_flow_map, streamlines, inside_polygon,
};
