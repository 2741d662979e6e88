// Baustelle's report viewer: the construction replayed in 3-D from the frames that
// `baustelle report` packs into data.js. One mesh per shape (a few hundred draw calls for the
// pavilion); per frame only the poses are interpolated from typed arrays.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { ConvexGeometry } from "three/examples/jsm/geometries/ConvexGeometry.js";
import { decodeTracks, poseAt, PartInfo, ReportData, ShapeSpec, Tracks } from "./data";
import { addProps, PropState } from "./props";

declare global {
  interface Window {
    BAUSTELLE_REPORT?: ReportData;
    baustelle?: ViewerHooks;
  }
}

/** What the browser test (and a curious person in the console) can ask the viewer. */
interface ViewerHooks {
  ready: boolean;
  firstFrameMs: number; // performance.now() at the first rendered frame
  partCount: number; // part instances in the scene
  duration: number; // s of plan time
  setTime(t: number): void;
  play(speed?: number): void;
  pause(): void;
  /** World pose [x, y, z, qw, qx, qy, qz] of each part's mesh, by part id. */
  partPoses(): Record<string, number[]>;
  /** Screen position (CSS px, page coordinates) of a part's centre, or null if off screen. */
  screenOf(id: string): { x: number; y: number; depth: number } | null;
  /** The temporary props by id: drawn or not at the current time, and their cylinder. */
  props(): Record<string, PropState>;
  /** Frame times (ms) recorded while playing. */
  frameTimes: number[];
  /** Time (ms) spent per rendered frame in pose interpolation + renderer.render (CPU side). */
  workTimes: number[];
  selected: string | null;
}

// Dark (first) to light (last), as the SVG figures (report/design_picture.cpp).
const RAMP = [0x221150, 0x5f187f, 0xb63679, 0xf7705c, 0xfcefb4].map((c) => new THREE.Color(c));
function ramp(t: number): THREE.Color {
  const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
  const k = Math.min(Math.floor(x), RAMP.length - 2);
  return RAMP[k].clone().lerp(RAMP[k + 1], x - k);
}

function el<T extends HTMLElement>(id: string): T {
  const e = document.getElementById(id);
  if (!e) throw new Error(`viewer: page has no #${id}`);
  return e as T;
}

function geometryOf(s: ShapeSpec): THREE.BufferGeometry {
  switch (s.type) {
    case "box": {
      const [x, y, z] = s.size ?? [1, 1, 1];
      return new THREE.BoxGeometry(x, y, z);
    }
    case "sphere":
      return new THREE.SphereGeometry(s.radius ?? 0.5, 24, 16);
    case "capsule": {
      const g = new THREE.CapsuleGeometry(s.radius ?? 0.5, s.length ?? 1, 6, 16);
      return g.rotateX(Math.PI / 2); // three's axis is y; ours is z
    }
    case "cylinder": {
      const r = s.radius ?? 0.5;
      return new THREE.CylinderGeometry(r, r, s.length ?? 1, 24).rotateX(Math.PI / 2);
    }
    case "convex": {
      const pts = (s.vertices ?? []).map((v) => new THREE.Vector3(v[0], v[1], v[2]));
      const g = new ConvexGeometry(pts);
      g.computeVertexNormals();
      return g;
    }
    case "mesh": {
      // A non-convex part: its exact surface, each convex face as a fan, flat-shaded.
      const v = s.vertices ?? [];
      const position: number[] = [];
      for (const face of s.faces ?? []) {
        for (let k = 1; k + 1 < face.length; ++k) {
          for (const i of [face[0], face[k], face[k + 1]]) position.push(v[i][0], v[i][1], v[i][2]);
        }
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(position, 3));
      g.computeVertexNormals();
      return g;
    }
  }
}

function fmtTime(t: number): string {
  if (t < 120) return `${t.toFixed(1)} s`;
  const m = Math.floor(t / 60);
  if (m < 120) return `${m} min ${Math.floor(t - 60 * m)} s`;
  return `${Math.floor(m / 60)} h ${m % 60} min`;
}

function start(data: ReportData): void {
  const tracks: Tracks = decodeTracks(data);
  const times = tracks.times;
  const t0 = times.length ? times[0] : 0;
  // The timeline runs on past the robots' last sample while the crew takes out the props the
  // finished structure no longer needs (docs/plan-format.md, "The crew's window").
  const removals = (data.props ?? []).filter((p) => p.removed_after >= 0).map((p) => p.t_removed);
  const t1 = Math.max(times.length ? times[times.length - 1] : 0, ...removals);

  const canvas = el<HTMLCanvasElement>("scene");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f2ec);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 5000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a7f70, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(-30, -50, 80);
  scene.add(sun);

  // Shapes: the parts in one BatchedMesh (one draw call for hundreds of unique convex parts)
  // with their outlines in one LineSegments; robots and site as plain meshes.
  const placedCount = data.parts.filter((p) => p.step >= 0).length;
  const robotMaterial = {
    crane: new THREE.MeshLambertMaterial({ color: 0xe0a526, transparent: true, opacity: 0.85 }),
    mobile: new THREE.MeshLambertMaterial({ color: 0x3a6ea5, transparent: true, opacity: 0.9 }),
    site: new THREE.MeshLambertMaterial({ color: 0xb9b3a6 }),
  };
  const partOfShape = new Map<number, number>(); // shape index -> index into parts[]
  const parts: PartInfo[] = [];
  for (const p of data.parts) {
    if (p.shape < 0) continue;
    partOfShape.set(p.shape, parts.length);
    parts.push(p);
  }
  const partGeometry = parts.map((p) => geometryOf(data.shapes[p.shape]).toNonIndexed());
  for (const g of partGeometry) for (const name of Object.keys(g.attributes)) if (name !== "position" && name !== "normal") g.deleteAttribute(name);
  const partColour = parts.map((p) =>
    p.step >= 0 ? ramp(placedCount > 1 ? p.step / (placedCount - 1) : 0) : new THREE.Color(0x999999)
  );
  const vertexTotal = partGeometry.reduce((a, g) => a + g.getAttribute("position").count, 0);
  const batch = new THREE.BatchedMesh(Math.max(parts.length, 1), Math.max(vertexTotal, 3), undefined, new THREE.MeshLambertMaterial({ color: 0xffffff }));
  batch.perObjectFrustumCulled = false;
  batch.sortObjects = false;
  const instance = partGeometry.map((g, k) => {
    const id = batch.addInstance(batch.addGeometry(g));
    batch.setColorAt(id, partColour[k]);
    return id;
  });
  scene.add(batch);
  const partMatrix = parts.map(() => new THREE.Matrix4());
  const partBox = partGeometry.map((g) => (g.computeBoundingBox(), g.boundingBox!.clone()));
  const one = new THREE.Vector3(1, 1, 1);
  // Outlines: each part's feature edges in its frame, transformed on the CPU every frame.
  const localEdges = partGeometry.map((g) => new THREE.EdgesGeometry(g, 20).getAttribute("position").array as Float32Array);
  const edgeStart: number[] = [];
  let edgeFloats = 0;
  for (const e of localEdges) {
    edgeStart.push(edgeFloats);
    edgeFloats += e.length;
  }
  const edgePositions = new Float32Array(edgeFloats);
  const edgeGeometry = new THREE.BufferGeometry();
  edgeGeometry.setAttribute("position", new THREE.BufferAttribute(edgePositions, 3));
  const outlines = new THREE.LineSegments(edgeGeometry, new THREE.LineBasicMaterial({ color: 0x2e2a26, transparent: true, opacity: 0.35 }));
  outlines.frustumCulled = false;
  outlines.raycast = () => {}; // picking hits the parts, not their outlines
  scene.add(outlines);

  // Ghost of the finished building: every part's outline at its target, faint, so the
  // structure can be seen growing into it.
  const ghostPositions = new Float32Array(edgeFloats);
  parts.forEach((p, k) => {
    const T = p.target;
    const M = new THREE.Matrix4().compose(new THREE.Vector3(T[0], T[1], T[2]), new THREE.Quaternion(T[4], T[5], T[6], T[3]), one);
    const src = localEdges[k], o = edgeStart[k], w = new THREE.Vector3();
    for (let i = 0; i < src.length; i += 3) {
      w.set(src[i], src[i + 1], src[i + 2]).applyMatrix4(M);
      ghostPositions.set([w.x, w.y, w.z], o + i);
    }
  });
  const ghostGeometry = new THREE.BufferGeometry();
  ghostGeometry.setAttribute("position", new THREE.BufferAttribute(ghostPositions, 3));
  const ghost = new THREE.LineSegments(ghostGeometry, new THREE.LineBasicMaterial({ color: 0x8a8478, transparent: true, opacity: 0.25 }));
  ghost.raycast = () => {};
  scene.add(ghost);

  const meshes: (THREE.Mesh | null)[] = data.shapes.map((s, i) => {
    if (partOfShape.has(i)) return null;
    const owner = s.owner as keyof typeof robotMaterial;
    const mesh = new THREE.Mesh(geometryOf(s), robotMaterial[owner] ?? robotMaterial.site);
    mesh.matrixAutoUpdate = false;
    mesh.name = s.name;
    scene.add(mesh);
    return mesh;
  });

  const propLayer = addProps(scene, data);

  const pose = new Float64Array(7);
  const q = new THREE.Quaternion();
  const v = new THREE.Vector3();
  function applyTime(t: number): void {
    for (let s = 0; s < data.shapes.length; ++s) {
      const k = partOfShape.get(s);
      const has = poseAt(tracks, s, t, pose);
      if (k === undefined) {
        const m = meshes[s]!;
        m.visible = has;
        if (!has) continue;
        v.set(pose[0], pose[1], pose[2]);
        q.set(pose[4], pose[5], pose[6], pose[3]);
        m.matrix.compose(v, q, one);
        m.matrixWorldNeedsUpdate = true;
        continue;
      }
      batch.setVisibleAt(instance[k], has);
      if (!has) continue;
      v.set(pose[0], pose[1], pose[2]);
      q.set(pose[4], pose[5], pose[6], pose[3]);
      const M = partMatrix[k].compose(v, q, one);
      batch.setMatrixAt(instance[k], M);
      const e = M.elements, src = localEdges[k], o = edgeStart[k];
      for (let i = 0; i < src.length; i += 3) {
        const x = src[i], y = src[i + 1], z = src[i + 2];
        edgePositions[o + i] = e[0] * x + e[4] * y + e[8] * z + e[12];
        edgePositions[o + i + 1] = e[1] * x + e[5] * y + e[9] * z + e[13];
        edgePositions[o + i + 2] = e[2] * x + e[6] * y + e[10] * z + e[14];
      }
    }
    edgeGeometry.getAttribute("position").needsUpdate = true;
    propLayer.apply(t);
  }

  // Ground and camera fitted to everything at the start and at the end.
  const bounds = new THREE.Box3();
  for (const t of [t0, t1]) {
    applyTime(t);
    scene.updateMatrixWorld(true);
    for (const m of meshes) if (m && m.visible) bounds.expandByObject(m);
    parts.forEach((_, k) => batch.getVisibleAt(instance[k]) && bounds.union(partBox[k].clone().applyMatrix4(partMatrix[k])));
  }
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-5, -5, 0), new THREE.Vector3(5, 5, 5));
  const size = bounds.getSize(new THREE.Vector3());
  const centre = bounds.getCenter(new THREE.Vector3());
  const groundSize = 1.3 * Math.max(size.x, size.y, 4);
  const ground = new THREE.Mesh(
    new THREE.PlaneGeometry(groundSize, groundSize),
    new THREE.MeshLambertMaterial({ color: 0xdcd8cc })
  );
  ground.position.set(centre.x, centre.y, -0.002);
  scene.add(ground);
  const grid = new THREE.GridHelper(groundSize, Math.max(4, Math.round(groundSize)), 0xc2bdae, 0xc9c5b8);
  grid.rotateX(Math.PI / 2);
  grid.position.set(centre.x, centre.y, 0);
  scene.add(grid);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  const az = (-55 * Math.PI) / 180, el0 = (30 * Math.PI) / 180;
  // Far enough that the bounding sphere fits the vertical field of view.
  const radius = 0.5 * size.length();
  const dist = (1.05 * radius) / Math.sin((camera.fov * Math.PI) / 360);
  camera.position.set(
    controls.target.x + dist * Math.cos(el0) * Math.cos(az),
    controls.target.y + dist * Math.cos(el0) * Math.sin(az),
    controls.target.z + dist * Math.sin(el0)
  );
  camera.far = 20 * dist;
  camera.near = dist / 1000;
  camera.updateProjectionMatrix();
  controls.update();

  // Timeline.
  const slider = el<HTMLInputElement>("timeline");
  const playButton = el<HTMLButtonElement>("play");
  const speedSelect = el<HTMLSelectElement>("speed");
  const timeLabel = el<HTMLSpanElement>("time");
  const stepLabel = el<HTMLSpanElement>("step");
  const jumpInput = el<HTMLInputElement>("jump");
  const jumpList = el<HTMLDataListElement>("part-ids");
  const info = el<HTMLDivElement>("info");
  const SLIDER_MAX = 10000;
  slider.max = String(SLIDER_MAX);
  // Default speed: the whole run in about a minute.
  const duration = Math.max(t1 - t0, 1e-9);
  for (const s of [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000]) {
    const o = document.createElement("option");
    o.value = String(s);
    o.textContent = `${s}x`;
    speedSelect.appendChild(o);
  }
  const want = duration / 60;
  let best = "1";
  for (const o of Array.from(speedSelect.options)) if (Number(o.value) <= want) best = o.value;
  speedSelect.value = best;
  const placements = data.parts
    .filter((p) => p.step >= 0 && p.t !== null)
    .sort((a, b) => a.step - b.step);
  for (const p of placements) {
    const o = document.createElement("option");
    o.value = p.id;
    jumpList.appendChild(o);
  }

  let t = t0;
  let playing = false;
  let lastWall = 0;
  let dirty = true;
  const hooks: ViewerHooks = {
    ready: false,
    firstFrameMs: 0,
    partCount: batch.instanceCount,
    duration,
    setTime: (x: number) => setTime(x),
    play: (speed?: number) => {
      if (speed) speedSelect.value = String(speed);
      setPlaying(true);
    },
    pause: () => setPlaying(false),
    partPoses: () => {
      const out: Record<string, number[]> = {};
      parts.forEach((p, k) => {
        const pos = new THREE.Vector3(), rot = new THREE.Quaternion(), sc = new THREE.Vector3();
        batch.getMatrixAt(instance[k], new THREE.Matrix4()).decompose(pos, rot, sc);
        out[p.id] = [pos.x, pos.y, pos.z, rot.w, rot.x, rot.y, rot.z];
      });
      return out;
    },
    screenOf: (id: string) => {
      const k = parts.findIndex((p) => p.id === id);
      if (k < 0) return null;
      const c = partBox[k].getCenter(new THREE.Vector3()).applyMatrix4(batch.getMatrixAt(instance[k], new THREE.Matrix4()));
      const depth = c.distanceTo(camera.position);
      c.project(camera);
      if (Math.abs(c.x) > 1 || Math.abs(c.y) > 1 || c.z > 1) return null;
      const r = canvas.getBoundingClientRect();
      return { x: r.left + ((c.x + 1) / 2) * r.width, y: r.top + ((1 - c.y) / 2) * r.height, depth };
    },
    props: () => propLayer.states(),
    frameTimes: [],
    workTimes: [],
    selected: null,
  };
  window.baustelle = hooks;

  function placedBy(time: number): number {
    let n = 0;
    for (const p of placements) if ((p.t as number) <= time + 1e-9) ++n;
    return n;
  }
  function setTime(x: number): void {
    t = Math.min(Math.max(x, t0), t1);
    slider.value = String(Math.round(((t - t0) / duration) * SLIDER_MAX));
    dirty = true;
  }
  function setPlaying(on: boolean): void {
    playing = on;
    if (on && t >= t1) setTime(t0);
    playButton.textContent = on ? "\u275a\u275a pause" : "\u25b6 play";
    lastWall = performance.now();
  }
  playButton.addEventListener("click", () => setPlaying(!playing));
  slider.addEventListener("input", () => {
    t = t0 + (Number(slider.value) / SLIDER_MAX) * duration;
    dirty = true;
  });
  function jump(): void {
    const p = data.parts.find((x) => x.id === jumpInput.value.trim());
    if (!p || p.t === null) {
      jumpInput.setCustomValidity("no placed part with this id");
      jumpInput.reportValidity();
      return;
    }
    jumpInput.setCustomValidity("");
    setPlaying(false);
    // Show the step that places it: from its subgoal's start.
    const sg = data.subgoals.find((s) => s.index === p.subgoal);
    setTime(sg ? sg.t_begin : p.t);
    select(p);
  }
  el<HTMLButtonElement>("jump-go").addEventListener("click", jump);
  jumpInput.addEventListener("keydown", (e) => {
    if (e.key === "Enter") jump();
  });
  window.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type === "text") return;
    if (e.key === " ") {
      e.preventDefault();
      setPlaying(!playing);
    }
  });

  // Picking.
  let selectedPart = -1;
  const highlight = new THREE.Color(0x19c3a0);
  function select(p: PartInfo | null): void {
    if (selectedPart >= 0) batch.setColorAt(instance[selectedPart], partColour[selectedPart]);
    selectedPart = p ? parts.indexOf(p) : -1;
    hooks.selected = p ? p.id : null;
    if (!p) {
      info.innerHTML = "<em>Click a part to see when and how it was placed.</em>";
      dirty = true;
      return;
    }
    if (selectedPart >= 0) batch.setColorAt(instance[selectedPart], highlight);
    const row = (k: string, val: string) => `<tr><th>${k}</th><td>${val}</td></tr>`;
    const num = (x: number | null, d = 3) => (x === null ? "\u2013" : x.toFixed(d));
    info.innerHTML =
      `<div class="part-id" data-part="${p.id}">part <b>${p.id}</b></div><table>` +
      row("placement step", p.step >= 0 ? `${p.step + 1} of ${data.parts.length}` : "not placed") +
      row("placed at", p.t === null ? "\u2013" : fmtTime(p.t)) +
      row("subgoal", p.subgoal === null ? "\u2013" : String(p.subgoal)) +
      row("n<sub>h</sub> then", p.n_h === null ? "\u2013" : String(p.n_h)) +
      row(`\u03c8 (${data.psi || "P_stab"})`, num(p.psi)) +
      row("path from", p.bound === null ? "\u2013" : p.bound === "rrt" ? "P_RRT" : "P_full") +
      row("props then", p.props && p.props.length ? p.props.join(", ") : "none") +
      row("stands after it", verdict(p)) +
      "</table>";
    dirty = true;
  }
  select(null);
  function verdict(p: PartInfo): string {
    if (p.stable === null) return "not checked";
    const n = p.props?.length ?? 0;
    const on = n ? ` (on ${n} prop${n === 1 ? "" : "s"})` : "";
    return p.stable ? `yes${on}` : `<b>no</b>${on}`;
  }
  const raycaster = new THREE.Raycaster();
  let downAt: { x: number; y: number } | null = null;
  canvas.addEventListener("pointerdown", (e) => (downAt = { x: e.clientX, y: e.clientY }));
  canvas.addEventListener("pointerup", (e) => {
    if (!downAt || Math.hypot(e.clientX - downAt.x, e.clientY - downAt.y) > 4) return; // a drag
    const r = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, 1 - ((e.clientY - r.top) / r.height) * 2);
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObject(batch, false)[0];
    const k = hit && hit.batchId !== undefined ? instance.indexOf(hit.batchId) : -1;
    select(k >= 0 ? parts[k] : null);
  });

  function resize(): void {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
      dirty = true;
    }
  }
  controls.addEventListener("change", () => (dirty = true));

  let lastFrame = 0;
  function frame(now: number): void {
    requestAnimationFrame(frame);
    resize();
    if (playing) {
      const dt = (now - lastWall) / 1000;
      lastWall = now;
      t = Math.min(t + dt * Number(speedSelect.value), t1);
      slider.value = String(Math.round(((t - t0) / duration) * SLIDER_MAX));
      if (t >= t1) setPlaying(false);
      if (lastFrame) hooks.frameTimes.push(now - lastFrame);
      dirty = true;
    }
    lastFrame = now;
    if (!dirty) return;
    dirty = false;
    const w0 = performance.now();
    applyTime(t);
    timeLabel.textContent = `${fmtTime(t - t0)} / ${fmtTime(duration)}`;
    stepLabel.textContent = `${placedBy(t)} of ${data.parts.length} parts placed`;
    renderer.render(scene, camera);
    if (playing) hooks.workTimes.push(performance.now() - w0);
    if (!hooks.ready) {
      hooks.ready = true;
      hooks.firstFrameMs = performance.now();
      document.body.dataset.ready = "1";
    }
  }
  requestAnimationFrame(frame);
}

try {
  if (!window.BAUSTELLE_REPORT) throw new Error("data.js is missing or did not load (keep it beside index.html)");
  start(window.BAUSTELLE_REPORT);
} catch (e) {
  const box = document.getElementById("info");
  if (box) box.textContent = `The 3-D view could not start: ${(e as Error).message}`;
  document.body.dataset.error = String((e as Error).message);
  console.error(e);
}
