// The teaching page in a real browser (Debian's headless Chromium driven by playwright-core):
// every lesson is loaded, a slider is moved with the keyboard, the numbers on the page are
// checked against the spanwind command line on the same case files, screenshots and the
// per-move timings are written to web/test-output/, and any console error fails the test.
//
//   web/build.sh && node web/test/browser.mjs        (SPANWIND_BIN, CHROMIUM override the paths)
import { chromium } from "playwright-core";
import http from "node:http";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { execFileSync } from "node:child_process";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const web = path.resolve(here, "..");
const root = path.resolve(web, "..");
const dist = path.join(web, "dist");
const out = path.join(web, "test-output");
const bin = process.env.SPANWIND_BIN || path.join(root, "target/release/spanwind");
const browserPath = process.env.CHROMIUM || "/usr/bin/chromium";
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });

const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
};
const rel = (a, b) => Math.abs(a - b) / Math.max(Math.abs(b), 1e-300);

// A static server for dist/ on a free port of localhost.
const types = { ".html": "text/html", ".js": "text/javascript", ".css": "text/css", ".wasm": "application/wasm", ".json": "application/json" };
const server = http.createServer((req, res) => {
  const p = path.join(dist, decodeURIComponent(new URL(req.url, "http://x").pathname).replace(/\/$/, "/index.html"));
  if (!p.startsWith(dist) || !fs.existsSync(p)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { "content-type": types[path.extname(p)] || "application/octet-stream" });
  fs.createReadStream(p).pipe(res);
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const url = `http://127.0.0.1:${server.address().port}/`;

const browser = await chromium.launch({
  executablePath: browserPath,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"],
});
const consoleErrors = [];
const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
page.on("pageerror", (e) => consoleErrors.push(String(e)));
// No network beyond the page's own server.
await page.route("**/*", (r) => (r.request().url().startsWith(url) ? r.continue() : r.abort()));
await page.goto(url);
await page.waitForFunction(() => window.spanwind && window.spanwind.ready, null, { timeout: 60000 });

const text = async (id) => (await page.textContent(`#${id}`)).trim();
const num = async (id) => Number(await text(id));
const timings = {};

// Moves a slider by `presses` arrow keys (keyboard operation) and returns the lesson's time.
async function press(lesson, name, key, presses) {
  const sel = `form[data-lesson="${lesson}"] [name="${name}"]`;
  await page.focus(sel);
  const ms = [];
  for (let i = 0; i < presses; i++) {
    await page.keyboard.press(key);
    ms.push(await num(`${lesson}-ms`));
  }
  timings[lesson] = (timings[lesson] || []).concat(ms);
  return ms;
}

function writeCase(files) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "spanwind-page-"));
  for (const [n, t] of Object.entries(files)) fs.writeFileSync(path.join(dir, n), t);
  return dir;
}
const cli = (...args) => execFileSync(bin, args, { encoding: "utf8", maxBuffer: 1 << 28, stdio: ["ignore", "pipe", "pipe"] });

async function shoot(name) {
  await page.screenshot({ path: path.join(out, `${name}.png`), fullPage: true });
}

// 1. Flutter: the onset shown equals `spanwind flutter` on the section's case files.
{
  await page.click("#tab-flutter");
  await press("flutter", "torsion_hz", "ArrowRight", 5);
  const shown = await num("flutter-pk");
  const r = await page.evaluate(() => window.spanwind.results.flutter);
  const dir = writeCase(r.files);
  const j = JSON.parse(cli("flutter", "--json", path.join(dir, "section.toml")));
  check(Number(shown.toPrecision(4)) === Number(j.method.pk_eigen.speed_m_s.toPrecision(4)),
    `flutter: page ${shown} m/s = spanwind flutter ${j.method.pk_eigen.speed_m_s} m/s to 4 digits`);
  const sp = await num("flutter-sp");
  check(rel(sp, j.method.spectral_peak.speed_m_s) < 1e-4, `flutter: spectral peak ${sp} = CLI ${j.method.spectral_peak.speed_m_s}`);
  // The flat plate: Selberg's estimate within a few per cent of p-k (B 30 m, f ratio 2).
  await page.selectOption('form[data-lesson="flutter"] [name="aero"]', "flat_plate");
  const pk = await num("flutter-pk"), sel = await num("flutter-selberg");
  check(rel(pk, sel) < 0.05, `flutter: flat plate p-k ${pk} within 5 % of Selberg ${sel}`);
  await shoot("flutter");
}

// 2. Buffeting: σ at mid-span equals `spanwind run` on the deck's files.
{
  await page.click("#tab-buffeting");
  await page.waitForFunction(() => window.spanwind.results.buffeting);
  await press("buffeting", "iu", "ArrowRight", 4);
  const r = await page.evaluate(() => window.spanwind.results.buffeting);
  const dir = writeCase(r.files);
  const o = path.join(dir, "out");
  cli("run", path.join(dir, "deck.toml"), "--out", o);
  const s = JSON.parse(fs.readFileSync(path.join(o, "summary.json"), "utf8"));
  const node = s.speeds[0].nodes[0];
  for (const [k, id, v] of [["eta", "buffeting-eta", node.eta.rms[0]], ["theta", "buffeting-theta", node.theta.rms[0]], ["xi", "buffeting-xi", node.xi.rms[0]]]) {
    const shown = await num(id);
    check(rel(shown, v) < 1e-3, `buffeting: σ ${k} page ${shown} = spanwind run ${v}`);
  }
  // Admittance below one lowers the vertical response.
  check((await num("buffeting-eta")) < (await num("buffeting-eta-unity")), "buffeting: Sears-Horlock admittance lowers σ η below unity admittance");
  await shoot("buffeting");
}

// 3. Time domain: the record's RMS against the frequency domain's σ and band.
{
  await page.click("#tab-record");
  await page.waitForFunction(() => window.spanwind.results.record, null, { timeout: 120000 });
  await press("record", "seed", "ArrowRight", 1);
  const r = await page.evaluate(() => window.spanwind.results.record);
  for (const d of ["eta", "theta"]) {
    const last = r[d].running_rms[r[d].running_rms.length - 1][1];
    const b = r[d].band[r[d].band.length - 1];
    const w = b[3] - b[1];
    check(last > b[1] - w && last < b[3] + w, `record: σ ${d} of one record ${last.toPrecision(4)} near its 95 % band [${b[1].toPrecision(4)}, ${b[3].toPrecision(4)}]`);
    check(r[d].sigma_fd > b[1] && r[d].sigma_fd < b[3] * 1.05, `record: frequency-domain σ ${d} ${r[d].sigma_fd.toPrecision(4)} inside the band`);
  }
  await page.waitForTimeout(500); // let the animation draw a few frames
  await shoot("record");
}

// 4. Vortex lock-in: the curve equals `spanwind viv` on the same section with the same I_u.
{
  await page.click("#tab-vortex");
  await page.waitForFunction(() => window.spanwind.results.vortex);
  await press("vortex", "iu", "ArrowRight", 4); // I_u = 0.02
  const r = await page.evaluate(() => window.spanwind.results.vortex);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "spanwind-viv-"));
  const toml = fs.readFileSync(path.join(root, "data/karkinen-section/section.toml"), "utf8")
    .replace(/^iu = .*$/m, "iu = 0.02").replace(/^speeds_m_s = .*$/m, 'speeds_m_s = "2.0:14.0:0.1"');
  fs.writeFileSync(path.join(dir, "section.toml"), toml);
  const j = JSON.parse(cli("viv", "--json", path.join(dir, "section.toml")));
  const pts = j.points || j;
  let worst = 0, matched = 0;
  for (const p of r.points) {
    const q = pts.find((x) => Math.abs(x.speed_m_s - p.speed_m_s) < 1e-9);
    if (!q) continue;
    matched++;
    for (const d of ["heave", "torsion"]) {
      worst = Math.max(worst, Math.abs(q[d].vortex - p[d].vortex) / Math.max(q[d].vortex, 1e-12));
    }
  }
  check(matched === r.points.length && matched > 100, `vortex: every page speed (${matched}) found in spanwind viv's table`);
  check(worst < 1e-9, `vortex: page curves = spanwind viv at I_u 0.02 (worst relative difference ${worst})`);
  await shoot("vortex");
}

// 5. Identification: high SNR recovers the true derivatives; the fit follows the record.
{
  await page.click("#tab-identify");
  await page.waitForFunction(() => window.spanwind.results.identify, null, { timeout: 60000 });
  await press("identify", "snr_db", "End", 1); // 60 dB
  const r = await page.evaluate(() => window.spanwind.results.identify);
  const scale = Math.max(...r.truth.map(Math.abs));
  const worst = Math.max(...r.identified.map((v, k) => Math.abs(v - r.truth[k]) / scale));
  check(worst < 0.1, `identify: at 60 dB every derivative within 10 % of the largest true one (worst ${worst.toFixed(3)})`);
  const rows = await page.$$eval("#identify-table tbody tr", (t) => t.length);
  check(rows === 8, "identify: the table lists H1*-H4*, A1*-A4*");
  await shoot("identify");
}

// Keyboard: the tabs move with the arrow keys.
await page.focus("#tab-identify");
await page.keyboard.press("ArrowRight");
check(await page.getAttribute("#tab-flutter", "aria-selected") === "true", "keyboard: ArrowRight on the last tab selects the first");

// A phone's width: nothing wider than the viewport.
await page.setViewportSize({ width: 390, height: 844 });
await page.click("#tab-flutter");
await page.waitForTimeout(300); // the charts follow the new width on the next frame
const chartOverflow = await page.evaluate(() => Math.max(...[...document.querySelectorAll("#flutter .chart")].map((c) => c.scrollWidth - c.clientWidth)));
check(chartOverflow <= 0, `phone width: the charts fit their column (${chartOverflow} px cut)`);
const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
check(overflow <= 0, `phone width: no horizontal scrolling (${overflow} px)`);
await shoot("flutter-phone");

check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ": " + consoleErrors.join(" | ") : ""}`);
const median = (a) => { const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; };
const summary = Object.fromEntries(Object.entries(timings).map(([k, v]) => [k, { moves: v.length, median_ms: median(v), max_ms: Math.max(...v) }]));
fs.writeFileSync(path.join(out, "timings.json"), JSON.stringify(summary, null, 2));
console.log("per slider move (ms):", JSON.stringify(summary));
await browser.close();
server.close();
if (failures.length) {
  console.error(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log(`all checks passed; screenshots in ${path.relative(root, out)}`);
