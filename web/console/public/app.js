// nudge operator console: WebSocket client, keyboard/mouse master, HUD and study protocol UI.
import { ConsoleView, dirColorCss } from './view.js';

const $ = (id) => document.getElementById(id);
const view = new ConsoleView($('view'));

// Exposed for the end-to-end test and for debugging in the browser console.
const stats = { states: 0, rate: 0, lastState: null, role: null, scene: null, errors: [] };
window.__nudge = stats;

// ---------------------------------------------------------------- connection
// The socket lives in a worker (link.worker.js): master samples keep their rate however slow
// the page renders.
const token = new URLSearchParams(location.search).get('token');
let commander = false;
const link = new Worker('link.worker.js');
link.postMessage({ type: 'connect', url: `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws` +
                                          (token ? `?token=${encodeURIComponent(token)}` : '') });
link.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'state') { stats.states++; rateCount++; stats.lastState = m; pending = m; }
  else if (m.type === 'scene') { stats.scene = m; view.setScene(m); }
  else if (m.type === 'role') { stats.role = m; commander = !!m.commander; updateRole(); }
  else if (m.type === 'error') { stats.errors.push(m.message); $('study-msg').textContent = m.message; }
  else if (m.type === 'pong') stats.rtt_ms = performance.now() - m.t;
  else if (m.type === 'event') $('event').textContent = m.text;
  else if (m.type === 'link') {
    $('conn').textContent = m.up ? 'online' : 'offline'; $('conn').className = 'badge ' + (m.up ? 'ok' : 'bad');
    if (!m.up) { commander = false; updateRole(); }
  }
};
let pending = null;  // newest state not yet drawn
function send(obj) { link.postMessage({ type: 'send', msg: obj }); }

function updateRole() {
  $('role').textContent = commander ? 'commander' : 'watcher';
  $('role').className = 'badge' + (commander ? ' cmd' : '');
  $('btn-control').textContent = commander ? 'Release control' : 'Take control';
  // Someone else commands: an explicit take-over (logged, everyone is told) instead.
  $('btn-takeover').hidden = commander || !stats.role || !stats.role.commander_id;
  renderStudy(stats.lastState && stats.lastState.study);
}
$('btn-control').onclick = () => send({ type: commander ? 'release_control' : 'request_control' });
$('btn-takeover').onclick = () => send({ type: 'take_control' });
$('btn-estop').onclick = () => send({ type: 'stop' });
$('btn-resume').onclick = () => send({ type: 'resume' });

// State rate over a sliding one-second window.
let rateCount = 0, rateT0 = performance.now();
setInterval(() => {
  const t = performance.now();
  stats.rate = rateCount * 1000 / (t - rateT0);
  rateCount = 0; rateT0 = t;
  $('rate').textContent = stats.rate.toFixed(0);
}, 1000);

// ---------------------------------------------------------------- master input
// Axes in the master frame: x forward, y left, z up, rx, ry, rz; each in [-1, 1].
const KEYS = {
  KeyW: [0, 1], KeyS: [0, -1], KeyA: [1, 1], KeyD: [1, -1], KeyQ: [2, 1], KeyE: [2, -1],
  KeyZ: [3, 1], KeyC: [3, -1], ArrowUp: [4, 1], ArrowDown: [4, -1], ArrowLeft: [5, 1], ArrowRight: [5, -1],
};
const held = new Set();
const drag = { active: false, x0: 0, y0: 0, ry: 0, rz: 0 };
let clutch = false, gripperClosed = false;
const typing = (e) => e.target && (e.target.tagName === 'INPUT' || e.target.tagName === 'TEXTAREA');

window.addEventListener('keydown', (e) => {
  if (typing(e)) return;
  if (KEYS[e.code]) { held.add(e.code); e.preventDefault(); }
  else if (e.code === 'Space') { clutch = true; e.preventDefault(); }
  else if (e.code === 'KeyG' && !e.repeat) gripperClosed = !gripperClosed;
});
window.addEventListener('keyup', (e) => {
  held.delete(e.code);
  if (e.code === 'Space') clutch = false;
});
window.addEventListener('blur', () => { held.clear(); clutch = false; });

const canvas = view.renderer.domElement;
canvas.addEventListener('pointerdown', (e) => {
  if (!e.shiftKey) return;
  drag.active = true; drag.x0 = e.clientX; drag.y0 = e.clientY;
  view.controls.enabled = false;
  canvas.setPointerCapture(e.pointerId);
});
canvas.addEventListener('pointermove', (e) => {
  if (!drag.active) return;
  const clamp = (v) => Math.max(-1, Math.min(1, v));
  drag.rz = clamp(-(e.clientX - drag.x0) / 150);
  drag.ry = clamp((e.clientY - drag.y0) / 150);
});
const endDrag = () => { drag.active = false; drag.ry = drag.rz = 0; view.controls.enabled = true; };
canvas.addEventListener('pointerup', endDrag);
canvas.addEventListener('pointercancel', endDrag);

function postTarget() {
  const target = [0, 0, 0, 0, 0, 0];
  for (const code of held) { const [i, sgn] = KEYS[code]; target[i] += sgn; }
  if (drag.active) { target[4] += drag.ry; target[5] += drag.rz; }
  link.postMessage({ type: 'target', axes: target, clutch, gripper: gripperClosed });
}
for (const ev of ['keydown', 'keyup', 'blur', 'pointermove', 'pointerup']) window.addEventListener(ev, postTarget);
setInterval(postTarget, 100);

// ---------------------------------------------------------------- HUD
function bars(el, n, make) {
  while (el.children.length < n) el.appendChild(make(el.children.length));
  while (el.children.length > n) el.removeChild(el.lastChild);
}
function lambdaRow(i) {
  const d = document.createElement('div');
  d.className = 'bar';
  d.innerHTML = `<span></span><div class="track"><div class="mid"></div><div class="fill"></div></div>` +
                `<div class="track"><div class="mid"></div><div class="fill"></div></div><span class="num"></span>`;
  d.children[0].style.color = dirColorCss(i);
  d.children[1].children[1].style.background = dirColorCss(i);
  d.children[2].children[1].style.background = '#ff5722';
  return d;
}
function setCentred(fill, rel) {  // rel in [-1, 1]
  rel = Math.max(-1, Math.min(1, rel));
  fill.style.left = rel >= 0 ? '50%' : `${50 + 50 * rel}%`;
  fill.style.width = `${50 * Math.abs(rel)}%`;
}
function limitRow(i) {
  const d = document.createElement('div');
  d.className = 'lim';
  d.innerHTML = `<span>q${i + 1}</span><div class="track" style="position:relative;height:10px;background:#2a2e38">` +
                `<div class="fill" style="position:absolute;top:0;bottom:0;left:0"></div></div><span class="num"></span>`;
  return d;
}

function onState(s) {
  view.update(s);
  $('condition').textContent = s.cond || '—';
  $('phase').textContent = s.trial ? s.trial.phase : '';
  const latched = s.mode === 'slave_stall' || s.mode === 'fault';
  $('mode').textContent = latched && s.stall && s.stall !== 'none' ? `${s.mode} (${s.stall})` : s.mode;
  $('btn-ack').hidden = !latched;
  $('btn-ack').disabled = !commander;
  $('btn-resume').hidden = !s.stopped_by;
  $('btn-resume').disabled = !commander;
  $('dist').textContent = s.d.toFixed(3);
  $('cost').textContent = s.H.toFixed(3);
  if (s.trial) {
    $('trial-time').textContent = s.trial.time.toFixed(1);
    $('trial-length').textContent = s.trial.length.toFixed(2);
    $('trial-angle').textContent = s.trial.angle.toFixed(2);
  }
  const k = s.lambda.length, lam = $('lambda');
  bars(lam, k, lambdaRow);
  for (let i = 0; i < k; ++i) {
    const row = lam.children[i];
    row.children[0].textContent = s.labels[i];
    setCentred(row.children[1].children[1], s.lambda[i] / (s.lambda_max[i] || 1));
    setCentred(row.children[2].children[1], s.cues[i] / 10);
    row.children[3].textContent = s.cues[i].toFixed(2);
  }
  const lim = $('limits');
  bars(lim, 6, limitRow);
  s.limits.forEach((p, i) => {
    const row = lim.children[i];
    const fill = row.children[1].children[0];
    fill.style.width = `${Math.min(100, 100 * p)}%`;
    fill.style.background = p > 0 ? '#ff7043' : '#4caf50';
    row.children[2].textContent = s.q[i].toFixed(2);
    if (p === 0) fill.style.width = '2%';
  });
  $('gripper').textContent = `gripper ${s.grip.grasped ? 'holding the block' : s.grip.close ? 'closing' : 'open'}` +
                             ` (${(100 * s.grip.opening).toFixed(1)} cm)` + (s.clutch ? ' · CLUTCH' : '');
  renderStudy(s.study);
}

// ---------------------------------------------------------------- study protocol
let likertValue = null, prefValue = null, builtLikert = false;
function buildLikert() {
  const box = $('likert');
  for (let v = -4; v <= 4; ++v) {
    const l = document.createElement('label');
    l.innerHTML = `<input type="radio" name="likert" value="${v}" id="likert-${v}">${v > 0 ? '+' + v : v}`;
    l.querySelector('input').onchange = () => { likertValue = v; $('btn-likert').disabled = false; };
    box.appendChild(l);
  }
  builtLikert = true;
}
function renderStudy(st) {
  if (!builtLikert) buildLikert();
  const can = commander && st;
  const phase = st ? st.phase : 'none';
  $('btn-begin').disabled = !commander || !(phase === 'none' || phase === 'done');
  $('subject').disabled = !commander || !(phase === 'none' || phase === 'done');
  $('btn-train').disabled = !can || !(phase === 'ready' || phase === 'training');
  $('btn-train').textContent = phase === 'training' ? 'Stop training' : 'Start training';
  $('btn-trial').disabled = !can || phase !== 'ready';
  $('btn-stop').disabled = !can || phase !== 'trial';
  $('btn-reset').disabled = !commander || phase === 'trial';
  $('likert-box').hidden = phase !== 'likert';
  $('pref-box').hidden = phase !== 'preference';
  if (!st) return;
  const ol = $('order');
  if (ol.dataset.key !== st.order.join(',') + st.index + phase) {
    ol.dataset.key = st.order.join(',') + st.index + phase;
    ol.innerHTML = '';
    st.order.forEach((c, i) => {
      const li = document.createElement('li');
      li.textContent = c;
      li.className = i < st.index || phase === 'done' || phase === 'preference' ? 'done' : i === st.index ? 'current' : '';
      ol.appendChild(li);
    });
  }
  $('study-step').textContent = st.message || '';
  if (phase === 'likert') $('likert-q').textContent =
      `How effective was condition ${st.condition} in completing the task? (−4 very ineffective … +4 very effective)`;
  if (phase === 'preference' && $('pref').children.length === 0) {
    st.order.slice().sort().forEach((c) => {
      const l = document.createElement('label');
      l.innerHTML = `<input type="radio" name="pref" value="${c}" id="pref-${c.replace('+', '')}"> ${c}`;
      l.querySelector('input').onchange = () => { prefValue = c; $('btn-pref').disabled = false; };
      $('pref').appendChild(l);
    });
  }
  if (phase !== 'preference') $('pref').innerHTML = '';
}
$('btn-begin').onclick = () => send({ type: 'study_begin', subject: $('subject').value.trim() });
$('btn-train').onclick = () => send({ type: 'training', start: stats.lastState.study.phase !== 'training' });
$('btn-trial').onclick = () => send({ type: 'trial_start' });
$('btn-stop').onclick = () => send({ type: 'trial_stop' });
$('btn-reset').onclick = () => send({ type: 'reset_robot' });
// A latched stop (slave stall or fault) is released only by the operator, after checking the robot.
$('btn-ack').onclick = () => send({ type: 'acknowledge' });
$('btn-likert').onclick = () => {
  if (likertValue === null) return;
  send({ type: 'likert', condition: stats.lastState.study.condition, value: likertValue });
  likertValue = null; $('btn-likert').disabled = true;
  document.querySelectorAll('input[name=likert]').forEach((r) => { r.checked = false; });
};
$('btn-pref').onclick = () => { if (prefValue) send({ type: 'preference', condition: prefValue }); };

// ---------------------------------------------------------------- render loop
// `?fps=N` caps the 3D view and HUD at N frames per second: on a software rasteriser (no
// GPU, e.g. headless Chromium's SwiftShader) full-rate rendering can starve the page's other
// work. The master samples are unaffected (they are sent from the worker).
const maxFps = Math.max(0, Number(new URLSearchParams(location.search).get('fps')) || 0);
let lastFrameMs = -Infinity;
function frame(tMs) {
  requestAnimationFrame(frame);
  if (maxFps > 0 && tMs - lastFrameMs < 1000 / maxFps - 1) return;
  lastFrameMs = tMs;
  if (pending) { onState(pending); pending = null; }
  view.render();
}
requestAnimationFrame(frame);
