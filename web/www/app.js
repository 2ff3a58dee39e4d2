// The teaching page: sliders in, the library's JSON out, charts by uPlot. No physics here.
import init, * as sw from "./pkg/spanwind_web.js";

const $ = (id) => document.getElementById(id);
const fmt = (v, d = 4) => (v === null || v === undefined || !isFinite(v) ? "–" : Number(v).toPrecision(d));
// The last result of every lesson, for the browser test and the curious.
window.spanwind = { results: {}, ready: false };

function params(form) {
  const p = {};
  for (const el of form.elements) {
    if (!el.name) continue;
    p[el.name] = el.type === "range" ? Number(el.value) : el.value;
  }
  return p;
}

function showOutputs(form) {
  for (const label of form.querySelectorAll("label")) {
    const input = label.querySelector("input");
    const out = label.querySelector("output");
    if (input && out) out.textContent = input.value;
  }
}

// Tick labels: plain for moderate magnitudes, scientific otherwise (log axes reach 1e-8).
const ticks = (u, vals) => vals.map((v) => {
  if (v === null || v === undefined) return "";
  const a = Math.abs(v);
  if (a === 0) return "0";
  if (a >= 1e-3 && a < 1e4) return String(Number(v.toPrecision(3)));
  return v.toExponential(0);
});

// One chart per container; redrawn in place on every slider move.
const charts = {};
function chart(id, { title, xLabel, yLabel, xLog = false, yLog = false, series, data, marks = [] }) {
  const el = $(id);
  const width = Math.max(280, Math.min(el.clientWidth || 600, 900));
  // (280 px is the narrowest: a 320 px phone less the margins)
  const opts = {
    title,
    width,
    height: 280,
    scales: { x: { time: false, distr: xLog ? 3 : 1 }, y: { distr: yLog ? 3 : 1 } },
    axes: [{ label: xLabel, values: ticks }, { label: yLabel, size: 70, values: ticks }],
    series: [{ label: xLabel }, ...series],
    legend: { live: false },
    plugins: [marksPlugin(marks)],
  };
  if (charts[id]) charts[id].destroy();
  charts[id] = new uPlot(opts, data, el);
}

// Vertical marker lines (the flutter onset), drawn over the plot.
function marksPlugin(marks) {
  return {
    hooks: {
      draw: (u) => {
        const ctx = u.ctx;
        for (const m of marks) {
          if (m.x === null || m.x === undefined || !isFinite(m.x)) continue;
          const x = u.valToPos(m.x, "x", true);
          ctx.save();
          ctx.strokeStyle = m.color || "#c00";
          ctx.setLineDash([6, 4]);
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.fillStyle = m.color || "#c00";
          ctx.font = "14px sans-serif";
          ctx.fillText(m.label, x + 6, u.bbox.top + 16);
          ctx.restore();
        }
      },
    },
  };
}

const C = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"];
const line = (label, i, dash) => ({ label, stroke: C[i % C.length], width: 2, dash, spanGaps: false });

function timed(name, f) {
  const t0 = performance.now();
  try {
    f();
    $("status").textContent = "";
  } catch (e) {
    $("status").textContent = String(e.message || e);
  }
  const ms = performance.now() - t0;
  $(`${name}-ms`).textContent = ms.toFixed(0);
  return ms;
}

const lessons = {
  flutter(p) {
    const r = JSON.parse(sw.flutter(JSON.stringify({
      width_m: p.width_m, mass_kg_m: p.mass_kg_m, inertia_kg_m2_m: p.inertia_kg_m2_m,
      heave_hz: p.heave_hz, torsion_hz: p.torsion_hz, damping_ratio: p.damping_ratio,
      aero: p.aero, speed_max_m_s: 100,
    })));
    window.spanwind.results.flutter = r;
    const pk = r.report.method.pk_eigen, sp = r.report.method.spectral_peak;
    $("flutter-pk").textContent = pk ? fmt(pk.speed_m_s, 6) : `none below ${fmt(r.searched_to_m_s)}`;
    $("flutter-freq").textContent = pk ? fmt(pk.frequency_hz, 4) : "–";
    $("flutter-sp").textContent = sp ? fmt(sp.speed_m_s, 6) : "–";
    $("flutter-selberg").textContent = fmt(r.selberg_m_s, 4);
    const blob = new Blob([r.files["section.toml"]], { type: "text/plain" });
    $("flutter-download").href = URL.createObjectURL(blob);
    const marks = pk ? [{ x: pk.speed_m_s, label: `U_F = ${fmt(pk.speed_m_s, 4)} m/s` }] : [];
    const u = r.speeds_m_s;
    chart("flutter-freq-chart", {
      title: "In-wind frequencies (p-k)", xLabel: "U (m/s)", yLabel: "frequency (Hz)",
      series: [line("heave branch", 0), line("torsion branch", 1)],
      data: [u, r.frequency_hz[0], r.frequency_hz[1]], marks,
    });
    chart("flutter-damp-chart", {
      title: "Damping ratio of the in-wind modes", xLabel: "U (m/s)", yLabel: "damping ratio (–)",
      series: [line("heave branch", 0), line("torsion branch", 1)],
      data: [u, r.damping[0], r.damping[1]], marks,
    });
  },

  buffeting(p) {
    const r = JSON.parse(sw.buffeting(JSON.stringify({
      speed_m_s: p.speed_m_s, iu: p.iu, iw: p.iw, xlu_m: p.xlu_m,
      coherence_decay: p.coherence_decay, span_m: p.span_m, admittance: p.admittance,
    })));
    window.spanwind.results.buffeting = r;
    if (!r.stable) {
      for (const k of ["xi", "eta", "theta", "eta-peak", "eta-unity"]) $(`buffeting-${k}`).textContent = "flutter";
      return;
    }
    $("buffeting-xi").textContent = fmt(r.rms[0]);
    $("buffeting-eta").textContent = fmt(r.rms[1]);
    $("buffeting-theta").textContent = fmt(r.rms[2]);
    $("buffeting-eta-peak").textContent = fmt(r.mechanisms.eta.peak);
    $("buffeting-eta-unity").textContent = fmt(r.rms_unity[1]);
    // Both runs on one frequency axis: the unity run interpolated onto the chosen run's grid.
    const g = r.grid_hz, gu = r.grid_unity_hz;
    const onto = (ys) => g.map((x) => {
      let j = gu.findIndex((v) => v >= x);
      if (j <= 0) return ys[Math.max(j, 0)];
      const t = (x - gu[j - 1]) / (gu[j] - gu[j - 1]);
      return ys[j - 1] + t * (ys[j] - ys[j - 1]);
    });
    const pos = (v) => (v > 0 ? v : null);
    chart("buffeting-resp-chart", {
      title: "Response spectra at mid-span", xLabel: "frequency n (Hz)", yLabel: "S (m²/Hz, rad²/Hz)",
      xLog: true, yLog: true,
      series: [line("η", 0), line("θ", 1), line("η, unity admittance", 0, [5, 4]), line("θ, unity admittance", 1, [5, 4])],
      data: [g, r.spectra[1].map(pos), r.spectra[2].map(pos), onto(r.spectra_unity[1]).map(pos), onto(r.spectra_unity[2]).map(pos)],
    });
    chart("buffeting-load-chart", {
      title: "Modal load spectra (mass-normalised modes)", xLabel: "frequency n (Hz)", yLabel: "S_Q (per Hz)",
      xLog: true, yLog: true,
      series: [line("vertical mode", 0), line("torsional mode", 1), line("vertical, unity admittance", 0, [5, 4]), line("torsional, unity admittance", 1, [5, 4])],
      data: [g, r.load_spectra[1].map(pos), r.load_spectra[2].map(pos), r.load_spectra_unity[1].map(pos), r.load_spectra_unity[2].map(pos)],
    });
    chart("buffeting-wind-chart", {
      title: "Wind spectra at deck level", xLabel: "frequency n (Hz)", yLabel: "S (m²/s² per Hz)",
      xLog: true, yLog: true,
      series: [line("S_u", 2), line("S_w", 3)],
      data: [g, r.s_u.map(pos), r.s_w.map(pos)],
    });
  },

  record(p) {
    const r = JSON.parse(sw.record(JSON.stringify({
      span: { speed_m_s: p.speed_m_s, iu: 0.1, iw: 0.05, xlu_m: 200, coherence_decay: 10,
              span_m: 100, admittance: "sears_horlock", lateral_mode: false },
      seed: p.seed, record_s: p.record_s,
    })));
    window.spanwind.results.record = r;
    const last = (a) => a[a.length - 1][1];
    $("record-eta-fd").textContent = fmt(r.eta.sigma_fd);
    $("record-eta-td").textContent = fmt(last(r.eta.running_rms));
    $("record-theta-fd").textContent = fmt(r.theta.sigma_fd);
    $("record-theta-td").textContent = fmt(last(r.theta.running_rms));
    $("record-startup").textContent = fmt(r.start_up_s, 3);
    const t = r.eta.trace.map((_, i) => i * r.eta.trace_dt_s);
    chart("record-trace-chart", {
      title: `Record at mid-span (seed ${r.seed})`, xLabel: "t (s)", yLabel: "η (m), θ × B/2 (m)",
      series: [line("η", 0), line("θ B/2", 1)],
      data: [t, r.eta.trace, r.theta.trace.map((v) => (v * r.width_m) / 2)],
    });
    const tr = r.eta.running_rms.map((x) => x[0]);
    const interp = (band, k) => tr.map((x) => {
      let j = band.findIndex((b) => b[0] >= x);
      if (j <= 0) return band[Math.max(j, 0)][k];
      const s = (x - band[j - 1][0]) / (band[j][0] - band[j - 1][0]);
      return band[j - 1][k] + s * (band[j][k] - band[j - 1][k]);
    });
    const b = r.eta.band;
    chart("record-rms-chart", {
      title: "Running RMS of η and its 95 % band", xLabel: "record length T (s)", yLabel: "σ η (m)",
      series: [line("running RMS", 0), line("frequency domain σ", 2), line("95 % band, lower", 3, [4, 4]), line("95 % band, upper", 3, [4, 4])],
      data: [tr, r.eta.running_rms.map((x) => x[1]), tr.map(() => r.eta.sigma_fd), interp(b, 1), interp(b, 3)],
    });
    animate(r, p.magnify);
  },

  vortex(p) {
    const r = JSON.parse(sw.vortex(JSON.stringify({ iu: p.iu, damping: [p.zeta_heave, p.zeta_torsion] })));
    window.spanwind.results.vortex = r;
    const u = r.points.map((x) => x.speed_m_s);
    const heave = r.points.map((x) => x.heave.vortex);
    const torsion = r.points.map((x) => x.torsion.vortex);
    // Second stable solution where the fixed point has two (Eq. 86-91).
    // The other stable solution where the fixed point has two (the line is the reported one).
    const second = (d) => r.points.map((x) => {
      const s = x[d].solutions;
      if (s.length < 2) return null;
      return s.reduce((a, b) => (Math.abs(b - x[d].vortex) > Math.abs(a - x[d].vortex) ? b : a));
    });
    let best = 0, at = null, two = 0;
    r.points.forEach((x, i) => {
      if (heave[i] > best) { best = heave[i]; at = u[i]; }
      if (x.heave.solutions.length > 1 || x.torsion.solutions.length > 1) two++;
    });
    $("vortex-peak").textContent = fmt(best);
    $("vortex-peak-speed").textContent = fmt(at, 3);
    $("vortex-two").textContent = String(two);
    chart("vortex-heave-chart", {
      title: "Heave: σ_η / h", xLabel: "U (m/s)", yLabel: "σ_η / h (–)",
      series: [line("response", 0), { label: "second stable branch", stroke: C[1], width: 0, points: { show: true, size: 5 } }],
      data: [u, heave, second("heave")],
    });
    chart("vortex-torsion-chart", {
      title: "Torsion: σ_θ", xLabel: "U (m/s)", yLabel: "σ_θ (rad)",
      series: [line("response", 0), { label: "second stable branch", stroke: C[1], width: 0, points: { show: true, size: 5 } }],
      data: [u, torsion, second("torsion")],
    });
  },

  identify(p) {
    const r = JSON.parse(sw.identify(JSON.stringify({
      speed_m_s: p.speed_m_s, snr_db: p.snr_db, seed: p.seed, record_s: 3, simulator: p.simulator,
    })));
    window.spanwind.results.identify = r;
    $("identify-freq").textContent = `${fmt(r.frequency_hz[0])}, ${fmt(r.frequency_hz[1])}`;
    $("identify-iter").textContent = `${r.iterations}${r.converged ? "" : " (not converged)"}`;
    const body = $("identify-table").querySelector("tbody");
    body.innerHTML = "";
    r.names.forEach((n, k) => {
      const tr = document.createElement("tr");
      tr.innerHTML = `<th scope="row">${n}*</th><td>${fmt(r.identified[k])}</td><td>${r.truth ? fmt(r.truth[k]) : "–"}</td>`;
      body.appendChild(tr);
    });
    const t = r.measured[0].map((_, i) => i * r.dt_s);
    chart("identify-heave-chart", {
      title: "Heave acceleration: record and fit", xLabel: "t (s)", yLabel: "η̈ (m/s²)",
      series: [line("record", 0), line("fit (IV + output error)", 1, [5, 3])], data: [t, r.measured[0], r.fitted[0]],
    });
    chart("identify-torsion-chart", {
      title: "Torsion acceleration: record and fit", xLabel: "t (s)", yLabel: "θ̈ (rad/s²)",
      series: [line("record", 0), line("fit (IV + output error)", 1, [5, 3])], data: [t, r.measured[1], r.fitted[1]],
    });
  },
};

// The box girder's outline (B = 31 m, depth 3 m, y up), moved by η and turned by θ (nose up),
// looped over the record; the dashed outline is the rest position.
let anim = null;
function animate(r, magnify) {
  if (anim) cancelAnimationFrame(anim);
  const cv = $("record-canvas");
  const ctx = cv.getContext("2d");
  const B = r.width_m, D = 3, c = 3;
  const shape = [[-B / 2, D / 2], [B / 2, D / 2], [B / 2 - c, -D / 2], [-B / 2 + c, -D / 2]];
  const n = r.eta.trace.length;
  const s = (cv.width * 0.8) / B;
  const path = (eta, th) => {
    ctx.beginPath();
    shape.forEach(([x, y], i) => {
      const xr = x * Math.cos(th) - y * Math.sin(th);
      const yr = x * Math.sin(th) + y * Math.cos(th) + eta;
      const px = cv.width / 2 + xr * s, py = cv.height / 2 - yr * s;
      i ? ctx.lineTo(px, py) : ctx.moveTo(px, py);
    });
    ctx.closePath();
  };
  const t0 = performance.now();
  const frame = () => {
    const k = Math.floor(((performance.now() - t0) / 1000) * 20) % n; // 10 s of record per second
    ctx.clearRect(0, 0, cv.width, cv.height);
    ctx.strokeStyle = "#888";
    ctx.setLineDash([4, 4]);
    path(0, 0);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "rgba(31, 119, 180, 0.85)";
    path(r.eta.trace[k] * magnify, r.theta.trace[k] * magnify);
    ctx.fill();
    ctx.fillStyle = "#000";
    ctx.font = "14px sans-serif";
    ctx.fillText(`t = ${(k * r.eta.trace_dt_s).toFixed(0)} s   η = ${r.eta.trace[k].toFixed(3)} m   θ = ${(r.theta.trace[k] * 180 / Math.PI).toFixed(3)}°   (drawn × ${magnify}; wind from the right)`, 10, 20);
    anim = requestAnimationFrame(frame);
  };
  frame();
}

function recompute(form) {
  showOutputs(form);
  const name = form.dataset.lesson;
  return timed(name, () => lessons[name](params(form)));
}

function select(tab) {
  for (const t of document.querySelectorAll('[role="tab"]')) {
    const on = t === tab;
    t.setAttribute("aria-selected", String(on));
    t.tabIndex = on ? 0 : -1;
    $(t.getAttribute("aria-controls")).hidden = !on;
  }
  const form = $(tab.getAttribute("aria-controls")).querySelector("form");
  if (!form.dataset.done) {
    form.dataset.done = "1";
    recompute(form);
  }
}

// Charts follow the width of their column (a phone turned, a window resized).
let resizing = false;
window.addEventListener("resize", () => {
  if (resizing) return;
  resizing = true;
  requestAnimationFrame(() => {
    resizing = false;
    for (const [id, c] of Object.entries(charts)) {
      const w = Math.max(280, Math.min($(id).clientWidth || 600, 900));
      c.setSize({ width: w, height: 280 });
    }
  });
});

async function main() {
  await init();
  $("version").textContent = sw.version();
  for (const form of document.querySelectorAll("form.controls")) {
    form.addEventListener("input", () => recompute(form));
    form.addEventListener("submit", (e) => e.preventDefault());
  }
  const tabs = [...document.querySelectorAll('[role="tab"]')];
  tabs.forEach((t, i) => {
    t.addEventListener("click", () => select(t));
    t.addEventListener("keydown", (e) => {
      const d = e.key === "ArrowRight" ? 1 : e.key === "ArrowLeft" ? -1 : 0;
      if (d) { const n = tabs[(i + d + tabs.length) % tabs.length]; n.focus(); select(n); }
    });
  });
  window.spanwind.recompute = (name) => recompute(document.querySelector(`form[data-lesson="${name}"]`));
  window.spanwind.select = (name) => select($(`tab-${name}`));
  select(tabs[0]);
  window.spanwind.ready = true;
}

main().catch((e) => { $("status").textContent = `Could not start: ${e}`; console.error(e); });
