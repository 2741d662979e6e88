// Browser test of the report (headless Debian chromium driven by playwright-core): opens
// REPORT_DIR/index.html from disk, waits for the 3-D scene and checks that
//   - the canvas shows non-blank pixels,
//   - the scene holds one mesh per part of the design,
//   - at the start the later parts are away from their targets, and scrubbing to the end puts
//     every part at its target pose (compared with the design file, not with the viewer's data),
//   - clicking a part shows its id, and "jump to part" selects the part and moves the time,
//   - playing renders frames (the frame rate is reported, not asserted),
//   - given the plan file, its temporary props: at a few times exactly the props the plan says
//     stand then are drawn, each a cylinder from the ground to its head of the plan's
//     prop_radius, and the part panel lists the props standing at a part's placement.
// Writes ARTEFACT_DIR/report.png (and props.png) and ARTEFACT_DIR/metrics.json.
// --no-play skips playing (2 s; for a second run of a page whose frame rate another run reports).
// Usage: node report_test.mjs REPORT_DIR DESIGN.json ARTEFACT_DIR [PLAN.json] [--no-play]
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../../viewer/package.json"));
const { chromium } = require("playwright-core");

const args = process.argv.slice(2);
const noPlay = args.includes("--no-play");
const [reportDir, designPath, artefactDir, planPath] = args.filter((a) => a !== "--no-play");
const design = JSON.parse(fs.readFileSync(designPath, "utf8"));
fs.mkdirSync(artefactDir, { recursive: true });
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

// The plan's props against what the viewer draws, at times chosen from the plan: the middle of
// the first prop's stand, just before it is installed, just before and at the first removal, the
// end. A prop stands from t_installed until t_removed (excluded), or to the end.
async function checkProps(page, frame, plan) {
  const props = plan.props ?? [];
  check(props.length > 0, `the plan has ${props.length} props`);
  if (!props.length) return;
  // The viewer's end: the robots' last sample or the crew's last removal after it.
  const tEnd = Math.max(plan.trajectory.t[plan.trajectory.t.length - 1],
                        ...props.filter((p) => p.removed_after >= 0).map((p) => p.t_removed));
  const radius = plan.options.prop_radius ?? 0.05;
  const stands = (p, t) => t >= p.t_installed && (p.removed_after < 0 || t < p.t_removed);
  const first = props[0];
  const removed = props.filter((p) => p.removed_after >= 0).sort((a, b) => a.t_removed - b.t_removed);
  const times = [(first.t_installed + (first.removed_after >= 0 ? first.t_removed : tEnd)) / 2, tEnd];
  if (first.t_installed > 0) times.push(first.t_installed - 0.01);
  if (removed.length) times.push(removed[0].t_removed - 0.01, removed[0].t_removed);
  times.push(plan.trajectory.t[plan.trajectory.t.length - 1]);  // the robots done, the crew not
  for (const [k, t] of [...new Set(times)].entries()) {
    await page.evaluate((x) => window.baustelle.setTime(x), t);
    await frame();
    const state = await page.evaluate(() => window.baustelle.props());
    const want = props.filter((p) => stands(p, t)).map((p) => p.id);
    const drawn = Object.keys(state).filter((id) => state[id].visible);
    check(JSON.stringify(drawn.sort()) === JSON.stringify(want.sort()), `t=${t.toFixed(2)} s: props drawn [${drawn}], standing [${want}]`);
    let worst = 0;
    for (const p of props) {
      const s = state[p.id];
      if (!s) { worst = Infinity; continue; }
      worst = Math.max(worst, Math.abs(s.x - p.top[0]), Math.abs(s.y - p.top[1]), Math.abs(s.bottom), Math.abs(s.top - p.top[2]), Math.abs(s.radius - radius));
    }
    check(worst < 1e-6, `t=${t.toFixed(2)} s: every prop a cylinder from the ground to its head, radius ${radius} (worst ${worst.toExponential(2)} m)`);
    if (k === 0) await page.screenshot({ path: path.join(artefactDir, "props.png"), fullPage: false });
  }
  // The part panel of a part placed while props stand.
  const held = plan.placements.find((pl) => props.some((p) => p.part === pl.part));
  const want = props.filter((p) => p.installed_before <= held.subgoal && (p.removed_after < 0 || p.removed_after >= held.subgoal)).map((p) => p.id);
  await page.locator("#jump").fill(held.part);
  await page.locator("#jump-go").click();
  const text = await page.locator("#info").textContent();
  check(text.includes(`props then${want.join(", ")}`) && /stands after it(yes|no) \(on \d+ props?\)/.test(text),
    `the panel of ${held.part} lists the props then (${want}) and a verdict: "${text}"`);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  // Offline: any request that is not a file is a bug.
  const remote = [];
  await page.route(/^(?!file:).*/, (route) => { remote.push(route.request().url()); route.abort(); });
  const url = "file://" + path.resolve(reportDir, "index.html");
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => window.baustelle?.ready || document.body.dataset.error, null, { timeout: 120000 });
  const loadMs = Date.now() - t0;
  const startError = await page.evaluate(() => document.body.dataset.error ?? null);
  check(startError === null, `viewer started (${startError ?? "no error"})`);
  const firstFrameMs = await page.evaluate(() => window.baustelle.firstFrameMs);

  // Non-blank canvas: pixels that differ clearly from the background colour.
  const pixels = await page.evaluate(() => {
    const c = document.getElementById("scene");
    const copy = document.createElement("canvas");
    copy.width = c.width; copy.height = c.height;
    const g = copy.getContext("2d");
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let differing = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0xf4) + Math.abs(d[i + 1] - 0xf2) + Math.abs(d[i + 2] - 0xec) > 30) differing++;
      if (i % 64 === 0) colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
    }
    return { differing, total: d.length / 4, colours: colours.size };
  });
  check(pixels.differing > 0.01 * pixels.total && pixels.colours > 8,
    `canvas not blank (${pixels.differing} of ${pixels.total} pixels off the background, ${pixels.colours} colours)`);

  const partCount = await page.evaluate(() => window.baustelle.partCount);
  check(partCount === design.parts.length, `parts in the scene: ${partCount}, design: ${design.parts.length}`);

  const err = (a, g) => {
    const dp = Math.hypot(a[0] - g.pose.position[0], a[1] - g.pose.position[1], a[2] - g.pose.position[2]);
    const q = g.pose.quaternion, s = Math.hypot(...q);
    // Rotation angle from the chord between the unit quaternions (acos near 1 is too coarse).
    const sign = a[3] * q[0] + a[4] * q[1] + a[5] * q[2] + a[6] * q[3] < 0 ? -1 : 1;
    const chord = Math.hypot(...[0, 1, 2, 3].map((k) => a[3 + k] - (sign * q[k]) / s));
    return { dp, angle: 4 * Math.asin(Math.min(1, chord / 2)) };
  };
  const frame = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await page.evaluate(() => window.baustelle.setTime(-1));
  await frame();
  const atStart = await page.evaluate(() => window.baustelle.partPoses());
  const away = design.parts.filter((p) => err(atStart[p.id], p).dp > 0.05).length;
  check(away >= design.parts.length - 1, `at the start ${away} of ${design.parts.length} parts are away from their targets`);

  // Scrub to the end with the slider, as a person would.
  await page.locator("#timeline").fill("10000");
  await frame();
  const atEnd = await page.evaluate(() => window.baustelle.partPoses());
  let worst = { dp: 0, angle: 0 }, missing = 0;
  for (const p of design.parts) {
    if (!atEnd[p.id]) { missing++; continue; }
    const e = err(atEnd[p.id], p);
    worst = { dp: Math.max(worst.dp, e.dp), angle: Math.max(worst.angle, e.angle) };
  }
  check(missing === 0 && worst.dp < 1e-3 && worst.angle < 1e-3,
    `at the end every part at its target (worst ${worst.dp.toExponential(2)} m, ${worst.angle.toExponential(2)} rad, ${missing} missing)`);
  const stepText = await page.locator("#step").textContent();
  check(stepText.startsWith(`${design.parts.length} of ${design.parts.length}`), `step label at the end: "${stepText}"`);

  // Click the part nearest to the camera (its centre is not hidden by another part).
  const screens = await page.evaluate((ids) => ids.map((id) => ({ id, s: window.baustelle.screenOf(id) })), design.parts.map((p) => p.id));
  const visible = screens.filter((x) => x.s).sort((a, b) => a.s.depth - b.s.depth);
  check(visible.length > 0, `${visible.length} parts on screen`);
  if (visible.length) {
    const { id, s } = visible[0];
    await page.mouse.click(s.x, s.y);
    const shown = await page.locator("#info .part-id").getAttribute("data-part", { timeout: 5000 }).catch(() => null);
    const text = await page.locator("#info").textContent();
    check(shown === id && text.includes(id) && text.includes("placement step"), `clicking part ${id} shows "${shown}"`);
  }

  // Jump to the step that places the last part.
  const last = await page.evaluate(() => {
    const ps = window.BAUSTELLE_REPORT.parts.filter((p) => p.step >= 0).sort((a, b) => b.step - a.step);
    return ps[0].id;
  });
  await page.locator("#jump").fill(last);
  await page.locator("#jump-go").click();
  await frame();
  const jumped = await page.evaluate(() => ({ sel: window.baustelle.selected, slider: Number(document.getElementById("timeline").value) }));
  check(jumped.sel === last && jumped.slider < 10000, `jump to ${last}: selected ${jumped.sel}, slider at ${jumped.slider}`);

  if (planPath) await checkProps(page, frame, JSON.parse(fs.readFileSync(planPath, "utf8")));

  // Play for two seconds at a speed that runs through the whole plan.
  await page.evaluate(() => { window.baustelle.frameTimes.length = 0; window.baustelle.workTimes.length = 0; window.baustelle.setTime(0); window.baustelle.play(); });
  if (!noPlay) await page.waitForTimeout(2000);
  const [times, work] = await page.evaluate(() => { window.baustelle.pause(); return [window.baustelle.frameTimes.slice(), window.baustelle.workTimes.slice()]; });
  const mean = (xs) => (xs.length ? xs.reduce((a, b) => a + b, 0) / xs.length : 0);
  const fps = times.length ? 1000 / mean(times) : 0;
  if (!noPlay) check(times.length > 5, `playing rendered ${times.length} frames (${fps.toFixed(1)} fps)`);

  await page.screenshot({ path: path.join(artefactDir, "report.png"), fullPage: false });
  check(errors.length === 0, `no page errors${errors.length ? ": " + errors.join("; ") : ""}`);
  check(remote.length === 0, `no network requests${remote.length ? ": " + remote.join(", ") : ""}`);
  const size = fs.readdirSync(reportDir).reduce((a, f) => a + fs.statSync(path.join(reportDir, f)).size, 0);
  const metrics = { parts: partCount, report_bytes: size, load_ms: loadMs, first_frame_ms: Math.round(firstFrameMs), fps: Number(fps.toFixed(1)), frames: times.length, cpu_ms_per_frame: Number(mean(work).toFixed(2)) };
  fs.writeFileSync(path.join(artefactDir, "metrics.json"), JSON.stringify(metrics, null, 1) + "\n");
  console.log("metrics " + JSON.stringify(metrics));
} finally {
  await browser.close();
}
if (failures) {
  console.log(`${failures} check(s) failed`);
  process.exit(1);
}
console.log("all browser checks passed");
