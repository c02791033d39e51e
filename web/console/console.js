// ptsurg console: the page of `ptsurg console` (docs/console.md). Reads the
// server's Server-Sent Events ("state", "points"), draws with dygraphs, and posts
// the operator's actions with the token (header X-Ptsurg-Token) and the operator's
// name. Every text from the bus goes in with textContent, never as HTML.
"use strict";

const COL = { t: 0, th1: 1, th2: 2, r1: 3, r2: 4, thh1: 5, thh2: 6, y1: 7, y2: 8, fa1: 9, fa2: 10, fs1: 11, fs2: 12,
              u1: 13, u2: 14, us1: 15, us2: 16 };
const KEEP_ROWS = 1500;
const MARK = { high: "!!! HIGH", medium: "!! MEDIUM", low: "! LOW" };

const $ = (id) => document.getElementById(id);
const rows = [];
let state = null;
let plots = null;
let plotsDirty = false;
let audioCtx = null;
let lastBeep = 0;

// ---------------------------------------------------------------- credential
(function takeToken() {
  const url = new URL(window.location.href);
  const t = url.searchParams.get("token");
  if (t) {
    sessionStorage.setItem("ptsurg-token", t);
    url.searchParams.delete("token");
    history.replaceState(null, "", url.pathname + url.search);  // the token leaves the address bar
  }
  $("token").value = sessionStorage.getItem("ptsurg-token") || "";
  $("operator").value = localStorage.getItem("ptsurg-operator") || "";
  $("token").addEventListener("change", () => sessionStorage.setItem("ptsurg-token", $("token").value.trim()));
  $("operator").addEventListener("change", () => localStorage.setItem("ptsurg-operator", $("operator").value.trim()));
})();

function status(text, ok) {
  const s = $("action-status");
  s.textContent = text;
  s.className = ok ? "done" : "refused";
}

async function act(action, body) {
  const operator = $("operator").value.trim();
  const token = $("token").value.trim();
  if (!operator) { status(`${action}: enter your name as operator first`, false); return { ok: false, error: "no operator" }; }
  let res, answer;
  try {
    res = await fetch(`/api/${action}`, {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-Ptsurg-Token": token },
      body: JSON.stringify(Object.assign({ operator }, body || {})),
    });
    answer = await res.json();
  } catch (e) {
    answer = { ok: false, error: `the console server did not answer (${e})` };
  }
  status(answer.ok ? answer.message : `${action} refused: ${answer.error}`, answer.ok);
  return answer;
}

// ---------------------------------------------------------------- alarms
function fmtAge(s) {
  if (!(s >= 0)) return "–";
  return s < 60 ? `${s.toFixed(1)} s` : `${Math.floor(s / 60)} min ${Math.floor(s % 60)} s`;
}

function cell(tr, text, cls) {
  const td = document.createElement("td");
  td.textContent = text;
  if (cls) td.className = cls;
  tr.appendChild(td);
  return td;
}

// The rows are rebuilt only when an alarm changed (not for its age), so that a
// button does not move or vanish under the operator's pointer.
let drawnAlarms = "";
function drawAlarms(s) {
  const body = $("alarm-rows");
  // The rows' structure: which alarms, in which order, with which button.
  const key = JSON.stringify(s.alarms.map((a) => [a.id, a.priority, a.state, a.audible]));
  if (key === drawnAlarms) {  // same rows: update their text in place
    for (const a of s.alarms) {
      const tr = body.querySelector(`tr[data-alarm-id="${a.id}"]`);
      if (!tr) continue;
      tr.querySelector("td.age").textContent = fmtAge(a.age_s);
      tr.querySelector("td.message").textContent = a.message + (a.count > 1 ? ` [${a.count} episodes]` : "");
    }
    return;
  }
  drawnAlarms = key;
  body.replaceChildren();
  $("alarm-count").textContent = String(s.alarms.length);
  if (s.alarms.length === 0) {
    const tr = document.createElement("tr");
    tr.className = "none";
    cell(tr, "no open alarm").colSpan = 7;
    body.appendChild(tr);
    return;
  }
  for (const a of s.alarms) {
    const tr = document.createElement("tr");
    tr.dataset.alarmId = a.id;
    tr.dataset.state = a.state;
    tr.dataset.priority = a.priority;
    tr.className = `prio-${a.priority} state-${a.state}` + (a.audible ? " audible" : "");
    cell(tr, MARK[a.priority] || a.priority, "prio");
    cell(tr, a.state + (a.audible ? " (sounding)" : ""), "state");
    cell(tr, fmtAge(a.age_s), "age");
    cell(tr, `${a.code_name} (${a.code})`, "code");
    cell(tr, a.channel || "–", "channel");
    cell(tr, a.message + (a.count > 1 ? ` [${a.count} episodes]` : ""), "message");
    const td = cell(tr, "");
    if (a.state === "active" || a.state === "latched") {
      const b = document.createElement("button");
      b.type = "button";
      b.className = "ack";
      b.textContent = "Acknowledge";
      b.addEventListener("click", () => act("ack", { id: a.id }));
      td.appendChild(b);
    }
    body.appendChild(tr);
  }
}

function drawAudio(s) {
  const a = s.audio;
  $("audio-state").textContent = a.paused ? `audio paused, ${a.remaining_s.toFixed(0)} s left` : (a.audible ? "sounding" : "");
  if (!audioCtx || a.paused) return;
  const high = s.alarms.some((x) => x.audible && x.priority === "high");
  const now = performance.now();
  if (high && now - lastBeep > 2500) {  // a burst of three tones, the high-priority pattern's shape
    lastBeep = now;
    for (let i = 0; i < 3; ++i) {
      const o = audioCtx.createOscillator();
      const g = audioCtx.createGain();
      o.frequency.value = 880;
      g.gain.value = 0.15;
      o.connect(g).connect(audioCtx.destination);
      const t0 = audioCtx.currentTime + i * 0.25;
      o.start(t0);
      o.stop(t0 + 0.15);
    }
  }
}

$("sound").addEventListener("click", () => {  // browsers play audio only after a click
  audioCtx = audioCtx || new AudioContext();
  audioCtx.resume();
  $("sound").textContent = "Sound on";
});
$("pause-audio").addEventListener("click", () => act("pause-audio"));

// ---------------------------------------------------------------- plant mode, resume
function drawPlant(s) {
  const p = s.plant;
  const mode = p.mode;
  const m = $("mode");
  m.dataset.mode = mode;
  m.textContent = mode === "UNKNOWN" ? "PLANT: not seen" : mode;
  $("banner").className = mode === "RUN" ? "mode-run" : mode === "HOLD" ? "mode-hold" : "mode-unknown";
  $("mode-why").textContent = mode === "HOLD" ? `ordered by ${p.by || "?"}: ${p.why || ""}` : "";
  const blockers = $("resume-blockers");
  blockers.replaceChildren();
  if (mode === "HOLD") {
    const h = document.createElement("div");
    h.textContent = p.resume_blocked_by.length ? "RESUME is blocked while these are open:" : "No open alarm: RESUME may be granted.";
    blockers.appendChild(h);
    const ul = document.createElement("ul");
    for (const b of p.resume_blocked_by) {
      const li = document.createElement("li");
      li.textContent = `${b.code_name} on ${b.channel || "–"} (${b.id}): ${b.why}`;
      ul.appendChild(li);
    }
    blockers.appendChild(ul);
  }
  if (p.last_refusal) {
    const d = document.createElement("div");
    d.className = "quiet";
    d.textContent = `last refusal (${p.last_refusal.by}): ${p.last_refusal.why}`;
    blockers.appendChild(d);
  }
  $("resume").disabled = mode !== "HOLD";
}

$("resume").addEventListener("click", () => { $("resume-confirm").hidden = false; });
$("resume-no").addEventListener("click", () => { $("resume-confirm").hidden = true; });
$("resume-yes").addEventListener("click", async () => {
  $("resume-confirm").hidden = true;
  const r = $("resume-result");
  r.textContent = "RESUME requested...";
  r.className = "";
  const a = await act("resume");
  r.textContent = a.ok ? a.message : `RESUME refused: ${a.error}`;
  r.className = a.ok ? "done" : "refused";
});

// ---------------------------------------------------------------- windows, health
function drawWindows(s) {
  const box = $("windows");
  box.replaceChildren();
  if (s.windows.length === 0) {
    const q = document.createElement("span");
    q.className = "quiet";
    q.textContent = "no window opened yet";
    box.appendChild(q);
    return;
  }
  for (const w of s.windows.slice().reverse()) {
    const d = document.createElement("div");
    const over = w.error_rad !== null && w.error_rad > w.bound_rad;
    d.className = "window " + (w.open ? "open" : "closed") + (w.open && over ? " fail" : "");
    const bar = document.createElement("span");
    bar.className = "bar";
    bar.style.width = `${Math.max(0, Math.min(1, w.remaining_s / w.tp_s)) * 8}em`;
    const text = document.createElement("span");
    const err = w.error_rad === null ? "–" : w.error_rad.toFixed(4);
    text.textContent = w.open
      ? ` ${w.block}: ${w.remaining_s.toFixed(2)} s to t0 + T_p = ${w.deadline_s.toFixed(2)} s; ${w.check} = ${err} rad, bound ${w.bound_rad} rad`
      : ` ${w.block}: window ${w.t0_s.toFixed(2)}–${w.deadline_s.toFixed(2)} s closed`;
    d.append(bar, text);
    box.appendChild(d);
  }
}

function drawHealth(s) {
  const body = $("service-rows");
  body.replaceChildren();
  for (const [name, v] of Object.entries(s.services)) {
    const tr = document.createElement("tr");
    tr.dataset.service = name;
    cell(tr, name);
    cell(tr, v.state);
    cell(tr, `${v.age_s.toFixed(1)} s`, v.age_s > 1.0 && v.state !== "stopped" && v.state !== "finished" ? "stale" : "");
    cell(tr, String(v.k));
    cell(tr, v.detail);
    body.appendChild(tr);
  }
  const l = s.loop;
  const f = (x, d) => (x === null || x === undefined ? "–" : x.toFixed(d));
  $("loop-stats").textContent = `loop: ${l.steps_seen} steps seen, ${l.periods_missed} periods missed; ` +
    `release jitter p50 ${f(l.jitter_us_p50, 1)} µs (max ${f(l.jitter_us_max, 1)}); ` +
    `loop latency p50 ${f(l.latency_us_p50, 1)} µs, p99 ${f(l.latency_us_p99, 1)} µs (last 1000 steps)`;
  const rb = $("reader-rows");
  rb.replaceChildren();
  for (const [name, h] of Object.entries(s.readers)) {
    const tr = document.createElement("tr");
    cell(tr, name);
    cell(tr, String(h.samples));
    cell(tr, String(h.deadline_missed), h.deadline_missed > 0 ? "stale" : "");
    cell(tr, String(h.rejected), h.rejected > 0 ? "stale" : "");
    cell(tr, String(h.stale));
    cell(tr, String(h.lost));
    rb.appendChild(tr);
  }
}

function drawState(s) {
  state = s;
  $("t-s").textContent = s.t_s.toFixed(2);
  const sup = $("supervisor");
  sup.textContent = `supervisor: ${s.supervisor}`;
  sup.className = s.supervisor === "connected" ? "" : "supervisor-gone";
  drawPlant(s);
  drawAlarms(s);
  drawAudio(s);
  drawWindows(s);
  drawHealth(s);
}

// ---------------------------------------------------------------- plots
function hline(values, colour) {
  return (ctx, area, g) => {
    ctx.save();
    ctx.strokeStyle = colour;
    ctx.setLineDash([6, 4]);
    for (const v of values) {
      const y = g.toDomYCoord(v);
      if (y < area.y || y > area.y + area.h) continue;
      ctx.beginPath();
      ctx.moveTo(area.x, y);
      ctx.lineTo(area.x + area.w, y);
      ctx.stroke();
    }
    ctx.restore();
  };
}

function makePlots(limits) {
  const opts = (title, labels, ylabel, extra) => Object.assign({
    title, labels, ylabel, xlabel: "t (s)", legend: "always", labelsSeparateLines: false, connectSeparatedPoints: true,
    strokeWidth: 1.2,
  }, extra || {});
  const empty = (n) => [new Array(n).fill(0)];
  const fa = limits.actuator_threshold_nm, fs = limits.sensor_threshold_rad;
  const umax = Math.max(limits.u_max_nm[0], limits.u_max_nm[1]);
  return {
    track: { g: new Dygraph($("plot-track"), empty(5), opts("θ against r", ["t", "θ1", "θ2", "r1", "r2"], "rad")),
             cols: [COL.th1, COL.th2, COL.r1, COL.r2] },
    estimate: { g: new Dygraph($("plot-estimate"), empty(5), opts("estimate θ̂ against measurement y", ["t", "θ̂1", "θ̂2", "y1", "y2"], "rad")),
                cols: [COL.thh1, COL.thh2, COL.y1, COL.y2] },
    faults: { g: new Dygraph($("plot-faults"), empty(5), opts(`f̂a (N·m, threshold ±${fa}) and f̂s (rad, threshold ±${fs})`,
                ["t", "f̂a1", "f̂a2", "f̂s1", "f̂s2"], "", { underlayCallback: hline([fa, -fa, fs, -fs], "#b00020") })),
              cols: [COL.fa1, COL.fa2, COL.fs1, COL.fs2] },
    command: { g: new Dygraph($("plot-command"), empty(5), opts(`command u and u_s = sat(u) (saturation ±${umax} N·m)`,
                ["t", "u1", "u2", "u_s1", "u_s2"], "N·m", { underlayCallback: hline([umax, -umax], "#b00020") })),
               cols: [COL.u1, COL.u2, COL.us1, COL.us2] },
  };
}

function redrawPlots() {
  if (!plotsDirty || rows.length === 0 || !state) return;
  plotsDirty = false;
  if (!plots) plots = makePlots(state.limits);
  for (const p of Object.values(plots)) {
    const data = rows.filter((r) => r[COL.t] !== null).map((r) => [r[COL.t], ...p.cols.map((c) => r[c])]);
    if (data.length) p.g.updateOptions({ file: data });
  }
}
setInterval(redrawPlots, 500);  // 2 Hz: the plots must not slow the alarms' stream

// ---------------------------------------------------------------- the stream
// For tests and the curious: what the θ-against-r plot holds (rows, last θ1).
window.ptsurgConsole = {
  points: 0,
  states: 0,
  trackRows: () => (plots ? plots.track.g.numRows() : 0),
  lastTheta1: () => {  // the newest θ1 drawn (a row may lack GroundTruth: null)
    if (!plots) return null;
    const g = plots.track.g;
    for (let i = g.numRows() - 1; i >= 0; --i) if (g.getValue(i, 1) !== null) return g.getValue(i, 1);
    return null;
  },
};
function connect() {
  const es = new EventSource("/api/events");
  es.onopen = () => { $("stream").textContent = "stream: live"; $("stream").className = ""; };
  es.onerror = () => { $("stream").textContent = "stream: reconnecting"; $("stream").className = "stream-down"; };
  es.addEventListener("state", (e) => {
    window.ptsurgConsole.states++;
    drawState(JSON.parse(e.data));
  });
  es.addEventListener("points", (e) => {
    const batch = JSON.parse(e.data);
    for (const r of batch) rows.push(r);
    if (rows.length > KEEP_ROWS) rows.splice(0, rows.length - KEEP_ROWS);
    window.ptsurgConsole.points += batch.length;
    $("point-count").textContent = `${window.ptsurgConsole.points} points`;
    plotsDirty = true;
  });
}
connect();
