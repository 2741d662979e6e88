// The plan's temporary props in the 3-D view: one vertical cylinder per prop from the ground to
// its head, shown while it stands (from t_installed to t_removed, or to the end).
import * as THREE from "three";
import { propStandsAt, PropInfo, ReportData } from "./data";

/** What the viewer hooks report of a prop: whether it is drawn, and where. */
export interface PropState {
  visible: boolean;
  x: number; // m, the axis
  y: number;
  bottom: number; // m, z of its foot
  top: number; // m, z of its head
  radius: number; // m
}

export interface PropLayer {
  /** Shows the props standing at plan time t. */
  apply(t: number): void;
  /** By prop id. */
  states(): Record<string, PropState>;
}

export const PROP_COLOUR = 0x009e73;

export function addProps(scene: THREE.Scene, data: ReportData): PropLayer {
  const props: PropInfo[] = data.props ?? [];
  const radius = data.prop_radius ?? 0.05;
  // A unit cylinder standing on z = 0 (three's axis is y; ours is z), scaled to each prop.
  const unit = new THREE.CylinderGeometry(1, 1, 1, 16).rotateX(Math.PI / 2).translate(0, 0, 0.5);
  const material = new THREE.MeshLambertMaterial({ color: PROP_COLOUR });
  const meshes = props.map((p) => {
    const m = new THREE.Mesh(unit, material);
    m.name = `prop:${p.id}`;
    m.position.set(p.top[0], p.top[1], 0);
    m.scale.set(radius, radius, Math.max(p.top[2], 1e-6));
    m.raycast = () => {}; // picking hits the parts
    m.visible = false;
    scene.add(m);
    return m;
  });
  return {
    apply(t: number): void {
      props.forEach((p, k) => (meshes[k].visible = propStandsAt(p, t)));
    },
    states(): Record<string, PropState> {
      const out: Record<string, PropState> = {};
      props.forEach((p, k) => {
        const m = meshes[k];
        out[p.id] = { visible: m.visible, x: m.position.x, y: m.position.y, bottom: m.position.z, top: m.position.z + m.scale.z, radius: m.scale.x };
      });
      return out;
    },
  };
}
