// The web page against the real server: starts `shearfoil serve` on a free
// loopback port with a fresh database file, drives Debian's chromium headless
// through playwright-core, and checks what a person would: the default case
// solves, the Cl on the page is the API's, the plots are drawn, a bad value is
// reported next to its field, and the recent-jobs table shows a job's result.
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
  server = spawn(binary, ['serve', '--port', String(port), '--bind', '127.0.0.1',
    '--db', path.join(work_dir, 'jobs.db')], { stdio: ['ignore', 'pipe', 'pipe'] });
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
  await screenshot('gaussian');
  assert.deepEqual(page_errors, [], 'no script errors on the page');
});
