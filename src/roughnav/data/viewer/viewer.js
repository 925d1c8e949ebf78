"use strict";
const T0 = performance.now();
const D = JSON.parse(document.getElementById("data").textContent);
const S = D.style, W = D.world, R = D.robot;
const PX = 440 / W.width;  // pixels per metre
const panels = [];
let cycleIx = 0, step = 0, playing = false, timer = null;

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  return e;
}
function X(x) { return x * PX + 4; }
function Y(y) { return (W.height - y) * PX + 4; }

function drawWorld(g) {
  g.fillStyle = "#fff"; g.fillRect(0, 0, g.canvas.width, g.canvas.height);
  g.strokeStyle = "#000"; g.lineWidth = 2; g.strokeRect(X(0), Y(W.height), W.width * PX, W.height * PX);
  const [gx, gy, gh] = W.goal, tol = R.goal_tol;
  g.globalAlpha = 0.35; g.fillStyle = S.success;
  g.beginPath(); g.roundRect(X(gx - gh - tol), Y(gy + gh + tol), (2 * gh + 2 * tol) * PX, (2 * gh + 2 * tol) * PX, tol * PX); g.fill();
  g.globalAlpha = 1; g.strokeStyle = S.goal; g.lineWidth = 2; g.strokeRect(X(gx - gh), Y(gy + gh), 2 * gh * PX, 2 * gh * PX);
  for (const [cx, cy, r] of W.circles) {
    g.beginPath(); g.arc(X(cx), Y(cy), r * PX, 0, 2 * Math.PI);
    g.fillStyle = S.obstacle; g.fill(); g.strokeStyle = S.obstacle_edge; g.lineWidth = 0.8; g.stroke();
  }
  g.strokeStyle = S.obstacle_edge; g.lineWidth = 4; g.lineCap = "round";
  for (const [x1, y1, x2, y2] of W.walls) { g.beginPath(); g.moveTo(X(x1), Y(y1)); g.lineTo(X(x2), Y(y2)); g.stroke(); }
  g.fillStyle = "#000"; g.beginPath(); g.arc(X(W.start[0]), Y(W.start[1]), 3, 0, 2 * Math.PI); g.fill();
}

function rayColor(c, t, a) {
  if (c.forced[t] && a === 5) return S.allowed;
  if (!c.forced[t] && (c.allowed[t] >> a & 1)) return S.allowed;
  return a < 5 && (c.forbid[t] >> a & 1) ? S.forbidden : S.held;
}

function drawPanel(p) {
  const c = p.run.cycles[cycleIx], t = Math.min(step, c.x.length - 1), g = p.g;
  g.drawImage(p.bg, 0, 0);
  const x = c.x[t], y = c.y[t], th = c.theta[t], r = R.radius;
  g.strokeStyle = S.path; g.lineWidth = 1.5; g.beginPath(); g.moveTo(X(c.x[0]), Y(c.y[0]));
  for (let i = 1; i <= t; i++) g.lineTo(X(c.x[i]), Y(c.y[i]));
  g.stroke();
  const half = R.beam / 2 * Math.PI / 180;
  g.globalAlpha = 0.25; g.fillStyle = S.cone;
  for (let i = 0; i < 9; i++) {
    const a = c.ring[t] + R.sonar_angles[i] * Math.PI / 180, reach = (r + c.sonar[t][i]) * PX;
    g.beginPath(); g.moveTo(X(x), Y(y)); g.arc(X(x), Y(y), reach, -(a + half), -(a - half)); g.closePath(); g.fill();
  }
  g.globalAlpha = 1; g.lineWidth = 2.5; g.lineCap = "round";
  for (let a = 0; a < 6; a++) {
    if (a === 5 && !(c.forced[t] || (c.allowed[t] >> 5 & 1))) continue;
    const d = c.dirs[t][a], ln = r + (a < 5 ? 2.0 : 1.4) * R.step;
    g.strokeStyle = rayColor(c, t, a); g.beginPath();
    g.moveTo(X(x + r * Math.cos(d)), Y(y + r * Math.sin(d))); g.lineTo(X(x + ln * Math.cos(d)), Y(y + ln * Math.sin(d))); g.stroke();
  }
  const hit = t > 0 && c.collided[t - 1];
  g.beginPath(); g.arc(X(x), Y(y), r * PX, 0, 2 * Math.PI); g.fillStyle = S.robot; g.fill();
  g.lineWidth = hit ? 3 : 1; g.strokeStyle = hit ? S.collision : "#000"; g.stroke();
  g.lineWidth = 1.5; g.strokeStyle = "#000"; g.beginPath(); g.moveTo(X(x), Y(y)); g.lineTo(X(x + r * Math.cos(th)), Y(y + r * Math.sin(th))); g.stroke();
  p.cap.textContent = c.caption[t];
  drawCurve(p, c.cycle - 1);
  let rows = "<tr><th>move</th><th>Q</th><th>verdict</th><th>rule that fired</th></tr>";
  for (let a = 0; a < 6; a++) {
    const ok = c.forced[t] ? a === 5 : (c.allowed[t] >> a & 1);
    const cls = ok ? "ok" : (a < 5 && (c.forbid[t] >> a & 1) ? "no" : "held");
    const verdict = ok ? "allowed" : (cls === "no" ? "forbidden" : (c.forced[t] ? "forced: back move" : "not a choice"));
    const ids = a < 5 ? c.why[t][a] : [];
    const why = ids.slice(0, 2).map(i => D.rules[i]).join("; ") + (ids.length > 2 ? ` (+${ids.length - 2} more)` : "");
    const marks = (a === c.greedy[t] ? " greedy" : "") + (a === c.choice[t] ? " chosen" : "") + (a === c.move[t] ? " made" : "");
    rows += `<tr><td>${D.moves[a]}${marks ? "<b>" + marks + "</b>" : ""}</td><td>${c.q[t][a].toFixed(3)}</td><td class="${cls}">${verdict}</td><td>${esc(why)}</td></tr>`;
  }
  p.table.innerHTML = rows;
  const m = c.metrics;
  p.metrics.textContent = `cycle ${c.cycle}: ${m.success ? "reached" : "time-out"}, ${m.decisions} decisions, ${m.collisions} collisions, ` +
    `path ${m.path_length} m, SPL ${m.spl}, min clearance ${m.min_clearance} m; reward here ${c.reward[t]}; ` +
    `sonars (m from the body) F ${c.sonar[t].slice(0, 3).join(" ")} · L ${c.sonar[t].slice(3, 6).join(" ")} · ` +
    `R ${c.sonar[t].slice(6, 9).join(" ")}`;
}
function drawCurve(p, cycle) {  // the whole run per cycle, the replayed cycle marked
  const g = p.curve.getContext("2d"), w = p.curve.width, h = p.curve.height, k = p.run.curve;
  const n = k.decisions.length, top = Math.max(1, ...k.decisions, ...k.collisions);
  g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
  for (let i = 0; i < n; i++) if (!k.reached[i]) { g.fillStyle = "#eee"; g.fillRect(i * w / n, 0, Math.max(1, w / n), h); }
  for (const [key, colour] of [["decisions", S.path], ["collisions", S.forbidden]]) {
    g.strokeStyle = colour; g.lineWidth = 1; g.beginPath();
    k[key].forEach((v, i) => { const x = (i + 0.5) * w / n, y = h - 2 - v / top * (h - 4); i ? g.lineTo(x, y) : g.moveTo(x, y); });
    g.stroke();
  }
  g.fillStyle = "#000"; g.fillRect((cycle + 0.5) * w / n - 1, 0, 2, h);
}
function esc(s) { return s.replace(/&/g, "&amp;").replace(/</g, "&lt;"); }

function longest() { return Math.max(...panels.map(p => p.run.cycles[cycleIx].x.length)); }
function draw() {
  for (const p of panels) drawPanel(p);
  document.getElementById("pos").textContent = `step ${step} / ${longest() - 1}`;
  document.getElementById("scrub").value = step;
}
function seek(s) { step = Math.max(0, Math.min(longest() - 1, s | 0)); draw(); }
function setCycle(i) { cycleIx = i; document.getElementById("scrub").max = longest() - 1; seek(0); }
function tick() { if (step >= longest() - 1) { toggle(false); return; } seek(step + 1); }
function toggle(on) {
  playing = on; document.getElementById("play").textContent = on ? "pause" : "play";
  clearInterval(timer); timer = null;
  if (on) timer = setInterval(tick, 1000 / +document.getElementById("speed").value);
}

function build() {
  const box = document.getElementById("panels");
  for (const run of D.panels) {
    const div = el("div", {class: "panel"});
    div.appendChild(el("h2", {}, run.label + " — " + run.method_label));
    const cap = el("div", {class: "cap"});
    const cv = el("canvas", {width: Math.round(W.width * PX + 8), height: Math.round(W.height * PX + 8)});
    const bg = el("canvas", {width: cv.width, height: cv.height});
    drawWorld(bg.getContext("2d"));
    const metrics = el("div", {class: "note"}), table = el("table"), note = el("div", {class: "note"}, run.check);
    const curve = el("canvas", {width: cv.width, height: 60, title: "decisions (blue) and collisions (red) per cycle of the whole run; time-outs grey"});
    div.append(cap, cv, curve, metrics, table, note);
    box.appendChild(div);
    panels.push({run, g: cv.getContext("2d"), cv, bg, cap, table, metrics, curve});
  }
  const sel = document.getElementById("cycle");
  D.panels[0].cycles.forEach((c, i) => sel.appendChild(el("option", {value: i}, String(c.cycle))));
  sel.onchange = () => setCycle(+sel.value);
  document.getElementById("scrub").oninput = e => { toggle(false); seek(+e.target.value); };
  document.getElementById("play").onclick = () => toggle(!playing);
  document.getElementById("back").onclick = () => { toggle(false); seek(step - 1); };
  document.getElementById("fwd").onclick = () => { toggle(false); seek(step + 1); };
  document.getElementById("speed").onchange = () => { if (playing) toggle(true); };
  document.addEventListener("keydown", e => {
    if (e.key === " ") { e.preventDefault(); toggle(!playing); }
    if (e.key === "ArrowRight") seek(step + 1);
    if (e.key === "ArrowLeft") seek(step - 1);
  });
  setCycle(0);
}

build();
window.roughnav = {
  ready: true,
  loadMs: performance.now(),  // since navigation start: parse, data, first drawing
  scriptMs: performance.now() - T0,
  seek, setCycle,
  toPage(i, x, y) {  // page pixels of the point (x, y) m of panel i's canvas
    const p = panels[i], b = p.cv.getBoundingClientRect();
    return [b.left + X(x) * b.width / p.cv.width, b.top + Y(y) * b.height / p.cv.height];
  },
  robotPixel(i) {
    const p = panels[i], c = p.run.cycles[cycleIx], t = Math.min(step, c.x.length - 1), b = p.cv.getBoundingClientRect();
    return [b.left + X(c.x[t]) * b.width / p.cv.width, b.top + Y(c.y[t]) * b.height / p.cv.height];
  },
  benchmark(n) {  // n frames: as painted (one per animation frame), and drawing alone
    return new Promise(done => {
      let k = 0; const t0 = performance.now();
      function f() {
        seek((step + 1) % longest());
        if (++k < n) { requestAnimationFrame(f); return; }
        const painted = n * 1000 / (performance.now() - t0), t1 = performance.now();
        for (let i = 0; i < n; i++) seek((step + 1) % longest());
        done({painted, drawn: n * 1000 / (performance.now() - t1)});
      }
      requestAnimationFrame(f);
    });
  },
};
