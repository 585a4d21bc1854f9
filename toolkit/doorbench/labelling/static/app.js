// doorbench label: the page. Plain JS, no build step. Labels' text goes into the DOM only
// through textContent and input values (never innerHTML); every change is saved at once
// and shown as saved only when the server has it on disk.
"use strict";

const S = {
  camera: null, frames: [], pos: 0, index: null, labelled: false, labelledSet: new Set(),
  doors: [], proposals: [], carried: [], nextId: "door1", rev: {}, selected: null,
  drawing: null, drag: null, undo: [], redo: [], queue: Promise.resolve(), busy: 0,
  errorFrames: new Set(), scale: 1, token: 0, proposalsOn: true, info: null,
};
const $ = (id) => document.getElementById(id);
const img = new Image();
const PARTS = ["post", "post", "lintel"];
const STATES = ["closed", "open", "ajar"];

// ---- small helpers ----------------------------------------------------------------------
function busy(delta) { S.busy += delta; document.body.dataset.busy = String(S.busy); }
function status(state, text) { const el = $("status"); el.dataset.state = state; el.textContent = text; }
function hint(text) { $("hint").textContent = text || ""; }
const copy = (x) => JSON.parse(JSON.stringify(x));
function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "text") e.textContent = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.appendChild(c);
  return e;
}
async function api(path, options) {
  busy(+1);
  try {
    const r = await fetch(path, options);
    const body = await r.json();
    return { ok: r.ok, status: r.status, body };
  } finally { busy(-1); }
}

// ---- geometry (image pixels; the camera's centre is (cx, cy)) ---------------------------
const angleOf = (u, v) => Math.atan2(v - S.camera.cy, u - S.camera.cx);
const radiusOf = (u, v) => Math.hypot(u - S.camera.cx, v - S.camera.cy);
const at = (a, r) => [S.camera.cx + r * Math.cos(a), S.camera.cy + r * Math.sin(a)];
function meanAngle(a, b) { return Math.atan2(Math.sin(a) + Math.sin(b), Math.cos(a) + Math.cos(b)); }
function angleDiff(a, b) { return Math.abs(Math.atan2(Math.sin(a - b), Math.cos(a - b))); }
// a post on the radial line through the centre: both ends at the mean of their angles
function radial(seg) {
  const a = meanAngle(angleOf(seg[0], seg[1]), angleOf(seg[2], seg[3]));
  return [...at(a, radiusOf(seg[0], seg[1])), ...at(a, radiusOf(seg[2], seg[3]))];
}
function doorAngle(d) {
  const posts = d.post_segment.filter((s) => s);
  const segs = posts.length ? posts : d.lintel_segment ? [d.lintel_segment] : [];
  let x = 0, y = 0;
  for (const s of segs) for (const k of [0, 2]) { const a = angleOf(s[k], s[k + 1]); x += Math.cos(a); y += Math.sin(a); }
  return Math.atan2(y, x);
}
function distToSeg(p, s) {
  const [x0, y0, x1, y1] = s; const dx = x1 - x0, dy = y1 - y0;
  const t = Math.max(0, Math.min(1, ((p[0] - x0) * dx + (p[1] - y0) * dy) / (dx * dx + dy * dy || 1)));
  return Math.hypot(p[0] - x0 - t * dx, p[1] - y0 - t * dy);
}
// what the page sends: the clicks and what the labeller said; the server derives the rest
function clean(d) {
  return {
    id: d.id, post_segment: d.post_segment, post_visible: d.post_segment.map((s) => s !== null),
    post_double: d.post_double, lintel_segment: d.lintel_segment,
    lintel_visible: d.lintel_segment !== null, lintel_double: d.lintel_double,
    double_door: d.double_door, state: d.state, open_angle: d.open_angle,
    distance: d.distance, contrast: d.contrast,
  };
}
function newDoor(posts, lintel, id) {
  return { id, post_segment: posts, post_double: [false, false], lintel_segment: lintel,
    lintel_double: false, double_door: false, state: "closed", open_angle: null,
    distance: null, contrast: null };
}

// ---- saving: one at a time, in order; "saved" only once the server has it on disk ------
function snapshot() {
  return { labelled: S.labelled, doors: copy(S.doors), proposals: copy(S.proposals) };
}
function apply(state) {
  S.labelled = state.labelled; S.doors = copy(state.doors); S.proposals = copy(state.proposals);
  if (S.selected && !(S.selected.kind === "door" ? S.doors : S.proposals)[S.selected.i]) S.selected = null;
}
function save(index, state) {
  const body = JSON.stringify({ revision: S.rev[index] || "none", labelled: state.labelled,
    doors: state.doors.map(clean) });
  S.queue = S.queue.then(async () => {
    status("saving", "saving…");
    const r = await api(`/api/frames/${index}/labels`, { method: "PUT",
      headers: { "content-type": "application/json" }, body });
    if (!r.ok) {
      status("error", `not saved: ${r.body.error || r.status}`);
      if (r.status === 409 && S.index === index) { S.rev[index] = undefined; reload(index); }
      return;
    }
    S.rev[index] = r.body.revision;
    S.labelledSet = new Set(r.body.labelled_frames);
    showProgress(r.body.progress);
    if (S.index === index) { S.doors = r.body.doors; S.labelled = r.body.labelled; render(); }
    status("saved", `saved ${new Date().toLocaleTimeString()}`);
    scheduleErrors();
  });
  return S.queue;
}
// one change of the current frame: undoable, saved at once unless it is page state only
function change(mutate, { persist = true, before = null } = {}) {
  const b = before || snapshot();
  mutate();
  if (persist) S.labelled = true;
  const a = snapshot();
  S.undo.push({ index: S.index, before: b, after: a, persist });
  S.redo = [];
  render();
  if (persist) save(S.index, a);
}
async function step(from, to) {
  const entry = from.pop();
  if (!entry) { hint("nothing to " + (from === S.undo ? "undo" : "redo")); return; }
  if (entry.index !== S.index) await go(S.frames.indexOf(entry.index));
  const state = from === S.undo ? entry.before : entry.after;
  apply(state);
  to.push(entry);
  render();
  if (entry.persist) save(entry.index, state);
}

// ---- frames ----------------------------------------------------------------------------
async function go(pos) {
  if (pos < 0 || pos >= S.frames.length) return;
  S.pos = pos; S.drawing = null; S.selected = null;
  await reload(S.frames[pos]);
}
async function reload(index) {
  const token = ++S.token;
  busy(+1);
  try {
    await S.queue; // a frame is read after every save of it has landed
    const r = await api(`/api/frames/${index}`);
    if (token !== S.token) return;
    if (!r.ok) { status("error", r.body.error); return; }
    const f = r.body;
    S.index = f.index; S.labelled = f.labelled; S.doors = f.doors; S.rev[f.index] = f.revision;
    S.proposals = f.proposals; S.carried = f.carried; S.nextId = f.next_id;
    await new Promise((resolve) => {
      img.onload = resolve; img.onerror = resolve; img.src = `/api/frames/${index}/image.png`;
    });
    if (token !== S.token) return;
    S.info = f;
    $("proposal-note").textContent = !S.proposalsOn ? "(off)" :
      f.previous === null ? "(detector)" : `(detector, frame ${f.previous} carried over)`;
    document.body.dataset.frame = String(f.index);
    render();
  } finally { busy(-1); }
}
function nextUnlabelled() {
  for (let k = 1; k <= S.frames.length; k++) {
    const pos = (S.pos + k) % S.frames.length;
    if (!S.labelledSet.has(S.frames[pos])) return go(pos);
  }
  hint("every frame is labelled");
}

// ---- actions ---------------------------------------------------------------------------
function freshId() {
  const used = new Set([...S.doors, ...S.proposals.map((p) => p.door)].map((d) => d.id));
  let n = parseInt(S.nextId.slice(4), 10) || 1;
  while (used.has(`door${n}`)) n++;
  return `door${n}`;
}
function acceptDoor(p) {
  const d = copy(p.door);
  d.post_segment = d.post_segment.map((s) => (s ? radial(s) : null));
  return d;
}
function accept(i) {
  if (!S.proposals[i]) { hint("no proposal to accept"); return; }
  change(() => { S.doors.push(acceptDoor(S.proposals.splice(i, 1)[0])); S.selected = { kind: "door", i: S.doors.length - 1 }; });
}
function acceptAll() {
  change(() => { S.doors.push(...S.proposals.map(acceptDoor)); S.proposals = []; S.selected = null; });
}
function reject(i) {
  if (!S.proposals[i]) return;
  change(() => { S.proposals.splice(i, 1); S.selected = null; }, { persist: false });
}
function removeDoor(i) { change(() => { S.doors.splice(i, 1); S.selected = null; }); }
function setField(i, fn) { if (S.doors[i]) change(() => fn(S.doors[i])); }
const cycle = (v) => (v === false ? true : v === true ? null : false);
function selectedDoor() {
  if (S.selected && S.selected.kind === "door") return S.selected.i;
  hint("select a door first (Tab, or click it)");
  return null;
}
function startDrawing() { S.drawing = { parts: [], clicks: [] }; S.selected = null; render(); }
function drawClick(p) {
  const d = S.drawing;
  d.clicks.push(p);
  if (d.clicks.length === 2) {
    const seg = [...d.clicks[0], ...d.clicks[1]];
    d.parts.push(PARTS[d.parts.length] === "post" ? radial(seg) : seg);
    d.clicks = [];
  }
  if (d.parts.length === 3) finishDrawing(); else render();
}
function skipPart() {
  S.drawing.clicks = []; S.drawing.parts.push(null);
  if (S.drawing.parts.length === 3) finishDrawing(); else render();
}
function finishDrawing() {
  const d = S.drawing;
  S.drawing = null;
  while (d.parts.length < 3) d.parts.push(null);
  if (d.parts.every((x) => x === null)) { render(); return; }
  const door = newDoor([d.parts[0], d.parts[1]], d.parts[2], null);
  // the door id carries over from the last labelled frame's door nearest in bearing
  const a = doorAngle(door);
  let best = null;
  for (const c of S.carried) {
    const e = angleDiff(doorAngle(c), a);
    if (e < (6 * Math.PI) / 180 && !S.doors.some((x) => x.id === c.id) && (!best || e < best.e)) best = { c, e };
  }
  change(() => {
    if (best) {
      door.id = best.c.id; door.state = best.c.state; door.double_door = best.c.double_door;
      S.proposals = S.proposals.filter((p) => p.door.id !== best.c.id);
    } else door.id = freshId();
    S.doors.push(door);
    S.selected = { kind: "door", i: S.doors.length - 1 };
  });
}

// ---- mouse -----------------------------------------------------------------------------
function imagePoint(ev) {
  const r = $("frame").getBoundingClientRect();
  return [(ev.clientX - r.left) / S.scale, (ev.clientY - r.top) / S.scale];
}
function parts(d) {
  return [["post_segment", 0], ["post_segment", 1], ["lintel_segment", null]].map(([f, k]) => ({
    f, k, seg: k === null ? d[f] : d[f][k] }));
}
function hit(p) {
  const near = 8 / S.scale;
  for (const [kind, list] of [["door", S.doors], ["proposal", S.proposals.map((x) => x.door)]]) {
    for (let i = 0; i < list.length; i++) {
      for (const part of parts(list[i])) {
        if (!part.seg) continue;
        for (const end of [0, 2]) {
          if (Math.hypot(p[0] - part.seg[end], p[1] - part.seg[end + 1]) < near) return { kind, i, part, end };
        }
      }
    }
  }
  for (const [kind, list] of [["door", S.doors], ["proposal", S.proposals.map((x) => x.door)]]) {
    for (let i = 0; i < list.length; i++) {
      if (parts(list[i]).some((part) => part.seg && distToSeg(p, part.seg) < near)) return { kind, i };
    }
  }
  return null;
}
function dragTo(p) {
  const { kind, i, part, end } = S.drag.target;
  const door = kind === "door" ? S.doors[i] : S.proposals[i].door;
  const seg = part.k === null ? door[part.f] : door[part.f][part.k];
  if (part.f === "post_segment") {
    const a = angleOf(p[0], p[1]);
    const other = end === 0 ? 2 : 0;
    const moved = at(a, radiusOf(p[0], p[1])), kept = at(a, radiusOf(seg[other], seg[other + 1]));
    const next = end === 0 ? [...moved, ...kept] : [...kept, ...moved];
    door.post_segment[part.k] = next;
  } else { seg[end] = p[0]; seg[end + 1] = p[1]; }
}
function onMouseDown(ev) {
  $("frame").focus();
  const p = imagePoint(ev);
  if (S.drawing) { drawClick(p); return; }
  const target = hit(p);
  if (!target) { S.selected = null; render(); return; }
  S.selected = { kind: target.kind, i: target.i };
  if (target.part) S.drag = { target, before: snapshot(), moved: false };
  render();
}
function onMouseMove(ev) {
  if (!S.drag) return;
  S.drag.moved = true; dragTo(imagePoint(ev)); render();
}
function onMouseUp() {
  const drag = S.drag;
  S.drag = null;
  if (!drag || !drag.moved) return;
  const { kind, i } = drag.target;
  // adjusting a proposal accepts it as adjusted
  change(() => {
    if (kind === "proposal") { S.doors.push(acceptDoor(S.proposals.splice(i, 1)[0])); S.selected = { kind: "door", i: S.doors.length - 1 }; }
  }, { before: drag.before });
}

// ---- keyboard --------------------------------------------------------------------------
function onKey(ev) {
  if (ev.target instanceof HTMLInputElement || ev.target instanceof HTMLSelectElement) return;
  const k = ev.key, ctrl = ev.ctrlKey || ev.metaKey;
  if (ctrl && (k === "z" || k === "Z")) { ev.preventDefault(); (ev.shiftKey ? step(S.redo, S.undo) : step(S.undo, S.redo)); return; }
  if (ctrl && k === "y") { ev.preventDefault(); step(S.redo, S.undo); return; }
  if (ctrl || ev.altKey) return;
  if (S.drawing) {
    if (k === "s") skipPart();
    else if (k === "Enter") finishDrawing();
    else if (k === "Escape") { S.drawing = null; render(); }
    else return;
    ev.preventDefault(); return;
  }
  const sel = S.selected;
  const actions = {
    ArrowRight: () => go(S.pos + 1), ".": () => go(S.pos + 1),
    ArrowLeft: () => go(S.pos - 1), ",": () => go(S.pos - 1),
    n: nextUnlabelled, Enter: acceptAll, p: startDrawing,
    a: () => accept(sel && sel.kind === "proposal" ? sel.i : 0),
    x: () => (sel && sel.kind === "door" ? removeDoor(sel.i) : reject(sel ? sel.i : 0)),
    Delete: () => (sel && sel.kind === "door" ? removeDoor(sel.i) : reject(sel ? sel.i : 0)),
    Tab: () => {
      const all = [...S.proposals.map((_, i) => ({ kind: "proposal", i })), ...S.doors.map((_, i) => ({ kind: "door", i }))];
      if (!all.length) return;
      const at = sel ? all.findIndex((x) => x.kind === sel.kind && x.i === sel.i) : -1;
      S.selected = all[(at + (ev.shiftKey ? all.length - 1 : 1)) % all.length]; render();
    },
    z: () => step(S.undo, S.redo), y: () => step(S.redo, S.undo),
    1: () => state("closed"), 2: () => state("open"), 3: () => state("ajar"), 0: () => state(null),
    b: () => flag((d) => { d.double_door = cycle(d.double_door); }),
    j: () => flag((d) => { d.post_double[0] = cycle(d.post_double[0]); }),
    k: () => flag((d) => { d.post_double[1] = cycle(d.post_double[1]); }),
    l: () => flag((d) => { d.lintel_double = cycle(d.lintel_double); }),
    Escape: () => { S.selected = null; render(); },
  };
  if (!(k in actions)) return;
  ev.preventDefault();
  actions[k]();
}
function state(value) {
  const i = selectedDoor();
  if (i !== null) setField(i, (d) => { d.state = value; d.open_angle = null; });
}
function flag(fn) { const i = selectedDoor(); if (i !== null) setField(i, fn); }

// ---- drawing the frame -----------------------------------------------------------------
const COLOURS = { closed: "#4aa3ff", open: "#5fd35f", ajar: "#ffa53d", null: "#b0b0b0" };
function drawDoor(ctx, d, style) {
  const s = S.scale;
  ctx.save();
  ctx.lineWidth = style.selected ? 4 : 2.5;
  ctx.strokeStyle = style.colour;
  ctx.setLineDash(style.dashed ? [7, 5] : []);
  for (const part of parts(d)) {
    if (!part.seg) continue;
    const [u0, v0, u1, v1] = part.seg.map((x) => x * s);
    ctx.beginPath(); ctx.moveTo(u0, v0); ctx.lineTo(u1, v1); ctx.stroke();
    ctx.setLineDash([]);
    for (const [u, v] of [[u0, v0], [u1, v1]]) { ctx.beginPath(); ctx.arc(u, v, 3.5, 0, 2 * Math.PI); ctx.fillStyle = style.colour; ctx.fill(); }
    ctx.setLineDash(style.dashed ? [7, 5] : []);
  }
  const anchor = d.lintel_segment || d.post_segment.find((x) => x);
  if (anchor) {
    ctx.font = "13px system-ui"; ctx.fillStyle = style.colour;
    ctx.fillText(d.id + (style.dashed ? "?" : ""), anchor[0] * s + 6, anchor[1] * s - 6);
  }
  ctx.restore();
}
function renderTitle() {
  const f = S.info;
  if (!f) return;
  $("frame-title").textContent =
    `frame ${f.index} (${S.pos + 1}/${S.frames.length}) · ${f.sequence}` +
    (S.labelled ? " · labelled" : " · not labelled") + (f.odometry ? "" : " · no odometry");
}
function render() {
  renderTitle();
  const c = $("frame"), ctx = c.getContext("2d"), s = S.scale;
  ctx.clearRect(0, 0, c.width, c.height);
  if (img.complete && img.naturalWidth) ctx.drawImage(img, 0, 0, c.width, c.height);
  const sel = S.selected || {};
  S.proposals.forEach((p, i) => drawDoor(ctx, p.door, { dashed: true, selected: sel.kind === "proposal" && sel.i === i,
    colour: p.source === "previous" ? "#5fe0e0" : "#ffe04a" }));
  S.doors.forEach((d, i) => drawDoor(ctx, d, { selected: sel.kind === "door" && sel.i === i, colour: COLOURS[d.state] }));
  if (S.drawing) {
    const d = S.drawing;
    ctx.save(); ctx.strokeStyle = "#ff5cf0"; ctx.fillStyle = "#ff5cf0"; ctx.lineWidth = 2.5;
    for (const seg of d.parts) if (seg) { ctx.beginPath(); ctx.moveTo(seg[0] * s, seg[1] * s); ctx.lineTo(seg[2] * s, seg[3] * s); ctx.stroke(); }
    for (const p of d.clicks) {
      ctx.beginPath(); ctx.arc(p[0] * s, p[1] * s, 4, 0, 2 * Math.PI); ctx.fill();
      if (PARTS[d.parts.length] === "post") { // the radial line the post will snap to
        const a = angleOf(p[0], p[1]); const far = at(a, S.camera.radius);
        ctx.setLineDash([3, 4]); ctx.beginPath(); ctx.moveTo(S.camera.cx * s, S.camera.cy * s); ctx.lineTo(far[0] * s, far[1] * s); ctx.stroke();
      }
    }
    ctx.restore();
    const n = d.parts.length;
    hint(`drawing: click the ends of ${n === 2 ? "the lintel" : `post ${n + 1}`} · s: not visible · Enter: done · Esc: cancel`);
  } else if (!S.labelled) hint(S.proposals.length ? "a accept · x reject · Enter accept all" : "Enter: no door here · p: draw a door");
  else hint("");
  renderLists();
  renderTimeline();
}
function renderTimeline() {
  const c = $("timeline"), ctx = c.getContext("2d"), n = S.frames.length, w = c.width, h = c.height;
  ctx.clearRect(0, 0, w, h);
  S.frames.forEach((index, k) => {
    const x = (k / n) * w, bw = Math.max(1, w / n);
    if (S.labelledSet.has(index)) { ctx.fillStyle = "#2e8b46"; ctx.fillRect(x, 8, bw, h - 8); }
    if (S.errorFrames.has(index)) { ctx.fillStyle = "#d04040"; ctx.fillRect(x, 0, bw, 7); }
  });
  ctx.fillStyle = "#ffffff";
  ctx.fillRect((S.pos / n) * w, 0, Math.max(2, w / n), h);
}

// ---- side panel ------------------------------------------------------------------------
function select(options, value, onchange) {
  const s = el("select", { onchange: () => onchange(JSON.parse(s.value)) });
  for (const [label, v] of options) {
    const o = el("option", { text: label, value: JSON.stringify(v) });
    if (JSON.stringify(v) === JSON.stringify(value)) o.selected = true;
    s.appendChild(o);
  }
  return s;
}
const YES_NO = [["no", false], ["yes", true], ["unknown", null]];
function renderLists() {
  const sel = S.selected || {};
  const plist = $("proposals");
  plist.replaceChildren(...S.proposals.map((p, i) => el("li", { class: sel.kind === "proposal" && sel.i === i ? "selected" : "" },
    el("span", { text: p.door.id + " " }), el("span", { class: "src", text: p.source + " " }),
    el("button", { text: "accept", onclick: () => accept(i) }), el("button", { text: "reject", onclick: () => reject(i) }))));
  if (!S.proposals.length) plist.appendChild(el("li", { class: "src", text: S.proposalsOn ? "none left" : "proposals are off" }));
  const dlist = $("doors");
  dlist.replaceChildren(...S.doors.map((d, i) => {
    const id = el("input", { type: "text", value: d.id });
    id.value = d.id;
    id.addEventListener("change", () => {
      const v = id.value.trim();
      if (!v || S.doors.some((x, j) => j !== i && x.id === v)) { hint("a door id must be non-empty and unique on the frame"); id.value = d.id; return; }
      setField(i, (x) => { x.id = v; });
    });
    const row = (label, control) => [el("span", { text: label }), control];
    return el("li", { class: sel.kind === "door" && sel.i === i ? "selected door-row" : "door-row",
      onclick: (ev) => { if (ev.target.tagName !== "SELECT" && ev.target.tagName !== "INPUT") { S.selected = { kind: "door", i }; render(); } } },
      ...row("id", id),
      ...row("state", select([...STATES.map((s) => [s, s]), ["unknown", null]], d.state, (v) => setField(i, (x) => { x.state = v; x.open_angle = null; }))),
      ...row("double door", select(YES_NO, d.double_door, (v) => setField(i, (x) => { x.double_door = v; }))),
      ...row("post 0 / 1 double", el("span", {}, select(YES_NO, d.post_double[0], (v) => setField(i, (x) => { x.post_double[0] = v; })),
        select(YES_NO, d.post_double[1], (v) => setField(i, (x) => { x.post_double[1] = v; })))),
      ...row("lintel double", select(YES_NO, d.lintel_double, (v) => setField(i, (x) => { x.lintel_double = v; }))),
      ...row("", el("button", { text: "delete door", onclick: () => removeDoor(i) })));
  }));
  if (!S.doors.length) dlist.appendChild(el("li", { class: "src", text: S.labelled ? "labelled: no door" : "not labelled yet" }));
}
function showProgress(progress) {
  $("progress").textContent = progress.map((p) => `${p.sequence}: ${p.labelled}/${p.total}`).join(" · ");
}
let errorsTimer = null;
function scheduleErrors() { clearTimeout(errorsTimer); errorsTimer = setTimeout(loadErrors, 600); }
async function loadErrors() {
  if (!S.proposalsOn) { $("error-summary").textContent = "needs the detector (proposals are off)"; return; }
  const r = await api("/api/errors");
  if (!r.ok) return;
  const e = r.body;
  $("error-summary").textContent =
    `${e.frames.length} labelled frame(s): ${e.found} found, ${e.false} false, ${e.missed} missed (tolerance ${e.tolerance_deg}°)`;
  const bad = e.frames.filter((f) => f.false.length || f.missed.length);
  S.errorFrames = new Set(bad.map((f) => f.index));
  $("errors").replaceChildren(...bad.map((f) => el("li", { class: "error-row", onclick: () => go(S.frames.indexOf(f.index)) },
    el("span", { text: `frame ${f.index}: ` }),
    el("span", { text: [f.false.length ? `${f.false.length} false (pattern ${f.false.map((x) => x.pattern).join(", ")})` : "",
      f.missed.length ? `missed ${f.missed.join(", ")}` : ""].filter((x) => x).join(" · ") }))));
  renderTimeline();
}

// ---- start -----------------------------------------------------------------------------
async function start() {
  const r = await api("/api/session");
  const s = r.body;
  S.camera = s.camera; S.frames = s.frames; S.labelledSet = new Set(s.labelled); S.proposalsOn = s.proposals;
  $("recording").textContent = `${s.recording} → ${s.labels}`;
  showProgress(s.progress);
  const avail = Math.min(window.innerWidth - 460, window.innerHeight - 130);
  S.scale = Math.max(1, Math.min(3, avail / S.camera.width));
  const c = $("frame");
  c.width = Math.round(S.camera.width * S.scale); c.height = Math.round(S.camera.height * S.scale);
  S.scale = c.width / S.camera.width;
  $("timeline").width = c.width;
  c.addEventListener("mousedown", onMouseDown);
  window.addEventListener("mousemove", (ev) => { if (S.drag) onMouseMove(ev); });
  window.addEventListener("mouseup", onMouseUp);
  document.addEventListener("keydown", onKey);
  const tl = $("timeline");
  let scrubbing = false;
  const posAt = (ev) => Math.max(0, Math.min(S.frames.length - 1, Math.floor(((ev.clientX - tl.getBoundingClientRect().left) / tl.width) * S.frames.length)));
  tl.addEventListener("mousedown", (ev) => { scrubbing = true; S.pos = posAt(ev); img.src = `/api/frames/${S.frames[S.pos]}/image.png`; renderTimeline(); });
  window.addEventListener("mousemove", (ev) => { if (scrubbing) { S.pos = posAt(ev); img.src = `/api/frames/${S.frames[S.pos]}/image.png`; renderTimeline(); } });
  window.addEventListener("mouseup", () => { if (scrubbing) { scrubbing = false; go(S.pos); } });
  img.addEventListener("load", () => { if (scrubbing) render(); });
  for (const [id, fn] of [["prev", () => go(S.pos - 1)], ["next", () => go(S.pos + 1)], ["next-unlabelled", nextUnlabelled],
    ["accept-all", acceptAll], ["draw", startDrawing], ["undo", () => step(S.undo, S.redo)], ["redo", () => step(S.redo, S.undo)],
    ["refresh-errors", loadErrors]]) $(id).addEventListener("click", (ev) => { ev.currentTarget.blur(); fn(); });
  status("idle", "ready");
  await go(0);
  c.focus();
  loadErrors();
}
start();
