// Writes a small synthetic plan + frames export for a design (baustelle-design JSON), following
// docs/plan-format.md, for the report's browser test: parts go from a stock yard to their
// targets, carried by a "crane hook" and handed over to a "mobile robot" (simple collision
// shapes; no real kinematics). Deterministic.
// Usage: node make_fixture.mjs DESIGN.json OUT_DIR NAME PSI N_MAX
import fs from "node:fs";
import path from "node:path";

const [designPath, outDir, name = "plan", psi = "neighbors", nMaxText = "2"] = process.argv.slice(2);
const nMax = Number(nMaxText);
const design = JSON.parse(fs.readFileSync(designPath, "utf8"));
const parts = design.parts;
const n = parts.length;

// Placement order: ground parts first, then by height of the target.
const order = parts.map((p, i) => i).sort((a, b) => {
  const pa = parts[a], pb = parts[b];
  if (!!pa.ground !== !!pb.ground) return pa.ground ? -1 : 1;
  return pa.pose.position[2] - pb.pose.position[2] || a - b;
});
let xmin = Infinity, ymin = Infinity, ymax = -Infinity;
for (const p of parts) {
  xmin = Math.min(xmin, p.pose.position[0]);
  ymin = Math.min(ymin, p.pose.position[1]);
  ymax = Math.max(ymax, p.pose.position[1]);
}
const qOf = (p) => {
  const q = p.pose.quaternion;
  const s = Math.hypot(...q);
  return q.map((x) => x / s);
};
const stock = parts.map((p, i) => [xmin - 5 - 1.5 * (i % 4), ymin + 1.5 * Math.floor(i / 4), 0.6, 1, 0, 0, 0]);
const target = parts.map((p) => [...p.pose.position, ...qOf(p)]);

function lerpPose(a, b, f, lift = 0) {
  const p = [0, 1, 2].map((k) => a[k] + f * (b[k] - a[k]));
  p[2] += 4 * lift * f * (1 - f);
  let d = a[3] * b[3] + a[4] * b[4] + a[5] * b[5] + a[6] * b[6];
  const s = d < 0 ? -1 : 1;
  const q = [3, 4, 5, 6].map((k) => (1 - f) * a[k] + f * s * b[k]);
  const m = Math.hypot(...q);
  return [...p, ...q.map((x) => x / m)];
}

// Shapes: site pad, crane (tower, jib fixed; hook moves), mobile robot (base, mast, gripper).
const crane = [xmin - 3, ymax + 4];
const shapes = [
  { name: "yard", owner: "site", type: "box", size: [7, 6, 0.1] },
  { name: "tower", owner: "crane", type: "box", size: [1, 1, 14] },
  { name: "hook", owner: "crane", type: "sphere", radius: 0.25 },
  { name: "cable", owner: "crane", type: "capsule", radius: 0.05, length: 2 },
  { name: "base", owner: "mobile", type: "box", size: [1.6, 1.2, 0.6] },
  { name: "mast", owner: "mobile", type: "cylinder", radius: 0.15, length: 2.5 },
  { name: "gripper", owner: "mobile", type: "capsule", radius: 0.12, length: 0.5 },
  ...parts.map((p) => ({ name: p.id, owner: `part:${p.id}`, type: "convex", vertices: p.vertices })),
];
const fixed = {
  yard: [xmin - 7.75, ymin + 2, -0.05, 1, 0, 0, 0],
  tower: [crane[0], crane[1], 7, 1, 0, 0, 0],
};
const idle = [xmin - 2, ymin - 2, 0.3, 1, 0, 0, 0];

const PHASE = Number(process.env.FIXTURE_PHASE_SAMPLES ?? 5); // samples per phase (pick, lift, handover, place)
const samples = [];
const subgoals = [];
const grasps = [];
const placements = [];
const current = target.map((_, i) => stock[i]);
let hook = [crane[0], crane[1] - 3, 6, 1, 0, 0, 0];
let base = idle;
let t = 0;
const dt = 2.0;
function push() {
  const hookP = hook;
  const cable = [hook[0], hook[1], hook[2] + 1.25, 1, 0, 0, 0];
  const mast = [base[0], base[1], base[2] + 1.55, 1, 0, 0, 0];
  const gripper = [base[0] + 0.6, base[1], base[2] + 2.2, 1, 0, 0, 0];
  samples.push({
    t: Number(t.toFixed(6)),
    poses: [fixed.yard, fixed.tower, hookP, cable, base, mast, gripper, ...current.map((p) => p.slice())],
  });
  t += dt;
}
push();
// Subgoals of up to nMax parts; the horizon alternates so the n_h figure has a shape.
let step = 0, sg = 0;
while (step < n) {
  const nh = Math.min(n - step, 1 + (sg % nMax));
  const ids = [];
  const tBegin = samples[samples.length - 1].t;
  for (let j = 0; j < nh; ++j, ++step) {
    const i = order[step];
    ids.push(parts[i].id);
    const s = stock[i], g = target[i];
    const above = [s[0], s[1], s[2] + 0.4, 1, 0, 0, 0];
    const hand = [(s[0] + g[0]) / 2, (s[1] + g[1]) / 2, 3, 1, 0, 0, 0];
    const hookStart = hook;
    const t0 = samples[samples.length - 1].t;
    for (let k = 1; k <= PHASE; ++k) { hook = lerpPose(hookStart, above, k / PHASE); push(); } // pick
    const tPick = samples[samples.length - 1].t;
    for (let k = 1; k <= PHASE; ++k) { // lift: part with the hook
      hook = lerpPose(above, hand, k / PHASE, 1);
      current[i] = lerpPose(s, [hand[0], hand[1], hand[2] - 0.4, ...s.slice(3)], k / PHASE, 1);
      base = lerpPose(idle, [hand[0] - 0.6, hand[1], 0.3, 1, 0, 0, 0], k / PHASE);
      push();
    }
    const tHand = samples[samples.length - 1].t;
    const from = current[i];
    for (let k = 1; k <= PHASE; ++k) { // place: with the mobile robot
      current[i] = lerpPose(from, g, k / PHASE, 0.5);
      base = lerpPose([hand[0] - 0.6, hand[1], 0.3, 1, 0, 0, 0], [g[0] - 0.6, g[1] - 1.5, 0.3, 1, 0, 0, 0], k / PHASE);
      push();
    }
    const tPlace = samples[samples.length - 1].t;
    const baseFrom = base;
    for (let k = 1; k <= PHASE; ++k) { base = lerpPose(baseFrom, idle, k / PHASE); push(); } // retreat
    grasps.push({ part: parts[i].id, robot: "crane", t_begin: tPick, t_end: tHand, p_HP: [0, 0, -0.4], q_HP: [1, 0, 0, 0], subgoal: sg });
    grasps.push({ part: parts[i].id, robot: "mobile", t_begin: tHand, t_end: tPlace, p_HP: [0, 0, 0], q_HP: [1, 0, 0, 0], subgoal: sg });
    placements.push({ part: parts[i].id, t: tPlace, subgoal: sg });
    void t0;
  }
  const w = (k) => Number((0.01 * (1 + ((sg * 7 + k * 3) % 5))).toFixed(3)); // deterministic "timings"
  const seconds = { logic_stab: w(1), pose: w(2), seq: 2 * w(3), full: 3 * w(4), rrt: sg % 3 === 0 ? w(5) : 0 };
  seconds.total = Number(Object.values(seconds).reduce((a, b) => a + b, 0).toFixed(3));
  subgoals.push({
    index: sg, n_h: nh, parts: ids,
    skeleton: ids.map((id) => `(pick crane ${id}) (liftUp crane ${id}) (handover crane mobile ${id}) (place mobile ${id})`).join(" "),
    t_begin: tBegin, t_end: samples[samples.length - 1].t, psi: -1 - (sg % 3) / 2,
    candidates: { skeletons: 3, expansions: 4, evaluated: 2, exhausted: false },
    bound_used: sg % 3 === 0 ? "rrt" : "full",
    attempts: {
      pose: { calls: 2, solves: 2, restarts: sg % 2, restarted: sg % 2, feasible: 2 },
      seq: { calls: 1, solves: 1, restarts: 0, restarted: 0, feasible: 1 },
      full: { calls: 1, solves: 1, restarts: 0, restarted: 0, feasible: 1 },
      rrt: { calls: sg % 3 === 0 ? 1 : 0, solves: sg % 3 === 0 ? 1 : 0, restarts: 0, restarted: 0, feasible: sg % 3 === 0 ? 1 : 0 },
    },
    failed_horizons: [], seconds,
  });
  ++sg;
}
// Only-moving encoding: null where the pose equals the previous sample's.
for (let k = samples.length - 1; k > 0; --k) {
  samples[k].poses = samples[k].poses.map((p, s) => (JSON.stringify(p) === JSON.stringify(samples[k - 1].poses[s]) ? null : p));
}
const total = (key) => Number(subgoals.reduce((a, g) => a + g.seconds[key], 0).toFixed(3));
const restarts = subgoals.reduce((a, g) => a + g.attempts.pose.restarts + g.attempts.seq.restarts, 0);
const solves = subgoals.reduce((a, g) => a + g.attempts.pose.solves + g.attempts.seq.solves, 0);
const plan = {
  format: "baustelle-plan", version: 1, complete: true,
  design: { name: design.name, parts: n, hash: "fnv1a64:0000000000000000", file: path.resolve(designPath), origin: null },
  // A complete plan header (the report reads the plan through src/plan); the robots have no
  // joints: this fixture's motion is in its frames file.
  robots: Object.fromEntries(["crane", "mobile"].map((r) => [r, {
    urdf: `robots/${r}.urdf`, urdf_hash: "fnv1a64:0000000000000000", X_WB: [0, 0, 0, 1, 0, 0, 0],
    tool: r === "crane" ? "crane_hook" : "mobile_gripper", joints: [], lower: [], upper: [] }])),
  site: { part_scale: 1, stock: parts.map((p, i) => ({ part: p.id, X_WP: stock[i] })) },
  options: { psi, "n-max": nMax }, seed: 1, subgoals,
  trajectory: { t: samples.map((s) => s.t), crane: samples.map(() => []), mobile: samples.map(() => []) },
  grasps, placements, unplaced: [], planner_state: { n_h: 1, successes_in_row: 0, failures: [] },
  statistics: {
    parts_placed: n, parts_total: n, subgoals: subgoals.length,
    nlp_instances: solves, nlp_restarted_percent: (100 * restarts) / solves,
    motion_problems: subgoals.length, rrt_percent: (100 * subgoals.filter((g) => g.bound_used === "rrt").length) / subgoals.length,
    n_h: subgoals.map((g) => g.n_h),
    seconds: { logic_stab: total("logic_stab"), pose: total("pose"), seq: total("seq"), rrt_full: Number((total("rrt") + total("full")).toFixed(3)), total: total("total") },
  },
};
const frames = { format: "baustelle-frames", version: 1, design: design.name, shapes, samples };
fs.mkdirSync(outDir, { recursive: true });
fs.writeFileSync(path.join(outDir, `${name}.plan.json`), JSON.stringify(plan, null, 1));
fs.writeFileSync(path.join(outDir, `${name}.frames.json`), JSON.stringify(frames));
console.log(`fixture: ${n} parts, ${samples.length} samples, ${subgoals.length} subgoals -> ${outDir}/${name}.*`);
