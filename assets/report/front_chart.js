// The exact Pareto front as a chart: axes with ticks, the front as a dashed line, one point
// (circle `pt-i`, class `pt`) a front point, rings for its marks (shortest, lex, probe).
// Shared by the report and the planner page of `agvplan serve`. `points`: objects with
// `distance`, `preference` and `marks`; a click on a point calls `select(i)`.
function frontChart(chart, points, select) {
  "use strict";
  var svgNS = "http://www.w3.org/2000/svg";
  var W = 460, H = 340, L = 64, R = 16, T = 16, B = 48;
  chart.textContent = "";
  chart.setAttribute("viewBox", "0 0 " + W + " " + H);
  function el(name, attrs, parent) {
    var e = document.createElementNS(svgNS, name);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function extent(key) {
    var lo = Infinity, hi = -Infinity;
    points.forEach(function (p) { lo = Math.min(lo, p[key]); hi = Math.max(hi, p[key]); });
    if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
    var pad = 0.06 * (hi - lo);
    return [lo - pad, hi + pad];
  }
  var xr = extent("distance"), yr = extent("preference");
  function sx(v) { return L + (v - xr[0]) / (xr[1] - xr[0]) * (W - L - R); }
  function sy(v) { return H - B - (v - yr[0]) / (yr[1] - yr[0]) * (H - T - B); }
  function ticks(r, n) {
    var step = Math.pow(10, Math.floor(Math.log10((r[1] - r[0]) / n)));
    [1, 2, 5, 10].some(function (k) { if ((r[1] - r[0]) / (k * step) <= n) { step *= k; return true; } return false; });
    var out = [];
    for (var v = Math.ceil(r[0] / step) * step; v <= r[1]; v += step) { out.push(v); }
    return out;
  }
  el("rect", {x: L, y: T, width: W - L - R, height: H - T - B, fill: "#fafafa", stroke: "#999"}, chart);
  ticks(xr, 5).forEach(function (v) {
    el("line", {x1: sx(v), x2: sx(v), y1: H - B, y2: H - B + 5, stroke: "#333"}, chart);
    el("text", {x: sx(v), y: H - B + 18, "text-anchor": "middle", "class": "tick"}, chart).textContent = Math.round(v);
  });
  ticks(yr, 5).forEach(function (v) {
    el("line", {x1: L - 5, x2: L, y1: sy(v), y2: sy(v), stroke: "#333"}, chart);
    el("text", {x: L - 8, y: sy(v) + 4, "text-anchor": "end", "class": "tick"}, chart).textContent = +v.toFixed(2);
  });
  el("text", {x: (L + W - R) / 2, y: H - 8, "text-anchor": "middle"}, chart).textContent = "distance (m)";
  el("text", {x: 14, y: (T + H - B) / 2, "text-anchor": "middle", transform: "rotate(-90 14 " + (T + H - B) / 2 + ")"}, chart).textContent = "preference";
  el("polyline", {points: points.map(function (p) { return sx(p.distance) + "," + sy(p.preference); }).join(" "),
    fill: "none", stroke: "#bbb", "stroke-dasharray": "4 3"}, chart);
  var markShapes = {shortest: "#d62728", lex: "#1f77b4", probe: "#9467bd"};
  points.forEach(function (p, i) {
    var c = el("circle", {id: "pt-" + i, cx: sx(p.distance), cy: sy(p.preference), r: 6, "class": "pt", tabindex: 0}, chart);
    c.addEventListener("click", function () { select(i); });
    p.marks.forEach(function (m, k) {
      el("circle", {cx: sx(p.distance), cy: sy(p.preference), r: 10 + 4 * k, fill: "none", stroke: markShapes[m], "stroke-width": 2, "pointer-events": "none"}, chart);
    });
  });
}
