// The page's logic: a form built from the defaults (a select for every field whose schema
// lists its values), Solve (JSON and the SVG figure) and Verify. A failed request clears what
// an earlier one showed and marks the fields its problem names.
"use strict";
const defaults = JSON.parse(document.getElementById("defaults").textContent);
const choices = defaults.choices || {};

// One input per leaf of a defaults object; names are dotted paths ("system.tether.stiffness_n").
function addFields(parent, value, path) {
  for (const [key, v] of Object.entries(value)) {
    const p = path ? path + "." + key : key;
    if (v !== null && typeof v === "object" && !Array.isArray(v)) {
      addFields(parent, v, p);
      continue;
    }
    const label = document.createElement("label");
    label.textContent = p.split(".").slice(1).join(".");
    const id = "f-" + p.replace(/\./g, "-");
    if (choices[p]) {
      const select = document.createElement("select");
      select.name = p;
      select.id = id;
      for (const c of choices[p]) {
        const o = document.createElement("option");
        o.value = c;
        o.textContent = c;
        select.appendChild(o);
      }
      select.value = String(v);
      label.appendChild(select);
      parent.appendChild(label);
      continue;
    }
    const input = document.createElement("input");
    input.name = p;
    input.id = id;
    if (typeof v === "boolean") {
      input.type = "checkbox";
      input.checked = v;
    } else if (typeof v === "number" || v === null) {
      input.type = "number";
      input.step = "any";
      input.value = v === null ? "" : String(v);
      input.dataset.kind = "number";
    } else {
      input.type = "text";
      input.value = String(v);
    }
    label.appendChild(input);
    parent.appendChild(label);
  }
}
addFields(document.getElementById("system"), { system: defaults.system }, "");
addFields(document.getElementById("optimise"), { optimise: defaults.optimise }, "");

function setPath(obj, path, v) {
  const keys = path.split(".");
  let o = obj;
  for (const k of keys.slice(0, -1)) o = o[k] ??= {};
  o[keys[keys.length - 1]] = v;
}

function config() {
  const cfg = {};
  for (const input of document.querySelectorAll("#form input[name], #form select[name]")) {
    if (input.type === "checkbox") setPath(cfg, input.name, input.checked);
    else if (input.dataset.kind === "number") {
      if (input.value.trim() !== "") setPath(cfg, input.name, Number(input.value));
    } else setPath(cfg, input.name, input.value);
  }
  return cfg;
}

function headers() {
  const h = { "Content-Type": "application/json" };
  const t = document.getElementById("token").value.trim();
  if (t) h["Authorization"] = "Bearer " + t;
  return h;
}

// A problem answer as text: its title, then each offending field once (or the detail when
// it names none).
async function problemOf(r) {
  try {
    const p = await r.json();
    const errors = p.errors || [];
    const lines = errors.length
      ? errors.map(e => `${e.path || "(document)"}: ${e.message}`)
      : [p.detail];
    return { text: [`${p.status} ${p.title}`, ...lines].join("\n"), errors };
  } catch (_) {
    return { text: `${r.status} ${r.statusText}`, errors: [] };
  }
}

const fmt = (x, d) => (x === null || x === undefined) ? "–" : Number(x).toFixed(d);
const RESULTS = ["r-status", "r-thrust", "r-peak", "r-bound", "r-gap", "r-certificate"];
// The law the last solve put in the Verify box (cleared with its results).
let solvedLaw = null;

// Forgets what an earlier solve showed: numbers, figure, the law it filled in, marks.
function clearResults() {
  for (const id of RESULTS) document.getElementById(id).textContent = "–";
  document.getElementById("figure").textContent = "";
  document.getElementById("error").textContent = "";
  const law = document.getElementById("law");
  if (solvedLaw !== null && law.value === solvedLaw) {
    law.value = "";
    document.getElementById("verdict").textContent = "";
  }
  solvedLaw = null;
  for (const el of document.querySelectorAll("#form .invalid")) {
    el.classList.remove("invalid");
    el.removeAttribute("aria-invalid");
    el.removeAttribute("title");
  }
  for (const el of document.querySelectorAll("#form .field-error")) el.remove();
}

// Marks the form field of each error path (or the closest field above it in the document).
function markFields(errors) {
  for (const e of errors) {
    let path = e.path || "";
    let el = null;
    while (path && !(el = document.querySelector(`#form [name="${CSS.escape(path)}"]`))) {
      path = path.includes(".") ? path.slice(0, path.lastIndexOf(".")) : "";
    }
    if (!el) continue;
    el.classList.add("invalid");
    el.setAttribute("aria-invalid", "true");
    el.title = e.message;
    const note = document.createElement("span");
    note.className = "field-error";
    note.textContent = e.message;
    el.parentElement.appendChild(note);
  }
}

async function solve() {
  clearResults();
  const err = document.getElementById("error");
  document.getElementById("r-status").textContent = "solving…";
  const body = JSON.stringify(config());
  const r = await fetch("/v1/solve", { method: "POST", headers: headers(), body });
  if (!r.ok) {
    const p = await problemOf(r);
    document.getElementById("r-status").textContent = "–";
    err.textContent = p.text;
    markFields(p.errors);
    return;
  }
  const s = await r.json();
  document.getElementById("r-status").textContent = s.status + (s.message ? ` (${s.message})` : "");
  document.getElementById("r-thrust").textContent = fmt(s.thrust_n, 3);
  document.getElementById("r-peak").textContent = fmt(s.peak_tension_n, 3);
  document.getElementById("r-bound").textContent = fmt(s.lower_bound_peak_tension_n, 3);
  document.getElementById("r-gap").textContent = fmt(s.gap_to_bound_percent, 3);
  const c = s.certificate;
  document.getElementById("r-certificate").textContent =
    c ? (c.certified ? "certified" : "not certified") : "–";
  solvedLaw = JSON.stringify(s, null, 2);
  document.getElementById("law").value = solvedLaw;
  const f = await fetch("/v1/solve?plot=svg", { method: "POST", headers: headers(), body });
  const fig = document.getElementById("figure");
  fig.textContent = "";
  if (f.ok) {
    const img = document.createElement("img");
    img.alt = "L, dL/dt and T against t";
    img.id = "figure-img";
    img.src = URL.createObjectURL(await f.blob());
    fig.appendChild(img);
  } else {
    err.textContent = (await problemOf(f)).text;
  }
}

async function verify() {
  const out = document.getElementById("verdict");
  out.textContent = "verifying…";
  out.className = "";
  const r = await fetch("/v1/verify", {
    method: "POST", headers: headers(), body: document.getElementById("law").value,
  });
  if (!r.ok) {
    out.textContent = (await problemOf(r)).text;
    out.className = "bad";
    return;
  }
  const v = await r.json();
  out.className = v.ok ? "ok" : "bad";
  out.textContent = v.ok ? "verified: every requirement holds"
    : "FAILED: " + JSON.stringify(v.first_violation);
}

document.getElementById("solve").addEventListener("click", () => solve().catch(e => {
  document.getElementById("error").textContent = String(e);
}));
document.getElementById("verify").addEventListener("click", () => verify().catch(e => {
  document.getElementById("verdict").textContent = String(e);
}));
