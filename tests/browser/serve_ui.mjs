// serve_ui.mjs — drives the station page of a running `ats serve` in Debian's headless
// Chromium (playwright-core, pinned in package-lock.json) the way an operator would, and
// prints what it saw as one JSON object on stdout. tests/python/test_serve_browser.py
// starts the rig and `ats serve`, runs this and judges the result.
//
//   node serve_ui.mjs --url http://127.0.0.1:PORT/ --token HEX --plan ui.toml \
//        --serials SN-1,SN-2 --operator NAME --lot LOT --shots DIR [--docs DIR] [--end-s S]
//
// Steps: open the page with #token=…, prepare the plan, type each serial (Enter moves to
// the next slot, as a barcode scanner sends it), the operator and the lot, start; on the
// run page watch the chart grow, pause (confirm), resume (confirm), wait for the end and
// the verdicts; then the history and the device page. Every console error, page error,
// failed request and request to another origin is recorded. Screenshots go to --shots
// (and, smaller, to --docs when given: the pictures of docs/station-ui.md). --end-s: how
// long the run may take from resume to its end (default 180 s, the test plan's ×20).
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith('--') ? all[i + 1] : 'true']);
  return acc;
}, []));
const base = new URL(args.url);
const serials = args.serials.split(',');
const seen = {consoleErrors: [], pageErrors: [], failedRequests: [], foreignRequests: [], states: [], chartRows: [],
              screenshots: [], steps: []};
const step = (what) => seen.steps.push({what, at_s: (Date.now() - t0) / 1000});
const t0 = Date.now();

const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'ats-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: '/usr/bin/chromium', headless: true, viewport: {width: 1280, height: 900},
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync'],
});
const page = context.pages()[0] || await context.newPage();
page.on('console', (m) => { if (m.type() === 'error') seen.consoleErrors.push(m.text()); });
page.on('pageerror', (e) => seen.pageErrors.push(String(e)));
page.on('requestfailed', (r) => {
  // An event stream closed by the page (EventSource.close at the end) is not a failure.
  if (!r.url().includes('/stream')) seen.failedRequests.push(`${r.url()}: ${r.failure() && r.failure().errorText}`);
});
page.on('request', (r) => {
  const u = new URL(r.url());
  if (u.protocol !== 'data:' && u.origin !== base.origin) seen.foreignRequests.push(r.url());
});

const status = async (key) => page.$eval('#ats-status', (e, k) => e.dataset[k] || '', key);
async function shot(name, docsWidth) {
  const file = path.join(args.shots, `serve-${name}.png`);
  await page.screenshot({path: file, fullPage: true});
  seen.screenshots.push(file);
  if (args.docs && docsWidth) {
    await page.setViewportSize({width: docsWidth, height: 760});
    await page.screenshot({path: path.join(args.docs, `station-ui-${name}.png`), fullPage: false});
    await page.setViewportSize({width: 1280, height: 900});
  }
}
// Wait until #ats-status data-KEY is one of `values` / is at least `min` (no eval: the
// page's Content-Security-Policy forbids it, and rightly so).
const waitStatusIn = (key, values, timeout) => page.waitForFunction(([k, vs]) =>
  vs.includes(document.getElementById('ats-status').dataset[k] || ''), [key, values], {timeout, polling: 100});
const waitStatusAtLeast = (key, min, timeout) => page.waitForFunction(([k, m]) =>
  Number(document.getElementById('ats-status').dataset[k] || 0) >= m, [key, min], {timeout, polling: 100});
async function confirm() {
  await page.waitForSelector('#confirm-dialog[open]');
  await page.click('#confirm-yes');
  await page.waitForSelector('#confirm-dialog', {state: 'hidden'});
}

try {
  // ---- the station page, with the token from the address ------------------------
  step('open');
  await page.goto(new URL('/#token=' + args.token, base).href);
  await page.fill('#me', args.operator);
  await page.dispatchEvent('#me', 'change');
  await waitStatusIn('ready', ['true'], 15000);
  seen.access = await page.textContent('#access');
  seen.urlAfterToken = page.url();
  await shot('station', 1100);

  // ---- start: the plan, the serials typed, the operator, the lot --------------------
  step('prepare');
  await page.click(`a[href="/start/${encodeURIComponent(args.plan)}"]`);
  await page.waitForSelector('#start-form');
  await page.waitForSelector('#plan-check', {timeout: 60000});
  seen.planCheck = await page.textContent('#plan-check');
  seen.startDisabledEmpty = await page.isDisabled('#start-button');
  await page.click('input[name="serial-1"]');
  for (const s of serials) {
    await page.keyboard.type(s, {delay: 15});
    await page.keyboard.press('Enter');  // the scanner's Enter: next slot
  }
  seen.focusAfterScans = await page.evaluate(() => document.activeElement && document.activeElement.id);
  await page.fill('#operator', args.operator);
  await page.fill('#lot', args.lot);
  await waitStatusIn('formValid', ['true'], 15000);
  await page.waitForSelector('#start-button:not([disabled])');
  await shot('start', 1100);
  step('start');
  await Promise.all([page.waitForURL(/\/runs\/\d+$/, {timeout: 90000}), page.click('#start-button')]);
  seen.runPage = new URL(page.url()).pathname;

  // ---- live: the chart grows, pause, resume ---------------------------------------
  step('live');
  await waitStatusIn('state', ['preconditioning', 'running'], 60000);
  const rows0 = Number(await status('chartRows'));
  await waitStatusAtLeast('chartRows', rows0 + 5, 60000);
  seen.chartRows.push(rows0, Number(await status('chartRows')));
  await waitStatusIn('state', ['running'], 60000);
  await shot('live', 1100);
  step('pause');
  await page.click('#pause');
  await confirm();
  await waitStatusIn('state', ['paused'], 30000);
  seen.states.push(await status('state'));
  const rowsPaused = Number(await status('chartRows'));
  await waitStatusAtLeast('chartRows', rowsPaused + 2, 30000);  // sampling goes on while paused
  seen.chartRows.push(Number(await status('chartRows')));
  seen.pausedButtons = {pause: await page.isDisabled('#pause'), resume: await page.isDisabled('#resume')};
  await shot('paused');
  step('resume');
  await page.click('#resume');
  await confirm();
  await waitStatusIn('state', ['running'], 30000);
  seen.states.push(await status('state'));

  // ---- the end: verdicts stay, links to the report and exports --------------------
  step('wait for the end');
  await waitStatusIn('state', ['completed', 'aborted', 'interrupted'], Number(args['end-s'] || 180) * 1000);
  seen.states.push(await status('state'));
  await page.waitForSelector('#report-link', {timeout: 30000});
  seen.verdicts = await page.$$eval('#verdicts .verdict', (vs) => vs.map((v) => ({
    serial: v.dataset.serial, verdict: v.querySelector('.badge').textContent})));
  seen.events = Number(await status('events'));
  seen.eventsText = await page.textContent('#events');
  seen.actionsDisabled = {pause: await page.isDisabled('#pause'), abort: await page.isDisabled('#abort')};
  await shot('done', 1100);

  // ---- the report from the same process, the history, the device page --------------
  step('report');
  await page.click('#report-link');
  await page.waitForFunction(() => {  // the report's own status element (reports/html_page.hpp)
    const e = document.getElementById('ats-status');
    return e && e.dataset.chartsExpected && e.dataset.chartsRendered === e.dataset.chartsExpected;
  }, null, {timeout: 30000, polling: 100});
  seen.report = await page.$eval('#ats-status', (e) => ({expected: e.dataset.chartsExpected,
    rendered: e.dataset.chartsRendered, errors: e.dataset.errors || ''}));
  step('history');
  await page.goto(new URL('/history?serial=' + encodeURIComponent(serials[0]), base).href);
  await page.waitForSelector('#runs-table');
  seen.historyRuns = await page.$$eval('#runs-table tbody tr', (rs) => rs.length);
  await shot('history', 1100);
  step('device');
  await page.goto(new URL('/devices/' + encodeURIComponent(serials[0]), base).href);
  await page.waitForSelector('#compare-button');
  await shot('device', 1100);
  if (!(await page.isDisabled('#compare-button'))) {
    step('compare');
    await Promise.all([page.waitForURL(/compare/), page.click('#compare-button')]);
    await page.waitForSelector('.uplot');
    seen.compareCharts = await page.$$eval('.uplot', (c) => c.length);
    await shot('compare', 1100);
  }
  seen.appErrors = await status('errors');
  seen.ok = true;
} catch (e) {
  seen.ok = false;
  seen.error = String(e && e.stack || e);
  try { await page.screenshot({path: path.join(args.shots, 'serve-failure.png'), fullPage: true}); } catch (_) { /* closed */ }
} finally {
  await context.close();
  fs.rmSync(profile, {recursive: true, force: true});
}
console.log(JSON.stringify(seen));
process.exit(seen.ok ? 0 : 1);
