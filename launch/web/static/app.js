// The live page: the map and robots, the selected robot's scan and winning prototype, the
// learning curve and the clock. Frames come as server-sent events; only the newest is drawn.
"use strict";

// The page's state, read by the browser test.
window.soda = { frames: 0, tick: null, mode: null, robots: 0, scanDrawn: false, protoDrawn: false, poseTicks: [], ended: false };

const COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
let map = null, info = null, frame = null, selected = null, trails = {}, curves = [];
const $ = (id) => document.getElementById(id);

async function getJson(url) {
  const r = await fetch(url, { cache: "no-store" });
  if (!r.ok) throw new Error(url + ": " + r.status);
  return r.json();
}

function drawMap() {
  const c = $("map"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  if (!map) return;
  const f = fit(c, map.bounds, 12);
  drawMapBase(g, f, map);
  if (!frame) return;
  frame.robots.forEach((r, i) => {
    const col = COLORS[r.slot % COLORS.length];
    // Laser rays: beam k at −90° + k · 180°/179 from the heading.
    if (r.ranges.length > 1) {
      g.strokeStyle = col + "40"; g.lineWidth = 1; g.beginPath();
      const n = r.ranges.length;
      for (let k = 0; k < n; k += 3) {
        const a = r.theta - Math.PI / 2 + k * Math.PI / (n - 1);
        g.moveTo(f.X(r.x), f.Y(r.y));
        g.lineTo(f.X(r.x + r.ranges[k] * Math.cos(a)), f.Y(r.y + r.ranges[k] * Math.sin(a)));
      }
      g.stroke();
    }
  });
  const t = trails[selected];
  if (t) {
    g.strokeStyle = "#c22"; g.lineWidth = 1.5; g.beginPath();
    t.points.forEach((p, k) => (k ? g.lineTo(f.X(p[0]), f.Y(p[1])) : g.moveTo(f.X(p[0]), f.Y(p[1]))));
    g.stroke();
    g.font = "10px sans-serif";
    for (const s of t.starts) {
      g.fillStyle = "#135"; g.beginPath(); g.arc(f.X(s.x), f.Y(s.y), 3, 0, 2 * Math.PI); g.fill();
      g.fillText(s.action, f.X(s.x) + 4, f.Y(s.y) - 4);
    }
  }
  for (const r of frame.robots) {
    const col = COLORS[r.slot % COLORS.length], rad = Math.max(4, 0.2 * f.s);
    g.fillStyle = col; g.strokeStyle = r.slot === selected ? "#000" : "#fff"; g.lineWidth = 2;
    g.beginPath(); g.arc(f.X(r.x), f.Y(r.y), rad, 0, 2 * Math.PI); g.fill(); g.stroke();
    g.beginPath(); g.moveTo(f.X(r.x), f.Y(r.y));
    g.lineTo(f.X(r.x) + 2 * rad * Math.cos(r.theta), f.Y(r.y) - 2 * rad * Math.sin(r.theta)); g.stroke();
    g.fillStyle = "#000"; g.font = "12px sans-serif";
    g.fillText(String(r.slot), f.X(r.x) + rad + 2, f.Y(r.y) + rad + 10);
  }
}

// One half-disc polar plot (as the paper's Fig. 2): beam 0 on the right, beam 179 on the left.
function polar(g, cx, cy, R, ranges, maxR, col, title) {
  g.strokeStyle = "#ccc"; g.lineWidth = 1;
  for (let q = 1; q <= 4; q++) { g.beginPath(); g.arc(cx, cy, (R * q) / 4, Math.PI, 2 * Math.PI); g.stroke(); }
  g.beginPath(); g.moveTo(cx - R, cy); g.lineTo(cx + R, cy); g.stroke();
  g.fillStyle = "#333"; g.font = "12px sans-serif"; g.fillText(title, cx - R, 14);
  g.fillText(maxR.toFixed(1) + " m", cx + R - 30, cy + 14);
  if (!ranges || ranges.length < 2) { g.fillText("none", cx - 15, cy - R / 2); return false; }
  const n = ranges.length;
  g.strokeStyle = col; g.lineWidth = 2; g.beginPath();
  for (let k = 0; k < n; k++) {
    const a = k * Math.PI / (n - 1), r = (Math.min(ranges[k], maxR) / maxR) * R;
    const x = cx + r * Math.cos(a), y = cy - r * Math.sin(a);
    k ? g.lineTo(x, y) : g.moveTo(x, y);
  }
  g.stroke();
  return true;
}

function drawPolar() {
  const c = $("polar"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const r = frame && frame.robots.find((r) => r.slot === selected);
  if (!r) return;
  const maxR = Math.max(1, ...r.ranges, ...(r.prototype || []));
  const R = Math.min(c.width / 4 - 12, c.height - 40);
  window.soda.scanDrawn = polar(g, c.width / 4, c.height - 20, R, r.ranges, maxR, "#1f77b4", "scan (tick " + r.scan_tick + ")") || window.soda.scanDrawn;
  const ri = info && info.robots.find((x) => x.slot === selected);
  const ptitle = r.winner === null ? "winner: no unit" : "winning prototype " + r.winner;
  const drew = polar(g, (3 * c.width) / 4, c.height - 20, R, r.prototype, maxR, "#d62728", ptitle);
  window.soda.protoDrawn = drew || window.soda.protoDrawn;
  const top = r.top_n.map(([u, a]) => u + " (" + a.toFixed(3) + ")").join(", ");
  $("features").textContent =
    (r.winner === null ? "No unit wins. " : "Winner " + r.winner + ", activation " + r.activation.toFixed(4) + ". ") +
    "Top-" + r.top_n.length + ": " + (top || "-") + ". Units: " + r.units + " (features of tick " + r.features_tick + ")." +
    (ri && ri.perception === "train" ? " This slot's network is learning in the perception process: its prototypes are not published." : "");
}

function drawCurve() {
  const c = $("curve"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const pts = curves.flatMap((cv) => cv.points);
  if (!pts.length) { g.fillStyle = "#666"; g.fillText("no finished episodes yet", 20, 30); return; }
  const maxE = Math.max(1, ...pts.map((p) => p[0])), maxS = Math.max(1, ...pts.map((p) => p[1]));
  const L = 50, B = c.height - 30, W = c.width - L - 10, H = B - 10;
  g.strokeStyle = "#000"; g.lineWidth = 1; g.beginPath(); g.moveTo(L, 10); g.lineTo(L, B); g.lineTo(L + W, B); g.stroke();
  g.fillStyle = "#333"; g.font = "11px sans-serif";
  g.fillText(String(maxS), 4, 16); g.fillText("0", 30, B); g.fillText("episode " + maxE, L + W - 70, B + 20);
  curves.forEach((cv, i) => {
    g.strokeStyle = COLORS[i % COLORS.length]; g.lineWidth = 1.5; g.beginPath();
    cv.points.forEach((p, k) => {
      const x = L + (p[0] / maxE) * W, y = B - (p[1] / maxS) * H;
      k ? g.lineTo(x, y) : g.moveTo(x, y);
    });
    g.stroke();
  });
  const goals = pts.filter((p) => p[2]).length;
  $("curve-note").textContent = curves.length + " trials, " + pts.length + " episodes, " + goals + " reached the goal. Colours: trials " +
    curves.map((cv) => cv.trial).join(", ") + " in order.";
}

function drawTable() {
  const body = $("robots").tBodies[0];
  body.innerHTML = "";
  for (const r of frame.robots) {
    const ri = (info && info.robots.find((x) => x.slot === r.slot)) || {};
    const tr = document.createElement("tr");
    if (r.slot === selected) tr.className = "sel";
    const cells = [r.slot, ri.trial ?? "?", ri.agent ?? "?", r.episode,
      r.x.toFixed(2) + ", " + r.y.toFixed(2) + ", " + r.theta.toFixed(2) + (r.stall ? " stall" : "") + (r.in_goal ? " goal" : ""), r.action ?? "-"];
    for (const v of cells) { const td = document.createElement("td"); td.textContent = v; tr.appendChild(td); }
    tr.onclick = () => { selected = r.slot; draw(); };
    body.appendChild(tr);
  }
}

function draw() {
  drawMap();
  drawPolar();
  if (frame) drawTable();
  $("sel").textContent = selected;
}

function onFrame(f) {
  // A clock-only frame keeps the last robots.
  if (!f.robots.length && frame) f.robots = frame.robots;
  frame = f;
  const s = window.soda;
  s.frames++;
  s.ended = f.ended;
  if (f.clock) {
    s.tick = f.clock.tick; s.mode = f.clock.mode;
    $("tick").textContent = f.clock.tick; $("mode").textContent = f.clock.mode + (f.clock.mode === "paced" ? " ×" + f.clock.rtf : "");
    $("rate").textContent = f.clock.rate.toFixed(0);
  }
  if (f.ended) $("mode").textContent = "run over";
  s.robots = f.robots.length;
  s.poseTicks = f.robots.map((r) => r.tick);
  if (selected === null && f.robots.length) selected = f.robots[0].slot;
  for (const r of f.robots) {
    let t = trails[r.slot];
    if (!t || t.episode !== r.episode) t = trails[r.slot] = { episode: r.episode, points: [], starts: [] };
    const last = t.points[t.points.length - 1];
    if (!last || last[0] !== r.x || last[1] !== r.y) t.points.push([r.x, r.y]);
  }
  scheduleDraw();
}

let pending = false;
function scheduleDraw() {
  if (pending) return;
  pending = true;
  requestAnimationFrame(() => { pending = false; draw(); });
}

async function ctl(body) {
  $("error").textContent = "";
  try {
    const r = await fetch("/api/ctl", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
    const j = await r.json();
    if (j.error) $("error").textContent = j.error;
  } catch (e) { $("error").textContent = String(e); }
}

$("pause").onclick = () => ctl({ op: "pause" });
$("resume").onclick = () => ctl({ op: "resume" });
$("step").onclick = () => ctl({ op: "step", n: Number($("step-n").value) });
$("rtf").onclick = () => ctl({ op: "rtf", rtf: Number($("rtf-x").value) });

async function refresh() {
  // Trails with the action starts come from the server (it sees every look); curves from the CSV.
  try {
    const t = await getJson("/api/trails");
    for (const [slot, tr] of Object.entries(t)) trails[Number(slot)] = tr;
    curves = await getJson("/api/curve");
    drawCurve();
  } catch (e) { /* the server is gone: the last picture stays */ }
}

async function start() {
  map = await getJson("/api/map");
  info = await getJson("/api/info");
  $("map-name").textContent = map.name;
  $("run").textContent = "run " + info.run + ", pipeline " + info.pipeline + " of " + info.pipelines;
  const es = new EventSource("/api/events");
  es.onmessage = (e) => { const f = JSON.parse(e.data); if (f.robots) onFrame(f); };
  await refresh();
  setInterval(refresh, 1000);
}
start();
