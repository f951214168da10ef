// Several jobs on one picture: pick finished jobs in the recent-jobs table
// (the "Compare" check boxes), then "Compare" overlays their Cp curves
// (single cases: one colour per job, solid upper and dashed lower surface)
// and their polar curves (α polars: Cl-α and Cm_c/4-α, and the drag polar
// when every polar carries viscous drag), with a legend naming each job.
// Drawn here from each job's GET /v1/jobs/{id}/result; the server's own
// overlay SVG is not needed.
import { $ } from './dom.mjs';
import { api, link_href } from './api.mjs';
import { clear_svg } from './plot.mjs';
import { overlay_series } from './curves.mjs';
import { draw_curves, legend_item } from './sweeps.mjs';

const MAX_JOBS = 6;          // one colour each (series-0 .. series-5)
const picked = new Set();    // ids of the jobs picked for comparison, in order
const known = new Map();     // id -> the job as the list gave it (description, name, kind, links)
const results = new Map();   // id -> its result (a finished job's result does not change)

// Remembers the listed jobs (for their labels and links).
export function remember_jobs(jobs) {
  for (const job of jobs) known.set(String(job.id), job);
}

function job_label(id) {
  const job = known.get(id) || {};
  const what = job.name || job.description || (job.kind ? `${job.kind}` : '');
  return what ? `Job ${id}: ${what}` : `Job ${id}`;
}

function update_button() {
  const button = $('#compare-jobs');
  button.disabled = picked.size < 1;
  button.textContent = picked.size > 0 ? `Compare ${picked.size} job${picked.size === 1 ? '' : 's'}` : 'Compare';
}

// The table cell with a job's "compare" check box (finished single cases
// and polars; a flight's curves are along a path, not comparable here).
export function compare_cell(job) {
  const cell = document.createElement('td');
  const id = String(job.id);
  if (job.status !== 'succeeded' || job.kind === 'flight') return cell;
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.className = 'compare-pick';
  box.dataset.id = id;
  box.checked = picked.has(id);
  box.setAttribute('aria-label', `Compare job ${id}`);
  box.addEventListener('change', () => {
    if (box.checked) {
      if (picked.size >= MAX_JOBS) {
        box.checked = false;
        $('#compare-note').textContent = `At most ${MAX_JOBS} jobs in one picture.`;
        return;
      }
      picked.add(id);
    } else {
      picked.delete(id);
    }
    update_button();
  });
  cell.append(box);
  return cell;
}

async function result_of(id) {
  if (results.has(id)) return results.get(id);
  const job = known.get(id);
  const href = link_href(job && job.links, 'result', `/v1/jobs/${encodeURIComponent(id)}/result`);
  const response = await api('GET', href);
  if (response.status !== 200 || typeof response.body !== 'object') return null;
  results.set(id, response.body);
  return response.body;
}

export function clear_compare() {
  picked.clear();
  for (const box of document.querySelectorAll('.compare-pick')) box.checked = false;
  update_button();
  for (const id of ['compare-cp-plot', 'compare-cl-plot', 'compare-cm-plot', 'compare-drag-plot']) clear_svg(document.getElementById(id));
  $('#compare-legend').replaceChildren();
  $('#compare-note').textContent = '';
  $('#compare-section').hidden = true;
  delete $('#compare-section').dataset.jobs;
}

// Fetches the picked jobs' results and draws them over one another.
export async function compare_picked() {
  const ids = [...picked];
  if (ids.length === 0) return;
  const section = $('#compare-section');
  const note = $('#compare-note');
  note.textContent = 'Reading the results…';
  section.hidden = false;
  const entries = [];
  for (const id of ids) entries.push({ id, label: job_label(id), result: await result_of(id) });
  const series = overlay_series(entries);
  const colour = new Map(ids.map((id, k) => [id, `series-${k % MAX_JOBS}`]));
  const legend = [];

  $('#compare-cp-figure').hidden = series.cp.length === 0;
  if (series.cp.length) {
    const lines = [];
    for (const s of series.cp) {
      const cls = colour.get(s.id);
      lines.push({ xs: s.upper.xs, ys: s.upper.ys, cls: `${cls} upper`, markers: false, job: s.id });
      lines.push({ xs: s.lower.xs, ys: s.lower.ys, cls: `${cls} lower`, dashed: true, markers: false, job: s.id });
    }
    draw_curves($('#compare-cp-plot'), 'x/c', '−C_p', lines);
  }
  const polar_shown = series.polar.length > 0;
  $('#compare-polar-pair').hidden = !polar_shown;
  const all_viscous = polar_shown && series.polar.every((p) => p.viscous);
  $('#compare-drag-figure').hidden = !all_viscous;
  if (polar_shown) {
    const lift = [], moment = [], drag = [];
    for (const p of series.polar) {
      const cls = colour.get(p.id);
      lift.push({ xs: p.alpha, ys: p.cl, cls, job: p.id });
      moment.push({ xs: p.alpha, ys: p.cm_le, cls, job: p.id });
      if (p.cm_c4) moment.push({ xs: p.alpha, ys: p.cm_c4, cls, dashed: true, job: p.id });
      if (all_viscous) drag.push({ xs: p.cd, ys: p.cl, cls, job: p.id });
    }
    draw_curves($('#compare-cl-plot'), 'α (deg)', 'Cl', lift);
    draw_curves($('#compare-cm-plot'), 'α (deg)', 'Cm', moment);
    if (all_viscous) draw_curves($('#compare-drag-plot'), 'Cd', 'Cl', drag);
  }
  for (const s of series.cp.concat(series.polar)) {
    const item = legend_item(colour.get(s.id), false, s.label);
    item.dataset.job = s.id;
    legend.push(item);
  }
  $('#compare-legend').replaceChildren(...legend);
  const notes = [];
  if (series.cp.length) notes.push('Cp: solid upper surface, dashed lower surface.');
  if (polar_shown) notes.push('Polars: Cm_le solid, Cm_c/4 dashed.');
  for (const s of series.skipped) notes.push(`${s.label} is not drawn: ${s.reason}.`);
  note.textContent = notes.join(' ');
  section.dataset.jobs = ids.join(',');
}
