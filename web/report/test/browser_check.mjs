// Opens a nudge study report from file:// in headless Chromium and checks that it works offline:
// no console errors or page errors, no request other than file:/data:/blob:, the four Fig. 4
// charts rendered as SVG with marks and axis titles. Saves a full-page screenshot.
// Usage: node browser_check.mjs REPORT.html SCREENSHOT.png [CHROMIUM]
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [html, shot, exe = '/usr/bin/chromium'] = process.argv.slice(2);
if (!html || !shot) {
  console.error('usage: node browser_check.mjs REPORT.html SCREENSHOT.png [CHROMIUM]');
  process.exit(2);
}
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'nudge-report-chromium-'));
const failures = [];
let context;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: exe,
    headless: true,
    viewport: { width: 1240, height: 900 },
    deviceScaleFactor: 2,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  const page = context.pages()[0] ?? await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') failures.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => failures.push('page error: ' + e.message));
  page.on('request', (r) => {
    const u = r.url();
    if (!/^(file|data|blob|about):/.test(u)) failures.push('network request: ' + u);
  });
  await page.goto(pathToFileURL(path.resolve(html)).href, { waitUntil: 'load' });
  await page.waitForSelector('body[data-charts-ready="true"]', { timeout: 30000 })
    .catch(() => failures.push('charts did not all render within 30 s'));
  for (const id of ['fig4a', 'fig4b', 'fig4c', 'fig4d']) {
    const info = await page.evaluate((sel) => {
      const el = document.getElementById(sel);
      const svg = el && el.querySelector('svg');
      if (!svg) return null;
      const box = svg.getBoundingClientRect();
      return {
        marks: svg.querySelectorAll('path, rect').length,
        text: Array.from(svg.querySelectorAll('text')).map((t) => t.textContent).join('|'),
        width: box.width, height: box.height,
      };
    }, id);
    if (!info) { failures.push(`${id}: no <svg> chart`); continue; }
    if (info.marks < 8) failures.push(`${id}: only ${info.marks} marks drawn`);
    if (info.width < 100 || info.height < 100) failures.push(`${id}: chart is ${info.width}x${info.height} px`);
    for (const label of ['S+PV', 'S+VV', 'T+PV', 'T+VV', 'Condition'])
      if (!info.text.includes(label)) failures.push(`${id}: axis text "${label}" missing`);
    console.log(`${id}: svg ${Math.round(info.width)}x${Math.round(info.height)} px, ${info.marks} marks`);
  }
  await page.screenshot({ path: shot, fullPage: true });
  const figShot = shot.replace(/\.png$/, '') + '_fig4.png';
  await page.locator('figure').first().screenshot({ path: figShot });
  console.log('screenshot: ' + shot + ', ' + figShot);
} catch (e) {
  failures.push('browser check crashed: ' + (e && e.message ? e.message : e));
} finally {
  if (context) await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
if (failures.length) {
  for (const f of failures) console.error('FAIL ' + f);
  process.exit(1);
}
console.log('browser check passed');
