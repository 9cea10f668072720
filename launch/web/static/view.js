// The page of a finished experiment folder: its figures, its curves from episodes.csv, its summary.
"use strict";

window.sodaView = { files: 0, figures: 0, figuresLoaded: 0, curves: 0, rows: 0 };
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

function drawCurves(curves) {
  const c = $("curve"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const pts = curves.flatMap((cv) => cv.points);
  if (!pts.length) { g.fillText("no episodes.csv rows", 20, 30); return; }
  const maxE = Math.max(1, ...pts.map((p) => p[0])), maxS = Math.max(1, ...pts.map((p) => p[1]));
  const L = 50, B = c.height - 30, W = c.width - L - 160, H = B - 10;
  g.strokeStyle = "#000"; g.beginPath(); g.moveTo(L, 10); g.lineTo(L, B); g.lineTo(L + W, B); g.stroke();
  g.fillStyle = "#333"; g.font = "11px sans-serif";
  g.fillText(String(Math.round(maxS)), 4, 16); g.fillText("0", 30, B); g.fillText("episode " + maxE, L + W - 70, B + 20);
  curves.forEach((cv, i) => {
    const col = COLORS[i % COLORS.length];
    g.strokeStyle = col; g.lineWidth = 1.5; g.beginPath();
    cv.points.forEach((p, k) => { const x = L + (p[0] / maxE) * W, y = B - (p[1] / maxS) * H; k ? g.lineTo(x, y) : g.moveTo(x, y); });
    g.stroke();
    g.fillStyle = col; g.fillText(cv.name, L + W + 10, 20 + 14 * i);
  });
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
  if (names.has("summary.md")) $("summary").textContent = await (await fetch("/files/summary.md")).text();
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
