// The viewer's input: `window.BAUSTELLE_REPORT`, set by data.js that `baustelle report` writes
// beside index.html (format "baustelle-viewer-data", version 1; docs/report.md). A <script> file
// rather than JSON because browsers refuse fetch() of file:// URLs.

/** One collision shape, as in the frames export (docs/plan-format.md). Lengths in metres. */
export interface ShapeSpec {
  name: string;
  owner: string; // "crane" | "mobile" | "site" | "part:ID"
  type: "box" | "sphere" | "capsule" | "cylinder" | "convex" | "mesh";
  size?: [number, number, number]; // box: full edge lengths
  radius?: number;
  length?: number; // capsule/cylinder: along local z (capsule: between the cap centres)
  vertices?: number[][]; // convex, mesh: in the shape frame
  faces?: number[][]; // mesh (a part that is not convex): convex polygons, CCW from outside
}

/** A part of the design and what the run did with it. */
export interface PartInfo {
  id: string;
  shape: number; // index into shapes, -1 if the frames have no shape for it
  step: number; // 0-based placement step, -1: not placed
  t: number | null; // s, plan time of its placement
  subgoal: number | null;
  n_h: number | null; // horizon of the subgoal that placed it
  psi: number | null; // P_stab value of that subgoal's skeleton
  stable: boolean | null; // the structure stands after its placement (null: not checked)
  bound: string | null; // "full" | "rrt"
  target: number[]; // pose [x, y, z, qw, qx, qy, qz] of its design frame at the target
  props?: string[]; // ids of the temporary props standing while its subgoal is executed
}

/** A temporary prop (docs/plan-format.md, "props"): a vertical shore from the ground to top. */
export interface PropInfo {
  id: string;
  part: string; // the part it holds
  top: [number, number, number]; // m, its head; its foot is (top[0], top[1], 0)
  installed_before: number; // subgoal index
  removed_after: number; // subgoal index, -1: never removed
  t_installed: number; // s, it stands from here
  t_removed: number; // s, it stands until here; -1: to the end
}

/**
 * Whether a prop stands at plan time t: from t_installed until t_removed (excluded, so that at
 * the sample two subgoals share the props are those of the later one, and the end of the plan
 * shows the props it leaves standing), or to the end.
 */
export function propStandsAt(p: PropInfo, t: number): boolean {
  return t >= p.t_installed && (p.removed_after < 0 || p.t_removed < 0 || t < p.t_removed);
}

export interface SubgoalInfo {
  index: number;
  n_h: number;
  parts: string[];
  t_begin: number;
  t_end: number;
  bound_used: string;
  psi: number | null;
}

export interface ReportData {
  format: "baustelle-viewer-data";
  version: 1;
  title: string;
  design: string;
  psi: string;
  shapes: ShapeSpec[];
  /** base64 of a little-endian Float64Array: the sample times, s, strictly increasing. */
  times: string;
  /** CSR over shapes: keys of shape i are key_sample/key_pose[track_begin[i] .. track_begin[i+1]). */
  track_begin: number[];
  /** base64 Int32Array: sample index of each key (ascending within a track). */
  key_sample: string;
  /** base64 Float32Array: 7 numbers per key, pose [x, y, z, qw, qx, qy, qz]. */
  key_pose: string;
  parts: PartInfo[];
  subgoals: SubgoalInfo[];
  props?: PropInfo[]; // absent in reports from before props
  prop_radius?: number; // m, the plan's options.prop_radius
}

/** Decoded, typed-array form of ReportData's tracks. */
export interface Tracks {
  times: Float64Array;
  begin: Int32Array;
  keySample: Int32Array;
  keyTime: Float64Array;
  keyPose: Float32Array;
}

function bytes(b64: string): ArrayBuffer {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
  return out.buffer;
}

export function decodeTracks(data: ReportData): Tracks {
  const times = new Float64Array(bytes(data.times));
  const keySample = new Int32Array(bytes(data.key_sample));
  const keyPose = new Float32Array(bytes(data.key_pose));
  if (keyPose.length !== 7 * keySample.length) throw new Error("viewer data: key_pose size");
  const begin = Int32Array.from(data.track_begin);
  if (begin.length !== data.shapes.length + 1 || begin[begin.length - 1] !== keySample.length)
    throw new Error("viewer data: track_begin does not match the keys");
  const keyTime = new Float64Array(keySample.length);
  for (let k = 0; k < keySample.length; ++k) keyTime[k] = times[keySample[k]];
  return { times, begin, keySample, keyTime, keyPose };
}

/**
 * Pose of shape s at time t into out[0..6] (position lerped, quaternion nlerped along the
 * shorter arc). Before the first key / after the last the end key holds. Returns false if the
 * shape has no keys.
 */
export function poseAt(tr: Tracks, s: number, t: number, out: Float64Array): boolean {
  const lo0 = tr.begin[s], hi0 = tr.begin[s + 1];
  if (hi0 <= lo0) return false;
  const kt = tr.keyTime, p = tr.keyPose;
  let k: number;
  if (t <= kt[lo0]) k = lo0;
  else if (t >= kt[hi0 - 1]) k = hi0 - 1;
  else {
    // Largest key with time <= t.
    let lo = lo0, hi = hi0 - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (kt[mid] <= t) lo = mid;
      else hi = mid;
    }
    const f = (t - kt[lo]) / (kt[hi] - kt[lo]);
    const a = 7 * lo, b = 7 * hi;
    for (let i = 0; i < 3; ++i) out[i] = p[a + i] + f * (p[b + i] - p[a + i]);
    const sign = p[a + 3] * p[b + 3] + p[a + 4] * p[b + 4] + p[a + 5] * p[b + 5] + p[a + 6] * p[b + 6] < 0 ? -1 : 1;
    let n = 0;
    for (let i = 3; i < 7; ++i) {
      out[i] = (1 - f) * p[a + i] + f * sign * p[b + i];
      n += out[i] * out[i];
    }
    n = Math.sqrt(n) || 1;
    for (let i = 3; i < 7; ++i) out[i] /= n;
    return true;
  }
  for (let i = 0; i < 7; ++i) out[i] = p[7 * k + i];
  return true;
}
