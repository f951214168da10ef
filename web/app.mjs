// shearfoil's web page, the entry module: wires the form, the result panel
// and the recent-jobs table together. The page builds a case from the form
// (form.mjs, case_builder.mjs; defaults from GET /v1/schema/case),
// submits it to POST /v1/jobs and follows the job (jobs.mjs), and draws its
// result as inline SVG (results.mjs: Cp, shape, history, flow, boundary
// layers; sweeps.mjs: polars and flights), the wind field it flies through
// (windfields.mjs, fields.mjs) and several jobs over one another
// (compare.mjs). Plain ES modules with no build step and no dependencies;
// every value from the server reaches the page through textContent or SVG
// attributes, never as markup.
import { $ } from './dom.mjs';
import { api, open_api_link } from './api.mjs';
import { load_schema_defaults, update_visibility, convert_units, apply_domain_default, apply_joukowski_preset } from './form.mjs';
import { clear_errors, clear_field_error, show_general_error } from './errors.mjs';
import { clear_result, draw_flow, shown } from './results.mjs';
import { schedule_form_redraw, refresh_windfields, upload_windfield } from './windfields.mjs';
import { submit_case, cancel_job, refresh_jobs } from './jobs.mjs';
import { compare_picked, clear_compare } from './compare.mjs';

const JOBS_REFRESH_MS = 5000;

async function fetch_case_schema() {
  const response = await api('GET', '/v1/schema/case');
  if (response.status !== 200 || typeof response.body !== 'object') throw new Error(`HTTP ${response.status}`);
  return response.body;
}

async function init() {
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
      if (shown()) clear_result();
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
  $('#refresh-windfields').addEventListener('click', () => refresh_windfields().catch(() => {}));
  $('#windfield-upload').addEventListener('click', upload_windfield);
  $('#cancel').addEventListener('click', () => cancel_job().catch((error) => show_general_error('Network error', [String(error)])));
  $('#flow-zoom').addEventListener('change', () => { if (shown()) draw_flow(shown().result); });
  for (const anchor of [$('#table-csv'), $('#plot-svg'), $('#bl-csv')]) {
    anchor.addEventListener('click', (event) => open_api_link(event).catch((error) => show_general_error('Network error', [String(error)])));
  }
  $('#dat-file').addEventListener('change', async (event) => {
    const file = event.target.files && event.target.files[0];
    if (!file) return;
    $('#dat-text').value = await file.text();
    clear_field_error($('#dat-text'));
  });
  $('#refresh-jobs').addEventListener('click', refresh_jobs);
  $('#compare-jobs').addEventListener('click', () => compare_picked().catch((error) => show_general_error('Network error', [String(error)])));
  $('#compare-clear').addEventListener('click', clear_compare);
  clear_result('Submit a case to see its pressure distribution.');
  refresh_jobs();
  refresh_windfields().catch(() => {});

  // The form's defaults come from the contract's schema; Solve waits for
  // them (an empty field would be left to the server's default anyway). A
  // server started with --protect-reads answers 401 until the API token is
  // given: then the defaults are read again when it is.
  const read_defaults = async (keep_edits) => {
    try {
      const filled = await load_schema_defaults(fetch_case_schema, keep_edits);
      form.dataset.defaults = `schema:${filled}`;
      $('#defaults-note').textContent = '';
    } catch (error) {
      form.dataset.defaults = 'unavailable';
      const needs_token = /HTTP 401/.test(String(error.message));
      $('#defaults-note').textContent = `The case schema could not be read (${error.message || error}): ` +
        'empty fields take the server\'s defaults.' + (needs_token ? ' This server needs the API token (under "Connection").' : '');
      if (needs_token) $('#api-token').closest('details').open = true;
    }
  };
  await read_defaults(false);
  $('#api-token').addEventListener('change', () => {
    if (form.dataset.defaults === 'unavailable') read_defaults(true).then(() => schedule_form_redraw());
  });
  remember_units();
  update_visibility();
  schedule_form_redraw();
  $('#submit').disabled = false;
  setInterval(() => { if (document.visibilityState === 'visible') refresh_jobs(); }, JOBS_REFRESH_MS);
}

init();
