// refplan's web GUI: draws the state the server pushes (server-sent events on /events)
// and posts the user's choices. It decides nothing: every menu, plan and message comes
// from the server, which has them from the bus.
"use strict";

const $ = (id) => document.getElementById(id);
let state = null; // the last state pushed
let drawn = {}; // what each part was last drawn from (redrawn only when it changes)
let digits = ""; // a number being typed
let submitting = false; // a submit is on its way to the server

const KEY_OF_KIND = { back: "b", any: "a", other: "o" };

function el(tag, attributes, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes || {})) {
    if (name === "class") node.className = value;
    else if (name.startsWith("data-")) node.setAttribute(name, value);
    else node[name] = value;
  }
  for (const child of children) {
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

function once(part, data, draw) {
  const text = JSON.stringify(data);
  if (drawn[part] === text) return;
  drawn[part] = text;
  draw(data);
}

// --- drawing ------------------------------------------------------------------------------

function drawMenu(menu) {
  const box = $("menu");
  const focused = document.activeElement && document.activeElement.dataset.index;
  box.replaceChildren();
  if (!menu) {
    $("goal").textContent = "no menu: is the goals service running?";
    $("submit").disabled = true;
    return;
  }
  box.dataset.seq = String(menu.seq);
  $("goal").textContent = menu.title;
  $("goal").classList.toggle("complete", menu.complete);
  // The planner's check of the goal: submittable only once it has answered.
  const verdict = menu.verdict;
  $("verdict").textContent = verdict ? verdict.text : "";
  $("verdict").className = verdict ? `verdict ${verdict.status}` : "verdict";
  // The button keeps its place (disabled, not hidden), so the second click of a double
  // click never lands on an entry of the fresh menu that replaces a submitted goal.
  $("submit").disabled = !menu.submittable || submitting;
  menu.entries.forEach((entry, index) => {
    const key = KEY_OF_KIND[entry.kind] || String(index);
    const counted = ["refine", "other", "any"].includes(entry.kind);
    const button = el(
      "button",
      { class: `entry ${entry.kind}${entry.impossible ? " impossible" : ""}`,
        "data-index": String(index), "data-key": entry.key, type: "button",
        title: entry.impossible ? `impossible: ${entry.impossible}` : `${entry.label} (key ${key})` },
      el("kbd", {}, key),
      el("span", { class: "words" }, entry.label),
      counted ? el("span", { class: "count" }, `${entry.count}`) : "",
      entry.impossible ? el("span", { class: "impossible-mark" }, "impossible") : "",
    );
    button.disabled = Boolean(entry.impossible);
    button.addEventListener("click", (event) => { if (!repeated(event)) choose(entry.key); });
    box.append(button);
  });
  const again = focused !== undefined && box.querySelector(`[data-index="${focused}"]`);
  if (menu.submittable) $("submit").focus();
  else (again || box.querySelector("button"))?.focus();
}

function drawRun(run) {
  const box = $("run");
  box.replaceChildren();
  $("cancel").disabled = !run || run.status !== "running";
  if (!run) {
    box.append(el("p", { class: "dim" }, "no goal yet"));
    return;
  }
  box.append(
    el("p", { class: `goal-status ${run.status}` },
      el("strong", {}, `${run.goal_id}: ${run.status}`),
      run.detail ? ` — ${run.detail}` : ""),
    el("p", { class: "sentence" }, run.sentence),
  );
  run.plans.forEach((plan) => {
    const steps = el("ol", { class: "steps" });
    for (const step of plan.steps) {
      steps.append(el("li", { class: `step ${step.status}`, "data-status": step.status },
        el("span", { class: "mark" }, { pending: "·", running: "▶", done: "✓", failed: "✗" }[step.status]),
        el("span", {}, step.text),
        step.detail ? el("span", { class: "detail" }, ` — ${step.detail}`) : ""));
    }
    const block = el("div", { class: `plan ${plan.replaced ? "replaced" : "current"}` },
      el("p", { class: "plan-head" }, `plan ${plan.plan_id} (kb revision ${plan.revision})`), steps);
    if (plan.replaced) block.append(el("p", { class: "replan" }, `replanned: ${plan.replaced}`));
    box.append(block);
  });
}

function drawNotices(notices) {
  $("notices").replaceChildren(
    ...notices.slice(-3).reverse().map((n) => el("li", { class: `notice ${n.level}` }, n.text)));
}

function drawChanges(changes) {
  $("changes").replaceChildren(...changes.slice().reverse().map((c) => el("li", {}, c)));
}

function drawCameras(cameras) {
  const box = $("cameras");
  const names = Object.keys(cameras).sort();
  if (!names.length) {
    box.replaceChildren(el("p", { class: "dim" }, "no camera on this system"));
    return;
  }
  if (box.querySelector("p.dim")) box.replaceChildren();
  for (const name of names) {
    const camera = cameras[name];
    let figure = box.querySelector(`figure[data-camera="${name}"]`);
    if (!figure) {
      const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
      figure = el("figure", { "data-camera": name },
        el("div", { class: "frame" }, el("img", { alt: `camera ${name}` }), svg),
        el("figcaption", {}, ""));
      box.append(figure);
    }
    const img = figure.querySelector("img");
    const source = `/camera/${encodeURIComponent(name)}.jpg?step=${camera.step}`;
    if (img.getAttribute("src") !== source) img.setAttribute("src", source);
    const svg = figure.querySelector("svg");
    svg.setAttribute("viewBox", `0 0 ${camera.width} ${camera.height}`);
    svg.replaceChildren(...camera.markers.flatMap((m) => outline(m)));
    const seen = camera.markers.map((m) => m.object).join(", ");
    figure.querySelector("figcaption").textContent =
      `${name}, step ${camera.step}` + (seen ? ` — markers: ${seen}` : "");
  }
}

function outline(marker) {
  const ns = "http://www.w3.org/2000/svg";
  const rect = document.createElementNS(ns, "rect");
  const side = 2 * marker.half;
  Object.entries({ x: marker.u - marker.half, y: marker.v - marker.half, width: side,
    height: side, class: "marker" }).forEach(([k, v]) => rect.setAttribute(k, v));
  const label = document.createElementNS(ns, "text");
  label.setAttribute("x", marker.u - marker.half);
  label.setAttribute("y", marker.v - marker.half - 4);
  label.setAttribute("class", "marker-label");
  label.textContent = marker.object;
  return [rect, label];
}

function draw(next) {
  state = next;
  $("status").textContent = next.status + (next.revision >= 0 ? `, kb revision ${next.revision}` : "");
  once("menu", next.menu, drawMenu);
  once("run", next.run, drawRun);
  once("notices", next.notices, drawNotices);
  once("changes", next.changes, drawChanges);
  drawCameras(next.cameras);
}

// --- requests -----------------------------------------------------------------------------

function answer(text) {
  $("answer").textContent = text;
  $("answer").hidden = !text;
}

async function post(action, body) {
  const menu = state && state.menu;
  const payload = menu ? { seq: menu.seq, session: menu.session, ...body } : body;
  try {
    const reply = await fetch(`/api/${action}`, {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify(payload),
    });
    const data = await reply.json();
    answer(reply.ok ? "" : data.notice);
  } catch (error) {
    answer(`refplan ui does not answer (${error.message}): is it still running?`);
  }
}

// The second click of a double click (detail 2) may land on the menu that the first
// click's answer drew, on whatever entry is now under the pointer: it counts as nothing,
// however fast the answer came. (Keys give detail 0.)
function repeated(event) { return event.detail > 1; }

function choose(key) { post("choose", { key }); }
function back() { post("back", {}); }
async function submit() {
  if (submitting) return; // one goal per click, however fast the clicks come
  submitting = true;
  $("submit").disabled = true;
  try {
    await post("submit", {});
  } finally {
    submitting = false;
    $("submit").disabled = !(state && state.menu && state.menu.submittable);
  }
}
function cancel() { post("cancel", {}); }

function control(kind) {
  const entry = state && state.menu && state.menu.entries.find((e) => e.kind === kind);
  if (entry) choose(entry.key);
  else answer(`this menu has no '${kind}'`);
}

function byNumber(digit) {
  const entries = (state && state.menu && state.menu.entries) || [];
  let typed = digits + digit;
  if (Number(typed) >= entries.length) typed = digit;
  const index = Number(typed);
  if (index >= entries.length) {
    digits = "";
    answer(`no entry ${index} on this menu`);
    return;
  }
  $("menu").querySelector(`[data-index="${index}"]`)?.focus();
  if (index === 0 || index * 10 >= entries.length) { // no longer number starts so
    digits = "";
    choose(entries[index].key);
  } else {
    digits = typed;
  }
}

function moveFocus(step) {
  const buttons = [...document.querySelectorAll("#submit-row button:not(:disabled), #menu button")];
  if (!buttons.length) return;
  const at = buttons.indexOf(document.activeElement);
  const next = at < 0 ? 0 : (at + step + buttons.length) % buttons.length;
  buttons[next].focus();
}

document.addEventListener("keydown", (event) => {
  if (event.ctrlKey || event.altKey || event.metaKey) return;
  const key = event.key;
  if (/^[0-9]$/.test(key)) { byNumber(key); event.preventDefault(); return; }
  digits = "";
  const actions = {
    ArrowDown: () => moveFocus(1), ArrowRight: () => moveFocus(1),
    ArrowUp: () => moveFocus(-1), ArrowLeft: () => moveFocus(-1),
    b: back, Backspace: back, a: () => control("any"), o: () => control("other"),
    s: submit, c: cancel,
  };
  if (actions[key]) { actions[key](); event.preventDefault(); }
});

$("submit").addEventListener("click", (event) => { if (!repeated(event)) submit(); });
$("cancel").addEventListener("click", cancel);

// --- the stream ---------------------------------------------------------------------------

const events = new EventSource("/events");
events.addEventListener("state", (event) => {
  $("connection").hidden = true;
  draw(JSON.parse(event.data));
});
events.addEventListener("error", () => {
  $("connection").textContent =
    "lost the connection to refplan ui (stopped?): reconnecting… what is shown may be out of date";
  $("connection").hidden = false;
});
