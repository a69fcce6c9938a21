// The vta console: one page, no build step. Talks to the server it came from:
// POST /api/v1/robot/execute (typed commands, yes/no answers), POST /api/v1/robot/stop (the stop),
// WS /api/v1/events (what happens, the map), WS /api/v1/mic (push-to-talk as a remote microphone).
"use strict";

const $ = (id) => document.getElementById(id);
const state = { map: null, robot: null, objects: {}, people: {}, user: null, path: [], token: localStorage.getItem("vta-token") || "" };

// ---- HTTP with the token (asked once when the server wants one) ------------------------------------------
function headers() {
  const h = { "Content-Type": "application/json" };
  if (state.token) h["Authorization"] = "Bearer " + state.token;
  return h;
}
async function api(path, body) {
  const r = await fetch(path, { method: "POST", headers: headers(), body: JSON.stringify(body || {}) });
  if (r.status === 401) {
    const t = prompt("This robot needs its access token:");
    if (t) { state.token = t.trim(); localStorage.setItem("vta-token", state.token); connectEvents(); return api(path, body); }
  }
  const out = await r.json().catch(() => ({}));
  if (!r.ok) log(`${out.code || r.status}: ${out.message || r.statusText}`, "err");
  return out;
}
function wsUrl(path) {
  const u = new URL(path, location.href);
  u.protocol = location.protocol === "https:" ? "wss:" : "ws:";
  if (state.token) u.searchParams.set("token", state.token);
  return u.toString();
}

// ---- the log and the "now" panel ------------------------------------------------------------------------------
function log(text, cls) {
  const li = document.createElement("li");
  li.textContent = text;
  if (cls) li.className = cls;
  $("log").prepend(li);
  while ($("log").children.length > 200) $("log").lastChild.remove();
}
const show = (id, text) => { $(id).textContent = text || "–"; };
const fmtPlan = (plan) => (plan || []).map((s) => s.action + (s.location ? " " + s.location : "") +
  (s.object ? " " + [s.color, s.object].filter(Boolean).join(" ") : "")).join(", ");

function onEvent(ev) {
  switch (ev.type) {
    case "map": state.map = ev; state.robot = ev.robot; state.objects = ev.objects || {}; state.user = ev.user;
      state.people = ev.people || {}; state.path = ev.path || []; break;
    case "robot": state.robot = ev; showRobot(); break;
    case "world": state.objects = ev.objects; state.user = ev.user; state.people = ev.people || {}; break;
    case "path": state.path = ev.points; break;
    case "command": show("transcript", ev.text); log("you typed: " + ev.text); break;
    case "speech_started": show("transcript", "…"); break;
    case "transcript": show("transcript", ev.text + (ev.partial ? " …" : "")); if (!ev.partial) log("heard: " + ev.text); break;
    case "dropped": show("transcript", "(no speech: " + ev.reason + ")"); break;
    case "parse": show("understood", `${ev.outcome}: ${ev.intent || "?"} ${fmtPlan(ev.plan)}`); break;
    case "turn": if (ev.action !== "ask") hideQuestion();
      log(`decided: ${ev.action}${ev.plan && ev.plan.length ? " (" + fmtPlan(ev.plan) + ")" : ""}`); break;
    case "prompt": askQuestion(ev.text); break;
    case "reply": show("reply", ev.text); log("robot: " + ev.text); break;
    case "reply_audio": play(ev.url); break;
    case "action": if (ev.event !== "accepted") show("done", `${ev.action}: ${ev.event}${ev.reason ? " (" + ev.reason + ")" : ""}`); break;
    case "plan_result": show("done", `${ev.status}: ` + (ev.results || []).map((r) => `${r.action} ${r.status}`).join(", "));
      log("done: " + ev.status); break;
    case "estop": log(`STOP (${ev.source}: ${ev.reason})`, "err"); show("done", "stopped"); break;
  }
}
function showRobot() {
  const r = state.robot;
  if (!r) return;
  $("robot-line").textContent = `robot: ${r.room || "?"}, ${r.activity}${r.held_object ? ", holding " + r.held_object : ""}` +
    ` (${r.x.toFixed(2)}, ${r.y.toFixed(2)})`;
  const c = $("map");
  c.dataset.robotX = r.x.toFixed(3); c.dataset.robotY = r.y.toFixed(3);
}

// ---- replies, played ---------------------------------------------------------------------------------------------
function play(url) {
  const a = $("voice");
  a.src = url + (state.token ? "?token=" + encodeURIComponent(state.token) : "");
  a.play().catch(() => {}); // a browser may refuse until the page was touched once
}

// ---- questions with yes/no ----------------------------------------------------------------------------------------
function askQuestion(text) { $("question-text").textContent = text; $("question").hidden = false; }
function hideQuestion() { $("question").hidden = true; }
$("yes").onclick = () => { hideQuestion(); api("/api/v1/robot/execute", { command: "yes" }); };
$("no").onclick = () => { hideQuestion(); api("/api/v1/robot/execute", { command: "no" }); };

// ---- typing and the stop ---------------------------------------------------------------------------------------------
$("command-form").onsubmit = (e) => {
  e.preventDefault();
  const text = $("command-input").value.trim();
  if (!text) return;
  $("command-input").value = "";
  api("/api/v1/robot/execute", { command: text });
};
async function stop() {
  const t0 = performance.now();
  const out = await api("/api/v1/robot/stop", { reason: "console stop button" });
  if (out.stopped) log(`stopped in ${(performance.now() - t0).toFixed(0)} ms`);
}
$("stop").onclick = stop;
document.addEventListener("keydown", (e) => { if (e.key === "Escape") stop(); });

// ---- hold to talk: the microphone, resampled to 16 kHz float32, on the mic socket -----------------------------
const mic = { ws: null, ctx: null, node: null, stream: null, live: false };
async function talkStart() {
  if (mic.live) return;
  mic.live = true;
  $("talk").classList.add("live");
  try {
    if (!mic.stream) mic.stream = await navigator.mediaDevices.getUserMedia({ audio: { channelCount: 1, echoCancellation: true, noiseSuppression: true } });
    if (!mic.ws || mic.ws.readyState > 1) {
      mic.ws = new WebSocket(wsUrl("/api/v1/mic"));
      mic.ws.binaryType = "arraybuffer";
      await new Promise((ok, bad) => { mic.ws.onopen = ok; mic.ws.onerror = bad; });
    }
    mic.ws.send(JSON.stringify({ type: "start" }));
    mic.ctx = mic.ctx || new AudioContext();
    const src = mic.ctx.createMediaStreamSource(mic.stream);
    mic.node = mic.ctx.createScriptProcessor(4096, 1, 1);
    const ratio = mic.ctx.sampleRate / 16000;
    mic.node.onaudioprocess = (e) => {
      if (!mic.live || mic.ws.readyState !== 1) return;
      const x = e.inputBuffer.getChannelData(0), n = Math.floor(x.length / ratio), out = new Float32Array(n);
      for (let i = 0; i < n; i++) { // average over each 16 kHz sample's span: a cheap anti-alias filter
        const a = Math.floor(i * ratio), b = Math.max(a + 1, Math.floor((i + 1) * ratio));
        let s = 0; for (let j = a; j < b; j++) s += x[j]; out[i] = s / (b - a);
      }
      mic.ws.send(out.buffer);
    };
    src.connect(mic.node); mic.node.connect(mic.ctx.destination);
    show("transcript", "listening…");
  } catch (err) {
    log("microphone: " + err, "err");
    talkEnd();
  }
}
function talkEnd() {
  if (!mic.live) return;
  mic.live = false;
  $("talk").classList.remove("live");
  if (mic.node) { mic.node.disconnect(); mic.node = null; }
  if (mic.ws && mic.ws.readyState === 1) mic.ws.send(JSON.stringify({ type: "end" }));
}
$("talk").addEventListener("pointerdown", talkStart);
$("talk").addEventListener("pointerup", talkEnd);
$("talk").addEventListener("pointerleave", talkEnd);
document.addEventListener("keydown", (e) => { if (e.code === "Space" && e.target.tagName !== "INPUT" && !e.repeat) { e.preventDefault(); talkStart(); } });
document.addEventListener("keyup", (e) => { if (e.code === "Space" && e.target.tagName !== "INPUT") talkEnd(); });

// ---- the event stream, reconnected when it drops ---------------------------------------------------------------------
let events = null;
function connectEvents() {
  if (events) events.close();
  events = new WebSocket(wsUrl("/api/v1/events"));
  events.onopen = () => { $("conn").textContent = "connected"; $("conn").className = "on"; };
  events.onmessage = (m) => onEvent(JSON.parse(m.data));
  events.onclose = (e) => {
    $("conn").textContent = e.code === 4401 ? "token needed (send a command)" : "disconnected";
    $("conn").className = "off";
    if (e.code !== 4401) setTimeout(connectEvents, 1000);
  };
}
connectEvents();

// ---- the map -----------------------------------------------------------------------------------------------------------
const COLORS = { red: "#dc2626", blue: "#2563eb", green: "#16a34a", yellow: "#ca8a04", white: "#ddd", black: "#111", "": "#c2410c" };
function draw() {
  const c = $("map"), g = c.getContext("2d"), m = state.map;
  g.clearRect(0, 0, c.width, c.height);
  if (!m) { requestAnimationFrame(draw); return; }
  const pad = 20, W = 10.2, H = 8.2, k = Math.min((c.width - 2 * pad) / W, (c.height - 2 * pad) / H);
  const X = (x) => pad + (x + 0.1) * k, Y = (y) => c.height - pad - (y + 0.1) * k;
  g.fillStyle = "#e9e4d8";
  for (const [name, f] of Object.entries(m.furniture || {})) {
    g.fillRect(X(f.x - f.half_x), Y(f.y + f.half_y), 2 * f.half_x * k, 2 * f.half_y * k);
    g.fillStyle = "#776"; g.font = "10px sans-serif"; g.fillText(name, X(f.x - f.half_x), Y(f.y + f.half_y) - 2); g.fillStyle = "#e9e4d8";
  }
  g.fillStyle = "#334";
  for (const [x, y, hx, hy] of m.walls || []) g.fillRect(X(x - hx), Y(y + hy), 2 * hx * k, 2 * hy * k);
  g.fillStyle = "#999"; g.font = "11px sans-serif";
  for (const [name, p] of Object.entries(m.places || {})) { g.beginPath(); g.arc(X(p.x), Y(p.y), 2.5, 0, 7); g.fill(); g.fillText(name, X(p.x) + 4, Y(p.y) + 4); }
  if (state.path && state.path.length > 1) {
    g.strokeStyle = "#1a7f37"; g.setLineDash([5, 4]); g.beginPath();
    state.path.forEach(([x, y], i) => (i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y)))); g.stroke(); g.setLineDash([]);
  }
  for (const [name, o] of Object.entries(state.objects || {})) {
    g.fillStyle = COLORS[o.color] || COLORS[""]; g.beginPath(); g.arc(X(o.x), Y(o.y), o.held ? 3 : 5, 0, 7); g.fill();
    g.strokeStyle = "#333"; g.lineWidth = 0.5; g.stroke(); g.lineWidth = 1;
  }
  for (const [name, p] of Object.entries(state.people || {})) {
    g.fillStyle = "#7c3aed"; g.beginPath(); g.arc(X(p.x), Y(p.y), 7, 0, 7); g.fill();
    g.fillStyle = "#5b21b6"; g.font = "10px sans-serif";
    g.fillText(name + (p.gesture ? " (" + p.gesture + ")" : ""), X(p.x) + 9, Y(p.y) + 3);
  }
  if (state.user) {
    g.fillStyle = "#2563eb"; g.beginPath(); g.arc(X(state.user.x), Y(state.user.y), 8, 0, 7); g.fill();
    g.fillStyle = "#fff"; g.font = "bold 9px sans-serif"; g.fillText("you", X(state.user.x) - 7, Y(state.user.y) + 3);
  }
  const r = state.robot;
  if (r) {
    const a = (r.yaw * Math.PI) / 180, cx = X(r.x), cy = Y(r.y), s = 13;
    g.fillStyle = r.stopped ? "#b91c1c" : "#1a7f37"; g.beginPath();
    g.moveTo(cx + s * Math.cos(a), cy - s * Math.sin(a));
    g.lineTo(cx + s * 0.7 * Math.cos(a + 2.4), cy - s * 0.7 * Math.sin(a + 2.4));
    g.lineTo(cx + s * 0.7 * Math.cos(a - 2.4), cy - s * 0.7 * Math.sin(a - 2.4));
    g.closePath(); g.fill();
  }
  requestAnimationFrame(draw);
}
requestAnimationFrame(draw);
