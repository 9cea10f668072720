// The page of a finished experiment folder: its figures, its curves from episodes.csv, its summary,
// and the route of fig7_route.json replayed on its map.
"use strict";

// The page's state, read by the browser test; `replay.frame` is the pose index drawn.
window.sodaView = {
  files: 0, figures: 0, figuresLoaded: 0, curves: 0, rows: 0, summaryTables: 0,
  axis: null,
  replay: { steps: 0, frame: 0, playing: false, x: null, y: null, startsShown: 0, action: null, draws: 0 },
};
const COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
const $ = (id) => document.getElementById(id);

// Rows of a CSV whose fields hold no quotes or commas (as the project writes them), by header.
function parseCsv(text) {
  const lines = text.split("\n").filter((l) => l.length);
  const head = lines.shift().split(",");
  return lines.map((l) => Object.fromEntries(l.split(",").map((v, i) => [head[i], v])));
}

// One curve per agent and condition (an experiment's rows) or per trial (a run's rows): the mean
// steps at each episode over the trials in it.
function curvesOf(rows) {
  const groups = new Map();
  for (const r of rows) {
    const key = r.agent !== undefined ? r.agent + (r.condition && r.condition !== "-" ? " " + r.condition : "") : "trial " + r.trial;
    if (!groups.has(key)) groups.set(key, new Map());
    const g = groups.get(key), e = Number(r.episode);
    if (!g.has(e)) g.set(e, []);
    g.get(e).push(Number(r.steps));
  }
  return [...groups].map(([name, g]) => ({
    name,
    points: [...g].sort((a, b) => a[0] - b[0]).map(([e, v]) => [e, v.reduce((s, x) => s + x, 0) / v.length]),
  }));
}

// Ticks of a log axis over [lo, hi] (both > 0): the decades, and 2 and 5 of each while the range
// spans few enough decades for them to fit.
function logTicks(lo, hi) {
  const d0 = Math.floor(Math.log10(lo)), d1 = Math.ceil(Math.log10(hi));
  const steps = d1 - d0 <= 3 ? [1, 2, 5] : [1];
  const ticks = [];
  for (let d = d0; d <= d1; d++) {
    for (const m of steps) {
      const v = m * Math.pow(10, d);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push(Number(v.toPrecision(6)));
    }
  }
  return ticks;
}

// Ticks of a linear axis from 0 to `max`: a 1-2-5 step giving at most about eight of them.
function linearTicks(max) {
  const raw = Math.max(1, max / 8), p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
  const ticks = [];
  for (let v = 0; v <= max + 1e-9; v += step) ticks.push(v);
  return ticks;
}

// A tick's label: 1, 20, 500, 1k, 20k.
function tickLabel(v) {
  return v >= 1000 ? v / 1000 + "k" : String(v);
}

// Mean steps per episode against the episode, steps on a log scale (as Figs. 6 and 9).
function drawCurves(curves) {
  const c = $("curve"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const pts = curves.flatMap((cv) => cv.points);
  if (!pts.length) { g.fillText("no episodes.csv rows", 20, 30); return; }
  // An episode of 0 steps (an HC case with no run) is drawn at the axis' foot.
  const pos = pts.map((p) => p[1]).filter((v) => v > 0);
  const maxE = Math.max(1, ...pts.map((p) => p[0]));
  const top = Math.max(1, ...pos), bottom = Math.min(top, ...pos);
  let lo = Math.pow(10, Math.floor(Math.log10(bottom))), hi = Math.pow(10, Math.ceil(Math.log10(top)));
  if (hi <= lo) hi = lo * 10;
  const L = 56, T = 12, B = c.height - 40, W = c.width - L - 170, H = B - T;
  const X = (e) => L + (e / maxE) * W;
  const Y = (v) => B - ((Math.log10(Math.max(v, lo)) - Math.log10(lo)) / (Math.log10(hi) - Math.log10(lo))) * H;
  const yTicks = logTicks(lo, hi), xTicks = linearTicks(maxE);
  g.font = "11px sans-serif"; g.lineWidth = 1;
  g.textAlign = "right"; g.textBaseline = "middle";
  for (const v of yTicks) {
    const y = Y(v), decade = Number.isInteger(Math.log10(v));
    g.strokeStyle = decade ? "#ccc" : "#eee"; g.beginPath(); g.moveTo(L, y); g.lineTo(L + W, y); g.stroke();
    g.strokeStyle = "#000"; g.beginPath(); g.moveTo(L - 4, y); g.lineTo(L, y); g.stroke();
    g.fillStyle = "#333"; g.fillText(tickLabel(v), L - 6, y);
  }
  g.textAlign = "center"; g.textBaseline = "top";
  for (const e of xTicks) {
    const x = X(e);
    g.strokeStyle = "#000"; g.beginPath(); g.moveTo(x, B); g.lineTo(x, B + 4); g.stroke();
    g.fillStyle = "#333"; g.fillText(tickLabel(e), x, B + 6);
  }
  g.fillText("episode", L + W / 2, B + 22);
  g.save(); g.translate(12, T + H / 2); g.rotate(-Math.PI / 2); g.textBaseline = "middle";
  g.fillText("steps per episode (log scale)", 0, 0); g.restore();
  g.strokeStyle = "#000"; g.beginPath(); g.moveTo(L, T); g.lineTo(L, B); g.lineTo(L + W, B); g.stroke();
  g.textAlign = "left"; g.textBaseline = "alphabetic";
  curves.forEach((cv, i) => {
    const col = COLORS[i % COLORS.length];
    g.strokeStyle = col; g.lineWidth = 1.5; g.beginPath();
    cv.points.forEach((p, k) => { k ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1])); });
    g.stroke();
    g.fillStyle = col; g.fillText(cv.name, L + W + 10, T + 10 + 14 * i);
  });
  window.sodaView.axis = { y: "log", yTicks: yTicks.map(tickLabel), xTicks: xTicks.map(tickLabel) };
}

// The route replay: the map, the path so far, a triangle where each high-level action began (as
// Fig. 7) and the robot at pose `frame`.
const replay = { data: null, timer: null };
// Frames advanced per 40 ms, so that any route plays in about 16 s.
let perTick = 1;

function drawReplay() {
  const d = replay.data, st = window.sodaView.replay, c = $("replay"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const m = d.map, f = fit(c, m.bounds, 12), P = d.poses, k = st.frame;
  drawMapBase(g, f, m);
  g.fillStyle = "#000"; g.beginPath(); g.arc(f.X(m.start[0]), f.Y(m.start[1]), 4, 0, 2 * Math.PI); g.fill();
  // The whole route faintly, the part driven so far boldly.
  const line = (from, to) => { g.beginPath(); for (let i = from; i <= to; i++) i > from ? g.lineTo(f.X(P[i][0]), f.Y(P[i][1])) : g.moveTo(f.X(P[i][0]), f.Y(P[i][1])); g.stroke(); };
  g.lineWidth = 1; g.strokeStyle = "#d6272840"; line(0, P.length - 1);
  g.lineWidth = 2; g.strokeStyle = "#d62728"; line(0, k);
  const shown = d.starts.filter((s) => s.step <= k);
  g.fillStyle = "#000";
  for (const s of shown) {
    const [x, y, t] = P[s.step], r = 7, X = f.X(x), Y = f.Y(y);
    g.beginPath();
    g.moveTo(X + r * Math.cos(t), Y - r * Math.sin(t));
    g.lineTo(X + r * Math.cos(t + 2.5), Y - r * Math.sin(t + 2.5));
    g.lineTo(X + r * Math.cos(t - 2.5), Y - r * Math.sin(t - 2.5));
    g.closePath(); g.fill();
  }
  const [x, y, t] = P[k], rad = Math.max(4, 0.2 * f.s), action = shown.length ? shown[shown.length - 1].action : null;
  g.fillStyle = "#1f77b4"; g.strokeStyle = "#000"; g.lineWidth = 2;
  g.beginPath(); g.arc(f.X(x), f.Y(y), rad, 0, 2 * Math.PI); g.fill(); g.stroke();
  g.beginPath(); g.moveTo(f.X(x), f.Y(y)); g.lineTo(f.X(x) + 2 * rad * Math.cos(t), f.Y(y) - 2 * rad * Math.sin(t)); g.stroke();
  if (action) {
    // Beside the robot, on whichever side has room.
    g.font = "12px sans-serif"; g.fillStyle = "#000";
    const w = g.measureText(action).width, right = f.X(x) + rad + 4 + w < c.width;
    g.fillText(action, right ? f.X(x) + rad + 4 : f.X(x) - rad - 4 - w, f.Y(y) - rad - 4);
  }
  $("scrub").value = String(k);
  $("replay-at").textContent = "step " + k + " of " + (P.length - 1) + ", action " + shown.length + " of " + d.starts.length + (action ? ": " + action : "");
  Object.assign(st, { x, y, startsShown: shown.length, action, draws: st.draws + 1 });
}

function setPlaying(on) {
  const st = window.sodaView.replay;
  clearInterval(replay.timer);
  replay.timer = null;
  st.playing = on;
  $("play").textContent = on ? "pause" : "play";
  if (!on) return;
  // At the end, play starts over.
  if (st.frame >= st.steps) { st.frame = 0; drawReplay(); }
  replay.timer = setInterval(() => {
    st.frame = Math.min(st.steps, st.frame + perTick);
    drawReplay();
    if (st.frame >= st.steps) setPlaying(false);
  }, 40);
}

function startReplay(d) {
  replay.data = d;
  const st = window.sodaView.replay;
  st.steps = d.poses.length - 1;
  perTick = Math.max(1, Math.ceil(d.poses.length / 400));
  const s = $("scrub");
  s.max = String(st.steps); s.disabled = false; $("play").disabled = false;
  s.addEventListener("input", () => { st.frame = Number(s.value); drawReplay(); });
  $("play").addEventListener("click", () => setPlaying(!st.playing));
  $("replay-note").textContent = d.label + ": " + st.steps + " primitive steps, " + d.starts.length +
    " high-level actions (triangles, as Fig. 7) on " + d.map.name + ".";
  drawReplay();
}

async function start() {
  const listing = await (await fetch("/api/files")).json();
  $("dir").textContent = listing.dir;
  window.sodaView.files = listing.files.length;
  const names = new Set(listing.files);
  if (names.has("episodes.csv")) {
    const rows = parseCsv(await (await fetch("/files/episodes.csv")).text());
    const curves = curvesOf(rows);
    drawCurves(curves);
    window.sodaView.rows = rows.length;
    window.sodaView.curves = curves.length;
    $("curve-note").textContent = rows.length + " episodes in " + curves.length + " curves.";
  }
  if (names.has("summary.md")) {
    // Rendered by the server from its Markdown; raw HTML in it arrives as text.
    $("summary").innerHTML = await (await fetch("/api/summary")).text();
    window.sodaView.summaryTables = $("summary").querySelectorAll("table").length;
  }
  if (names.has("fig7_route.json")) {
    const d = await (await fetch("/files/fig7_route.json")).json();
    if (d.poses && d.poses.length) startReplay(d);
  }
  // Each figure once: its SVG when there is one, else its PNG.
  const figs = listing.files.filter((n) => n.endsWith(".svg") || (n.endsWith(".png") && !names.has(n.replace(/\.png$/, ".svg"))));
  window.sodaView.figures = figs.length;
  for (const n of figs) {
    const h = document.createElement("h2"); h.textContent = n;
    const img = document.createElement("img"); img.src = "/files/" + encodeURIComponent(n); img.alt = n;
    img.onload = () => window.sodaView.figuresLoaded++;
    $("figures").append(h, img);
  }
}
start();
