// Jobs on the page: submitting the form's case, following a job until it
// is terminal (status, progress, cancel), and the table of recent jobs, from
// which a finished job is shown again or picked for comparison.
import { $, $$, sleep } from './dom.mjs';
import { api, link_href } from './api.mjs';
import { build_case } from './form.mjs';
import { clear_errors, show_field_errors, show_general_error, show_problem, error_text } from './errors.mjs';
import { clear_result, render_result } from './results.mjs';
import { compare_cell, remember_jobs } from './compare.mjs';

const TERMINAL = new Set(['succeeded', 'failed', 'canceled']);
const JOBS_LIMIT = 20;
const POLL_FIRST_MS = 120;   // first status poll; grows to POLL_MAX_MS
const POLL_MAX_MS = 1000;
const FOLLOW_LIMIT_MS = 30 * 60 * 1000;  // stop polling one job after 30 min

function format_time(value) {
  if (value === undefined || value === null || value === '') return '';
  let date;
  if (typeof value === 'number') date = new Date(value < 1e12 ? value * 1000 : value);
  else date = new Date(value);
  if (Number.isNaN(date.getTime())) return String(value);
  const today = new Date().toDateString() === date.toDateString();
  return today ? date.toLocaleTimeString() : date.toLocaleString();
}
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
export async function cancel_job() {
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

export async function submit_case(event) {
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
    row.append(id_cell, status_cell, time_cell, action_cell, compare_cell(job));
    rows.push(row);
  }
  if (rows.length === 0) {
    const row = document.createElement('tr');
    const cell = document.createElement('td');
    cell.colSpan = 5;
    cell.className = 'empty';
    cell.textContent = 'No jobs yet.';
    row.append(cell);
    rows.push(row);
  }
  body.replaceChildren(...rows);
  mark_selected_row(shown_job);
}

export async function refresh_jobs() {
  if (jobs_in_flight) return;
  jobs_in_flight = true;
  try {
    const response = await api('GET', `/v1/jobs?limit=${JOBS_LIMIT}`);
    if (response.status === 200 && response.body && Array.isArray(response.body.jobs)) {
      remember_jobs(response.body.jobs);
      render_jobs(response.body.jobs);
      $('#jobs').dataset.loaded = 'true';
    }
  } catch {
    // The table keeps its last contents; the next refresh tries again.
  } finally {
    jobs_in_flight = false;
  }
}

export function show_job(job_id) {
  clear_errors();
  clear_result('Loading…');
  $('#status').textContent = `Job ${job_id}: loading…`;
  $('#status').dataset.state = 'loading';
  max_iterations = null;
  mark_selected_row(job_id);
  follow(job_id, null).catch((error) => show_general_error('Network error', [String(error)]));
}
