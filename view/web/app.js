// ffrig-view's page: the state the server renders (state.json, then each server-sent event) as
// text (tables, lists: what the console prints, for readers and tests) and as uPlot plots.
"use strict";
(function () {
  const token = window.FFRIG_TOKEN;
  const plots = {};  // name -> uPlot (window.ffrigView.plots: tests read their data)
  // shown: [ms, this machine's clock] when each task's decision was first on the page (tests
  // compare it with the decision's own utime); opened: when the first state was shown.
  window.ffrigView = { plots: plots, state: null, updates: 0, shown: {}, opened: null, received: 0, showMs: 0 };
  const $ = (id) => document.getElementById(id);
  const fmt = (v, d) => (v === null || v === undefined) ? "-" : Number(v).toPrecision(d || 4);

  // Axis numbers with 3 significant digits (exponents for the small ones): uPlot's default
  // shows 3e-5 as 0.
  const tick = (v) => v === null ? "" : (v !== 0 && (Math.abs(v) < 1e-2 || Math.abs(v) >= 1e5))
    ? Number(v).toExponential(2) : Number(v).toPrecision(3);
  const axes = [{}, { size: 70, values: (u, vals) => vals.map(tick) }];

  function plot(name, el, opts, data) {
    const width = Math.max(420, Math.min(700, (el.parentElement.clientWidth || 900) / 2 - 20));
    const labels = opts.series.map((x) => x.label).join("|");
    if (!plots[name] || plots[name].ffrigLabels !== labels) {  // new series or new task names
      if (plots[name]) plots[name].destroy();
      el.innerHTML = "";
      plots[name] = new uPlot(Object.assign({ width: width, height: 220, axes: axes }, opts), data, el);
      plots[name].ffrigLabels = labels;
    } else {
      plots[name].setData(data);
    }
  }

  function thetaPlots(s) {
    const host = $("theta-plots");
    const names = s.theta_names.length ? s.theta_names : (s.tasks[0] ? s.tasks[0].theta.map((_, i) => "theta_" + i) : []);
    names.forEach((name, i) => {
      let el = $("theta-plot-" + i);
      if (!el) {
        el = document.createElement("div");
        el.id = "theta-plot-" + i;
        el.className = "plot";
        host.appendChild(el);
      }
      const x = [], ran = [], next = [], lo = [], hi = [], truth = [];
      s.tasks.forEach((t) => {
        x.push(t.task);
        ran.push(t.theta[i] ?? null);
        next.push(t.theta_next ? t.theta_next[i] : null);
        lo.push(t.ci95_low ? t.ci95_low[i] : null);
        hi.push(t.ci95_high ? t.ci95_high[i] : null);
        truth.push(s.theta0 ? s.theta0[i] : null);
      });
      const series = [{ label: "task" },
        { label: name + " (ran with)", stroke: "#1f77b4", points: { show: true } },
        { label: "next", stroke: "#d62728", points: { show: true } },
        { label: "95% low", stroke: "#d62728", dash: [4, 4] },
        { label: "95% high", stroke: "#d62728", dash: [4, 4] }];
      const data = [x, ran, next, lo, hi];
      if (s.theta0) { series.push({ label: "theta0", stroke: "#2ca02c", dash: [8, 4] }); data.push(truth); }
      plot("theta" + i, el, { title: name, scales: { x: { time: false } }, series: series }, data);
    });
  }

  function envelopeData(env) {
    return env ? [env.t, env.e_min, env.e_max, env.r_min, env.r_max] : [[], [], [], [], []];
  }

  function servoPlots(s) {
    // Two tasks on one time axis: the running one and the last one, each its min/max envelope.
    const run = envelopeData(s.running), last = envelopeData(s.last);
    const t = Array.from(new Set(run[0].concat(last[0]))).sort((a, b) => a - b);
    const at = (d, col) => { const m = new Map(); d[0].forEach((x, j) => m.set(x, d[col][j])); return t.map((x) => m.has(x) ? m.get(x) : null); };
    const rt = s.running ? "task " + s.running.task : "running", lt = s.last ? "task " + s.last.task : "last";
    plot("e", $("plot-e"), { title: "e(t) [m], per-pixel min/max", scales: { x: { time: false } },
      series: [{ label: "t [s]" },
        { label: rt + " min", stroke: "#1f77b4" }, { label: rt + " max", stroke: "#1f77b4" },
        { label: lt + " min", stroke: "#aaa" }, { label: lt + " max", stroke: "#aaa" }] },
      [t, at(run, 1), at(run, 2), at(last, 1), at(last, 2)]);
    plot("r", $("plot-r"), { title: "r(t) [m]", scales: { x: { time: false } },
      series: [{ label: "t [s]" }, { label: rt, stroke: "#ff7f0e" }, { label: lt, stroke: "#ccc" }] },
      [t, at(run, 4), at(last, 4)]);
    $("running-text").textContent = s.running
      ? `running task ${s.running.task}: ${s.running.seen} of ${s.running.samples} servo samples, ` +
        `${s.running.t.length} envelope bins drawn, max|e| ${s.running.max_abs_e.toExponential(3)} m` +
        (s.last ? `; last task ${s.last.task}: ${s.last.seen} of ${s.last.samples}, max|e| ${s.last.max_abs_e.toExponential(3)} m` : "")
      : "no task running yet";
  }

  function rmsPlot(s) {
    const x = [], rms = [], lam = [];
    s.tasks.forEach((t) => { x.push(t.task); rms.push(t.rms_e ?? null); lam.push(t.lambda_hat ?? null); });
    plot("rms", $("plot-rms"), { title: "rms(e) and lambda_hat [m]", scales: { x: { time: false }, y: { distr: 3 } },
      series: [{ label: "task" }, { label: "rms(e)", stroke: "#1f77b4", points: { show: true } },
        { label: "lambda_hat", stroke: "#9467bd", dash: [4, 4], points: { show: true } }] }, [x, rms, lam]);
  }

  function cell(tr, text, cls) {
    const td = document.createElement("td");
    td.textContent = text;
    if (cls) td.className = cls;
    tr.appendChild(td);
  }

  function tables(s) {
    const pb = $("processes").tBodies[0];
    pb.innerHTML = "";
    s.processes.forEach((p) => {
      const tr = document.createElement("tr");
      tr.id = "process-" + p.name;
      tr.className = p.liveness;
      cell(tr, p.name); cell(tr, p.liveness); cell(tr, p.pid, "num"); cell(tr, p.state);
      cell(tr, p.task, "num"); cell(tr, p.age_s.toFixed(1), "num"); cell(tr, p.received, "num");
      cell(tr, p.lost, "num"); cell(tr, p.decode_errors, "num"); cell(tr, p.last_error);
      pb.appendChild(tr);
    });
    const tb = $("tasks").tBodies[0];
    tb.innerHTML = "";
    s.tasks.forEach((t) => {
      const tr = document.createElement("tr");
      tr.id = "task-" + t.task;
      cell(tr, t.task, "num"); cell(tr, t.theta_text);
      cell(tr, t.rms_e_text || "-", "num"); cell(tr, t.max_abs_e.toExponential(3), "num");
      cell(tr, `${t.servo_seen} of ${t.samples}`, "num");
      cell(tr, t.interval_text ? `${t.method} ${t.interval_text}` : "-");
      cell(tr, fmt(t.lambda_hat, 3), "num");
      cell(tr, t.decision ? (t.decision.accepted ? "applied: " + t.decision.theta_text
        : "kept theta: " + t.decision.reason) : (t.refusal ? "refused: " + t.refusal : "-"));
      tb.appendChild(tr);
    });
    $("task-lines").textContent = s.tasks.map((t) => t.line +
      (t.warnings || []).map((w) => "\n          warning: " + w).join("")).join("\n");
    $("events-count").textContent = `${s.events_total} refusals and warnings, ` +
      `${s.refused_total} messages refused by authentication`;
    const ul = $("events");
    ul.innerHTML = "";
    s.events.slice().reverse().forEach((e) => {
      const li = document.createElement("li");
      li.className = e.kind.replace(/\s/g, "-");
      li.textContent = `${e.kind}: ${e.text}`;
      ul.appendChild(li);
    });
    $("session").textContent = s.method ? `method ${s.method}, ${s.clock}, Ts ${s.Ts} s, ` +
      `${s.tasks.length} tasks seen` : "waiting for the rig";
    $("theta0").textContent = s.theta0 ? "theta0 (the config's true parameters): " + s.theta0_text : "";
  }

  function show(s) {
    const began = performance.now();
    window.ffrigView.state = s;
    window.ffrigView.updates++;
    tables(s);
    const now = Date.now();
    if (window.ffrigView.opened === null) window.ffrigView.opened = now;
    s.tasks.forEach((t) => { if (t.decision && !(t.task in window.ffrigView.shown)) window.ffrigView.shown[t.task] = now; });
    thetaPlots(s);
    servoPlots(s);
    rmsPlot(s);
    window.ffrigView.showMs = performance.now() - began;  // how long drawing a state takes
  }

  // Each state is asked for once the last one is drawn (state.json?after=VERSION answers when a
  // newer one exists): one in flight, so a browser slower than the rig skips states instead of
  // working through a backlog of them. (events?token= streams the same states as server-sent
  // events, for other clients.)
  let version = 0;
  function next() {
    fetch(`state.json?token=${token}&after=${version}`, { cache: "no-store" })
      .then((r) => {
        if (!r.ok) throw new Error("HTTP " + r.status);
        version = Number(r.headers.get("X-Ffrig-Version")) || version;
        return r.json();
      })
      .then((s) => {
        $("connection").textContent = "live";
        $("connection").className = "";
        window.ffrigView.received++;
        show(s);
        next();
      })
      .catch((e) => {
        $("connection").textContent = "connection lost (" + e.message + "): retrying";
        $("connection").className = "lost";
        setTimeout(next, 1000);
      });
  }
  next();
})();
