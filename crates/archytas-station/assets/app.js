// Archytas station page: hand-written canvas 2D, no third-party code, no network but the
// station's own WebSocket. Angles arrive in degrees (ZYX Euler, body FRD -> earth NED).
"use strict";
const $ = (id) => document.getElementById(id);
const D = Math.PI / 180;
const S = {
  rpy: null, truth: null, R: null, seq: 0, frames: 0, connected: false, wsOpen: false,
  an: false, dcm: false, raw: null, dt: null, st: 0, lines: 0, errors: 0, rate: 0,
  lastLines: null, lastTime: null, hist: [], magcal: "idle", magMin: null, magMax: null, filters: null, kind: "",
};
window.station = S;

// R = Rz(yaw) Ry(pitch) Rx(roll), body -> NED, row-major 3x3.
function rotation(r, p, y) {
  r *= D; p *= D; y *= D;
  const cr = Math.cos(r), sr = Math.sin(r), cp = Math.cos(p), sp = Math.sin(p), cy = Math.cos(y), sy = Math.sin(y);
  return [
    [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
    [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
    [-sp, cp * sr, cp * cr],
  ];
}
const mul = (R, v) => [0, 1, 2].map((i) => R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2]);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

// Camera: looking north and 30 deg down from behind the board, turned 30 deg to the east.
const EL = 30 * D, AZ = 30 * D;
const CF = [Math.cos(EL) * Math.cos(AZ), Math.cos(EL) * Math.sin(AZ), Math.sin(EL)];
const CR = [-Math.sin(AZ), Math.cos(AZ), 0];
const CU = [CR[1] * CF[2] - CR[2] * CF[1], CR[2] * CF[0] - CR[0] * CF[2], CR[0] * CF[1] - CR[1] * CF[0]];
function project(p, cx, cy, k) {
  // CU points up (away from earth down): canvas y grows downwards.
  return [cx + k * dot(p, CR), cy - k * dot(p, CU), dot(p, CF)];
}

function drawModel() {
  const c = $("model"), g = c.getContext("2d"), w = c.width, h = c.height;
  g.clearRect(0, 0, w, h);
  const R = S.R || rotation(0, 0, 0);
  const k = 85, cx = w / 2, cy = h / 2 + 10;
  // Earth reference: north arrow and level grid.
  g.strokeStyle = "#26313d"; g.lineWidth = 1;
  for (let i = -2; i <= 2; i++) {
    let a = project([i, -2, 0.5], cx, cy, k), b = project([i, 2, 0.5], cx, cy, k);
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
    a = project([-2, i, 0.5], cx, cy, k); b = project([2, i, 0.5], cx, cy, k);
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
  }
  const nn = project([2.3, 0, 0.5], cx, cy, k);
  g.fillStyle = "#8fa3b8"; g.font = "bold 13px sans-serif"; g.fillText("N", nn[0] - 4, nn[1]);
  // Board: a box 2 x 1.2 x 0.12 (body units) with a nose.
  const L = 1.0, W = 0.6, T = 0.06;
  const v = [];
  for (const x of [-L, L]) for (const y of [-W, W]) for (const z of [-T, T]) v.push([x, y, z]);
  const P = v.map((b) => project(mul(R, b), cx, cy, k));
  const faces = [[0, 1, 3, 2, -1, 0, 0], [4, 5, 7, 6, 1, 0, 0], [0, 1, 5, 4, 0, -1, 0], [2, 3, 7, 6, 0, 1, 0], [0, 2, 6, 4, 0, 0, -1], [1, 3, 7, 5, 0, 0, 1]];
  const light = [-0.3, -0.2, -0.93];
  const list = faces.map((f) => {
    const n = mul(R, [f[4], f[5], f[6]]);
    const depth = (P[f[0]][2] + P[f[1]][2] + P[f[2]][2] + P[f[3]][2]) / 4;
    return { f, n, depth };
  }).filter((o) => dot(o.n, CF) < 0).sort((a, b) => b.depth - a.depth);
  for (const o of list) {
    const top = o.f[6] === -1, bottom = o.f[6] === 1;
    const s = 0.45 + 0.55 * Math.max(0, -dot(o.n, light) * -1 + 0.3);
    const base = top ? [30, 120, 70] : bottom ? [120, 90, 40] : [60, 80, 100];
    g.fillStyle = `rgb(${base.map((x) => Math.min(255, Math.round(x * (0.6 + 0.6 * s)))).join(",")})`;
    g.beginPath();
    for (let i = 0; i < 4; i++) { const q = P[o.f[i]]; i ? g.lineTo(q[0], q[1]) : g.moveTo(q[0], q[1]); }
    g.closePath(); g.fill(); g.strokeStyle = "#0c1117"; g.stroke();
  }
  // Body axes (FRD), from the centre.
  const axes = [[[1.6, 0, 0], "#ff5a4e", "x fwd"], [[0, 1.2, 0], "#4ee06a", "y right"], [[0, 0, 1.0], "#55a6ff", "z down"]];
  const o = project([0, 0, 0], cx, cy, k);
  g.lineWidth = 3;
  for (const [a, col, name] of axes) {
    const e = project(mul(R, a), cx, cy, k);
    g.strokeStyle = col; g.beginPath(); g.moveTo(o[0], o[1]); g.lineTo(e[0], e[1]); g.stroke();
    g.fillStyle = col; g.beginPath(); g.arc(e[0], e[1], 4, 0, 7); g.fill();
    g.font = "bold 12px sans-serif"; g.fillText(name, e[0] + 6, e[1] - 4);
  }
  g.lineWidth = 1;
  c.dataset.transform = JSON.stringify(R.map((r) => r.map((x) => +x.toFixed(4))));
  if (!S.connected) {
    g.fillStyle = "rgba(138,35,35,0.85)"; g.fillRect(0, h - 30, w, 30);
    g.fillStyle = "#fff"; g.font = "bold 15px sans-serif"; g.fillText("DISCONNECTED", 12, h - 10);
  }
}

function drawHorizon() {
  const c = $("horizon"), g = c.getContext("2d"), w = c.width, h = c.height, r = w / 2 - 6;
  const [roll, pitch] = S.rpy ? [S.rpy[0] || 0, S.rpy[1] || 0] : [0, 0];
  g.clearRect(0, 0, w, h);
  g.save(); g.beginPath(); g.arc(w / 2, h / 2, r, 0, 7); g.clip();
  g.translate(w / 2, h / 2); g.rotate(-roll * D);
  const off = pitch * 2;
  g.fillStyle = "#2f6fb0"; g.fillRect(-w, -2 * h + off, 2 * w, 2 * h);
  g.fillStyle = "#7a5a2e"; g.fillRect(-w, off, 2 * w, 2 * h);
  g.strokeStyle = "#fff"; g.beginPath(); g.moveTo(-w, off); g.lineTo(w, off); g.stroke();
  g.font = "10px sans-serif"; g.fillStyle = "#fff";
  for (let a = -30; a <= 30; a += 10) if (a) {
    const y = off - a * 2; g.beginPath(); g.moveTo(-20, y); g.lineTo(20, y); g.stroke(); g.fillText(String(a), 24, y + 3);
  }
  g.restore();
  g.strokeStyle = "#ffcc33"; g.lineWidth = 3; g.beginPath();
  g.moveTo(w / 2 - 50, h / 2); g.lineTo(w / 2 - 15, h / 2); g.moveTo(w / 2 + 15, h / 2); g.lineTo(w / 2 + 50, h / 2); g.stroke();
  g.lineWidth = 1; g.strokeStyle = "#8fa3b8"; g.beginPath(); g.arc(w / 2, h / 2, r, 0, 7); g.stroke();
}

function drawCompass() {
  const c = $("compass"), g = c.getContext("2d"), w = c.width, h = c.height, r = w / 2 - 8;
  const yaw = S.rpy && S.rpy[2] != null ? S.rpy[2] : 0;
  g.clearRect(0, 0, w, h);
  g.save(); g.translate(w / 2, h / 2); g.rotate(-yaw * D);
  g.strokeStyle = "#8fa3b8"; g.beginPath(); g.arc(0, 0, r, 0, 7); g.stroke();
  g.fillStyle = "#dde3ea"; g.font = "bold 14px sans-serif"; g.textAlign = "center";
  for (let a = 0; a < 360; a += 10) {
    const big = a % 30 === 0; g.beginPath();
    g.moveTo(0, -r); g.lineTo(0, -r + (big ? 12 : 6)); g.stroke();
    if (a % 90 === 0) { g.fillStyle = a === 0 ? "#ff5a4e" : "#dde3ea"; g.fillText("NESW"[a / 90], 0, -r + 28); }
    else if (big) { g.fillStyle = "#dde3ea"; g.font = "10px sans-serif"; g.fillText(String(a), 0, -r + 24); g.font = "bold 14px sans-serif"; }
    g.rotate(10 * D);
  }
  g.restore();
  g.fillStyle = "#ffcc33"; g.beginPath(); g.moveTo(w / 2, 6); g.lineTo(w / 2 - 7, 20); g.lineTo(w / 2 + 7, 20); g.fill();
  g.fillStyle = "#dde3ea"; g.font = "bold 16px sans-serif"; g.textAlign = "center";
  g.fillText(((yaw % 360 + 360) % 360).toFixed(1) + "°", w / 2, h / 2 + 6); g.textAlign = "start";
}

function drawCharts() {
  const now = S.hist.length ? S.hist[S.hist.length - 1].t : 0;
  ["roll", "pitch", "yaw"].forEach((name, i) => {
    const c = $("chart-" + name), g = c.getContext("2d"), w = c.width, h = c.height;
    const lim = i === 1 ? 90 : 180;
    g.clearRect(0, 0, w, h);
    g.strokeStyle = "#26313d"; g.beginPath(); g.moveTo(0, h / 2); g.lineTo(w, h / 2); g.stroke();
    g.fillStyle = "#8fa3b8"; g.font = "11px sans-serif"; g.fillText(`${name} (±${lim}°)`, 4, 12);
    const trace = (key, col, dash) => {
      g.strokeStyle = col; g.setLineDash(dash); g.beginPath(); let pen = false, last = null;
      for (const s of S.hist) {
        const v = s[key] ? s[key][i] : null; if (v == null) { pen = false; continue; }
        const x = w - (now - s.t) / 60 * w, y = h / 2 - v / lim * (h / 2 - 4);
        if (pen && last != null && Math.abs(v - last) > lim) pen = false; // wrap
        pen ? g.lineTo(x, y) : g.moveTo(x, y); pen = true; last = v;
      }
      g.stroke(); g.setLineDash([]);
    };
    trace("truth", "#dde3ea", [4, 3]);
    trace("rpy", ["#ff5a4e", "#4ee06a", "#55a6ff"][i], []);
  });
}

const BITS = [[1, "gyro read failed"], [2, "accel read failed"], [4, "mag read failed"], [8, "sample rejected"], [16, "loop overran"], [32, "chip re-initialised"]];
function drawStatus() {
  $("status").innerHTML = BITS.map(([b, n]) => `<span class="${S.st & b ? "set" : ""}">${n}</span>`).join("");
}

function render() {
  drawModel(); drawHorizon(); drawCompass(); drawCharts();
  requestAnimationFrame(render);
}

function fmt(v) { return v == null ? "–" : v.toFixed(2); }

function onAng(m) {
  S.frames++; S.seq = m.seq; S.st = m.st || 0;
  if (m.rpy && m.rpy.every((x) => x != null)) { S.rpy = m.rpy; S.R = rotation(m.rpy[0], m.rpy[1], m.rpy[2]); }
  S.truth = m.truth || null;
  $("roll").textContent = fmt(m.rpy && m.rpy[0]); $("pitch").textContent = fmt(m.rpy && m.rpy[1]); $("yaw").textContent = fmt(m.rpy && m.rpy[2]);
  const last = S.hist.length ? S.hist[S.hist.length - 1].t : -1;
  if (m.time - last >= 0.02 || m.time < last) {
    if (m.time < last) S.hist = [];
    S.hist.push({ t: m.time, rpy: m.rpy, truth: m.truth });
    while (S.hist.length && m.time - S.hist[0].t > 60) S.hist.shift();
  }
  S.an = !!m.raw; S.dcm = !!m.dcm; S.raw = m.raw || null;
  $("btn-an").classList.toggle("on", S.an); $("btn-dcm").classList.toggle("on", S.dcm);
  const cells = $("raw").querySelectorAll("td");
  for (let i = 0; i < 9; i++) cells[i].textContent = m.raw ? m.raw[i] : "";
  cells[9].textContent = m.dt != null ? m.dt : "";
  if (m.raw && S.magcal === "calibrating") {
    const mg = m.raw.slice(6, 9);
    S.magMin = S.magMin ? S.magMin.map((x, i) => Math.min(x, mg[i])) : mg.slice();
    S.magMax = S.magMax ? S.magMax.map((x, i) => Math.max(x, mg[i])) : mg.slice();
    $("magcal-bars").innerHTML = "xyz".split("").map((a, i) => {
      const span = S.magMax[i] - S.magMin[i];
      return `<div class="small">${a} span ${span} counts</div><div class="bar"><div style="width:${Math.min(100, span / 10)}%"></div></div>`;
    }).join("");
  }
  if (m.filters) {
    $("replay").hidden = false;
    const rows = m.filters.map((f) => `<tr><td>${f.name}</td>${f.rpy.map((x) => `<td>${fmt(x)}</td>`).join("")}<td>${fmt(f.err)}</td><td>${fmt(f.rms)}</td></tr>`);
    if (m.truth) rows.push(`<tr><td>truth</td>${m.truth.map((x) => `<td>${fmt(x)}</td>`).join("")}<td></td><td></td></tr>`);
    $("filters").querySelector("tbody").innerHTML = rows.join("");
  }
}

function onMsg(m) {
  const li = document.createElement("li"); li.textContent = m.text; $("messages").prepend(li);
  while ($("messages").children.length > 30) $("messages").lastChild.remove();
  if (m.kind === "magcal") {
    if (m.detail === "start") {
      S.magcal = "calibrating"; S.magMin = S.magMax = null;
      $("magcal").textContent = "magnetometer calibration: running — turn the board in all directions (AN mode shows progress), then Finish";
    } else {
      S.magcal = "idle";
      $("magcal").textContent = "magnetometer calibration: " + (m.detail.saved ? "saved" : m.detail);
    }
  }
}

function onStats(m) {
  S.connected = m.connected && S.wsOpen; S.kind = m.kind;
  $("conn").textContent = S.connected ? "connected" : "disconnected";
  $("conn").className = "conn " + (S.connected ? "ok" : "bad");
  $("source").textContent = m.source + (m.kind === "replay" ? " (replay)" : "");
  $("controls").style.display = m.kind === "replay" ? "none" : "";
  if (S.lastLines != null && m.time > S.lastTime) S.rate = (m.lines - S.lastLines) / (m.time - S.lastTime);
  if (S.lastLines == null || m.time - S.lastTime >= 0.9) { S.lastLines = m.lines; S.lastTime = m.time; }
  S.lines = m.lines; S.errors = m.errors;
  $("rate").textContent = S.rate.toFixed(0); $("lines").textContent = m.lines; $("errors").textContent = m.errors;
  $("lasterror").textContent = m.last_error ? "last error: " + m.last_error : "";
  $("recording").textContent = m.recording ? "recording to " + m.recording : "";
  drawStatus();
}

let ws = null;
function connect() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onopen = () => { S.wsOpen = true; };
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    if (m.t === "ang") onAng(m); else if (m.t === "msg") onMsg(m); else if (m.t === "stats") onStats(m);
  };
  ws.onclose = () => {
    S.wsOpen = false; S.connected = false;
    $("conn").textContent = "disconnected (station)"; $("conn").className = "conn bad";
    setTimeout(connect, 1000);
  };
}
document.querySelectorAll("button[data-cmd]").forEach((b) => b.addEventListener("click", () => {
  if (ws && ws.readyState === 1) ws.send(JSON.stringify({ cmd: b.dataset.cmd }));
}));
drawStatus();
connect();
requestAnimationFrame(render);
