// The page's logic: a form built from the defaults, Solve (JSON and the SVG figure) and Verify.
"use strict";
const defaults = JSON.parse(document.getElementById("defaults").textContent);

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
    const input = document.createElement("input");
    input.name = p;
    input.id = "f-" + p.replace(/\./g, "-");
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
  for (const input of document.querySelectorAll("#form input[name]")) {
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

async function problemText(r) {
  try {
    const p = await r.json();
    const fields = (p.errors || []).map(e => `  ${e.path || "(document)"}: ${e.message}`);
    return [`${p.status} ${p.title}: ${p.detail}`, ...fields].join("\n");
  } catch (_) {
    return `${r.status} ${r.statusText}`;
  }
}

const fmt = (x, d) => (x === null || x === undefined) ? "–" : Number(x).toFixed(d);

async function solve() {
  const err = document.getElementById("error");
  err.textContent = "";
  document.getElementById("r-status").textContent = "solving…";
  const body = JSON.stringify(config());
  const r = await fetch("/v1/solve", { method: "POST", headers: headers(), body });
  if (!r.ok) {
    err.textContent = await problemText(r);
    document.getElementById("r-status").textContent = "–";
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
  document.getElementById("law").value = JSON.stringify(s, null, 2);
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
    err.textContent = await problemText(f);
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
    out.textContent = await problemText(r);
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
