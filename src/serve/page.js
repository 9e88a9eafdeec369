"use strict";
const $ = (id) => document.getElementById(id);
const NS = "http://www.w3.org/2000/svg";
const hash = new URLSearchParams(location.hash.slice(1));
const token = hash.get("token");
const st = { graph: null, start: null, end: null, mandatory: [], blocked: new Set(), current: null,
  vehicle: false, plan: null, replanned: false, seq: 0 };
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
async function call(path, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers.Authorization = "Bearer " + token;
  const r = await fetch(path, body ? { method: "POST", headers, body: JSON.stringify(body) } : { headers });
  if (!r.ok) { let m = r.statusText; try { m = (await r.json()).error || m; } catch (_) { } throw new Error(m); }
  return r;
}
const api = async (path, body) => (await call(path, body)).json();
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
  if (hash.get("graph")) $("graph").value = hash.get("graph");
  for (const id of ["rain", "fog", "wind", "eps", "model", "cost", "objective", "probe", "lambda"]) $(id).oninput = () => { show(); plan(); };
  $("graph").onchange = () => load(false);
  $("reset").onclick = () => { st.start = st.end = st.current = null; st.mandatory = []; st.blocked.clear(); paint(); plan(); };
  $("labels").onchange = () => { setMission($("labels").value.trim().split(/[\s,]+/).filter((x) => x)); plan(); };
  $("vehicle").onclick = () => { st.vehicle = !st.vehicle; $("vehicle").classList.toggle("on", st.vehicle); };
  $("replan").onclick = replan;
  $("download").onclick = download;
  show(); await load(true);
}
function setMission(parts) {
  [st.start, st.end] = [parts[0] || null, parts[1] || null];
  st.mandatory = parts.slice(2); paint();
}
function show() { for (const id of ["rain", "fog", "wind", "eps"]) $(id + "v").textContent = $(id).value; }
async function load(fromHash) {
  const name = $("graph").value;
  st.graph = await api("/api/graphs/" + encodeURIComponent(name));
  st.start = st.end = st.current = null; st.mandatory = []; st.blocked.clear();
  let image = null;
  if (st.graph.map) {
    // The report's map, drawn by the server; shown as an image, so nothing in it runs.
    const svg = await (await call("/api/graphs/" + encodeURIComponent(name) + "/map.svg")).text();
    const bytes = new TextEncoder().encode(svg);
    let bin = ""; for (let i = 0; i < bytes.length; i += 8192) bin += String.fromCharCode(...bytes.subarray(i, i + 8192));
    image = "data:image/svg+xml;base64," + btoa(bin);
  }
  draw(image);
  if (fromHash && hash.get("start")) setMission([hash.get("start"), hash.get("end") || hash.get("start"), ...(hash.get("mandatory") || "").split(",").filter((x) => x)]);
  plan();
}
function frame(nodes) {
  const xs = nodes.map((n) => n.x ?? 0), ys = nodes.map((n) => n.y ?? 0);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const s = 900 / Math.max(x1 - x0, y1 - y0, 1e-9);
  return (n) => [20 + ((n.x ?? 0) - x0) * s, 20 + (y1 - (n.y ?? 0)) * s];
}
function draw(image) {
  const svg = $("map"); svg.textContent = "";
  const g = st.graph;
  if (image) {
    svg.setAttribute("viewBox", `0 0 ${g.map.width} ${g.map.height}`);
    el("image", { href: image, x: 0, y: 0, width: g.map.width, height: g.map.height }, svg);
    st.at = g.nodes.map((n) => n.px);
  } else {
    svg.setAttribute("viewBox", "0 0 940 940");
    st.at = g.nodes.map(frame(g.nodes));
  }
  g.edges.forEach(([u, v]) => {
    const key = g.nodes[u].label + ":" + g.nodes[v].label;
    const line = el("line", { class: "ed", x1: st.at[u][0], y1: st.at[u][1], x2: st.at[v][0], y2: st.at[v][1], "data-edge": key }, svg);
    el("title", {}, line).textContent = "block " + g.nodes[u].label + " \u2013 " + g.nodes[v].label;
    line.onclick = () => { if (st.blocked.has(key)) st.blocked.delete(key); else st.blocked.add(key); paint(); };
  });
  el("polyline", { id: "walk", points: "" }, svg);
  el("polyline", { id: "rewalk", points: "" }, svg);
  g.nodes.forEach((n, i) => {
    const c = el("circle", { class: "n", cx: st.at[i][0], cy: st.at[i][1], r: 5, "data-label": n.label }, svg);
    el("title", {}, c).textContent = n.label;
    c.onclick = () => click(n.label);
  });
  paint();
}
function click(label) {
  if (st.vehicle) { st.current = label; st.vehicle = false; $("vehicle").classList.remove("on"); fillVisited(); paint(); return; }
  if (!st.start) st.start = label;
  else if (!st.end) st.end = label;
  else if (st.mandatory.includes(label)) st.mandatory = st.mandatory.filter((m) => m !== label);
  else st.mandatory.push(label);
  paint(); plan();
}
function paint() {
  for (const c of $("map").querySelectorAll("circle")) {
    const l = c.getAttribute("data-label");
    const kind = l === st.current ? " c" : l === st.start ? " s" : l === st.end ? " e" : st.mandatory.includes(l) ? " m" : "";
    c.setAttribute("class", "n" + kind);
  }
  for (const e of $("map").querySelectorAll("line.ed")) e.setAttribute("class", "ed" + (st.blocked.has(e.getAttribute("data-edge")) ? " b" : ""));
  $("labels").value = [st.start, st.end, ...st.mandatory].filter((x) => x).join(" ");
  $("current").textContent = st.current || "-";
  $("blocked").textContent = st.blocked.size ? [...st.blocked].join(" ") : "none";
}
// The mandatory nodes the plan's walk visits before it first reaches the vehicle.
function fillVisited() {
  const walk = st.plan?.walk || [], at = walk.indexOf(st.current);
  $("visited").value = at < 0 ? "" : [...new Set(walk.slice(0, at + 1).filter((l) => st.mandatory.includes(l)))].join(" ");
}
function request() {
  const r = { graph: $("graph").value, start: st.start, end: st.end, mandatory: st.mandatory,
    objective: $("objective").value, eps: +$("eps").value, cost: $("cost").value };
  if (r.objective === "probe") r.probe = $("probe").value;
  if (r.objective === "weighted") r.lambda = Math.max(0, +$("lambda").value || 0);
  const m = $("model").value;
  if (m) { r.weather = [+$("rain").value, +$("fog").value, +$("wind").value]; if (m === "oracle") r.oracle = true; else r.model = m; }
  return r;
}
function replanRequest() {
  return Object.assign(request(), { current: st.current, block: [...st.blocked],
    visited: $("visited").value.trim().split(/[\s,]+/).filter((x) => x) });
}
function line(labels) {
  const index = new Map(st.graph.nodes.map((n, i) => [n.label, i]));
  return labels.filter((l) => index.has(l)).map((l) => st.at[index.get(l)].join(",")).join(" ");
}
function drawWalk(labels) {
  $("walk").setAttribute("points", line(labels));
  $("walklabels").textContent = "walk: " + labels.join(" \u2192 ");
}
function numbers(p) {
  const expected = $("cost").value === "expected" && $("model").value;
  const what = $("model").value === "oracle" ? "true expected interventions" : expected ? "predicted expected interventions" : "preference";
  const rows = [["status", "status", p.status], ["distance", "distance (m)", p.distance?.toFixed(1)],
    ["preference", what, p.preference?.toFixed(4)], ["bound", "bound", p.lower_bound?.toFixed?.(1) ?? p.lower_bound],
    ["gap", "gap", p.gap], ["seconds", "solve time (s)", p.solve_seconds?.toFixed(3)], ["engine", "engine", p.engine]];
  const t = $("numbers"); t.textContent = "";
  for (const [id, k, v] of rows) { const tr = t.insertRow(); tr.insertCell().textContent = k; const c = tr.insertCell(); c.textContent = v ?? "-"; c.id = "num-" + id; }
  $("status").textContent = p.status + (p.infeasible_reason ? ": " + p.infeasible_reason : "");
}
async function plan() {
  if (!st.start || !st.end) return;
  const seq = ++st.seq, body = request();
  $("status").textContent = "planning\u2026";
  try {
    const [p, f] = await Promise.all([api("/api/plan", body), api("/api/front", body)]);
    if (seq !== st.seq) return;
    st.plan = p; st.replanned = false; $("rewalk").setAttribute("points", "");
    numbers(p);
    if (p.walk) drawWalk(p.walk);
    drawFront(f);
    document.body.setAttribute("data-planned", String(seq));
  } catch (e) { if (seq === st.seq) $("status").textContent = "error: " + e.message; }
}
async function replan() {
  if (!st.start || !st.end || !st.current) { $("status").textContent = "set the mission and where the vehicle is first"; return; }
  const seq = ++st.seq;
  $("status").textContent = "replanning\u2026";
  try {
    const p = await api("/api/replan", replanRequest());
    if (seq !== st.seq) return;
    st.replanned = true; numbers(p);
    $("rewalk").setAttribute("points", p.walk ? line(p.walk) : "");
    $("walklabels").textContent = "replanned from " + st.current + ": " + (p.walk || []).join(" \u2192 ");
    document.body.setAttribute("data-replanned", String(seq));
  } catch (e) { if (seq === st.seq) $("status").textContent = "error: " + e.message; }
}
async function download() {
  const format = $("format").value;
  try {
    const r = await call("/api/export/" + format, st.replanned ? replanRequest() : request());
    const a = document.createElement("a");
    a.href = URL.createObjectURL(await r.blob());
    a.download = (r.headers.get("Content-Disposition") || "").split('filename="')[1]?.replace(/"$/, "") || "agvplan-" + format;
    document.body.appendChild(a); a.click(); a.remove();
  } catch (e) { $("status").textContent = "error: " + e.message; }
}
// The front, drawn by the report's chart (frontChart, front_chart.js), with the report's marks.
function drawFront(f) {
  const same = (p, q) => q && p.distance === q.distance && p.preference === q.preference;
  const pts = f.points.map((p) => Object.assign({}, p, { marks: [["shortest", f.distance_only], ["lex", f.lex?.point], ["probe", f.probe?.point]]
    .filter(([, q]) => same(p, q)).map(([m]) => m) }));
  const svg = $("front");
  frontChart(svg, pts, (i) => {
    for (const q of svg.querySelectorAll(".pt")) q.classList.remove("selected");
    $("pt-" + i).classList.add("selected"); drawWalk(pts[i].walk);
    $("num-distance").textContent = pts[i].distance.toFixed(1);
    $("num-preference").textContent = pts[i].preference.toFixed(4);
  });
  pts.forEach((p, i) => { el("title", {}, $("pt-" + i)).textContent = p.distance.toFixed(1) + ", " + p.preference.toFixed(4); });
}
init().catch((e) => { $("status").textContent = "error: " + e.message; });
