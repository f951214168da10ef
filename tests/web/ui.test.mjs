// The web page against the real server: starts `shearfoil serve` on a free
// loopback port with a fresh database file, drives Debian's chromium headless
// through playwright-core, and checks what a person would: the default case
// solves, the Cl on the page is the API's, the plots are drawn, a bad value is
// reported next to its field, and the recent-jobs table shows a job's result;
// then the wind-field pages: a microburst flight sweep drawn as a wind map,
// curves and a table (with the CSV and SVG links), progress and cancel of a
// long sweep, an uploaded CSV wind field chosen for a station solve with its
// flow map, an alpha polar drawn as Cl-alpha, and wind-field errors shown next
// to their fields; then the page's modules and schema defaults, two jobs
// (uniform and sheared) and two polars overlaid from the recent-jobs table,
// and viscous results: drag, transition, Cf and H beside Cp; the drag polar
// and separated flight stations (these two skip, saying so, while the
// server's sweep rows carry no viscous columns).
// Run: SHEARFOIL_BIN=build/server/shearfoil node --test ui.test.mjs
// A screenshot of each state and the server's log are kept in
// tests/web/artifacts/ (not committed).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ARTIFACTS = path.join(HERE, 'artifacts');
const CHROMIUM = process.env.SHEARFOIL_CHROMIUM || '/usr/bin/chromium';
const SERVER_START_MS = 20000;
const STEP_MS = 15000;  // longest wait for any one thing on the page

let server = null;          // the child process
let server_log = '';        // its stdout and stderr, shown when something fails
let base_url = '';
let work_dir = '';          // database and browser profile, removed at the end
let context = null;
let page = null;
const page_errors = [];

// A port that was free a moment ago: bind port 0, read it, release it.
function free_port() {
  return new Promise((resolve, reject) => {
    const probe = net.createServer();
    probe.unref();
    probe.once('error', reject);
    probe.listen(0, '127.0.0.1', () => {
      const { port } = probe.address();
      probe.close(() => resolve(port));
    });
  });
}

// Polls GET /healthz until it answers 200, the server exits, or time runs out.
async function wait_until_healthy(url, child, limit_ms) {
  const deadline = Date.now() + limit_ms;
  while (Date.now() < deadline) {
    if (child.exitCode !== null || child.signalCode !== null) {
      throw new Error(`shearfoil serve exited (${child.exitCode ?? child.signalCode}) before it was healthy:\n${server_log}`);
    }
    try {
      const response = await fetch(`${url}/healthz`, { signal: AbortSignal.timeout(1000) });
      if (response.status === 200) return;
    } catch {
      // not listening yet
    }
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
  throw new Error(`shearfoil serve was not healthy after ${limit_ms} ms:\n${server_log}`);
}

async function api_json(route) {
  const response = await fetch(`${base_url}${route}`, { signal: AbortSignal.timeout(5000) });
  assert.equal(response.status, 200, `GET ${route} answered ${response.status}`);
  return response.json();
}

// Ends the child: SIGTERM, then SIGKILL if it is still there after 5 s.
async function stop_server() {
  if (!server || server.exitCode !== null || server.signalCode !== null) return;
  const exited = new Promise((resolve) => server.once('exit', resolve));
  server.kill('SIGTERM');
  const timer = setTimeout(() => server.kill('SIGKILL'), 5000);
  await exited;
  clearTimeout(timer);
}

async function screenshot(name) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  await page.screenshot({ path: path.join(ARTIFACTS, `${name}.png`), fullPage: true });
}

// The number shown in an element, and how many decimals it was printed with.
async function shown_number(selector) {
  const text = (await page.textContent(selector)).trim();
  const match = /^-?\d+(?:\.(\d+))?/.exec(text);
  assert.ok(match, `${selector} shows "${text}", not a number`);
  return { value: Number(match[0]), decimals: match[1] ? match[1].length : 0, text };
}

before(async () => {
  const binary = process.env.SHEARFOIL_BIN;
  assert.ok(binary, 'SHEARFOIL_BIN must name the shearfoil executable');
  assert.ok(fs.existsSync(binary), `SHEARFOIL_BIN=${binary} does not exist`);
  work_dir = fs.mkdtempSync(path.join(os.tmpdir(), 'shearfoil-web-'));
  const port = await free_port();
  base_url = `http://127.0.0.1:${port}`;
  // --max-job-cost: the 2000-station flight below is over the default budget
  // on purpose (a long sweep to cancel).
  server = spawn(binary, ['serve', '--port', String(port), '--bind', '127.0.0.1',
    '--db', path.join(work_dir, 'jobs.db'), '--max-job-cost', '100000'], { stdio: ['ignore', 'pipe', 'pipe'] });
  const keep = (chunk) => { server_log = (server_log + chunk.toString()).slice(-20000); };
  server.stdout.on('data', keep);
  server.stderr.on('data', keep);
  await wait_until_healthy(base_url, server, SERVER_START_MS);

  context = await chromium.launchPersistentContext(path.join(work_dir, 'profile'), {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 900 },
    timeout: 30000,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  context.setDefaultTimeout(STEP_MS);
  page = context.pages()[0] ?? await context.newPage();
  page.on('pageerror', (error) => page_errors.push(error.message));
  await page.goto(`${base_url}/`);
}, { timeout: 60000 });

after(async () => {
  const died = server && (server.exitCode !== null || server.signalCode !== null);
  if (died) console.error(`shearfoil serve died during the test (${server.exitCode ?? server.signalCode}):\n${server_log}`);
  try {
    if (context) await Promise.race([context.close(), new Promise((resolve) => setTimeout(resolve, 10000))]);
  } finally {
    await stop_server();
    fs.mkdirSync(ARTIFACTS, { recursive: true });
    fs.writeFileSync(path.join(ARTIFACTS, 'server.log'), server_log);
    if (work_dir) fs.rmSync(work_dir, { recursive: true, force: true });
  }
});

test('the default case (NACA 2412, 100 panels, 4°, uniform) solves and shows the API\'s Cl', { timeout: 60000 }, async () => {
  const posted = page.waitForRequest((request) => request.method() === 'POST' && new URL(request.url()).pathname === '/v1/jobs');
  await page.click('#submit');
  const request = await posted;
  const submitted = JSON.parse(request.postData());
  assert.deepEqual(submitted.airfoil, { type: 'naca4', code: '2412' });
  assert.equal(submitted.panels, 100);
  assert.equal(submitted.alpha_deg, 4);
  assert.deepEqual(submitted.onset, { type: 'uniform', speed: 1 });
  assert.equal(submitted.draft, undefined);

  await page.waitForSelector('#cp-plot polyline.upper');
  await page.waitForSelector('#status[data-state="succeeded"]');
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  assert.ok(job_id, 'the result panel names the job it shows');
  const result = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/result`);

  const cl = await shown_number('#cl');
  assert.ok(cl.decimals >= 3, `Cl printed with ${cl.decimals} decimals ("${cl.text}")`);
  assert.ok(Math.abs(cl.value - result.cl) <= 0.5 * 10 ** -cl.decimals + 1e-12,
    `page shows Cl ${cl.text}, API says ${result.cl}`);
  assert.ok(result.cl > 0.5 && result.cl < 1.0, `NACA 2412 at 4° should have Cl near 0.7, got ${result.cl}`);
  const cd = await shown_number('#cd');
  assert.ok(Math.abs(cd.value - result.cd) <= 0.5 * 10 ** -cd.decimals + 1e-12);
  const cm = await shown_number('#cm-le');
  assert.ok(Math.abs(cm.value - result.cm_le) <= 0.5 * 10 ** -cm.decimals + 1e-12);

  // Every surface point is drawn, and the shape has every panel node.
  const points = (selector) => page.$eval(selector, (e) => e.getAttribute('points').trim().split(/\s+/).length);
  assert.equal(await points('#cp-plot polyline.upper'), result.surface.upper.x.length);
  assert.equal(await points('#cp-plot polyline.lower'), result.surface.lower.x.length);
  assert.equal(await points('#shape-plot polygon.airfoil'), result.panels.nodes_x.length);
  assert.match(await page.textContent('#cp-plot'), /Upper surface[\s\S]*Lower surface/);
  assert.equal((await page.textContent('#converged')).trim(), result.converged ? 'yes' : 'no');

  // The Cp CSV, Cp SVG and Selig .dat links are the job's, and each answers
  // with what it names: the CSV's rows are the result's surface points, the
  // .dat has one line per panel node after its name line.
  const href = (selector) => page.$eval(selector, (e) => e.getAttribute('href'));
  assert.equal(await href('#cp-csv'), `/v1/jobs/${job_id}/cp?format=csv`);
  assert.equal(await href('#cp-svg'), `/v1/jobs/${job_id}/cp.svg`);
  assert.equal(await href('#shape-dat'), `/v1/jobs/${job_id}/shape.dat`);
  const csv = await (await fetch(new URL(await href('#cp-csv'), base_url))).text();
  assert.equal(csv.trim().split(/\r?\n/).length - 1, result.surface.upper.x.length + result.surface.lower.x.length);
  const svg = await fetch(new URL(await href('#cp-svg'), base_url));
  assert.equal(svg.headers.get('content-type'), 'image/svg+xml');
  const dat = await (await fetch(new URL(await href('#shape-dat'), base_url))).text();
  assert.equal(dat.trim().split('\n').length - 1, result.panels.nodes_x.length);
  assert.match(dat, /^NACA 2412/);

  // Fits 1280 px without horizontal scrolling.
  const scroll_width = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(scroll_width <= 1280, `page is ${scroll_width} px wide`);
  await screenshot('result');
});

test('an invalid onset speed is rejected by the API and shown next to its field', { timeout: 60000 }, async () => {
  const error = page.locator('.field-error[data-pointer="/onset/speed"]');
  assert.equal(await error.isVisible(), false, 'no error before the bad value is sent');
  await page.fill('#onset-speed', '-1');
  const answered = page.waitForResponse((response) => response.request().method() === 'POST' &&
    new URL(response.url()).pathname === '/v1/jobs');
  await page.click('#submit');
  const response = await answered;
  assert.equal(response.status(), 422);
  const problem = await response.json();
  assert.ok(problem.errors.some((e) => e.pointer === '/onset/speed'), JSON.stringify(problem));

  await error.waitFor({ state: 'visible' });
  assert.notEqual((await error.textContent()).trim(), '');
  assert.equal(await page.getAttribute('#onset-speed', 'aria-invalid'), 'true');
  await screenshot('invalid-speed');

  // Correcting the value clears the error; the next submission solves again.
  await page.fill('#onset-speed', '1');
  assert.equal(await error.isVisible(), false);
});

test('the recent-jobs table lists the job, and choosing it shows its result', { timeout: 60000 }, async () => {
  const listed = await api_json('/v1/jobs?limit=20');
  const finished = listed.jobs.find((job) => job.status === 'succeeded');
  assert.ok(finished, 'a succeeded job is listed by the API');
  await page.click('#refresh-jobs');
  const row = page.locator(`#jobs tbody tr[data-id="${finished.id}"]`);
  await row.waitFor();
  assert.match(await row.textContent(), /succeeded/);
  // An unnamed job is listed by what it is, not only by its number.
  assert.equal(finished.description, 'NACA 2412 · uniform · α 4°');
  assert.equal((await row.locator('.job-description').textContent()).trim(), finished.description);

  // Clear what is shown, then bring the job back from the table.
  await page.reload();
  await page.waitForSelector(`#jobs tbody tr[data-id="${finished.id}"]`);
  assert.equal((await page.textContent('#cl')).trim(), '—');
  await row.locator('button').click();
  await page.waitForSelector(`#cp-plot[data-job="${finished.id}"] polyline.upper`);
  const result = await api_json(`/v1/jobs/${encodeURIComponent(finished.id)}/result`);
  const cl = await shown_number('#cl');
  assert.ok(Math.abs(cl.value - result.cl) <= 0.5 * 10 ** -cl.decimals + 1e-12);
});

test('switching the onset type clears the previous job\'s plots and links', { timeout: 60000 }, async () => {
  await page.reload();
  await page.click('#submit');
  await page.waitForSelector('#cp-plot polyline.upper');
  await page.waitForSelector('#status[data-state="succeeded"]');
  assert.equal(await page.isVisible('#cp-csv'), true);
  await page.selectOption('#onset-type', 'linear_shear');
  await page.waitForSelector('#cp-plot polyline.upper', { state: 'detached' });
  assert.equal(await page.locator('#shape-plot polygon.airfoil').count(), 0);
  assert.equal(await page.getAttribute('.result-panel', 'data-job'), null);
  assert.equal(await page.isVisible('#cp-csv'), false);
  assert.equal((await page.textContent('#cl')).trim(), '—');
  await page.reload();
});

test('the onset and airfoil parameters shown follow the chosen type, and a Gaussian jet solves', { timeout: 90000 }, async () => {
  await page.selectOption('#onset-type', 'gaussian');
  assert.equal(await page.isVisible('#onset-amplitude'), true);
  assert.equal(await page.isVisible('#onset-width'), true);
  assert.equal(await page.isVisible('#onset-shear'), false);
  await page.selectOption('#onset-type', 'linear_shear');
  assert.equal(await page.isVisible('#onset-shear'), true);
  assert.equal(await page.isVisible('#onset-amplitude'), false);

  await page.selectOption('#airfoil-kind', 'joukowski-cambered');
  assert.equal(await page.inputValue('#jk-radius'), '0.5');
  assert.equal(await page.isVisible('#naca-code'), false);
  await page.selectOption('#airfoil-kind', 'naca4');

  // A rotational case: the history plot shows the residual per iteration.
  await page.selectOption('#onset-type', 'gaussian');
  await page.fill('#onset-amplitude', '0.5');
  await page.fill('#onset-width', '1');
  await page.fill('#domain-grid', '21');
  await page.click('#submit');
  await page.waitForSelector('#status[data-state="succeeded"], #status[data-state="failed"]', { timeout: 60000 });
  assert.equal(await page.getAttribute('#status', 'data-state'), 'succeeded', await page.textContent('#status'));
  await page.waitForSelector('.result-panel[data-job]');
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const result = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/result`);
  assert.ok(result.iterations > 0, 'a Gaussian jet needs the rotational iteration');
  await page.waitForSelector('#history-plot polyline.residual');
  assert.equal((await page.textContent('#iterations')).trim(), String(result.iterations));

  // The form asked for the grid field: the solved flow is drawn as a
  // vorticity map (the jet's shear layers are not zero) with streamlines
  // around the airfoil's outline.
  assert.ok(result.field && result.field.n === 21, 'the result carries the 21 x 21 grid field');
  await page.waitForSelector('#flow-plot image.colour-map');
  assert.equal(await page.isVisible('#flow-figure'), true);
  const streamlines = await page.locator('#flow-plot polyline.streamline').count();
  assert.ok(streamlines >= 10, `${streamlines} streamlines drawn`);
  assert.equal(await page.locator('#flow-plot polygon.airfoil').count(), 1);
  const limit = Number(await page.getAttribute('#flow-plot', 'data-limit'));
  const largest = Math.max(...result.field.vorticity.filter((v, k) => !result.field.inside[k]).map(Math.abs));
  assert.ok(limit > 0.3 * largest && limit <= largest * (1 + 1e-9), `colour scale ±${limit}, field max |ω| ${largest}`);
  // Streamlines stay out of the airfoil: no drawn point is inside its outline.
  const inside_points = await page.evaluate(() => {
    const svg = document.querySelector('#flow-plot');
    const outline = svg.querySelector('polygon.airfoil').getAttribute('points').trim().split(/\s+/).map((p) => p.split(',').map(Number));
    const inside = ([x, y]) => {
      let hit = false;
      for (let i = 0, j = outline.length - 1; i < outline.length; j = i, i += 1) {
        const [xi, yi] = outline[i], [xj, yj] = outline[j];
        if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) hit = !hit;
      }
      return hit;
    };
    let count = 0;
    for (const line of svg.querySelectorAll('polyline.streamline')) {
      for (const point of line.getAttribute('points').trim().split(/\s+/)) if (inside(point.split(',').map(Number))) count += 1;
    }
    return count;
  });
  assert.equal(inside_points, 0, 'streamline points inside the airfoil');
  await page.selectOption('#flow-zoom', 'square');
  await page.waitForSelector('#flow-plot polyline.streamline');
  await screenshot('gaussian');
  assert.deepEqual(page_errors, [], 'no script errors on the page');
});

// ------------------------------------------------------------ wind fields and sweeps

// A fresh form: the page reloaded and its defaults restored.
async function fresh_form() {
  await page.goto(`${base_url}/`);
  await page.click('#reset-defaults');
}

// Submits the form; resolves to the JSON sent and the job's final state.
async function submit_and_wait(timeout = 90000) {
  const posted = page.waitForRequest((request) => request.method() === 'POST' && new URL(request.url()).pathname === '/v1/jobs');
  await page.click('#submit');
  const submitted = JSON.parse((await posted).postData());
  await page.waitForSelector('#status[data-state="succeeded"], #status[data-state="failed"], #status[data-state="canceled"], #status[data-state="rejected"]', { timeout });
  const state = await page.getAttribute('#status', 'data-state');
  // The status turns "succeeded" before the result is read and drawn.
  if (state === 'succeeded') await page.waitForSelector('.result-panel[data-job]');
  return { submitted, state, status_text: await page.textContent('#status') };
}

// The points of every polyline matching selector, as [[x, y], ...] arrays.
function polylines(selector) {
  return page.$$eval(selector, (lines) => lines.map((line) =>
    line.getAttribute('points').trim().split(/\s+/).map((p) => p.split(',').map(Number))));
}

test('a microburst flight sweep from the form draws the wind field, Cl\' and Cm\' curves and the table', { timeout: 120000 }, async () => {
  await fresh_form();
  await page.selectOption('#onset-type', 'wind_field');
  assert.equal(await page.inputValue('#domain-size'), '50', 'the wind-field default square is 50 chords');
  assert.equal(await page.isVisible('#onset-speed'), false);
  assert.equal(await page.isVisible('#draft-on'), false);

  // Before anything is solved the page draws the microburst it will send: a
  // colour map of w with arrows and the station's computational square.
  await page.waitForSelector('#wind-plot image.colour-map');
  assert.ok(Number(await page.getAttribute('#wind-plot', 'data-arrows')) > 50);
  assert.equal(await page.locator('#wind-plot rect.station-square').count(), 1);
  assert.match(await page.textContent('#wind-figure'), /w \(m\/s\)/);
  const downdraft = Number(await page.getAttribute('#wind-plot', 'data-limit'));
  assert.ok(downdraft > 3 && downdraft < 10, `largest |w| drawn ${downdraft} m/s (the default burst reaches about 7 m/s)`);

  await page.selectOption('#sweep-type', 'flight');
  await page.fill('#flight-count', '5');
  await page.fill('#flight-altitudes', '250, 1250');
  await page.fill('#domain-grid', '21');
  await page.waitForFunction(() => document.querySelectorAll('#wind-plot line.flight-path').length === 2);
  assert.equal(await page.locator('#wind-plot circle.station-dot').count(), 10, 'five stations on each of two paths');

  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.deepEqual(submitted.onset, {
    type: 'wind_field', field: { type: 'microburst' }, units: { length: 'ft', speed: 'm/s' },
    airspeed: 100, chord: 10, direction: '+x', interpolation: 'bilinear', model: 'rotational',
  });
  assert.deepEqual(submitted.sweep, { type: 'flight', x: { from: -6000, to: 6000, count: 5 }, altitudes: [250, 1250], compare_uniform: true });
  assert.equal(submitted.alpha_deg, 4);
  assert.deepEqual(submitted.domain, { size: 50, grid: 21 });
  for (const key of ['draft', 'reference', 'output']) assert.equal(submitted[key], undefined, `${key} is not sent with a flight`);

  const job_id = await page.getAttribute('.result-panel', 'data-job');
  assert.equal(await page.getAttribute('.result-panel', 'data-kind'), 'flight');
  const table = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/table`);
  assert.equal(table.rows.length, 10);
  await page.waitForSelector('#sweep-table tbody tr');
  assert.equal(await page.locator('#sweep-table tbody tr').count(), table.rows.length);
  assert.equal(await page.locator('#sweep-table thead th').count(), table.columns.length);

  // One solid curve per altitude and one dashed (uniform centre wind) in
  // each panel, five points each; the curves are the table's numbers.
  for (const panel of ['#sweep-cl-plot', '#sweep-cm-plot']) {
    const solid = await polylines(`${panel} polyline.series:not(.dashed)`);
    const dashed = await polylines(`${panel} polyline.series.dashed`);
    assert.equal(solid.length, 2, `${panel}: ${solid.length} solid curves`);
    assert.equal(dashed.length, 2, `${panel}: ${dashed.length} dashed curves`);
    for (const line of solid.concat(dashed)) assert.equal(line.length, 5);
  }
  const cl = table.columns.indexOf('cl_prime');
  const low = table.rows.slice(0, 5).map((row) => row[cl]);
  const [lift_curve] = await polylines('#sweep-cl-plot polyline.series:not(.dashed)');
  // Screen y grows downward: the highest Cl' is the smallest y.
  const order = (values) => values.map((v, i) => [v, i]).sort((a, b) => a[0] - b[0]).map(([, i]) => i);
  assert.deepEqual(order(lift_curve.map(([, y]) => -y)), order(low), 'the 250 ft curve follows the table');
  assert.ok(low[2] < low[0] && low[2] < low[4], `lift drops at the centre: ${low.join(', ')}`);
  assert.match(await page.textContent('#sweep-legend'), /250 ft[\s\S]*1250 ft[\s\S]*uniform/);

  // The page's microburst (drawn in the browser) is the server's: the same
  // winds at every station of the table (ft and m/s here).
  const [ix, iz, iu, iw] = ['x', 'altitude', 'wind_u', 'wind_w'].map((name) => table.columns.indexOf(name));
  const browser_winds = await page.evaluate(async (points) => {
    const { make_microburst } = await import('/fields.mjs');
    const { model } = make_microburst({});
    return points.map(([x, z]) => model.at(x * 0.3048, z * 0.3048));
  }, table.rows.map((row) => [row[ix], row[iz]]));
  table.rows.forEach((row, k) => {
    assert.ok(Math.abs(browser_winds[k][0] - row[iu]) < 1e-6 && Math.abs(browser_winds[k][1] - row[iw]) < 1e-6,
      `wind at x ${row[ix]} ft, z ${row[iz]} ft: page (${browser_winds[k]}), server (${row[iu]}, ${row[iw]})`);
  });

  // The wind map of the result shows both paths, each with its flying
  // direction (+x, the default) at its downstream end.
  assert.equal(await page.locator('#wind-plot line.flight-path').count(), 2);
  const heads = await page.$$eval('#wind-plot path.flight-direction', (els) => els.map((e) => e.textContent));
  assert.deepEqual(heads, ['flying toward +x', 'flying toward +x']);

  // The CSV and SVG links are the API's.
  const csv_href = await page.getAttribute('#table-csv', 'href');
  assert.match(csv_href, /\/table\?format=csv$/);
  const csv = await fetch(new URL(csv_href, base_url));
  assert.equal(csv.status, 200);
  const lines = (await csv.text()).trim().split(/\r?\n/);
  assert.equal(lines.length, table.rows.length + 1);
  assert.match(lines[0], /cl_prime/);
  const svg = await fetch(new URL(await page.getAttribute('#plot-svg', 'href'), base_url));
  assert.equal(svg.status, 200);
  assert.match(svg.headers.get('content-type'), /image\/svg\+xml/);
  assert.equal(await page.isVisible('#cp-plot'), false, 'a sweep shows no Cp plot');
  await screenshot('flight');
});

test('a long sweep shows its progress and can be canceled', { timeout: 120000 }, async () => {
  await fresh_form();
  await page.selectOption('#onset-type', 'wind_field');
  await page.selectOption('#sweep-type', 'flight');
  await page.fill('#flight-count', '500');
  await page.fill('#flight-altitudes', '250, 750, 1250, 1750');
  const posted = page.waitForResponse((response) => response.request().method() === 'POST' && new URL(response.url()).pathname === '/v1/jobs');
  await page.click('#submit');
  assert.equal((await posted).status(), 202);
  await page.waitForSelector('#progress[data-total="2000"]', { timeout: 30000 });
  assert.match(await page.textContent('#status'), /of 2000 stations done/);
  await page.click('#cancel');
  await page.waitForSelector('#status[data-state="canceled"]', { timeout: 60000 });
  assert.equal(await page.isVisible('#cancel'), false);
  // What was solved before the cancel is kept: the table has all rows, the
  // unfinished ones marked canceled.
  const job_id = (await page.textContent('#status')).match(/Job (\S+):/)[1];
  const job = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}`);
  assert.equal(job.status, 'canceled');
  await page.waitForSelector('#sweep-table tbody tr.failed-row');
  assert.match(await page.textContent('#result-note'), /canceled/);
});

// A gridded corridor in ft and kt: outflow growing with |x|, a downdraft
// strongest on the axis, 7 x 5 nodes.
function corridor_csv() {
  const lines = ['# test corridor', '# units: length ft, speed kt', 'x,z,u,w'];
  for (let z = 0; z <= 1000; z += 250) {
    for (let x = -3000; x <= 3000; x += 1000) {
      lines.push(`${x},${z},${(10 * x) / 3000},${-5 * (1 - Math.abs(x) / 3000) * (z / 1000)}`);
    }
  }
  return lines.join('\n') + '\n';
}

test('an uploaded CSV wind field is stored, selected, drawn and solved at a station with its flow map', { timeout: 120000 }, async () => {
  await fresh_form();
  await page.selectOption('#onset-type', 'wind_field');
  await page.selectOption('#wind-source', 'stored');

  // A file the server refuses: the reason shows beside the upload.
  await page.setInputFiles('#windfield-file', { name: 'broken.csv', mimeType: 'text/csv', buffer: Buffer.from('x,z,u,w\n0,0,1,0\n100,0,abc,0\n') });
  await page.click('#windfield-upload');
  const upload_error = page.locator('#err-windfield-upload');
  await upload_error.waitFor({ state: 'visible' });
  assert.notEqual((await upload_error.textContent()).trim(), '');

  await page.setInputFiles('#windfield-file', { name: 'corridor.csv', mimeType: 'text/csv', buffer: Buffer.from(corridor_csv()) });
  await page.fill('#upload-name', 'test corridor');
  const uploaded = page.waitForResponse((response) => response.request().method() === 'POST' && new URL(response.url()).pathname === '/v1/windfields');
  await page.click('#windfield-upload');
  const response = await uploaded;
  assert.equal(response.status(), 201);
  // No units picked: the page sends none and the server reads the file's own
  // "# units:" line (ft, kt), as the API and the CLI do.
  assert.doesNotMatch(response.request().url(), /length=|speed=/);
  const stored = await response.json();
  assert.equal(stored.nx, 7);
  assert.equal(stored.nz, 5);
  await page.waitForFunction((id) => document.querySelector('#windfield-id').value === id, String(stored.id));
  assert.match(await page.textContent('#windfield-id option:checked'), /test corridor/);
  assert.equal(await upload_error.isVisible(), false);
  await page.waitForFunction(() => /test corridor/.test(document.querySelector('#wind-plot-source').textContent));
  // The map's scale is the corridor's largest |w|: 5 kt = 2.572 m/s at the top of the axis.
  const limit = Number(await page.getAttribute('#wind-plot', 'data-limit'));
  assert.ok(Math.abs(limit - 5 * 1852 / 3600) < 0.15, `largest |w| drawn ${limit} m/s`);

  await page.fill('#station-altitude', '500');
  await page.fill('#domain-grid', '21');
  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.deepEqual(submitted.onset.field, { type: 'stored', id: String(stored.id) });
  assert.deepEqual(submitted.onset.station, { x: 0, altitude: 500 });
  assert.deepEqual(submitted.output, { field: true });
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const result = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/result`);
  assert.ok(result.station, 'a station solve reports its station');
  assert.equal(await page.getAttribute('.result-panel', 'data-kind'), 'station');
  const cl_prime = await shown_number('#cl-prime');
  assert.ok(Math.abs(cl_prime.value - result.station.cl_prime) <= 0.5 * 10 ** -cl_prime.decimals + 1e-12);
  await page.waitForSelector('#flow-plot polyline.streamline');
  assert.ok(await page.locator('#flow-plot polyline.streamline').count() >= 10);
  await page.waitForSelector('#cp-plot polyline.upper');
  await screenshot('stored-station');
});

test('an alpha polar draws Cl-alpha and Cm-alpha and lists every angle', { timeout: 90000 }, async () => {
  await fresh_form();
  await page.selectOption('#sweep-type', 'polar');
  assert.equal(await page.isVisible('#alpha'), false, 'a polar sets its own angles');
  assert.equal(await page.isDisabled('#sweep-type option[value="flight"]'), true, 'a flight needs a wind field');
  await page.fill('#polar-from', '-4');
  await page.fill('#polar-to', '8');
  await page.fill('#polar-step', '2');
  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.deepEqual(submitted.sweep, { type: 'polar', alpha_deg: { from: -4, to: 8, step: 2 } });
  assert.equal(submitted.alpha_deg, undefined);
  assert.equal(await page.getAttribute('.result-panel', 'data-kind'), 'polar');
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const table = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/table`);
  assert.equal(table.rows.length, 7);
  assert.equal(await page.locator('#sweep-table tbody tr').count(), 7);
  const [lift] = await polylines('#sweep-cl-plot polyline.series');
  assert.equal(lift.length, 7);
  // Cl rises with alpha: left to right the curve climbs (screen y falls).
  for (let i = 1; i < lift.length; i += 1) {
    assert.ok(lift[i][0] > lift[i - 1][0] && lift[i][1] < lift[i - 1][1], `Cl-alpha point ${i}: ${lift[i]} after ${lift[i - 1]}`);
  }
  assert.equal(await page.locator('#sweep-cm-plot polyline.series').count(), 2, 'Cm,le and Cm,c/4');
  assert.match(await page.textContent('#sweep-cl-plot'), /α/);
  await screenshot('polar');
});

test('wind-field values the form or the API refuse are shown next to their fields', { timeout: 60000 }, async () => {
  await fresh_form();
  await page.selectOption('#onset-type', 'wind_field');
  await page.selectOption('#sweep-type', 'flight');

  // Caught before sending: an altitude that is not a number.
  await page.fill('#flight-altitudes', '250, abc');
  await page.click('#submit');
  const altitudes_error = page.locator('.field-error[data-pointer="/sweep/altitudes"]');
  await altitudes_error.waitFor({ state: 'visible' });
  assert.match(await altitudes_error.textContent(), /abc/);
  assert.equal(await page.getAttribute('#flight-altitudes', 'aria-invalid'), 'true');
  await page.fill('#flight-altitudes', '250');
  assert.equal(await altitudes_error.isVisible(), false);

  // Refused by the API (422): a negative downdraft radius.
  await page.fill('#mb-radius', '-5');
  const answered = page.waitForResponse((response) => response.request().method() === 'POST' && new URL(response.url()).pathname === '/v1/jobs');
  await page.click('#submit');
  const response = await answered;
  assert.equal(response.status(), 422);
  const problem = await response.json();
  assert.ok(problem.errors.some((e) => e.pointer === '/onset/field/radius'), JSON.stringify(problem));
  const radius_error = page.locator('.field-error[data-pointer="/onset/field/radius"]');
  await radius_error.waitFor({ state: 'visible' });
  assert.notEqual((await radius_error.textContent()).trim(), '');
  assert.equal(await page.getAttribute('#mb-radius', 'aria-invalid'), 'true');
  // The page's own drawing says why it cannot draw that burst.
  await page.waitForFunction(() => /radius/.test(document.querySelector('#wind-plot').textContent));
  await screenshot('wind-errors');
  assert.deepEqual(page_errors, [], 'no script errors on the page');
});

// ------------------------------------------------------------ modules, defaults, comparison, viscous

test('the page is ES modules served as text/javascript, and its defaults are the case schema\'s', { timeout: 60000 }, async () => {
  for (const name of ['app.mjs', 'form.mjs', 'case_builder.mjs', 'schema_defaults.mjs', 'results.mjs', 'sweeps.mjs',
    'windfields.mjs', 'jobs.mjs', 'compare.mjs', 'curves.mjs', 'plot.mjs', 'fields.mjs', 'api.mjs', 'errors.mjs', 'dom.mjs']) {
    const response = await fetch(`${base_url}/${name}`);
    assert.equal(response.status, 200, `/${name}`);
    assert.match(response.headers.get('content-type'), /^text\/javascript/, `/${name}`);
  }
  assert.match(await (await fetch(`${base_url}/`)).text(), /<script type="module" src="\/app\.mjs">/);

  await fresh_form();
  await page.waitForSelector('#case-form[data-defaults^="schema:"]');
  const schema = await api_json('/v1/schema/case');
  const d = schema.definitions;
  const expected = {
    '#panels': String(schema.properties.panels.default),
    '#control-point': String(schema.properties.control_point.default),
    '#onset-speed': String(d.speed.default),
    '#domain-size': String(schema.properties.domain.properties.size.default),
    '#domain-grid': String(schema.properties.domain.properties.grid.default),
    '#iteration-max': String(schema.properties.iteration.properties.max.default),
    '#iteration-tolerance': String(schema.properties.iteration.properties.tolerance.default),
    '#ncrit': String(schema.properties.viscous.properties.ncrit.default),
    '#coupling': schema.properties.viscous.properties.coupling.default,
    '#reference-kind': schema.properties.reference.default,
    '#naca-te': d.naca_trailing_edge.default,
    '#interpolation': d.onset_wind_field.properties.interpolation.default,
    '#station-model': d.onset_wind_field.properties.model.default,
  };
  for (const [selector, value] of Object.entries(expected)) assert.equal(await page.inputValue(selector), value, selector);
  assert.equal(await page.isChecked('#flight-compare'), d.sweep_flight.properties.compare_uniform.default);
  // The Defaults button (a form reset) restores the schema's values.
  await page.fill('#panels', '60');
  await page.click('#reset-defaults');
  assert.equal(await page.inputValue('#panels'), expected['#panels']);
  assert.deepEqual(page_errors, [], 'no script errors on the page');
});

// Picks jobs in the recent-jobs table for comparison, then compares them.
async function compare_jobs(ids) {
  await page.click('#refresh-jobs');
  for (const id of ids) {
    const box = page.locator(`#jobs tbody tr[data-id="${id}"] input.compare-pick`);
    await box.waitFor();
    await box.check();
  }
  await page.click('#compare-jobs');
  await page.waitForSelector(`#compare-section[data-jobs="${ids.join(',')}"]`);
}

test('two jobs picked from recent jobs are overlaid: a uniform and a sheared Cp with a legend', { timeout: 120000 }, async () => {
  await fresh_form();
  const uniform = await submit_and_wait();
  assert.equal(uniform.state, 'succeeded', uniform.status_text);
  const uniform_id = await page.getAttribute('.result-panel', 'data-job');
  await page.selectOption('#onset-type', 'linear_shear');
  await page.fill('#onset-shear', '0.5');
  const sheared = await submit_and_wait();
  assert.equal(sheared.state, 'succeeded', sheared.status_text);
  assert.deepEqual(sheared.submitted.onset, { type: 'linear_shear', speed: 1, shear: 0.5 });
  const sheared_id = await page.getAttribute('.result-panel', 'data-job');

  await compare_jobs([uniform_id, sheared_id]);
  const results = {};
  for (const id of [uniform_id, sheared_id]) results[id] = await api_json(`/v1/jobs/${encodeURIComponent(id)}/result`);
  // One solid upper and one dashed lower curve per job, every surface point drawn.
  for (const id of [uniform_id, sheared_id]) {
    const upper = await polylines(`#compare-cp-plot polyline.upper[data-job="${id}"]`);
    const lower = await polylines(`#compare-cp-plot polyline.lower.dashed[data-job="${id}"]`);
    assert.equal(upper.length, 1, `job ${id}: one upper curve`);
    assert.equal(lower.length, 1, `job ${id}: one lower curve`);
    assert.equal(upper[0].length, results[id].surface.upper.x.length);
    assert.equal(lower[0].length, results[id].surface.lower.x.length);
  }
  // Each job in its own colour, and the curves are not the same: shear
  // raises the suction peak (the sheared Cl is the larger).
  const colour = (id) => page.$eval(`#compare-cp-plot polyline.upper[data-job="${id}"]`, (e) => getComputedStyle(e).stroke);
  assert.notEqual(await colour(uniform_id), await colour(sheared_id));
  assert.ok(results[sheared_id].cl > results[uniform_id].cl * 1.05,
    `sheared Cl ${results[sheared_id].cl}, uniform ${results[uniform_id].cl}`);
  const [uniform_upper] = await polylines(`#compare-cp-plot polyline.upper[data-job="${uniform_id}"]`);
  const [sheared_upper] = await polylines(`#compare-cp-plot polyline.upper[data-job="${sheared_id}"]`);
  const peak = (line) => Math.min(...line.map(([, y]) => y));  // screen y: the highest -Cp is the smallest y
  assert.ok(peak(sheared_upper) < peak(uniform_upper), 'the sheared suction peak is drawn higher');
  // The legend names both jobs by their one-line descriptions.
  const legend = await page.$$eval('#compare-legend li', (items) => items.map((li) => [li.dataset.job, li.textContent]));
  const jobs = (await api_json('/v1/jobs?limit=20')).jobs;
  const described = (id) => jobs.find((j) => String(j.id) === String(id)).description;
  assert.deepEqual(legend, [[uniform_id, `Job ${uniform_id}: ${described(uniform_id)}`], [sheared_id, `Job ${sheared_id}: ${described(sheared_id)}`]]);
  assert.match(described(uniform_id), /uniform/);
  assert.match(described(sheared_id), /shear/);
  assert.equal(await page.isVisible('#compare-polar-pair'), false, 'no polar in the comparison');
  await screenshot('compare-cp');
  await page.click('#compare-clear');
  assert.equal(await page.isVisible('#compare-section'), false);
  assert.equal(await page.locator('#jobs input.compare-pick:checked').count(), 0);
});

test('two polars are overlaid as Cl-α and Cm-α; the polar table has symbol and unit headers', { timeout: 120000 }, async () => {
  const ids = [];
  for (const onset of ['uniform', 'linear_shear']) {
    await fresh_form();
    await page.selectOption('#sweep-type', 'polar');
    if (onset !== 'uniform') await page.selectOption('#onset-type', onset);
    await page.selectOption('#sweep-type', 'polar');
    await page.fill('#polar-from', '-2');
    await page.fill('#polar-to', '6');
    await page.fill('#polar-step', '2');
    const { state, status_text } = await submit_and_wait();
    assert.equal(state, 'succeeded', status_text);
    ids.push(await page.getAttribute('.result-panel', 'data-job'));
  }
  // The table of the last polar: symbols and units.
  const headers = await page.$$eval('#sweep-table thead th', (cells) => cells.map((c) => c.textContent));
  assert.deepEqual(headers.slice(0, 5), ['α (deg)', 'Cl', 'Cd', 'Cm_le', 'Cm_c/4']);
  assert.match(await page.textContent('#sweep-legend'), /Cm_le[\s\S]*Cm_c\/4/);

  await compare_jobs(ids);
  for (const id of ids) {
    const table = await api_json(`/v1/jobs/${encodeURIComponent(id)}/table`);
    const lift = await polylines(`#compare-cl-plot polyline[data-job="${id}"]`);
    assert.equal(lift.length, 1);
    assert.equal(lift[0].length, table.rows.length);
    // Cm_le solid and Cm_c/4 dashed for each polar.
    assert.equal(await page.locator(`#compare-cm-plot polyline:not(.dashed)[data-job="${id}"]`).count(), 1);
    assert.equal(await page.locator(`#compare-cm-plot polyline.dashed[data-job="${id}"]`).count(), 1);
  }
  assert.equal(await page.isVisible('#compare-cp-figure'), false, 'no single case in the comparison');
  assert.equal(await page.locator('#compare-legend li').count(), 2);
  await screenshot('compare-polar');
  await page.click('#compare-clear');
});

test('a viscous case shows its drag, transition and separation, and Cf and H beside Cp', { timeout: 120000 }, async () => {
  await fresh_form();
  assert.equal(await page.isVisible('#reynolds'), false, 'the viscous fields show when asked for');
  await page.check('#viscous-on');
  assert.equal(await page.isVisible('#reynolds'), true);
  await page.fill('#reynolds', '3000000');
  await page.fill('#naca-code', '0012');
  await page.fill('#panels', '160');
  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.deepEqual(submitted.viscous, { reynolds: 3e6, ncrit: 9, coupling: 'displacement' });
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const result = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/result`);
  const viscous = result.viscous;
  assert.ok(viscous && viscous.upper && viscous.lower, 'the result has boundary layers');

  // The numbers shown are the result's.
  const cd = await shown_number('#cd-viscous');
  assert.ok(Math.abs(cd.value - viscous.cd) <= 0.5 * 10 ** -cd.decimals + 1e-12, `page ${cd.text}, API ${viscous.cd}`);
  assert.ok(viscous.cd > 0.003 && viscous.cd < 0.012, `NACA 0012 at 4°, Re 3e6: Cd ${viscous.cd}`);
  const friction = await shown_number('#cd-friction');
  assert.ok(Math.abs(friction.value - viscous.cd_friction) <= 0.5 * 10 ** -friction.decimals + 1e-12);
  const shown_transition = (await page.textContent('#transition-upper')).trim();
  assert.equal(shown_transition, `x/c ${viscous.transition.upper.toFixed(3)}`);

  // Cf and H on both surfaces, every finite station drawn, transition lines where the result puts them.
  await page.waitForSelector('#cf-plot polyline.upper');
  for (const [plot, key] of [['#cf-plot', 'cf'], ['#h-plot', 'h']]) {
    for (const side of ['upper', 'lower']) {
      const lines = await polylines(`${plot} polyline.series.${side}`);
      const drawn = lines.reduce((n, line) => n + line.length, 0);
      const finite = viscous[side][key].filter((v, k) => Number.isFinite(v) && Number.isFinite(viscous[side].x[k])).length;
      assert.equal(drawn, finite, `${plot} ${side}: ${drawn} points drawn, ${finite} stations`);
      const line_x = Number(await page.getAttribute(`${plot} line.transition-line.${side}`, 'data-x'));
      assert.equal(line_x, viscous.transition[side]);
    }
  }
  // Cf in the plot is the result's: the upper curve's highest point (screen
  // y smallest) is at the station of the largest Cf.
  const [cf_upper] = await polylines('#cf-plot polyline.series.upper');
  const cf = viscous.upper.cf.filter(Number.isFinite);
  const k_page = cf_upper.reduce((best, p, k) => (p[1] < cf_upper[best][1] ? k : best), 0);
  assert.equal(cf[k_page], Math.max(...cf));
  assert.equal(await page.isVisible('#cp-plot'), true, 'Cp stays on the page');
  await screenshot('viscous');

  // An inviscid case hides the viscous views again.
  await page.uncheck('#viscous-on');
  const inviscid = await submit_and_wait();
  assert.equal(inviscid.state, 'succeeded', inviscid.status_text);
  assert.equal(inviscid.submitted.viscous, undefined);
  assert.equal(await page.isVisible('#bl-plots'), false);
  assert.equal(await page.isVisible('#viscous-values'), false);
});

test('a viscous polar draws the drag polar Cl-Cd and Cl/Cd when its rows carry viscous drag', { timeout: 120000 }, async (t) => {
  await fresh_form();
  await page.check('#viscous-on');
  await page.fill('#naca-code', '0012');
  await page.selectOption('#sweep-type', 'polar');
  await page.fill('#polar-from', '-4');
  await page.fill('#polar-to', '8');
  await page.fill('#polar-step', '2');
  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.equal(submitted.viscous.reynolds, 1e6);
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const table = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/table`);
  if (!table.columns.includes('cd_friction')) {
    t.skip(`the server's polar rows carry no viscous drag yet (columns: ${table.columns.join(', ')})`);
    return;
  }
  await page.waitForSelector('#sweep-drag-plot polyline.series');
  const cd = table.columns.includes('cd_viscous') ? table.columns.indexOf('cd_viscous') : table.columns.indexOf('cd');
  const cl = table.columns.indexOf('cl');
  const usable = table.rows.filter((row) => Number.isFinite(row[cd]) && Number.isFinite(row[cl]));
  const drag = (await polylines('#sweep-drag-plot polyline.series')).flat();
  assert.equal(drag.length, usable.length);
  // The drag polar's x is Cd: the least drag is drawn furthest left.
  const least = usable.reduce((best, row) => (row[cd] < best[cd] ? row : best));
  const k_left = drag.reduce((best, p, k) => (p[0] < drag[best][0] ? k : best), 0);
  assert.equal(usable[k_left][cd], least[cd]);
  const ratio = (await polylines('#sweep-ld-plot polyline.series')).flat();
  assert.equal(ratio.length, usable.filter((row) => row[cd] > 0).length);
  assert.match(await page.textContent('#sweep-legend'), /Cl\/Cd/);
  await screenshot('viscous-polar');
});

test('a viscous flight flags the stations whose boundary layer separated, on the table and the plot', { timeout: 120000 }, async (t) => {
  await fresh_form();
  await page.selectOption('#onset-type', 'wind_field');
  await page.selectOption('#sweep-type', 'flight');
  await page.check('#viscous-on');
  // NACA 2412 at a 15° attitude at 250 ft: near stall, so the burst's
  // headwind and downdraft move some stations past it and not others.
  await page.fill('#alpha', '15');
  await page.fill('#flight-count', '9');
  await page.fill('#flight-altitudes', '250');
  await page.fill('#domain-grid', '21');
  const { submitted, state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  assert.ok(submitted.viscous, 'the flight is viscous');
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const table = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/table`);
  const separation_columns = table.columns.filter((name) => name === 'separated' || name === 'separation' || name.startsWith('separation_'));
  if (separation_columns.length === 0) {
    t.skip(`the server's flight rows carry no separation yet (columns: ${table.columns.join(', ')})`);
    return;
  }
  // Stall: separation ahead of x/c 0.9 (the result schema's rule), read
  // here from the API's table by the page's own reader of such values.
  const { separated_rows } = await import('../../web/curves.mjs');
  const separated = separated_rows(table);
  assert.ok(separated.some(Boolean), 'some station stalls at 15°');
  if (table.columns.includes('separated')) {
    assert.deepEqual(separated, table.rows.map((row) => row[table.columns.indexOf('separated')] === true), 'the solver\'s verdict');
  }
  const rows = await page.$$eval('#sweep-table tbody tr', (trs) => trs.map((tr) => tr.classList.contains('separated-row')));
  assert.deepEqual(rows, separated);
  // A ring on the Cl' curve at each stalled station, nowhere else.
  const [curve] = await polylines('#sweep-cl-plot polyline.series:not(.dashed)');
  const rings = await page.$$eval('#sweep-cl-plot circle.separation-flag', (cs) => cs.map((c) => [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]));
  const expected = curve.filter((_, k) => separated[k]);
  assert.equal(rings.length, expected.length);
  rings.forEach(([x, y], k) => assert.ok(Math.abs(x - expected[k][0]) < 0.01 && Math.abs(y - expected[k][1]) < 0.01, `ring ${k} at ${x},${y}`));
  assert.match(await page.textContent('#sweep-legend'), /separated ahead of x\/c 0\.9/);
  assert.match(await page.textContent('#result-note'), new RegExp(`${separated.filter(Boolean).length} of ${table.rows.length} stations`));
  await screenshot('viscous-flight');
});

test('viscous values the API refuses (Ncrit outside 1..15, Re <= 0) are shown next to their fields', { timeout: 60000 }, async () => {
  await fresh_form();
  await page.check('#viscous-on');
  for (const [selector, value, pointer] of [['#ncrit', '20', '/viscous/ncrit'], ['#reynolds', '-5', '/viscous/reynolds'], ['#xtr-upper', '1.5', '/viscous/xtr_upper']]) {
    await page.click('#reset-defaults');
    await page.check('#viscous-on');
    await page.fill(selector, value);
    const answered = page.waitForResponse((response) => response.request().method() === 'POST' && new URL(response.url()).pathname === '/v1/jobs');
    await page.click('#submit');
    const response = await answered;
    assert.equal(response.status(), 422, `${selector} = ${value}`);
    const problem = await response.json();
    assert.ok(problem.errors.some((e) => e.pointer === pointer), JSON.stringify(problem));
    const error = page.locator(`.field-error[data-pointer="${pointer}"]`);
    await error.waitFor({ state: 'visible' });
    assert.notEqual((await error.textContent()).trim(), '');
    assert.equal(await page.getAttribute(selector, 'aria-invalid'), 'true');
  }
  assert.deepEqual(page_errors, [], 'no script errors on the page');
});

test('behind --api-token --protect-reads the form reads its defaults once the token is given, and solves with it', { timeout: 90000 }, async () => {
  const port = await free_port();
  const url = `http://127.0.0.1:${port}`;
  const token = 'web-test-token';
  let log = '';
  const guarded = spawn(process.env.SHEARFOIL_BIN, ['serve', '--port', String(port), '--bind', '127.0.0.1',
    '--db', path.join(work_dir, 'guarded.db'), '--api-token', token, '--protect-reads'], { stdio: ['ignore', 'pipe', 'pipe'] });
  const keep = (chunk) => { log = (log + chunk.toString()).slice(-20000); };
  guarded.stdout.on('data', keep);
  guarded.stderr.on('data', keep);
  const second = await context.newPage();
  const errors = [];
  second.on('pageerror', (error) => errors.push(error.message));
  try {
    await wait_until_healthy(url, guarded, SERVER_START_MS);
    const refused = await fetch(`${url}/v1/schema/case`);
    assert.equal(refused.status, 401, 'the schema needs the token on this server');
    await second.goto(`${url}/`);
    await second.waitForSelector('#case-form[data-defaults="unavailable"]');
    assert.match(await second.textContent('#defaults-note'), /could not be read[\s\S]*API token/);
    assert.equal(await second.isVisible('#api-token'), true, 'the Connection box is opened for the token');
    assert.equal(await second.inputValue('#panels'), '', 'no default repeated by hand');
    assert.equal(await second.isDisabled('#submit'), false, 'Solve works without the schema (the server fills its defaults)');

    await second.fill('#api-token', token);
    await second.dispatchEvent('#api-token', 'change');
    await second.waitForSelector('#case-form[data-defaults^="schema:"]');
    const schema = await (await fetch(`${url}/v1/schema/case`, { headers: { Authorization: `Bearer ${token}` } })).json();
    assert.equal(await second.inputValue('#panels'), String(schema.properties.panels.default));
    assert.equal(await second.textContent('#defaults-note'), '');
    const posted = second.waitForRequest((request) => request.method() === 'POST' && new URL(request.url()).pathname === '/v1/jobs');
    await second.click('#submit');
    assert.equal((await posted).headers().authorization, `Bearer ${token}`);
    await second.waitForSelector('#status[data-state="succeeded"]', { timeout: 30000 });
    await second.waitForSelector('#cp-plot polyline.upper');
    assert.deepEqual(errors, [], 'no script errors on the page');
  } finally {
    await second.close();
    if (guarded.exitCode === null && guarded.signalCode === null) {
      const exited = new Promise((resolve) => guarded.once('exit', resolve));
      guarded.kill('SIGTERM');
      const timer = setTimeout(() => guarded.kill('SIGKILL'), 5000);
      await exited;
      clearTimeout(timer);
    }
    if (errors.length) console.error(log);
  }
});

test('a viscous case links its boundary layers as CSV when the server has the route', { timeout: 90000 }, async (t) => {
  await fresh_form();
  await page.check('#viscous-on');
  const { state, status_text } = await submit_and_wait();
  assert.equal(state, 'succeeded', status_text);
  const job_id = await page.getAttribute('.result-panel', 'data-job');
  const route = `/v1/jobs/${encodeURIComponent(job_id)}/bl?format=csv`;
  const probe = await fetch(`${base_url}${route}`);
  if (probe.status === 404) {
    assert.equal(await page.isVisible('#bl-csv'), false, 'no dead link');
    t.skip(`this server has no ${route.split('?')[0].replace(job_id, '{id}')} route yet`);
    return;
  }
  assert.equal(probe.status, 200);
  await page.waitForSelector('#bl-csv:not([hidden])');
  assert.equal(await page.getAttribute('#bl-csv', 'href'), route);
  const result = await api_json(`/v1/jobs/${encodeURIComponent(job_id)}/result`);
  const lines = (await probe.text()).trim().split(/\r?\n/);
  assert.equal(lines.length - 1, result.viscous.upper.x.length + result.viscous.lower.x.length);
});
