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
