// The study page: every button calls the server's JSON API; what every open page shows (the
// last outcome, the job, memory, recent days, the surprise) arrives as a "state" event, the
// robot's camera, step and progress as their own events.  Every word shown comes from the
// string table (strings.<lang>.json, put in the page by the server).  No framework, nothing
// from another origin.
"use strict";

const $ = (id) => document.getElementById(id);
const STRINGS = JSON.parse($("strings").textContent);
const token = document.querySelector('meta[name="breakfast-token"]').content;
const pageNo = document.querySelector('meta[name="breakfast-page"]').content;
const live = { frames: 0, latencies: [], lastFrame: null, steps: [], progress: [], labels: [], rooms: 0, states: 0 };  // read by tests and bench/bench_gui.py
window.breakfastLive = live;
let catalog = { objects: [], sim: false };
let shown = 0;  // the last outcome drawn (its request's number)
let shownRun = 0;  // the last run drawn in the result panel
let job = null;  // the robot's current job, as the server last said
let lastDone = 0;  // the newest job this page saw end (a state computed before its end is not believed)
const ROBOT_BUTTONS = ["teach", "bring", "surprise", "surprise-bring", "surprise-accept", "surprise-reject"];

// T("taught", {name: "toast"}): the string table's text with its {fields} filled in
function T(key, fields) {
  const text = STRINGS[key];
  if (text === undefined) return key;
  return text.replace(/\{(\w+)\}/g, (m, f) => (fields && fields[f] !== undefined ? String(fields[f]) : m));
}

function words(name) { return name.replace(/_/g, " "); }

function list(names) {
  const w = names.map(words);
  if (w.length < 2) return w.join("");
  return T("list_and", { first: w.slice(0, -1).join(", "), last: w[w.length - 1] });
}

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

// POST an action; its outcome is drawn here at once (the other pages get it as a state event)
async function post(path, action, body) {
  const headers = { "Content-Type": "application/json", "X-Breakfast-Page": pageNo };
  if (token) headers["X-Breakfast-Token"] = token;
  let r, doc;
  try {
    r = await fetch(path, { method: "POST", headers, body: JSON.stringify(body || {}), credentials: "same-origin" });
    doc = await r.json();
  } catch (e) {
    say(T("no_answer", { error: e.message }), "error");
    return null;
  }
  const seq = Number(r.headers.get("X-Breakfast-Seq") || 0);
  tell({ seq, action, status: r.status, doc }, true);
  if (r.ok && action === "surprise") focusSurprise();  // this page asked (the state event may have drawn it first)
  return r.ok ? doc : null;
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
    label.append(input, img, el("span", words(o.name)));
    box.append(label);
  }
}

function chosenItems() {
  const items = [...document.querySelectorAll("#items input:checked")].map((i) => i.value);
  const typed = $("typed").value.trim();
  if (typed) for (const t of typed.split(",")) items.push(t.trim());
  return items;
}

// -- memory and STM ---------------------------------------------------------------------------------
function showMemory(doc) {
  const body = $("memory").tBodies[0];
  body.replaceChildren();
  if (!doc.breakfasts.length) {
    const tr = el("tr"); const td = el("td", T("no_breakfasts")); td.colSpan = 4; tr.append(td); body.append(tr);
  }
  for (const b of doc.breakfasts) {
    const tr = el("tr");
    const forget = el("button", T("forget"), "secondary");
    forget.type = "button";
    forget.dataset.robot = "1";
    forget.disabled = busy();
    forget.setAttribute("aria-label", T("forget_label", { name: b.name }));
    forget.addEventListener("click", () => confirmForget(b.name));
    const cell = el("td"); cell.append(forget);
    tr.append(el("td", b.name), el("td", b.items.map(words).join(", ")), el("td", b.origin), cell);
    body.append(tr);
  }
}

function showSTM(doc) {
  const body = $("stm").tBodies[0];
  body.replaceChildren();
  for (const d of doc.window) body.append(rowOf([d.day, d.breakfast, reasonWords(d.reason)]));
  const least = doc.least_eaten.length ? T("stm_least", { names: doc.least_eaten.join(", ") }) : "";
  $("stm-summary").textContent = T("stm_summary", { k: doc.k, next: doc.next_day }) + least;
}

function rowOf(cells) {
  const tr = el("tr");
  for (const c of cells) tr.append(el("td", String(c)));
  return tr;
}

function confirmForget(name) {
  const dialog = $("confirm");
  $("confirm-text").textContent = T("forget_question", { name });
  const yes = $("confirm-yes"), no = $("confirm-no");
  const close = () => { yes.onclick = null; no.onclick = null; dialog.close(); };
  yes.onclick = async () => { close(); await post("/api/forget", "forget", { name, confirm: true }); };
  no.onclick = () => { close(); say(T("kept_it", { name }), "ok"); };
  dialog.showModal();
  no.focus();
}

// -- one outcome, from this page's request or another's -------------------------------------------------
function tell(told, mine) {
  if (told.seq && told.seq <= shown) return;  // drawn already (the response and the state event both bring it)
  if (told.seq) shown = told.seq;
  const doc = told.doc || {};
  if (told.status !== 200) {
    if (told.status === 409 && !mine) return;  // a refused request is its own page's news only
    say(told.status === 409 ? doc.error : T("error", { error: doc.error }), "error");
    return;
  }
  const act = told.action;
  if (act === "teach") showTaught(doc);
  else if (act === "bring" || act === "surprise-bring") { showServed(doc); shownRun = told.seq; }
  else if (act === "surprise") { showSurprise(doc); say(T("surprise_ready"), "ok"); }
  else if (act === "accept") say(T("kept_as", { name: doc.name, items: list(doc.items) }), "ok");
  else if (act === "reject") say(T("rejected", { items: list(doc.items) }), "ok");
  else if (act === "forget") say(T("forgot", { name: doc.name }), "ok");
}

function showTaught(doc) {
  let text = T("taught", { name: doc.name, items: doc.items.join(", ") });
  if (doc.source === "sim") {
    text = T("taught_sim", { name: doc.name, items: doc.items.join(", ") });
    if (doc.learning_error) {
      text += T("learning_error", { missed: doc.missed.join(", ") || T("nothing"), extra: doc.extra.join(", ") || T("nothing") });
    }
    if (doc.views && doc.views.length) {
      const v = doc.views[Math.floor(doc.views.length / 2)];
      showFrame(v.jpeg, v);
      drawBoxes(v);
    }
  }
  say(text, "ok");
  for (const i of document.querySelectorAll("#items input:checked")) i.checked = false;
  $("typed").value = "";
  $("picker").open = false;  // collapsed outside Teach
}

// -- the shared state -----------------------------------------------------------------------------------
function applyState(st) {
  live.states += 1;
  showMemory(st.memory);
  showSTM(st.stm);
  showPending(st.surprise);
  const stale = st.job ? st.job.id <= lastDone : job !== null && job.id > st.jobs;
  if (!stale) setJob(st.job);
  if (st.last_run && st.last_run.seq > shownRun && !busy()) { showServed(st.last_run.doc); shownRun = st.last_run.seq; }
  if (st.last && !busy()) tell(st.last, false);
}

function busy() { return job !== null && job.state === "running"; }

function jobWords(j) {
  const name = j.inputs && j.inputs.name;
  const c = j.chosen;
  if (j.action === "bring") {
    if (c) return T("what_bring_chosen", { name: c.breakfast, why: reasonWords(c.reason), items: list(c.items) });
    return name ? T("what_bring_named", { name }) : T("what_bring");
  }
  if (j.action === "surprise-bring") return c ? T("what_surprise_bring_chosen", { items: list(c.items) }) : T("what_surprise_bring");
  if (j.action === "teach") return catalog.sim ? T("what_teach") : T("what_teach_plain", { name: name || "" });
  if (j.action === "forget") return T("what_forget", { name: name || "" });
  if (j.action === "accept") return T("what_accept");
  if (j.action === "reject") return T("what_reject");
  return T("what_surprise");
}

// the robot's job: every page's buttons are off while it runs, and say why
function setJob(j) {
  job = j && j.state === "running" ? j : null;
  document.body.dataset.job = j ? j.state : "none";
  const on = busy();
  for (const id of ROBOT_BUTTONS) $(id).disabled = on;
  for (const b of document.querySelectorAll("button[data-robot]")) b.disabled = on;
  const why = $("busy-why"), banner = $("job-banner");
  why.hidden = banner.hidden = !on;
  $("robot-state").textContent = on ? T("state_working", { what: jobWords(job) }) : T("state_free") + (catalog.sim ? "" : T("state_no_sim"));
  if (on) {
    why.textContent = T("busy_why", { what: jobWords(job) });
    banner.textContent = T("state_working", { what: jobWords(job) });
  }
}

function onJob(d) {
  const starting = d.state === "running" && (!job || job.id !== d.id);
  if (d.state !== "running") lastDone = Math.max(lastDone, d.id);
  else if (d.id <= lastDone) return;  // an old job's event, replayed
  setJob(d);
  if (d.state !== "running") return;
  if (starting && (d.action === "bring" || d.action === "surprise-bring")) clearRun();
  if (d.action === "teach") say(catalog.sim ? T("looking") : T("teaching"));
  else if (d.action === "bring") say(d.chosen ? T("bringing_named", { name: d.chosen.breakfast }) : (d.inputs.name ? T("bringing_named", { name: d.inputs.name }) : T("bringing_least")));
  else if (d.action === "surprise-bring") say(T("bringing_surprise"));
  else if (d.action === "surprise") say(T("thinking"));
}

// -- actions ------------------------------------------------------------------------------------------
async function teach() {
  const items = chosenItems();
  if (!items.length && !$("picker").open) {  // the picker opens for Teach only
    $("picker").open = true;
    say(T("choose_items"));
    $("picker-summary").focus();
    return;
  }
  say(catalog.sim ? T("looking") : T("teaching"));
  await post("/api/teach", "teach", { name: $("name").value.trim(), items });
}

async function bring() {
  const name = $("name").value.trim();
  clearRun();
  say(name ? T("bringing_named", { name }) : T("bringing_least"));
  await post("/api/bring", "bring", { name });
}

function clearRun() {
  $("result").replaceChildren();
  $("table-figure").hidden = true;
}

function reasonWords(reason) {
  if (reason === "requested") return T("reason_requested");
  if (reason === "least-eaten") return T("reason_least");
  if (reason === "surprise") return T("reason_surprise");
  return reason;
}

function showServed(doc) {
  const box = $("result");
  box.replaceChildren();
  box.append(el("h3", T("day_heading", { day: doc.day, name: doc.breakfast, why: reasonWords(doc.reason) })));
  if (doc.objects) {
    box.append(el("p", doc.correct ? T("set_correctly") : T("set_wrongly"), doc.correct ? "ok-cell" : "bad-cell"));
    const wrap = el("div", null, "outcome-wrap");
    const t = el("table"); t.id = "outcome";
    const head = el("tr");
    for (const h of ["col_object", "col_result", "col_pe", "col_me", "col_ge", "col_note"]) { const th = el("th", T(h)); th.scope = "col"; head.append(th); }
    t.append(head);
    for (const o of doc.objects) {
      const fine = !(o.pe || o.me || o.ge);
      const result = o.user_fetch ? T("you_fetch") : (fine ? T("on_table") : T("went_wrong"));
      const tr = el("tr");
      tr.append(el("td", words(o.item)), el("td", result, fine ? "ok-cell" : "bad-cell"),
                el("td", o.pe ? T("yes") : T("no")), el("td", o.me ? T("yes") : T("no")), el("td", o.ge ? T("yes") : T("no")),
                el("td", o.note || ""));
      t.append(tr);
    }
    wrap.append(t);
    box.append(wrap);
    $("progress").max = doc.objects.length; $("progress").value = doc.objects.length;
    $("progress-text").textContent = T("progress_text", { done: doc.objects.length, of: doc.objects.length });
    say(T("done", { name: doc.breakfast }), "ok");
  } else {
    box.append(el("p", T("plan_heading")));
    const ol = el("ol"); ol.id = "plan";
    for (const s of doc.plan) ol.append(el("li", describeStep(s)));
    box.append(ol);
    say(T("planned", { name: doc.breakfast, day: doc.day }), "ok");
  }
}

function describeStep(s) {
  if (s.action === "navigate") return T("step_navigate", { table: s.table });
  if (s.action === "place") return T("step_place", { object: words(s.object), slot: s.slot, table: s.table });
  return T(s.table ? "step_other_table" : "step_other", { action: s.action, object: s.object ? words(s.object) : "", table: s.table });
}

async function surprise() {
  say(T("thinking"));
  await post("/api/surprise", "surprise", {});
}

function storyLine(part) {
  if (part.kind === "like") {
    const f = { name: part.breakfast, added: list(part.added), dropped: list(part.dropped) };
    if (part.added.length && part.dropped.length) return T("story_like_both", f);
    if (part.added.length) return T("story_like_added", f);
    if (part.dropped.length) return T("story_like_dropped", f);
    return null;
  }
  if (part.kind === "needs") return T(part.added.length > 1 ? "story_needs_many" : "story_needs_one", { added: list(part.added), food: words(part.food) });
  if (part.kind === "valid") return T("story_valid");
  return null;
}

// the surprise on show: its items and why, in the participant's own food words
function showSurprise(doc) {
  $("surprise-items").textContent = doc.items.map(words).join(", ");
  $("surprise-items").dataset.items = doc.items.join(",");
  const ul = $("surprise-why");
  ul.replaceChildren();
  const lines = (doc.story || []).map(storyLine).filter((l) => l);
  if (!lines.length && doc.story) lines.push(T("story_none"));
  for (const line of lines) ul.append(el("li", line));
  if ($("surprise-items").dataset.shown !== doc.items.join(",")) $("surprise-name").value = "";
  $("surprise-items").dataset.shown = doc.items.join(",");
  $("surprise-panel").hidden = false;
}

// the heading takes the focus: the items and why stay in view, its buttons one Tab away
function focusSurprise() {
  $("surprise-heading").focus({ preventScroll: true });
  $("surprise-why").scrollIntoView({ block: "nearest" });  // why in view, then its heading and items above it
  $("surprise-heading").scrollIntoView({ block: "nearest" });
}

function showPending(s) {
  if (!s) { $("surprise-panel").hidden = true; return; }
  if ($("surprise-items").dataset.items !== s.items.join(",") || !$("surprise-why").children.length) showSurprise(s);
}

async function surpriseBring() {
  clearRun();
  say(T("bringing_surprise"));
  await post("/api/surprise/bring", "surprise-bring", {});
}

async function surpriseAccept() {
  const name = $("surprise-name").value.trim();
  await post("/api/surprise/accept", "accept", name ? { name } : {});
}

async function surpriseReject() {
  await post("/api/surprise/reject", "reject", {});
}

// -- live view ----------------------------------------------------------------------------------------
function showFrame(jpeg, doc) {
  const img = $("head");
  img.src = "data:image/jpeg;base64," + jpeg;
  img.alt = doc && doc.sim_time !== undefined ? T("head_alt_at", { t: doc.sim_time }) : T("head_alt");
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
    const label = words(d.label) + " " + d.score.toFixed(2);
    const tw = g.measureText(label).width + 8, th = doc.h / 22;
    g.fillStyle = "#00ff66";
    g.fillRect(x, Math.max(0, y - th), tw, th);
    g.fillStyle = "#000";
    g.fillText(label, x + 4, Math.max(th - 4, y - 4));
    names.push(d.label);
  }
  $("boxes").dataset.labels = names.join(",");
  $("head").alt = T("head_alt_sees", { names: names.map(words).join(", ") || T("nothing") });
}

function connect() {
  const es = new EventSource("/api/events");
  es.addEventListener("state", (e) => applyState(JSON.parse(e.data)));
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
    $("room").alt = d.sim_time !== null ? T("room_alt_at", { t: d.sim_time.toFixed(1) }) : T("room_alt");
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
    $("progress-text").textContent = d.object ? T("progress_text_object", { done: d.done, of: d.of, object: words(d.object) })
      : T("progress_text", { done: d.done, of: d.of });
  });
  es.addEventListener("table", (e) => {
    $("table").src = "data:image/jpeg;base64," + JSON.parse(e.data).jpeg;
    $("table-figure").hidden = false;
  });
  es.addEventListener("job", (e) => onJob(JSON.parse(e.data)));
}

async function start() {
  $("teach").addEventListener("click", teach);
  $("bring").addEventListener("click", bring);
  $("surprise").addEventListener("click", surprise);
  $("surprise-bring").addEventListener("click", surpriseBring);
  $("surprise-accept").addEventListener("click", surpriseAccept);
  $("surprise-reject").addEventListener("click", surpriseReject);
  $("progress-text").textContent = T("progress_text", { done: 0, of: 0 });
  try {
    const [cat, st] = await Promise.all([getJSON("/api/catalog"), getJSON("/api/state")]);
    catalog = cat;
    renderItems();
    $("picker-legend").textContent = cat.sim ? T("picker_legend_sim") : T("picker_legend");
    applyState(st);
    if (st.job && st.job.state === "running") onJob(st.job);
    connect();
  } catch (e) {
    say(T("cannot_load", { error: e.message }), "error");
  }
  window.breakfastReadyMs = performance.now();
  document.body.dataset.ready = "1";
}

start();
