// The study page: every button calls the server's JSON API; the robot's camera, step and
// progress arrive as server-sent events.  No framework, nothing from another origin.
"use strict";

const $ = (id) => document.getElementById(id);
const token = document.querySelector('meta[name="breakfast-token"]').content;
const live = { frames: 0, latencies: [], lastFrame: null, steps: [], progress: [], labels: [], rooms: 0 };  // read by tests and bench/bench_gui.py
window.breakfastLive = live;
let catalog = { objects: [], sim: false };
let pending = null;  // the surprise on show

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}

function say(text, kind) {
  const m = $("message");
  m.textContent = text;
  m.className = kind || "";
}

async function getJSON(path) {
  const r = await fetch(path, { credentials: "same-origin" });
  const doc = await r.json();
  if (!r.ok) throw new Error(doc.error || r.statusText);
  return doc;
}

async function post(path, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers["X-Breakfast-Token"] = token;
  let r, doc;
  try {
    r = await fetch(path, { method: "POST", headers, body: JSON.stringify(body || {}), credentials: "same-origin" });
    doc = await r.json();
  } catch (e) {
    say("The robot's server did not answer: " + e.message, "error");
    return null;
  }
  if (!r.ok) {
    say((r.status === 409 ? "" : "Error: ") + (doc.error || r.statusText), "error");
    return null;
  }
  return doc;
}

function busyButtons(on) {
  for (const id of ["teach", "bring", "surprise", "surprise-bring", "surprise-accept", "surprise-reject"]) {
    $(id).setAttribute("aria-busy", on ? "true" : "false");
  }
}

// -- the catalog picker ---------------------------------------------------------------------------
function renderItems() {
  const box = $("items");
  box.replaceChildren();
  for (const o of catalog.objects) {
    const label = el("label", null, "item");
    const input = el("input");
    input.type = "checkbox";
    input.value = o.name;
    input.name = "item";
    const img = el("img");
    img.src = "/api/items/" + encodeURIComponent(o.name) + ".png";
    img.alt = "";
    img.width = 64; img.height = 64;
    img.loading = "lazy";
    label.append(input, img, el("span", o.name.replace(/_/g, " ")));
    box.append(label);
  }
}

function chosenItems() {
  const items = [...document.querySelectorAll('#items input:checked')].map((i) => i.value);
  const typed = $("typed").value.trim();
  if (typed) for (const t of typed.split(",")) items.push(t.trim());
  return items;
}

// -- memory and STM ---------------------------------------------------------------------------------
async function refreshMemory() {
  const doc = await getJSON("/api/memory");
  const body = $("memory").tBodies[0];
  body.replaceChildren();
  if (!doc.breakfasts.length) {
    const tr = el("tr"); const td = el("td", "No breakfasts yet: teach one."); td.colSpan = 4; tr.append(td); body.append(tr);
  }
  for (const b of doc.breakfasts) {
    const tr = el("tr");
    const forget = el("button", "Forget", "secondary");
    forget.type = "button";
    forget.setAttribute("aria-label", "Forget " + b.name);
    forget.addEventListener("click", () => confirmForget(b.name));
    const cell = el("td"); cell.append(forget);
    tr.append(el("td", b.name), el("td", b.items.join(", ")), el("td", b.origin), cell);
    body.append(tr);
  }
}

async function refreshSTM() {
  const doc = await getJSON("/api/stm");
  const body = $("stm").tBodies[0];
  body.replaceChildren();
  for (const d of doc.window) body.append(rowOf([d.day, d.breakfast, d.reason]));
  const least = doc.least_eaten.length ? " Least eaten: " + doc.least_eaten.join(", ") + "." : "";
  $("stm-summary").textContent = "The last " + doc.k + " days (next is day " + doc.next_day + ")." + least;
}

function rowOf(cells) {
  const tr = el("tr");
  for (const c of cells) tr.append(el("td", String(c)));
  return tr;
}

function confirmForget(name) {
  const dialog = $("confirm");
  $("confirm-text").textContent = "Forget the breakfast '" + name + "'? The robot will no longer know it.";
  const yes = $("confirm-yes"), no = $("confirm-no");
  const close = () => { yes.onclick = null; no.onclick = null; dialog.close(); };
  yes.onclick = async () => {
    close();
    const doc = await post("/api/forget", { name, confirm: true });
    if (doc) say("Forgot '" + doc.name + "'.", "ok");
    refreshMemory();
  };
  no.onclick = () => { close(); say("Kept '" + name + "'.", "ok"); };
  dialog.showModal();
  no.focus();
}

// -- actions ------------------------------------------------------------------------------------------
async function teach() {
  const name = $("name").value.trim();
  say(catalog.sim ? "The robot is looking at what you placed..." : "Teaching...");
  busyButtons(true);
  const doc = await post("/api/teach", { name, items: chosenItems() });
  busyButtons(false);
  if (!doc) return;
  let text = "Taught '" + doc.name + "': " + doc.items.join(", ") + ".";
  if (doc.source === "sim") {
    text = "Taught '" + doc.name + "': the robot saw " + doc.items.join(", ") + ".";
    if (doc.learning_error) {
      text += " Learning error: it missed " + (doc.missed.join(", ") || "nothing") + " and saw extra " + (doc.extra.join(", ") || "nothing") + ".";
    }
    if (doc.views && doc.views.length) {
      const v = doc.views[Math.floor(doc.views.length / 2)];
      showFrame(v.jpeg, v);
      drawBoxes(v);
    }
  }
  say(text, "ok");
  for (const i of document.querySelectorAll('#items input:checked')) i.checked = false;
  $("typed").value = "";
  refreshMemory();
}

async function bring() {
  const name = $("name").value.trim();
  clearRun();
  say(name ? "Bringing '" + name + "'..." : "Bringing the breakfast you had least often...");
  busyButtons(true);
  const doc = await post("/api/bring", { name });
  busyButtons(false);
  if (!doc) return;
  showServed(doc);
  refreshSTM();
}

function clearRun() {
  $("result").replaceChildren();
  $("table-figure").hidden = true;
}

const REASONS = { "requested": "as asked", "least-eaten": "the one you had least often lately", "surprise": "a surprise" };

function showServed(doc) {
  const box = $("result");
  box.replaceChildren();
  const why = REASONS[doc.reason] || doc.reason;
  box.append(el("h3", "Day " + doc.day + ": " + doc.breakfast + " (" + why + ")"));
  if (doc.objects) {
    const verdict = doc.correct ? "The breakfast was set correctly." : "The breakfast was not set correctly.";
    box.append(el("p", verdict, doc.correct ? "ok-cell" : "bad-cell"));
    const t = el("table"); t.id = "outcome";
    const head = el("tr");
    for (const h of ["Object", "Result", "PE", "ME", "GE", "The robot's note"]) { const th = el("th", h); th.scope = "col"; head.append(th); }
    t.append(head);
    for (const o of doc.objects) {
      const fine = !(o.pe || o.me || o.ge);
      const result = o.user_fetch ? "you fetch it" : (fine ? "on the table" : "error");
      const tr = el("tr");
      tr.append(el("td", o.item), el("td", result, fine ? "ok-cell" : "bad-cell"),
                el("td", o.pe ? "yes" : "no"), el("td", o.me ? "yes" : "no"), el("td", o.ge ? "yes" : "no"),
                el("td", o.note || ""));
      t.append(tr);
    }
    box.append(t);
    $("progress").max = doc.objects.length; $("progress").value = doc.objects.length;
    $("progress-text").textContent = doc.objects.length + " of " + doc.objects.length;
    say("The robot is done: " + doc.breakfast + ".", "ok");
  } else {
    box.append(el("p", "The task plan:"));
    const ol = el("ol"); ol.id = "plan";
    for (const s of doc.plan) ol.append(el("li", describeStep(s)));
    box.append(ol);
    say("Planned '" + doc.breakfast + "' for day " + doc.day + ".", "ok");
  }
}

function describeStep(s) {
  if (s.action === "navigate") return "go to " + s.table;
  if (s.action === "place") return "place " + s.object + " at place " + s.slot + " of " + s.table;
  return s.action + " " + (s.object || "") + (s.table ? " on " + s.table : "");
}

async function surprise() {
  say("Thinking of something new...");
  const doc = await post("/api/surprise", {});
  if (!doc) return;
  showSurprise(doc);
  say("Here is a new breakfast: bring it, keep it or reject it.", "ok");
}

function showSurprise(doc) {
  pending = doc;
  $("surprise-items").textContent = doc.items.join(", ");
  const ul = $("surprise-why");
  ul.replaceChildren();
  for (const line of doc.explain || []) ul.append(el("li", line));
  $("surprise-name").value = "";
  $("surprise-panel").hidden = false;
  $("surprise-bring").focus();
}

async function surpriseBring() {
  clearRun();
  say("Bringing the surprise...");
  const doc = await post("/api/surprise/bring", {});
  if (!doc) return;
  showServed(doc);
  refreshSTM();
}

async function surpriseAccept() {
  const name = $("surprise-name").value.trim();
  const doc = await post("/api/surprise/accept", name ? { name } : {});
  if (!doc) return;
  $("surprise-panel").hidden = true;
  say("Kept as '" + doc.name + "': " + doc.items.join(", ") + ".", "ok");
  refreshMemory();
  refreshSTM();
}

async function surpriseReject() {
  const doc = await post("/api/surprise/reject", {});
  if (!doc) return;
  $("surprise-panel").hidden = true;
  say("Rejected " + doc.items.join(", ") + ": it will not be proposed again.", "ok");
}

// -- live view ----------------------------------------------------------------------------------------
function showFrame(jpeg, doc) {
  const img = $("head");
  img.src = "data:image/jpeg;base64," + jpeg;
  img.alt = "The robot's head camera" + (doc && doc.sim_time !== undefined ? " at " + doc.sim_time + " s" : "");
  const c = $("boxes");
  c.getContext("2d").clearRect(0, 0, c.width, c.height);
}

function drawBoxes(doc) {
  const c = $("boxes");
  if (c.width !== doc.w || c.height !== doc.h) { c.width = doc.w; c.height = doc.h; }
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  g.lineWidth = Math.max(2, doc.w / 200);
  g.font = Math.round(doc.h / 26) + "px sans-serif";
  const names = [];
  for (const d of doc.boxes) {
    const [x, y, w, h] = d.box;
    g.strokeStyle = "#00ff66";
    g.strokeRect(x, y, w, h);
    const label = d.label + " " + d.score.toFixed(2);
    const tw = g.measureText(label).width + 8, th = doc.h / 22;
    g.fillStyle = "#00ff66";
    g.fillRect(x, Math.max(0, y - th), tw, th);
    g.fillStyle = "#000";
    g.fillText(label, x + 4, Math.max(th - 4, y - 4));
    names.push(d.label);
  }
  $("boxes").dataset.labels = names.join(",");
  $("head").alt = "The robot's head camera; it detects: " + (names.join(", ") || "nothing");
}

function connect() {
  const es = new EventSource("/api/events");
  es.addEventListener("frame", (e) => {
    const d = JSON.parse(e.data);
    live.frames += 1;
    live.latencies.push(Date.now() / 1000 - d.taken);
    live.lastFrame = d.index;
    showFrame(d.jpeg, d);
  });
  es.addEventListener("detections", (e) => {
    const d = JSON.parse(e.data);
    for (const b of d.boxes) if (!live.labels.includes(b.label)) live.labels.push(b.label);
    drawBoxes(d);
  });
  es.addEventListener("room", (e) => {
    const d = JSON.parse(e.data);
    live.rooms += 1;
    $("room").src = "data:image/jpeg;base64," + d.jpeg;
    $("room").alt = "The room" + (d.sim_time !== null ? " at " + d.sim_time.toFixed(1) + " s" : "");
  });
  es.addEventListener("step", (e) => {
    const text = JSON.parse(e.data).text;
    live.steps.push(text);
    $("step").textContent = text;
  });
  es.addEventListener("progress", (e) => {
    const d = JSON.parse(e.data);
    live.progress.push([d.done, d.of]);
    $("progress").max = Math.max(1, d.of); $("progress").value = d.done;
    $("progress-text").textContent = d.done + " of " + d.of + (d.object ? ": " + d.object : "");
  });
  es.addEventListener("table", (e) => {
    $("table").src = "data:image/jpeg;base64," + JSON.parse(e.data).jpeg;
    $("table-figure").hidden = false;
  });
  es.addEventListener("job", (e) => {
    const d = JSON.parse(e.data);
    const name = d.inputs && d.inputs.name ? " '" + d.inputs.name + "'" : "";
    $("robot-state").textContent = d.state === "running" ? "The robot is working: " + d.action + name : "The robot is free";
    document.body.dataset.job = d.state;
  });
}

async function start() {
  $("teach").addEventListener("click", teach);
  $("bring").addEventListener("click", bring);
  $("surprise").addEventListener("click", surprise);
  $("surprise-bring").addEventListener("click", surpriseBring);
  $("surprise-accept").addEventListener("click", surpriseAccept);
  $("surprise-reject").addEventListener("click", surpriseReject);
  try {
    const [cat, status, waiting] = await Promise.all([getJSON("/api/catalog"), getJSON("/api/status"),
                                                       getJSON("/api/surprise"), refreshMemory(), refreshSTM()]);
    if (waiting.pending.length) {  // a surprise proposed before this page was opened still awaits its answer
      showSurprise({ items: waiting.pending[0].items, explain: [] });
      $("name").focus();
    }
    catalog = cat;
    renderItems();
    $("robot-state").textContent = (status.busy ? "The robot is working: " + status.job.action : "The robot is free") +
      (cat.sim ? "" : " (no simulation: Bring shows the task plan)");
    $("picker").querySelector("legend").textContent = cat.sim ? "Items to place on the table for the robot to see" : "Items to teach";
    connect();
  } catch (e) {
    say("Could not load the page: " + e.message, "error");
  }
  window.breakfastReadyMs = performance.now();
  document.body.dataset.ready = "1";
}

start();
