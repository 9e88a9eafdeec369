// agvplan mission report: the front chart, the selected walk on the map, its numbers.
// Self-contained: no library, no network. Data: the JSON in <script id="report-data">.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("report-data").textContent);
  var points = data.points;
  var svgNS = "http://www.w3.org/2000/svg";
  var chart = document.getElementById("chart");
  var W = 460, H = 340, L = 64, R = 16, T = 16, B = 48;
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
  var walk = document.getElementById("walk");
  var selected = -1;
  function select(i) {
    if (i < 0 || i >= points.length) { return; }
    if (selected >= 0) { document.getElementById("pt-" + selected).classList.remove("selected"); }
    selected = i;
    var p = points[i];
    document.getElementById("pt-" + i).classList.add("selected");
    walk.setAttribute("d", "M" + p.path.map(function (q) { return q[0] + " " + q[1]; }).join(" L"));
    document.getElementById("sel-index").textContent = (i + 1) + " of " + points.length;
    document.getElementById("sel-distance").textContent = p.distance.toFixed(1) + " m";
    document.getElementById("sel-preference").textContent = p.preference.toFixed(4);
    document.getElementById("sel-marks").textContent = p.marks.length ? p.marks.join(", ") : "-";
    document.getElementById("sel-steps").textContent = (p.labels.length - 1) + " edges";
    document.getElementById("sel-walk").textContent = p.labels.join(" \u2192 ");
  }
  document.addEventListener("keydown", function (e) {
    if (e.key === "ArrowRight" || e.key === "ArrowDown") { select(selected + 1); e.preventDefault(); }
    if (e.key === "ArrowLeft" || e.key === "ArrowUp") { select(selected - 1); e.preventDefault(); }
  });
  select(data.initial);
  document.body.setAttribute("data-ready", "1");
})();
