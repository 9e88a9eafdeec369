"use strict";
const $ = (id) => document.getElementById(id);
const NS = "http://www.w3.org/2000/svg";
const token = (location.hash.match(/token=([^&]+)/) || [])[1];
const st = { graph: null, start: null, end: null, mandatory: [], front: null, seq: 0 };
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
async function api(path, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers.Authorization = "Bearer " + decodeURIComponent(token);
  const r = await fetch(path, body ? { method: "POST", headers, body: JSON.stringify(body) } : { headers });
  const j = await r.json();
  if (!r.ok) throw new Error(j.error || r.statusText);
  return j;
}
function option(sel, value, text) {
  const o = document.createElement("option");
  o.value = value; o.textContent = text; sel.appendChild(o);
}
async function init() {
  const list = await api("/api/graphs");
  list.graphs.forEach((g) => option($("graph"), g, g));
  option($("model"), "", "the graph's own");
  option($("model"), "oracle", "oracle (true)");
  list.models.forEach((m) => option($("model"), m, m));
  if (list.graphs.includes("jacksboro")) $("graph").value = "jacksboro";
  if (list.models.includes("model-mlp")) $("model").value = "model-mlp";
  for (const id of ["rain", "fog", "wind", "eps", "model", "cost", "objective"]) $(id).oninput = () => { show(); plan(); };
  $("graph").onchange = load;
  $("reset").onclick = () => { st.start = st.end = null; st.mandatory = []; paint(); plan(); };
  $("labels").onchange = () => {
    const parts = $("labels").value.trim().split(/[\s,]+/).filter((x) => x);
    [st.start, st.end] = [parts[0] || null, parts[1] || null];
    st.mandatory = parts.slice(2); paint(); plan();
  };
  show(); await load();
}
function show() { for (const id of ["rain", "fog", "wind", "eps"]) $(id + "v").textContent = $(id).value; }
async function load() {
  st.graph = await api("/api/graphs/" + encodeURIComponent($("graph").value));
  st.start = st.end = null; st.mandatory = []; draw(); plan();
}
function frame(nodes) {
  const xs = nodes.map((n) => n.x ?? 0), ys = nodes.map((n) => n.y ?? 0);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const s = 900 / Math.max(x1 - x0, y1 - y0, 1e-9);
  return (n) => [20 + ((n.x ?? 0) - x0) * s, 20 + (y1 - (n.y ?? 0)) * s];
}
function draw() {
  const svg = $("map"); svg.textContent = "";
  svg.setAttribute("viewBox", "0 0 940 940");
  const g = st.graph, at = frame(g.nodes);
  st.at = g.nodes.map(at);
  for (const [u, v] of g.edges) el("line", { class: "ed", x1: st.at[u][0], y1: st.at[u][1], x2: st.at[v][0], y2: st.at[v][1] }, svg);
  el("polyline", { id: "walk", points: "" }, svg);
  g.nodes.forEach((n, i) => {
    const c = el("circle", { class: "n", cx: st.at[i][0], cy: st.at[i][1], r: 5, "data-label": n.label }, svg);
    el("title", {}, c).textContent = n.label;
    c.onclick = () => click(n.label);
  });
  paint();
}
function click(label) {
  if (!st.start) st.start = label;
  else if (!st.end) st.end = label;
  else if (st.mandatory.includes(label)) st.mandatory = st.mandatory.filter((m) => m !== label);
  else st.mandatory.push(label);
  paint(); plan();
}
function paint() {
  for (const c of $("map").querySelectorAll("circle")) {
    const l = c.getAttribute("data-label");
    c.setAttribute("class", "n" + (l === st.start ? " s" : l === st.end ? " e" : st.mandatory.includes(l) ? " m" : ""));
  }
  $("labels").value = [st.start, st.end, ...st.mandatory].filter((x) => x).join(" ");
}
function request() {
  const r = { graph: $("graph").value, start: st.start, end: st.end, mandatory: st.mandatory,
    objective: $("objective").value, eps: +$("eps").value, cost: $("cost").value };
  const m = $("model").value;
  if (m) { r.weather = [+$("rain").value, +$("fog").value, +$("wind").value]; if (m === "oracle") r.oracle = true; else r.model = m; }
  return r;
}
function drawWalk(labels) {
  const index = new Map(st.graph.nodes.map((n, i) => [n.label, i]));
  $("walk").setAttribute("points", labels.map((l) => st.at[index.get(l)].join(",")).join(" "));
  $("walklabels").textContent = "walk: " + labels.join(" \u2192 ");
}
async function plan() {
  if (!st.start || !st.end) return;
  const seq = ++st.seq, body = request();
  $("status").textContent = "planning\u2026";
  try {
    const [p, f] = await Promise.all([api("/api/plan", body), api("/api/front", body)]);
    if (seq !== st.seq) return;
    const rows = [["status", p.status], ["distance", p.distance?.toFixed(1)], ["preference", p.preference?.toFixed(4)],
      ["bound", p.lower_bound], ["gap", p.gap], ["solve time (s)", p.solve_seconds?.toFixed(3)], ["engine", p.engine]];
    const t = $("numbers"); t.textContent = "";
    for (const [k, v] of rows) { const tr = t.insertRow(); tr.insertCell().textContent = k; tr.insertCell().textContent = v ?? "-"; }
    $("status").textContent = p.status + (p.infeasible_reason ? ": " + p.infeasible_reason : "");
    if (p.walk) drawWalk(p.walk);
    drawFront(f);
  } catch (e) { if (seq === st.seq) $("status").textContent = "error: " + e.message; }
}
function drawFront(f) {
  const svg = $("front"); svg.textContent = ""; svg.setAttribute("viewBox", "0 0 400 260");
  const pts = f.points; if (!pts.length) return;
  const ds = pts.map((p) => p.distance), ps = pts.map((p) => p.preference);
  const [d0, d1, p0, p1] = [Math.min(...ds), Math.max(...ds), Math.min(...ps), Math.max(...ps)];
  const x = (d) => 30 + 350 * (d - d0) / Math.max(d1 - d0, 1e-9), y = (p) => 230 - 200 * (p - p0) / Math.max(p1 - p0, 1e-9);
  el("text", { x: 150, y: 255 }, svg).textContent = "distance \u2192";
  pts.forEach((p, i) => {
    const c = el("circle", { class: "pt", cx: x(p.distance), cy: y(p.preference), r: 5, "data-index": i }, svg);
    el("title", {}, c).textContent = p.distance.toFixed(1) + ", " + p.preference.toFixed(4);
    c.onclick = () => { for (const q of svg.querySelectorAll(".pt")) q.setAttribute("class", "pt"); c.setAttribute("class", "pt sel"); drawWalk(p.walk); };
  });
}
init().catch((e) => { $("status").textContent = "error: " + e.message; });
