// End-to-end test of `nudge console` in headless Chromium (Debian's /usr/bin/chromium via
// playwright-core; no browser download). Usage:
//   node e2e.mjs <path/to/nudge> <artifact dir>
// It starts the console on a free port with a fresh study folder, loads the page, takes
// control, measures the page's state rate, checks that a second page is only a watcher and
// that malformed messages are dropped and counted, runs a subject through the whole protocol
// (training, one trial per condition driven by simulated key presses, the Likert question
// after each condition, the preferred condition), keeps screenshots, and checks the study
// folder (the format `nudge analyze` reads).
import { chromium } from 'playwright-core';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const [nudgeBin, artifactDir] = process.argv.slice(2);
if (!nudgeBin || !artifactDir) { console.error('usage: node e2e.mjs NUDGE_BIN ARTIFACT_DIR'); process.exit(2); }
fs.mkdirSync(artifactDir, { recursive: true });
const studyDir = fs.mkdtempSync(path.join(os.tmpdir(), 'nudge-console-study-'));
const profileDir = fs.mkdtempSync(path.join(os.tmpdir(), 'nudge-console-chromium-'));
const results = { passed: 0, failed: 0 };
const report = {};
function check(ok, what) {
  if (ok) { results.passed++; console.log(`ok   ${what}`); } else { results.failed++; console.log(`FAIL ${what}`); }
  return ok;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const PHASE_MS = 15000;     // a protocol step (button -> new phase in the state), loaded machine
const ATTEMPT_MS = 45000;   // one grasp-and-lift attempt of the simulated operator
const T_START = Date.now();

// ------------------------------------------------------------------ server
const REPS = 1;  // one recorded trial per condition keeps the test short; the C++ tests cover 2
const server = spawn(nudgeBin, ['console', '--port', '0', '--out', studyDir, '--seed', '11', '--repetitions', String(REPS),
                                '--duration', '600'], { stdio: ['ignore', 'pipe', 'pipe'] });
let serverOut = '';
server.stdout.on('data', (d) => { serverOut += d; });
server.stderr.on('data', (d) => { serverOut += d; });
const url = await new Promise((resolve, reject) => {
  const t = setTimeout(() => reject(new Error('console did not start: ' + serverOut)), 60000);
  const poll = setInterval(() => {
    // The console prints its address with the access token it generated.
    const m = serverOut.match(/serving (http:\/\/127\.0\.0\.1:\d+\/)\?token=([0-9a-f]{32})/);
    if (m) { clearTimeout(t); clearInterval(poll); resolve({ base: m[1], token: m[2] }); }
  }, 50);
  server.on('exit', (c) => reject(new Error(`console exited (${c}): ${serverOut}`)));
});
console.log('console at', url.base);
// SwiftShader draws on the CPU: a capped frame rate leaves the loaded machine's cores to
// the page's input, the simulated operator and the server (the state rate is unaffected).
const pageUrl = url.base + '?token=' + url.token + '&aa=0&fps=' + (process.env.E2E_FPS || '5');

const browser = await chromium.launchPersistentContext(profileDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: 800, height: 500 },  // SwiftShader renders on the CPU: keep it small
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--no-first-run',
         // The operator page must keep its timers when another page (the watcher) was on top.
         '--disable-background-timer-throttling', '--disable-renderer-backgrounding',
         '--disable-backgrounding-occluded-windows'],
});

let exitCode = 1;
try {
  const page = await browser.newPage();
  page.on('pageerror', (e) => { console.log('page error:', e.message); results.failed++; });
  await page.goto(pageUrl);
  // Generous but bounded: on a loaded 2-core machine Chromium may take a while to compile
  // three.js and start SwiftShader.
  await page.waitForFunction(() => window.__nudge && window.__nudge.lastState && window.__nudge.scene, null,
                             { timeout: 60000 });
  check(true, 'page loaded and receives state');
  await page.click('#btn-control');
  await page.waitForFunction(() => window.__nudge.role && window.__nudge.role.commander, null, { timeout: PHASE_MS });
  check(true, 'first page is the commander');

  // State rate seen by the page (goal >= 60 Hz).
  const n0 = await page.evaluate(() => window.__nudge.states);
  const t0 = Date.now();
  await sleep(3000);
  const n1 = await page.evaluate(() => window.__nudge.states);
  const rate = (n1 - n0) * 1000 / (Date.now() - t0);
  report.state_rate_hz = +rate.toFixed(1);
  check(rate >= 60, `state rate ${rate.toFixed(1)} Hz >= 60 Hz`);

  // A second page is a watcher: it cannot take control and its input is ignored.
  const watcher = await browser.newPage();
  await watcher.goto(pageUrl);
  await watcher.waitForFunction(() => window.__nudge && window.__nudge.role, null, { timeout: 60000 });
  await watcher.click('#btn-control');
  await sleep(300);
  check(!(await watcher.evaluate(() => window.__nudge.role.commander)), 'second page stays a watcher');
  // While the commander's keys are idle, nothing the watcher sends may reach the handle.
  await page.evaluate(() => {
    window.__probe = { lam: 0, master: 0, n: 0 };
    window.__probeTimer = setInterval(() => {
      const s = window.__nudge.lastState;
      window.__probe.lam = Math.max(window.__probe.lam, ...s.lambda.map(Math.abs));
      window.__probe.master = Math.max(window.__probe.master, ...s.master.map(Math.abs));
      window.__probe.n++;
    }, 5);
  });
  // Malformed, oversized, unknown and out-of-range messages from a raw socket.
  const sent = await watcher.evaluate(async () => {
    const ws = new WebSocket(`ws://${location.host}/ws`);
    await new Promise((r) => { ws.onopen = r; });
    const bad = ['{bad json', JSON.stringify({ type: 'input', seq: 1, axes: [1e999, 0, 0, 0, 0, 0] }).replace('null', '1e999'),
                 JSON.stringify({ type: 'launch' }), JSON.stringify({ type: 'input', seq: 1, axes: [5, 0, 0, 0, 0, 0] }),
                 JSON.stringify({ type: 'ping', t: 1, pad: 'x'.repeat(10000) }), '[]'];
    ws.send(JSON.stringify({ type: 'request_control' }));
    for (const b of bad) ws.send(b);
    ws.send(JSON.stringify({ type: 'input', seq: 2, axes: [1, 0, 0, 0, 0, 0], clutch: false, gripper: false }));
    await new Promise((r) => setTimeout(r, 500));
    ws.close();
    return bad.length;
  });
  await sleep(300);
  const probe = await page.evaluate(() => { clearInterval(window.__probeTimer); return window.__probe; });
  check(probe.n > 20 && probe.lam < 1e-9 && probe.master < 1e-9,
        `watcher / malformed input never reached the handle (max |λ| ${probe.lam}, max |x_M| ${probe.master})`);
  await watcher.close();
  await page.bringToFront();

  // ---------------------------------------------------------------- the study
  await page.fill('#subject', 'E2E01');
  await page.click('#btn-begin');
  await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'ready', null, { timeout: PHASE_MS });
  const order = await page.evaluate(() => window.__nudge.lastState.study.order);
  check(order.length === 4 && new Set(order).size === 4, `condition order ${order.join(' ')}`);

  // Training run (not recorded).
  await page.click('#btn-train');
  await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'training', null, { timeout: PHASE_MS });
  // Real key presses move the handle, the operator command and the robot.
  const before = await page.evaluate(() => window.__nudge.lastState.tool.slice(0, 3));
  await page.evaluate(() => {
    window.__probe = { master: 0, lam: 0 };
    window.__probeTimer = setInterval(() => {
      const s = window.__nudge.lastState;
      window.__probe.master = Math.max(window.__probe.master, Math.abs(s.master[0]));
      window.__probe.lam = Math.max(window.__probe.lam, ...s.lambda.map(Math.abs));
    }, 10);
  });
  await page.keyboard.down('KeyW'); await sleep(800); await page.keyboard.up('KeyW');
  await sleep(200);
  const after = await page.evaluate(() => window.__nudge.lastState.tool.slice(0, 3));
  const moved = await page.evaluate(() => { clearInterval(window.__probeTimer); return window.__probe; });
  const dp = Math.hypot(after[0] - before[0], after[1] - before[1], after[2] - before[2]);
  report.training_move_m = +dp.toFixed(4);
  check(moved.master > 1e-3 && moved.lam > 1e-4 && dp > 0.005,
        `key W moves the handle (|x_M| ${moved.master.toFixed(3)}), λ (${moved.lam.toFixed(3)}) and the gripper (${(dp * 100).toFixed(1)} cm)`);
  await page.click('#btn-train');
  await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'ready', null, { timeout: PHASE_MS });

  let shot = false;
  for (let c = 0; c < 4; ++c) {
    for (let r = 1; r <= REPS; ++r) {
      // A missed attempt is stopped (the protocol logs it and repeats the repetition).
      let res = { ok: false, seconds: 0 };
      for (let attempt = 0; attempt < 3 && !res.ok; ++attempt) {
        if (attempt > 0) report.retries = (report.retries || 0) + 1;
        await page.click('#btn-trial');
        await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'trial', null, { timeout: PHASE_MS });
        res = await driveTrial(page, !shot ? path.join(artifactDir, 'console-e2e.png') : null, ATTEMPT_MS);
        shot = true;
        if (!res.ok) {
          console.log(`note: ${order[c]} attempt ${attempt + 1} not finished in ${res.seconds.toFixed(0)} s ` +
                      `(stage ${res.stage}, ${res.misses} missed grasps, ${res.steps} steps): stopped`);
          await page.click('#btn-stop');
          await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'ready', null, { timeout: PHASE_MS });
        }
      }
      check(res.ok, `trial ${order[c]} rep ${r}: block lifted in ${res.seconds.toFixed(1)} s (${res.misses} missed grasps)`);
      (report.trial_s = report.trial_s || []).push(+res.seconds.toFixed(1));
      if (!res.ok) throw new Error('trial failed');
    }
    await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'likert', null, { timeout: PHASE_MS });
    if (c === 0) await page.screenshot({ path: path.join(artifactDir, 'console-e2e-likert.png') });
    const answer = [3, 4, -2, -1][c];
    await page.check(`#likert-${answer}`);
    await page.click('#btn-likert');
    await page.waitForFunction((i) => { const s = window.__nudge.lastState.study;
      return s.phase === 'preference' || (s.phase === 'ready' && s.index === i + 1); }, c, { timeout: PHASE_MS });
  }
  await page.check('#pref-SVV');
  await page.click('#btn-pref');
  await page.waitForFunction(() => window.__nudge.lastState.study.phase === 'done', null, { timeout: PHASE_MS });
  check(true, 'protocol complete');
  await page.screenshot({ path: path.join(artifactDir, 'console-e2e-done.png') });

  // ---------------------------------------------------------------- study folder
  const read = (f) => fs.readFileSync(path.join(studyDir, f), 'utf8').trim().split('\n');
  const trials = read('trials.csv');
  check(trials[0].startsWith('subject,condition,repetition,time,length,angle'), 'trials.csv header');
  check(trials.length === 1 + 4 * REPS, `trials.csv has ${trials.length - 1} trials`);
  const rows = trials.slice(1).map((l) => l.split(','));
  check(rows.every((f, i) => f[0] === 'E2E01' && f[1] === order[Math.floor(i / REPS)]), 'trials in the subject\'s order');
  check(rows.every((f) => +f[3] > 0.5 && +f[3] < 60 && +f[4] > 0.05 && +f[4] < 3 && +f[5] >= 0 && +f[5] < 20),
        'time/length/angle plausible');
  const likert = read('likert.csv');
  check(likert[0] === 'subject,condition,likert' && likert.length === 5, 'likert.csv');
  check(likert.slice(1).map((l) => l.split(',')[2]).join() === '8,9,3,4', 'likert answers recorded (bipolar +3,+4,-2,-1 stored as 1..9)');
  const prefs = read('preferences.csv');
  check(prefs[0] === 'subject,preferred' && prefs[1] === 'E2E01,S+VV', 'preferences.csv');
  const proto = JSON.parse(fs.readFileSync(path.join(studyDir, 'protocol.json'), 'utf8'));
  check(proto.subjects.length === 1 && proto.subjects[0].order.join() === order.join(), 'protocol.json');
  const logs = fs.readdirSync(path.join(studyDir, 'logs'));
  check(logs.length >= 5, `logs/ has ${logs.length} files (training, trials, stopped attempts)`);
  // `nudge analyze` accepts the folder (the format of the virtual study).
  const statsPath = path.join(studyDir, 'stats-e2e.json');
  const an = spawnSync(nudgeBin, ['analyze', studyDir, '--json', statsPath, '--quiet'], { encoding: 'utf8', timeout: 60000 });
  // One subject is too few for its ANOVA: the folder must parse, and the only complaint may
  // be the number of subjects (analysis needs 3 with all four conditions).
  const anMsg = (an.stderr || an.stdout || '').trim().split('\n').pop();
  check((an.status === 0 && fs.existsSync(statsPath)) || (an.status === 1 && /fewer than 3 subjects/.test(anMsg)),
        `nudge analyze reads the study folder (exit ${an.status}${an.status ? ': ' + anMsg : ''})`);
  // Access token: a second console bound with --token refuses requests without it.
  const tokSrv = spawn(nudgeBin, ['console', '--port', '0', '--token', 'e2e-secret-0123456789', '--duration', '30'],
                       { stdio: ['ignore', 'pipe', 'pipe'] });
  let tokOut = '';
  tokSrv.stdout.on('data', (d) => { tokOut += d; });
  for (let i = 0; i < 600 && !/serving/.test(tokOut); ++i) await sleep(50);
  const base = tokOut.match(/(http:\/\/127\.0\.0\.1:\d+\/)/)[1];
  const tp = await browser.newPage();
  const denied = await tp.goto(base);
  check(denied.status() === 403, `no token: HTTP ${denied.status()}`);
  const wsDenied = await tp.evaluate((u) => new Promise((r) => {
    const w = new WebSocket(u.replace('http', 'ws') + 'ws');
    w.onopen = () => r('open'); w.onerror = () => r('refused');
  }), base);
  check(wsDenied === 'refused', 'no token: WebSocket upgrade refused');
  const allowed = await tp.goto(base + '?token=e2e-secret-0123456789');
  check(allowed.status() === 200, `with token: HTTP ${allowed.status()}`);
  await tp.waitForFunction(() => window.__nudge && window.__nudge.lastState, null, { timeout: 60000 });
  check(true, 'with token: page loads its modules and receives state');
  await tp.close();
  tokSrv.kill('SIGTERM');
  exitCode = 0;
} catch (e) {
  console.log('FAIL', e.message);
  results.failed++;
} finally {
  await browser.close();
  server.kill('SIGTERM');
  await new Promise((r) => { server.on('exit', r); setTimeout(r, 3000); });
  const m = serverOut.match(/dropped (\d+), from watchers (\d+)/);
  check(m && +m[1] >= 6, `server counted ${m ? m[1] : '?'} dropped messages`);
  check(m && +m[2] >= 1, `server ignored ${m ? m[2] : '?'} watcher messages`);
  console.log(serverOut.trim().split('\n').slice(-1)[0]);
  report.study_dir = studyDir;
  fs.writeFileSync(path.join(artifactDir, 'console-e2e.json'), JSON.stringify(report, null, 2));
  console.log(JSON.stringify(report));
  if (results.failed === 0 && exitCode === 0 && !process.env.E2E_KEEP) fs.rmSync(studyDir, { recursive: true, force: true });
  fs.rmSync(profileDir, { recursive: true, force: true });
  report.total_s = +((Date.now() - T_START) / 1000).toFixed(1);
  fs.writeFileSync(path.join(artifactDir, 'console-e2e.json'), JSON.stringify(report, null, 2));
  console.log(`${results.passed} passed, ${results.failed} failed in ${report.total_s} s`);
  process.exit(results.failed === 0 ? exitCode : 1);
}

// ------------------------------------------------------------------ simulated operator
// A closed-loop operator that runs inside the page (no DevTools round trip per step, so a
// loaded machine only slows it down): it reads the state the page shows, picks a goal for
// the TCP (above the block, then down to it, then up) and the finger orientation (Z_G down,
// X_G across the block), solves for the operator commands λ that best produce that motion
// with the directions the page shows (least squares over the n_i), and holds the keys of the
// master axes with the wanted signs (key events into the page's own keyboard handler). Like
// a person it retries a missed grasp (reopen, approach again). Resolves when the trial phase
// ends (lifted) or after timeoutMs.
async function driveTrial(page, screenshotPath, timeoutMs) {
  const t0 = Date.now();
  const run = page.evaluate(inPageOperator, { timeoutMs });
  let shot = !screenshotPath;
  while (!shot) {
    const done = await Promise.race([run.then(() => true), sleep(300).then(() => false)]);
    if (done) break;
    const stage = await page.evaluate(() => window.__driver && window.__driver.stage).catch(() => null);
    if (stage === 'down') { await page.screenshot({ path: screenshotPath }); shot = true; }
  }
  const res = await run;
  res.seconds = (Date.now() - t0) / 1000;
  return res;
}

async function inPageOperator({ timeoutMs }) {
  const KEYS = [['KeyW', 'KeyS'], ['KeyA', 'KeyD'], ['KeyQ', 'KeyE'], ['KeyZ', 'KeyC'], ['ArrowUp', 'ArrowDown'],
                ['ArrowLeft', 'ArrowRight']];
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const key = (type, code) => window.dispatchEvent(new KeyboardEvent(type, { code, bubbles: true }));
  const held = new Set();
  const setKeys = (want) => {
    for (const k of [...held]) if (!want.has(k)) { key('keyup', k); held.delete(k); }
    for (const k of want) if (!held.has(k)) { key('keydown', k); held.add(k); }
  };
  const pressG = () => { key('keydown', 'KeyG'); key('keyup', 'KeyG'); };
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const n = Math.hypot(...a) || 1; return a.map((v) => v / n); };
  const transpose = (M) => M[0].map((_, j) => M.map((r) => r[j]));
  const matmul = (A, B) => A.map((r) => B[0].map((_, j) => r.reduce((acc, v, k) => acc + v * B[k][j], 0)));
  const quatToMat = ([x, y, z, w]) => [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]];
  const rotvec = (M) => {  // axis * angle of a rotation matrix
    const c = Math.max(-1, Math.min(1, (M[0][0] + M[1][1] + M[2][2] - 1) / 2)), a = Math.acos(c);
    const v = [M[2][1] - M[1][2], M[0][2] - M[2][0], M[1][0] - M[0][1]];
    if (a < 1e-6) return v.map((x) => x / 2);
    const sn = Math.sin(a);
    if (sn < 1e-6) return [0, 0, 0];
    return v.map((x) => x * a / (2 * sn));
  };
  const solve = (A, b) => {  // Gaussian elimination with partial pivoting
    const n = b.length, M = A.map((r, i) => [...r, b[i]]);
    for (let c = 0; c < n; ++c) {
      let p = c;
      for (let r = c + 1; r < n; ++r) if (Math.abs(M[r][c]) > Math.abs(M[p][c])) p = r;
      [M[c], M[p]] = [M[p], M[c]];
      for (let r = 0; r < n; ++r) if (r !== c) {
        const f = M[r][c] / M[c][c];
        for (let j = c; j <= n; ++j) M[r][j] -= f * M[c][j];
      }
    }
    return M.map((r, i) => r[n] / r[i]);
  };

  const drv = window.__driver = { stage: 'above', misses: 0, steps: 0 };
  const t0 = performance.now();
  let closedAt = 0, liftZ = null, openMax = 0;
  try {
    while (performance.now() - t0 < timeoutMs) {
      const s = window.__nudge.lastState;
      if (s.study.phase !== 'trial') return { ok: true, misses: drv.misses, steps: drv.steps };
      drv.steps++;
      const p = s.tool.slice(0, 3), R = quatToMat(s.tool.slice(3)), o = s.object.slice(0, 3), Ro = quatToMat(s.object.slice(3));
      openMax = Math.max(openMax, s.grip.opening);
      const yO = [Ro[0][1], Ro[1][1], Ro[2][1]];
      const xG = [R[0][0], R[1][0], R[2][0]];
      const sgn = dot(xG, yO) >= 0 ? 1 : -1;
      const xT = norm([yO[0] * sgn, yO[1] * sgn, 0]), zT = [0, 0, -1], yT = cross(zT, xT);
      const Rt = [[xT[0], yT[0], zT[0]], [xT[1], yT[1], zT[1]], [xT[2], yT[2], zT[2]]];
      let goal;
      if (drv.stage === 'above') goal = [o[0], o[1], o[2] + 0.10];
      else if (drv.stage === 'down' || drv.stage === 'close') goal = [o[0], o[1], o[2] - 0.003];
      else goal = [p[0], p[1], liftZ];
      const e = sub(goal, p), ang = rotvec(matmul(Rt, transpose(R)));
      const eh = Math.hypot(e[0], e[1]);
      // One stage change per sample: the next stage's test needs the next stage's goal.
      if (drv.stage === 'above' && Math.hypot(...e) < 0.015 && Math.hypot(...ang) < 0.12) drv.stage = 'down';
      else if (drv.stage === 'down' && eh < 0.005 && Math.abs(e[2]) < 0.008 && Math.hypot(...ang) < 0.12) {
        drv.stage = 'close'; closedAt = performance.now();
        setKeys(new Set());
        if (!s.grip.close) pressG();
      }
      if (drv.stage === 'close') {
        if (s.grip.grasped) { drv.stage = 'lift'; liftZ = p[2] + 0.12; }
        else if (performance.now() - closedAt > 2000) {  // missed: open and approach again
          if (s.grip.close) { pressG(); drv.misses++; }
          else if (s.grip.opening > 0.9 * openMax) drv.stage = 'above';
        }
        await sleep(50);
        continue;
      }
      // Desired twist (base frame); λ by least squares over the translational part of the
      // n_i; a (nearly) pure rotation such as n2, the roll about s, takes the rotation error
      // about its axis.
      const u = [...e.map((v) => 1.5 * v), ...ang.map((v) => 1.0 * v)];
      const k = s.dirs.length;
      const rot = s.dirs.map((d) => Math.hypot(d[0], d[1], d[2]) < 0.02 * Math.hypot(d[3], d[4], d[5]));
      const A = Array.from({ length: k }, () => new Array(k).fill(0)), b = new Array(k).fill(0);
      for (let i = 0; i < k; ++i) {
        for (let j = 0; j < k; ++j) for (let r = 0; r < 3; ++r) if (!rot[i] && !rot[j]) A[i][j] += s.dirs[i][r] * s.dirs[j][r];
        for (let r = 0; r < 3; ++r) if (!rot[i]) b[i] += s.dirs[i][r] * u[r];
        A[i][i] += 1e-6;
      }
      const lam = solve(A, b);
      for (let i = 0; i < k; ++i) {
        const d = s.dirs[i], wn2 = d[3] * d[3] + d[4] * d[4] + d[5] * d[5];
        if (rot[i] && wn2 > 1e-12) lam[i] = (d[3] * u[3] + d[4] * u[4] + d[5] * u[5]) / wn2;
      }
      // Keys are on/off and ramp in over 0.2 s: far from the goal hold them, near it pulse
      // them (press for a fraction of the cycle) so the speed scales with the error.
      const CYCLE = 120;  // long enough that timer jitter on a loaded page stays a small part
      const want = new Set(), pulses = [];
      for (let i = 0; i < k; ++i) {
        const [axis, sign] = s.axis_map[i];
        const r = Math.min(1, Math.abs(lam[i]) / s.lambda_max[i]);
        if (r < 0.04) continue;
        const kc = KEYS[axis][(lam[i] * sign > 0) ? 0 : 1];
        want.add(kc);
        if (r < 1) pulses.push([kc, CYCLE * r]);
      }
      setKeys(want);
      pulses.sort((a, b2) => a[1] - b2[1]);
      let t = 0;
      for (const [kc, ms] of pulses) {
        await sleep(Math.max(0, ms - t)); t = ms;
        want.delete(kc);
        setKeys(want);
      }
      await sleep(Math.max(0, CYCLE - t));
    }
    return { ok: false, misses: drv.misses, steps: drv.steps, stage: drv.stage };
  } finally {
    setKeys(new Set());
  }
}
