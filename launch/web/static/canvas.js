// What both pages draw with: served as /canvas.js by the live observer and by `soda view`.
"use strict";

// The map's bounds `b` = [x0, y0, x1, y1] fitted into `canvas` with a margin of `pad` pixels,
// y up: the scale `s` and the pixel coordinates `X(x)`, `Y(y)`.
function fit(canvas, b, pad) {
  const w = canvas.width, h = canvas.height;
  const s = Math.min((w - 2 * pad) / (b[2] - b[0]), (h - 2 * pad) / (b[3] - b[1]));
  const ox = (w - s * (b[2] - b[0])) / 2, oy = (h - s * (b[3] - b[1])) / 2;
  return { s, X: (x) => ox + (x - b[0]) * s, Y: (y) => h - oy - (y - b[1]) * s };
}

// The map `m` (its goals shaded, its walls) drawn on context `g` through the fit `f`.
function drawMapBase(g, f, m) {
  g.fillStyle = "rgba(60,180,60,0.25)";
  for (const goal of m.goals) {
    if (goal.rect) { const r = goal.rect; g.fillRect(f.X(r.min_x), f.Y(r.max_y), (r.max_x - r.min_x) * f.s, (r.max_y - r.min_y) * f.s); }
    if (goal.circle) { const r = goal.circle; g.beginPath(); g.arc(f.X(r.x), f.Y(r.y), r.r * f.s, 0, 2 * Math.PI); g.fill(); }
  }
  g.strokeStyle = "#000"; g.lineWidth = 2; g.beginPath();
  for (const w of m.walls) { g.moveTo(f.X(w[0]), f.Y(w[1])); g.lineTo(f.X(w[2]), f.Y(w[3])); }
  g.stroke();
}
