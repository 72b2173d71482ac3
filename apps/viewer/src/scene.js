// The 3-D scene: renderer, cameras and orbit controls, the floor, obstacles, and the modules as instanced
// boxes placed at the body poses of the data (docs/viewer.md). Nothing here computes kinematics.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { frameIndex } from './data.js';

const DEAD = new THREE.Color('#8a8a8a');
const _m = new THREE.Matrix4(), _m2 = new THREE.Matrix4(), _q = new THREE.Quaternion(), _p = new THREE.Vector3();
const _s = new THREE.Vector3();

function poseMatrix(a, o, out) {
  _q.set(a[o + 3], a[o + 4], a[o + 5], a[o + 6]);
  _p.set(a[o], a[o + 1], a[o + 2]);
  _s.set(1, 1, 1);
  return out.compose(_p, _q, _s);
}

function localMatrix(pose7) {
  return poseMatrix(pose7, 0, new THREE.Matrix4());
}

// One geometry per frame: its boxes merged, in the frame's axes (one instanced draw call per frame).
function frameGeometry(boxes) {
  const parts = boxes.map((b) => {
    const g = new THREE.BoxGeometry(...b.size);
    g.translate(...b.center);
    return g;
  });
  return parts.length === 1 ? parts[0] : mergeGeometries(parts);
}

/// Rendering options from the page's query string: ?aa=0|1 (antialiasing; default on below
/// AA_MAX_MODULES modules), ?pr=X (pixel ratio; default the screen's, at most 2).
export const AA_MAX_MODULES = 2000;
function quality(n) {
  const q = new URLSearchParams(location.search);
  const aa = q.has('aa') ? q.get('aa') !== '0' : n <= AA_MAX_MODULES;
  const pr = q.has('pr') ? Number(q.get('pr')) : Math.min(window.devicePixelRatio || 1, 2);
  return { aa, pr: pr > 0 ? pr : 1 };
}

function labelSprite(text) {
  const c = document.createElement('canvas');
  c.width = 64;
  c.height = 32;
  const g = c.getContext('2d');
  g.fillStyle = 'rgba(255,255,255,0.85)';
  g.fillRect(0, 0, 64, 32);
  g.fillStyle = '#111';
  g.font = 'bold 22px sans-serif';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  g.fillText(text, 32, 17);
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  // Hidden behind boxes like the faces they name (a docked face's label is inside the pair).
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex }));
  return s;
}

export const MAX_LABELLED_MODULES = 200;
/// Scenes of more than POINTS_MIN_MODULES modules draw each body as one square point instead of its boxes
/// while a module's edge spans fewer than POINTS_MAX_PIXELS pixels on screen (a far view of a swarm): the
/// boxes' vertex work would dominate software renderers, and a box that small shows nothing more.
export const POINTS_MIN_MODULES = 2000;
export const POINTS_MAX_PIXELS = 8;

export class Scene3D {
  constructor(container, data) {
    this.data = data;
    this.n = data.modules.length;
    const q = quality(this.n);
    this.renderer = new THREE.WebGLRenderer({ antialias: q.aa, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(q.pr);
    this.renderer.setClearColor('#f4f5f7');
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight('#ffffff', '#777788', 1.6));
    const sun = new THREE.DirectionalLight('#ffffff', 1.6);
    sun.position.set(0.4, 0.6, 1);
    this.scene.add(sun);
    this.persp = new THREE.PerspectiveCamera(45, 1, 0.005, 1000);
    this.persp.up.set(0, 0, 1);
    this.ortho = new THREE.OrthographicCamera(-1, 1, 1, -1, -1000, 1000);
    this.ortho.up.set(0, 1, 0);
    this.camera = this.persp;
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    this.flat = false;
    this.groups = {};
    this.poses = new Float32Array(14 * this.n);
    this.dead = new Uint8Array(this.n);
    this.buildStatic();
    this.buildModules();
    this.needsRender = true;
    this.continuous = false;
    this.onFrame = null;
    this.frameCount = 0;
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  group(name, visible = true) {
    if (!this.groups[name]) {
      const g = new THREE.Group();
      g.visible = visible;
      this.scene.add(g);
      this.groups[name] = g;
    }
    return this.groups[name];
  }

  buildStatic() {
    const d = this.data;
    const size = d.floor ? d.floor.size : null;
    if (size) {
      const sx = size[0], sy = size[1];
      const floor = new THREE.Mesh(new THREE.PlaneGeometry(sx, sy), new THREE.MeshBasicMaterial({ color: '#e6e8ec' }));
      floor.position.z = -0.0005;
      this.group('floor').add(floor);
      // Lines every edge (the lattice pitch) times a power of 10: at most 60 lines a side.
      let step = d.module_type.edge || 0.1;
      while (Math.max(sx, sy) / step > 60) step *= 10;
      const pts = [];
      for (let x = -sx / 2; x <= sx / 2 + 1e-9; x += step) pts.push(x, -sy / 2, 0, x, sy / 2, 0);
      for (let y = -sy / 2; y <= sy / 2 + 1e-9; y += step) pts.push(-sx / 2, y, 0, sx / 2, y, 0);
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
      this.group('floor').add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: '#c4c8d0' })));
    }
    const obsMat = new THREE.MeshLambertMaterial({ color: '#9aa3ad' });
    for (const o of d.obstacles || []) {
      const m = new THREE.Mesh(new THREE.BoxGeometry(...o.size), obsMat);
      m.position.set(...o.center);
      m.rotation.z = o.yaw || 0;
      this.group('obstacles').add(m);
    }
  }

  buildModules() {
    const mt = this.data.module_type;
    const n = this.n;
    this.meshes = [];
    // One lit and one flat material per frame; U_b's pushed back by a polygon offset, so that where the two
    // frames' boxes share a plane (the top and bottom of an M2rBot at alpha = 0) U_a shows, not a flicker.
    const offset = (f) => (f ? { polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 } : {});
    this.litMats = [0, 1].map((f) => new THREE.MeshLambertMaterial({ color: '#ffffff', ...offset(f) }));
    this.flatMats = [0, 1].map((f) => new THREE.MeshBasicMaterial({ color: '#ffffff', ...offset(f) }));
    const colA = this.data.modules.map((m) => new THREE.Color(m.color_a));
    const colB = this.data.modules.map((m) => new THREE.Color(m.color_b));
    this.colors = [colA, colB];
    mt.frames.forEach((fr, f) => {
      if (fr.boxes.length === 0) return;
      const mesh = new THREE.InstancedMesh(frameGeometry(fr.boxes), this.litMats[f], n);
      mesh.frustumCulled = false;
      mesh.userData = { frame: f, local: null };
      for (let i = 0; i < n; ++i) mesh.setColorAt(i, this.colors[f][i]);
      this.group('modules').add(mesh);
      this.meshes.push(mesh);
    });
    this.faceLocal = mt.faces.map((fc) => ({ name: fc.name, frame: frameIndex(fc.frame, 'face'), T: localMatrix(fc.pose), role: fc.role }));
    if (n > POINTS_MIN_MODULES) {
      const geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6 * n), 3));
      const col = new Float32Array(6 * n);
      for (let i = 0; i < n; ++i) for (let f = 0; f < 2; ++f) this.colors[f][i].toArray(col, 3 * (2 * i + f));
      geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
      const edge = mt.edge || 0.1;
      // three.js attenuates a point's size as size * (viewport height / 2) / depth: divided by tan(fov / 2),
      // a point spans about 0.7 edge at any distance, like the module it stands for.
      const size = (0.7 * edge) / Math.tan((this.persp.fov * Math.PI) / 360);
      this.points = new THREE.Points(geo, new THREE.PointsMaterial({ size, vertexColors: true, sizeAttenuation: true }));
      this.points.frustumCulled = false;
      this.points.visible = false;
      // Each body's point: the centre of its frame's boxes' volume.
      this.pointLocal = mt.frames.map((fr) => {
        const c = new THREE.Vector3();
        let v = 0;
        for (const b of fr.boxes) {
          const w = b.size[0] * b.size[1] * b.size[2];
          c.addScaledVector(new THREE.Vector3(...b.center), w);
          v += w;
        }
        return v > 0 ? c.divideScalar(v) : c;
      });
      this.group('modules').add(this.points);
    }
    // Sensor cones: along C0's outward normal (face z) from its centre.
    const c0 = this.faceLocal.find((f) => f.name === 'C0');
    const us = mt.sensors && mt.sensors.ultrasonic;
    if (c0 && us && us.max_range > 0) {
      const r = us.max_range, rad = r * Math.tan(us.half_angle);
      const cone = new THREE.ConeGeometry(rad, r, 24, 1, true);
      // Apex at the face centre, opening along +z.
      cone.rotateX(-Math.PI / 2);
      cone.translate(0, 0, r / 2);
      const mat = new THREE.MeshBasicMaterial({ color: '#3b82f6', transparent: true, opacity: 0.12, side: THREE.DoubleSide, depthWrite: false });
      this.cones = new THREE.InstancedMesh(cone, mat, n);
      this.cones.frustumCulled = false;
      this.cones.userData = { frame: c0.frame, local: c0.T };
      this.group('sensors', false).add(this.cones);
    }
  }

  /// Draws modules 0 .. k-1 only (an assembly page's assembly of fewer modules than the largest).
  setShown(k) {
    this.shown = k;
    for (const mesh of this.meshes.concat(this.cones ? [this.cones] : [])) mesh.count = k;
    this.updateLabels();
    this.requestRender();
  }

  /// Shows `poses` (7 per body): every box, cone, label and dock marker moves there.
  setPoses(poses) {
    this.poses.set(poses);
    const n = this.n;
    for (const mesh of this.meshes.concat(this.cones ? [this.cones] : [])) {
      if (mesh === this.cones && !this.groups.sensors.visible) continue;
      const { frame, local } = mesh.userData;
      const arr = mesh.instanceMatrix.array;
      for (let i = 0; i < n; ++i) {
        poseMatrix(this.poses, (2 * i + frame) * 7, _m);
        if (local) _m2.multiplyMatrices(_m, local).toArray(arr, 16 * i);
        else _m.toArray(arr, 16 * i);
      }
      mesh.instanceMatrix.needsUpdate = true;
    }
    if (this.points) {
      const arr = this.points.geometry.attributes.position.array;
      for (let b = 0; b < 2 * n; ++b) {
        poseMatrix(this.poses, 7 * b, _m);
        _p.copy(this.pointLocal[b & 1]).applyMatrix4(_m).toArray(arr, 3 * b);
      }
      this.points.geometry.attributes.position.needsUpdate = true;
    }
    this.updateLabels();
    this.updateDockMarkers();
    this.requestRender();
  }

  /// Screen pixels per metre at the orbit target.
  pixelsPerMetre() {
    const h = this.renderer.domElement.clientHeight || 600;
    if (this.camera === this.ortho) return (h * this.ortho.zoom) / (this.ortho.top - this.ortho.bottom);
    const dist = this.camera.position.distanceTo(this.controls.target);
    return h / (2 * dist * Math.tan((this.persp.fov * Math.PI) / 360));
  }

  // Points or boxes (POINTS_MIN_MODULES), decided before each frame is drawn.
  chooseDetail() {
    if (!this.points) return;
    const far = !this.forceBoxes && (this.data.module_type.edge || 0.1) * this.pixelsPerMetre() < POINTS_MAX_PIXELS;
    if (far && this.camera === this.ortho) this.points.material.size = 0.7 * (this.data.module_type.edge || 0.1) * this.pixelsPerMetre();
    else if (far) this.points.material.size = (0.7 * (this.data.module_type.edge || 0.1)) / Math.tan((this.persp.fov * Math.PI) / 360);
    if (far === this.points.visible) return;
    this.points.visible = far;
    for (const m of this.meshes) m.visible = !far;
  }

  faceWorld(module, faceName, out) {
    const f = this.faceLocal.find((x) => x.name === faceName);
    if (!f) return null;
    poseMatrix(this.poses, (2 * module + f.frame) * 7, _m);
    return out.multiplyMatrices(_m, f.T);
  }

  setDead(deadFlags) {
    let changed = false;
    for (let i = 0; i < this.n; ++i) if (this.dead[i] !== deadFlags[i]) { this.dead[i] = deadFlags[i]; changed = true; }
    if (!changed) return;
    for (const mesh of this.meshes) {
      const f = mesh.userData.frame;
      for (let i = 0; i < this.n; ++i) mesh.setColorAt(i, this.dead[i] ? DEAD : this.colors[f][i]);
      mesh.instanceColor.needsUpdate = true;
    }
    if (this.points) {
      const col = this.points.geometry.attributes.color;
      for (let i = 0; i < this.n; ++i) for (let f = 0; f < 2; ++f) (this.dead[i] ? DEAD : this.colors[f][i]).toArray(col.array, 3 * (2 * i + f));
      col.needsUpdate = true;
    }
    this.requestRender();
  }

  setFlat(on) {
    this.flat = on;
    for (const mesh of this.meshes) mesh.material = (on ? this.flatMats : this.litMats)[mesh.userData.frame];
    this.requestRender();
  }

  // Face labels C0..C3: a sprite per face and module, made on first use; only for scenes of at most
  // MAX_LABELLED_MODULES modules (thousands of sprites would make the page unusable).
  setLabels(on) {
    if (on && this.n > MAX_LABELLED_MODULES) return false;
    const g = this.group('labels', false);
    if (on && g.children.length === 0) {
      for (let i = 0; i < this.n; ++i)
        for (const f of this.faceLocal) {
          const s = labelSprite(f.name);
          s.userData = { module: i, face: f.name };
          s.scale.set(0.03, 0.015, 1);
          g.add(s);
        }
    }
    g.visible = on;
    this.updateLabels();
    this.requestRender();
    return true;
  }

  updateLabels() {
    const g = this.groups.labels;
    if (!g || !g.visible) return;
    const edge = this.data.module_type.edge || 0.1;
    const shown = this.shown ?? this.n;
    for (const s of g.children) {
      s.visible = s.userData.module < shown;
      this.faceWorld(s.userData.module, s.userData.face, _m2);
      s.position.setFromMatrixPosition(_m2);
      // A little outside the face, along its normal.
      const nz = new THREE.Vector3().setFromMatrixColumn(_m2, 2).multiplyScalar(0.12 * edge);
      s.position.add(nz);
    }
  }

  /// The docks shown: a marker on each passive face.
  setDocks(docks) {
    this.docks = docks;
    this.updateDockMarkers();
  }

  updateDockMarkers() {
    const g = this.group('docks');
    const docks = this.docks || [];
    if (!this.dockMesh || this.dockMesh.count < docks.length) {
      if (this.dockMesh) g.remove(this.dockMesh);
      const edge = this.data.module_type.edge || 0.1;
      // A ring in the face's plane, drawn over everything: a docked face is pressed against its
      // partner's, where any marker would be hidden inside the boxes.
      const geo = new THREE.TorusGeometry(0.22 * edge, 0.035 * edge, 8, 24);
      const mat = new THREE.MeshBasicMaterial({ color: '#111827', depthTest: false, transparent: true, opacity: 0.8 });
      this.dockMesh = new THREE.InstancedMesh(geo, mat, Math.max(16, docks.length * 2));
      this.dockMesh.renderOrder = 5;
      this.dockMesh.frustumCulled = false;
      g.add(this.dockMesh);
    }
    let c = 0;
    for (const k of docks) {
      if (!this.faceWorld(k.passive, k.face, _m2)) continue;
      this.dockMesh.setMatrixAt(c++, _m2);
    }
    this.dockMesh.count = c;
    this.dockMesh.instanceMatrix.needsUpdate = true;
    this.requestRender();
  }

  /// Contact points and forces (kind assembly): a dot at each point, an arrow of 0.01 m per N.
  setContacts(contacts) {
    const g = this.group('contacts');
    for (const ch of [...g.children]) {
      g.remove(ch);
      if (ch.dispose) ch.dispose();
    }
    const dot = new THREE.SphereGeometry(0.004, 10, 8);
    const mat = new THREE.MeshBasicMaterial({ color: '#dc2626' });
    for (const c of contacts || []) {
      const p = new THREE.Vector3(...c.point);
      const s = new THREE.Mesh(dot, mat);
      s.position.copy(p);
      g.add(s);
      const f = new THREE.Vector3(...c.force);
      const len = f.length() * 0.01;
      if (len > 1e-4) g.add(new THREE.ArrowHelper(f.clone().normalize(), p, len, 0xdc2626, Math.min(0.02, 0.3 * len), Math.min(0.01, 0.15 * len)));
    }
    this.requestRender();
  }

  /// World bounds of the modules at the current poses, the obstacles and (when small) the floor.
  bounds() {
    const box = new THREE.Box3();
    const n = this.shown ?? this.n;
    for (let b = 0; b < 2 * n; ++b) box.expandByPoint(_p.set(this.poses[7 * b], this.poses[7 * b + 1], this.poses[7 * b + 2]));
    const e = this.data.module_type.edge || 0.1;
    box.expandByScalar(0.75 * e);
    for (const o of this.data.obstacles || []) box.expandByPoint(new THREE.Vector3(...o.center));
    return box;
  }

  /// Aims the camera at the whole scene: 'iso' (perspective, from the front left above), or 'top'
  /// (orthographic, straight down, +y up on the screen). Returns the pixels per metre of 'top'.
  fit(view = 'iso') {
    const box = this.bounds();
    const c = box.getCenter(new THREE.Vector3());
    const sz = box.getSize(new THREE.Vector3());
    const w = this.renderer.domElement.clientWidth || 800, h = this.renderer.domElement.clientHeight || 600;
    const aspect = w / h;
    let ppm = 0;
    if (view === 'top') {
      const halfH = 0.55 * Math.max(sz.y, sz.x / aspect, 1e-3);
      this.ortho.left = -halfH * aspect;
      this.ortho.right = halfH * aspect;
      this.ortho.top = halfH;
      this.ortho.bottom = -halfH;
      this.ortho.zoom = 1;
      this.ortho.position.set(c.x, c.y, c.z + 100);
      this.ortho.up.set(0, 1, 0);
      this.ortho.lookAt(c);
      this.ortho.updateProjectionMatrix();
      this.useCamera(this.ortho, c);
      ppm = h / (2 * halfH);
    } else {
      const r = Math.max(0.5 * sz.length(), 0.05);
      const dist = r / Math.sin((this.persp.fov * Math.PI) / 360) * 1.05;
      const dir = new THREE.Vector3(-0.55, -1, 0.75).normalize();
      this.persp.position.copy(c).addScaledVector(dir, dist);
      this.persp.near = dist / 100;
      this.persp.far = dist * 100;
      this.persp.updateProjectionMatrix();
      this.useCamera(this.persp, c);
    }
    this.requestRender();
    return ppm;
  }

  useCamera(cam, target) {
    this.camera = cam;
    this.controls.object = cam;
    this.controls.target.copy(target);
    this.controls.update();
  }

  resize() {
    const el = this.renderer.domElement.parentElement;
    const w = el.clientWidth || 800, h = el.clientHeight || 600;
    this.renderer.setSize(w, h);
    this.persp.aspect = w / h;
    this.persp.updateProjectionMatrix();
    const halfH = (this.ortho.top - this.ortho.bottom) / 2;
    const cx = (this.ortho.left + this.ortho.right) / 2;
    this.ortho.left = cx - halfH * (w / h);
    this.ortho.right = cx + halfH * (w / h);
    this.ortho.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    this.needsRender = true;
  }

  /// The render loop: draws when something changed, or every frame while `continuous`.
  start(onFirstFrame) {
    const loop = (now) => {
      requestAnimationFrame(loop);
      if (this.onFrame) this.onFrame(now);
      if (this.needsRender || this.continuous) {
        this.needsRender = false;
        this.chooseDetail();
        this.renderer.render(this.scene, this.camera);
        this.frameCount++;
        if (onFirstFrame) {
          const f = onFirstFrame;
          onFirstFrame = null;
          f();
        }
      }
    };
    requestAnimationFrame(loop);
  }

  savePng(name) {
    this.chooseDetail();
    this.renderer.render(this.scene, this.camera);
    const a = document.createElement('a');
    a.download = name;
    a.href = this.renderer.domElement.toDataURL('image/png');
    document.body.appendChild(a);
    a.click();
    a.remove();
  }
}
