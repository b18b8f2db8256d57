// 3D view of the slave side: arm (from the joint frames the server sends), gripper, table,
// block, the virtual sphere around the block, the operator directions n_i scaled by λ_i
// (paper Fig. 2) and the force cues f_i. Robot base frame: z up, x towards the block.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const DIR_COLORS = [0x42a5f5, 0xab47bc, 0x66bb6a, 0xffca28, 0x26c6da, 0xef5350];
export const dirColorCss = (i) => '#' + DIR_COLORS[i % DIR_COLORS.length].toString(16).padStart(6, '0');

function poseToMatrix(p) {  // [x y z qx qy qz qw]
  const m = new THREE.Matrix4();
  m.compose(new THREE.Vector3(p[0], p[1], p[2]), new THREE.Quaternion(p[3], p[4], p[5], p[6]).normalize(),
            new THREE.Vector3(1, 1, 1));
  return m;
}

export class ConsoleView {
  constructor(container) {
    // `?aa=0`: no multisampling (much cheaper on a software rasteriser such as SwiftShader).
    const antialias = new URLSearchParams(location.search).get('aa') !== '0';
    this.renderer = new THREE.WebGLRenderer({ antialias, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1d2026);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-0.15, -1.15, 0.85);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.45, 0.02, 0.18);
    this.controls.update();

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -1.5, 2.5);
    this.scene.add(sun);
    const axes = new THREE.AxesHelper(0.15);
    this.scene.add(axes);

    this.table = new THREE.Mesh(new THREE.BoxGeometry(1.6, 1.4, 0.04),
                                new THREE.MeshStandardMaterial({ color: 0x8d6e52, roughness: 0.9 }));
    this.table.position.set(0.35, 0, -0.02);
    this.scene.add(this.table);
    const grid = new THREE.GridHelper(1.4, 14, 0x6d5640, 0x6d5640);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(0.35, 0, 0.001);
    this.scene.add(grid);

    this.linkMat = new THREE.MeshStandardMaterial({ color: 0xd0d4da, metalness: 0.3, roughness: 0.5 });
    this.jointMat = new THREE.MeshStandardMaterial({ color: 0x37474f, metalness: 0.4, roughness: 0.5 });
    this.links = [];
    this.jointHousings = [];
    this.arm = new THREE.Group();
    this.scene.add(this.arm);
    const pedestal = new THREE.Mesh(new THREE.CylinderGeometry(0.09, 0.11, 0.02, 32), this.jointMat);
    pedestal.rotation.x = Math.PI / 2;
    pedestal.position.z = 0.01;
    this.scene.add(pedestal);

    // Gripper: palm and two fingers in the tool frame (Z_G approach, X_G closing).
    this.gripper = new THREE.Group();
    this.gripper.matrixAutoUpdate = false;
    this.fingerMat = new THREE.MeshStandardMaterial({ color: 0x90a4ae, metalness: 0.5, roughness: 0.4 });
    this.palm = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), this.jointMat);
    this.fingers = [0, 1].map(() => new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), this.fingerMat));
    // Mount between the flange and the palm, along Z_G.
    this.mount = new THREE.Mesh(new THREE.CylinderGeometry(0.03, 0.03, 1, 20), this.linkMat);
    this.mount.rotation.x = Math.PI / 2;
    this.gripper.add(this.palm, this.mount, ...this.fingers);
    this.scene.add(this.gripper);
    this.tcp = new THREE.AxesHelper(0.05);
    this.gripper.add(this.tcp);

    // Block.
    this.block = new THREE.Mesh(new THREE.BoxGeometry(0.21, 0.09, 0.03),
                                new THREE.MeshStandardMaterial({ color: 0xc58b4a, roughness: 0.8 }));
    this.block.matrixAutoUpdate = false;
    this.block.add(new THREE.LineSegments(new THREE.EdgesGeometry(this.block.geometry),
                                          new THREE.LineBasicMaterial({ color: 0x5d3a1a })));
    this.scene.add(this.block);

    // Virtual sphere centred on the block, through the gripper.
    this.sphere = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 20),
                                 new THREE.MeshBasicMaterial({ color: 0x64b5f6, wireframe: true, transparent: true,
                                                               opacity: 0.16 }));
    this.scene.add(this.sphere);
    this.bearing = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
                                  new THREE.LineDashedMaterial({ color: 0x90caf9, dashSize: 0.02, gapSize: 0.015 }));
    this.scene.add(this.bearing);

    this.dirArrows = [];   // operator directions, length ∝ λ
    this.cueArrows = [];   // force cues f
    this.rollArcs = [];    // rotational directions drawn as arcs about their axis
    for (let i = 0; i < 6; ++i) {
      const a = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, DIR_COLORS[i], 0.025, 0.015);
      const c = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xff5722, 0.03, 0.02);
      a.visible = c.visible = false;
      this.scene.add(a, c);
      this.dirArrows.push(a);
      this.cueArrows.push(c);
      const arc = new THREE.Mesh(new THREE.TorusGeometry(0.05, 0.004, 6, 32, Math.PI * 1.5),
                                 new THREE.MeshBasicMaterial({ color: DIR_COLORS[i] }));
      arc.visible = false;
      this.scene.add(arc);
      this.rollArcs.push(arc);
    }
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  resize() {
    const w = window.innerWidth, h = window.innerHeight;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  setScene(sc) {
    if (sc.object_size) this.block.geometry = new THREE.BoxGeometry(...sc.object_size);
    this.block.children[0].geometry = new THREE.EdgesGeometry(this.block.geometry);
    this.fingerSpec = sc.gripper || { finger_length_m: 0.06, finger_width_m: 0.02, finger_thickness_m: 0.01,
                                      tcp_offset_m: 0.17 };
  }

  link(i) {
    while (this.links.length <= i) {
      const m = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 20), this.linkMat);
      this.arm.add(m);
      this.links.push(m);
    }
    return this.links[i];
  }
  housing(i) {
    while (this.jointHousings.length <= i) {
      const m = new THREE.Mesh(new THREE.CylinderGeometry(0.045, 0.045, 0.1, 24), this.jointMat);
      this.arm.add(m);
      this.jointHousings.push(m);
    }
    return this.jointHousings[i];
  }

  update(s) {
    // Arm: cylinders between successive distinct origins (base, joints, flange).
    const pts = s.origins.map((p) => new THREE.Vector3(p[0], p[1], p[2]));
    let n = 0;
    const up = new THREE.Vector3(0, 1, 0);
    for (let i = 0; i + 1 < pts.length; ++i) {
      const a = pts[i], b = pts[i + 1];
      const len = a.distanceTo(b);
      if (len < 1e-3) continue;
      const m = this.link(n++);
      m.visible = true;
      const r = i >= 4 ? 0.028 : 0.04;
      m.scale.set(r, len, r);
      m.position.copy(a).add(b).multiplyScalar(0.5);
      m.quaternion.setFromUnitVectors(up, b.clone().sub(a).normalize());
    }
    for (let i = n; i < this.links.length; ++i) this.links[i].visible = false;
    s.axes.forEach((z, i) => {
      const h = this.housing(i);
      const o = pts[i + 1];
      h.position.copy(o);
      h.quaternion.setFromUnitVectors(up, new THREE.Vector3(z[0], z[1], z[2]).normalize());
      const r = i >= 3 ? 0.6 : 1.0;
      h.scale.set(r, r, r);
    });

    // Gripper in the tool frame: palm at −finger_length along Z_G, fingers ± opening/2 on X_G.
    const f = this.fingerSpec || { finger_length_m: 0.06, finger_width_m: 0.02, finger_thickness_m: 0.01 };
    this.gripper.matrix.copy(poseToMatrix(s.tool));
    const L = f.finger_length_m, open = s.grip.opening;
    this.palm.scale.set(open + 2 * f.finger_thickness_m + 0.02, f.finger_width_m * 2.2, 0.025);
    this.palm.position.set(0, 0, -L - 0.0125);
    const mountLen = Math.max(0.005, (f.tcp_offset_m || 0.17) - L - 0.025);
    this.mount.scale.set(1, mountLen, 1);
    this.mount.position.set(0, 0, -L - 0.025 - mountLen / 2);
    this.fingers.forEach((m, k) => {
      m.scale.set(f.finger_thickness_m, f.finger_width_m, L);
      m.position.set((k ? 1 : -1) * (open / 2 + f.finger_thickness_m / 2), 0, -L / 2);
    });
    this.fingerMat.color.set(s.grip.grasped ? 0x66bb6a : (s.grip.close ? 0xffa726 : 0x90a4ae));

    this.block.matrix.copy(poseToMatrix(s.object));
    const tool = new THREE.Vector3(s.tool[0], s.tool[1], s.tool[2]);
    const obj = new THREE.Vector3(s.object[0], s.object[1], s.object[2]);
    const shared = s.shared;
    this.sphere.visible = shared && s.d > 0.03;
    this.sphere.position.copy(obj);
    this.sphere.scale.setScalar(Math.max(s.d, 1e-3));
    this.bearing.visible = shared;
    this.bearing.geometry.setFromPoints([tool, obj]);
    this.bearing.computeLineDistances();

    // Operator directions n_i at the TCP, arrows ∝ λ_i (ghost length when idle).
    const k = s.dirs.length;
    const lamMax = Math.max(1e-9, ...s.lambda_max);
    for (let i = 0; i < 6; ++i) {
      const a = this.dirArrows[i], c = this.cueArrows[i], arc = this.rollArcs[i];
      a.visible = c.visible = arc.visible = false;
      if (i >= k) continue;
      const d = s.dirs[i];
      const v = new THREE.Vector3(d[0], d[1], d[2]), w = new THREE.Vector3(d[3], d[4], d[5]);
      const lam = s.lambda[i] || 0;
      const rel = Math.min(1, Math.abs(lam) / (s.lambda_max[i] || lamMax));
      const sign = lam < 0 ? -1 : 1;
      const translational = v.length() > 1e-6 && v.length() >= 0.5 * w.length() * Math.max(s.d, 0.05);
      if (translational) {
        const dir = v.clone().normalize().multiplyScalar(sign);
        a.position.copy(tool);
        a.setDirection(dir);
        a.setLength(0.07 + 0.15 * rel, 0.03, 0.018);
        a.setColor(DIR_COLORS[i]);
        a.visible = true;
      } else if (w.length() > 1e-9) {
        arc.position.copy(tool).addScaledVector(w.clone().normalize(), 0.02);
        arc.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), w.clone().normalize().multiplyScalar(sign));
        arc.scale.setScalar(0.6 + 0.8 * rel);
        arc.visible = true;
      }
      const cue = s.cues[i] || 0;
      if (Math.abs(cue) > 1e-3) {
        const base = translational ? v.clone().normalize() : w.clone().normalize();
        c.position.copy(tool);
        c.setDirection(base.multiplyScalar(cue < 0 ? -1 : 1));
        c.setLength(Math.min(0.3, 0.04 + 0.02 * Math.abs(cue)), 0.03, 0.02);
        c.visible = true;
      }
    }
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}
