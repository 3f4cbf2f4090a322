// flexsph's page: the job list, a job (live probe plots, report, case, cancel, download),
// and a submit form. Plain JS on the documented /v1 routes; the bearer token, where the
// service asks for one, is kept in this tab's sessionStorage.
"use strict";

const view = document.getElementById("view");
const streams = new Map(); // job id -> AbortController of its event stream
let timers = [];

function token() { return sessionStorage.getItem("flexsph-token"); }

function askToken(message) {
  const form = document.getElementById("token-form");
  form.hidden = false;
  document.getElementById("token-error").textContent = message || "";
  return new Promise((resolve) => {
    form.onsubmit = (ev) => {
      ev.preventDefault();
      sessionStorage.setItem("flexsph-token", document.getElementById("token-input").value);
      form.hidden = true;
      resolve();
    };
  });
}

// fetch on the API with the token; a 401 asks for it and tries again
async function api(path, opts = {}) {
  for (;;) {
    const headers = Object.assign({}, opts.headers || {});
    if (token()) headers["Authorization"] = "Bearer " + token();
    const r = await fetch(path, Object.assign({}, opts, { headers }));
    if (r.status !== 401) return r;
    await askToken(token() ? "that token was refused" : "");
  }
}

async function apiJson(path, opts) {
  const r = await api(path, opts);
  const body = r.status === 204 ? null : await r.json();
  if (!r.ok) throw Object.assign(new Error(body.title || r.statusText), { problem: body });
  return body;
}

// Server-Sent Events over fetch (EventSource cannot send the token): onEvent(type, data)
async function events(id, onEvent) {
  const ctl = new AbortController();
  streams.set(id, ctl);
  try {
    const r = await api(`/v1/jobs/${id}/events`, { signal: ctl.signal });
    if (!r.ok || !r.body) return;
    const reader = r.body.getReader();
    const dec = new TextDecoder();
    let buf = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buf = (buf + dec.decode(value, { stream: true })).replace(/\r\n/g, "\n");
      let k;
      while ((k = buf.indexOf("\n\n")) >= 0) {
        const block = buf.slice(0, k);
        buf = buf.slice(k + 2);
        let type = "message", data = "";
        for (const line of block.split("\n")) {
          if (line.startsWith("event:")) type = line.slice(6).trim();
          else if (line.startsWith("data:")) data += line.slice(5).trim();
        }
        if (data) onEvent(type, JSON.parse(data));
      }
    }
  } catch (e) {
    if (e.name !== "AbortError") console.warn("event stream", id, e);
  } finally {
    streams.delete(id);
  }
}

function stopAll() {
  for (const ctl of streams.values()) ctl.abort();
  streams.clear();
  timers.forEach(clearInterval);
  timers = [];
}

const TERMINAL = new Set(["succeeded", "failed", "cancelled"]);
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
const eta = (p) => (p && p.eta_s != null ? `${Math.round(p.eta_s)} s` : "");

// ------------------------------------------------------------------ the job list
function jobRow(j) {
  const f = j.progress.fraction;
  return `<tr id="job-${j.id}"><td><a href="#/job/${j.id}">${esc(j.id)}</a></td>
    <td>${esc(j.name)}</td><td id="state-${j.id}" class="state-${j.state}">${j.state}</td>
    <td><progress id="progress-${j.id}" max="1" value="${f}"></progress>
        <span id="pct-${j.id}">${(100 * f).toFixed(1)}%</span></td>
    <td id="eta-${j.id}">${eta(j.progress)}</td></tr>`;
}

function showProgress(id, p) {
  const bar = document.getElementById(`progress-${id}`);
  if (!bar) return;
  bar.value = p.fraction;
  document.getElementById(`pct-${id}`).textContent = `${(100 * p.fraction).toFixed(1)}%`;
  document.getElementById(`eta-${id}`).textContent = eta(p);
}

function showState(id, state) {
  const cell = document.getElementById(`state-${id}`);
  if (cell) { cell.textContent = state; cell.className = `state-${state}`; }
}

async function jobsView() {
  view.innerHTML = `<h2>Jobs</h2><table id="jobs-table"><thead><tr><th>id</th><th>name</th>
    <th>state</th><th>progress</th><th>ETA</th></tr></thead><tbody id="jobs"></tbody></table>`;
  const refresh = async () => {
    const page = await apiJson("/v1/jobs?limit=200");
    const body = document.getElementById("jobs");
    if (!body) return;
    body.innerHTML = page.items.map(jobRow).join("");
    for (const j of page.items) {
      if (TERMINAL.has(j.state) || streams.has(j.id)) continue;
      events(j.id, (type, data) => {
        if (type === "progress") showProgress(j.id, data);
        if (type === "state") showState(j.id, data.state);
      });
    }
  };
  await refresh();
  timers.push(setInterval(refresh, 3000));
}

// ------------------------------------------------------------------ one job
async function plotProbes(id) {
  const box = document.getElementById("probes");
  const list = await apiJson(`/v1/jobs/${id}/probes`);
  for (const p of list.probes) {
    const series = await apiJson(p.links.json);
    const cols = series.columns;
    const [tname] = Object.keys(cols);
    // the first quantity's unit on the left axis, any other unit on the right
    const unit = (c) => (c.match(/\[(.*)\]/) || [, ""])[1];
    const names = Object.keys(cols).filter((c) => c !== tname && !c.startsWith("kernel_sum"));
    const left = names.length ? unit(names[0]) : "";
    const traces = names.map((c) => ({
      x: cols[tname], y: cols[c], name: c, mode: "lines", yaxis: unit(c) === left ? "y" : "y2",
    }));
    const right = names.map(unit).find((u) => u !== left);
    let div = document.getElementById(`probe-plot-${p.name}`);
    if (!div) {
      box.insertAdjacentHTML("beforeend", `<h4>${esc(p.name)}</h4><div class="plot" id="probe-plot-${p.name}" data-points="0"></div>`);
      div = document.getElementById(`probe-plot-${p.name}`);
    }
    div.dataset.points = String(cols[tname].length);
    const layout = {
      margin: { t: 10 }, xaxis: { title: { text: tname } }, yaxis: { title: { text: left } },
      legend: { orientation: "h" },
    };
    if (right !== undefined) layout.yaxis2 = { title: { text: right }, overlaying: "y", side: "right" };
    Plotly.react(div, traces, layout, { displaylogo: false });
  }
}

async function download(id, name) {
  const r = await api(`/v1/jobs/${id}/result`);
  if (!r.ok) { alert((await r.json()).detail); return; }
  const url = URL.createObjectURL(await r.blob());
  const a = Object.assign(document.createElement("a"), { href: url, download: `${name}.h5` });
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
  document.getElementById("download").dataset.done = "1";
}

async function jobView(id) {
  const j = await apiJson(`/v1/jobs/${id}`);
  view.innerHTML = `<h2>${esc(j.name)} <small>${esc(j.id)}</small></h2>
    <p>State: <b id="job-state" class="state-${j.state}">${j.state}</b>
      <progress id="job-progress" max="1" value="${j.progress.fraction}"></progress>
      <span id="job-pct">${(100 * j.progress.fraction).toFixed(1)}%</span> <span id="job-eta">${eta(j.progress)}</span></p>
    <p id="job-error" class="error">${j.error ? esc(j.error) : ""}</p>
    <p><button id="cancel">Cancel</button><button id="download">Download results</button></p>
    <h3>Probes</h3><div id="probes"></div>
    <h3>Check report</h3><pre id="report">…</pre>
    <h3>Case</h3><pre id="case">…</pre>`;
  document.getElementById("cancel").onclick = async () => {
    try { await apiJson(`/v1/jobs/${id}:cancel`, { method: "POST" }); } catch (e) { alert(e.message); }
  };
  document.getElementById("download").onclick = () => download(id, j.name);
  const state = (s) => {
    const el = document.getElementById("job-state");
    el.textContent = s; el.className = `state-${s}`;
    document.getElementById("download").disabled = !TERMINAL.has(s);
    document.getElementById("cancel").disabled = TERMINAL.has(s);
  };
  const progress = (p) => {
    document.getElementById("job-progress").value = p.fraction;
    document.getElementById("job-pct").textContent = `${(100 * p.fraction).toFixed(1)}%`;
    document.getElementById("job-eta").textContent = eta(p);
  };
  state(j.state);
  await plotProbes(id).catch(() => {});
  if (!TERMINAL.has(j.state)) {
    let last = 0;
    events(id, async (type, data) => {
      if (type === "progress") {
        progress(data);
        if (Date.now() - last > 1000) { last = Date.now(); plotProbes(id).catch(() => {}); }
      }
      if (type === "state") {
        state(data.state);
        if (data.error) document.getElementById("job-error").textContent = data.error;
        if (TERMINAL.has(data.state)) { progress((await apiJson(`/v1/jobs/${id}`)).progress); plotProbes(id); }
      }
    });
  }
  const kase = await apiJson(`/v1/jobs/${id}/case`);
  document.getElementById("case").textContent = JSON.stringify(kase, null, 2);
  apiJson("/v1/cases:validate", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(kase) })
    .then((rep) => { document.getElementById("report").textContent = JSON.stringify(rep, null, 2); })
    .catch((e) => { document.getElementById("report").textContent = e.message; });
}

// ------------------------------------------------------------------ submit
function showErrors(problem) {
  const ul = document.getElementById("errors");
  const items = (problem && problem.errors) || [];
  ul.innerHTML = `<li class="error">${esc(problem ? problem.title + (problem.detail ? ": " + problem.detail : "") : "")}</li>` +
    items.map((e) => `<li class="error"><b>${esc(e.field)}</b>: ${esc(e.rule)}</li>`).join("");
}

function parsed() {
  try { return JSON.parse(document.getElementById("case-text").value); } catch (e) {
    showErrors({ title: "not JSON", detail: e.message, errors: [] });
    return null;
  }
}

function submitView() {
  view.innerHTML = `<h2>Submit a case</h2>
    <p><input type="file" id="case-file" accept=".json,application/json"></p>
    <textarea id="case-text" spellcheck="false" placeholder="paste a case JSON here"></textarea>
    <p><button id="validate">Validate</button><button id="submit">Submit</button>
      <span id="valid" class="state-succeeded"></span></p>
    <ul id="errors" class="errors"></ul><pre id="check" hidden></pre>`;
  document.getElementById("case-file").onchange = async (ev) => {
    const f = ev.target.files[0];
    if (f) document.getElementById("case-text").value = await f.text();
  };
  const post = (path) => {
    const c = parsed();
    if (!c) return null;
    document.getElementById("errors").innerHTML = "";
    document.getElementById("valid").textContent = "";
    return apiJson(path, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(c) });
  };
  document.getElementById("validate").onclick = async () => {
    try {
      const rep = await post("/v1/cases:validate");
      if (!rep) return;
      document.getElementById("valid").textContent = `valid: ${rep.particles} particles`;
      const pre = document.getElementById("check");
      pre.hidden = false;
      pre.textContent = JSON.stringify(rep, null, 2);
    } catch (e) { showErrors(e.problem); }
  };
  document.getElementById("submit").onclick = async () => {
    try {
      const job = await post("/v1/jobs");
      if (job) location.hash = `#/job/${job.id}`;
    } catch (e) { showErrors(e.problem); }
  };
}

// ------------------------------------------------------------------ routing
async function route() {
  stopAll();
  const h = location.hash || "#/";
  try {
    if (h.startsWith("#/job/")) await jobView(h.slice(6));
    else if (h === "#/submit") submitView();
    else await jobsView();
  } catch (e) {
    view.innerHTML = `<p class="error">${esc(e.message)}</p>`;
  }
}

window.addEventListener("hashchange", route);
route();
