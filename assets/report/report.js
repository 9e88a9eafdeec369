// agvplan mission report: the front chart (front_chart.js), the selected walk on the map, its
// numbers.
// Self-contained: no library, no network. Data: the JSON in <script id="report-data">.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("report-data").textContent);
  var points = data.points;
  frontChart(document.getElementById("chart"), points, function (i) { select(i); });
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
