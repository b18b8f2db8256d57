// The console's WebSocket runs in this worker so that a slow frame on the page (3D rendering
// on a weak GPU or a software rasteriser) never delays the master samples: the worker sends
// them at a steady 100 Hz from the key/mouse targets the page posts, ramping each axis so the
// handle never jumps. States and other server messages are parsed here and posted to the page.
let ws = null, url = null;
const target = [0, 0, 0, 0, 0, 0], axes = [0, 0, 0, 0, 0, 0];
let clutch = false, gripper = false, commander = false, seq = 0;
const INPUT_PERIOD_MS = 10;
const RAMP_PER_S = 5.0;  // full deflection in 0.2 s

function connect() {
  ws = new WebSocket(url);
  ws.onopen = () => postMessage({ type: 'link', up: true });
  ws.onclose = () => {
    commander = false;
    postMessage({ type: 'link', up: false });
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch { return; }
    if (m.type === 'role') commander = !!m.commander;
    postMessage(m);
  };
}
const send = (o) => { if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(o)); };

onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'connect') { url = m.url; connect(); }
  else if (m.type === 'target') { for (let i = 0; i < 6; ++i) target[i] = m.axes[i]; clutch = m.clutch; gripper = m.gripper; }
  else if (m.type === 'send') send(m.msg);
};

setInterval(() => {
  const step = RAMP_PER_S * INPUT_PERIOD_MS / 1000;
  for (let i = 0; i < 6; ++i) {
    const t = Math.max(-1, Math.min(1, target[i]));
    axes[i] += Math.max(-step, Math.min(step, t - axes[i]));
    if (Math.abs(axes[i]) < 1e-9) axes[i] = 0;
  }
  if (commander) send({ type: 'input', seq: seq++, axes: axes.map((a) => +a.toFixed(4)), clutch, gripper });
}, INPUT_PERIOD_MS);
setInterval(() => send({ type: 'ping', t: performance.now() }), 1000);
