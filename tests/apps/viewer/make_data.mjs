// Writes viewer data (docs/viewer.md "Data") of N free M2rBot modules standing upright on a grid, every
// joint at 0, for the browser tests. Test fixtures only: the poses are written here by hand (upright
// modules, joints about the module x axis), not computed by m2r, whose own pages come from `m2r view`.
//   node make_data.mjs KIND N OUT.json [--frames F] [--spacing S]
// KIND: assembly (one assembly, a slider table rotating each module's U_b), plan (each module drives
// forward, then turns its joint), recording (N modules driving in circles, a few dock events and deaths),
// bad-version, bad-format, bad-track (a recording whose track data is truncated), bad-body (a track entry
// naming a body that does not exist).
import { writeFileSync } from 'node:fs';

const [kind, nArg, out, ...rest] = process.argv.slice(2);
if (!kind || !nArg || !out) {
  console.error('usage: node make_data.mjs KIND N OUT.json [--frames F] [--spacing S]');
  process.exit(2);
}
const opt = (name, dflt) => {
  const i = rest.indexOf(name);
  return i >= 0 ? Number(rest[i + 1]) : dflt;
};
const n = Number(nArg);
const frames = opt('--frames', 20);
const spacing = opt('--spacing', 0.2);

// modules/m2rbot.yaml: the boxes, and the faces as T_frame_face (z along the outward normal, x along x_axis).
function quatFromAxes(x, z) {
  const y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
  const m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
  const tr = m[0][0] + m[1][1] + m[2][2];
  let qx, qy, qz, qw;
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    qw = s / 4; qx = (m[2][1] - m[1][2]) / s; qy = (m[0][2] - m[2][0]) / s; qz = (m[1][0] - m[0][1]) / s;
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const s = Math.sqrt(1 + m[0][0] - m[1][1] - m[2][2]) * 2;
    qw = (m[2][1] - m[1][2]) / s; qx = s / 4; qy = (m[0][1] + m[1][0]) / s; qz = (m[0][2] + m[2][0]) / s;
  } else if (m[1][1] > m[2][2]) {
    const s = Math.sqrt(1 + m[1][1] - m[0][0] - m[2][2]) * 2;
    qw = (m[0][2] - m[2][0]) / s; qx = (m[0][1] + m[1][0]) / s; qy = s / 4; qz = (m[1][2] + m[2][1]) / s;
  } else {
    const s = Math.sqrt(1 + m[2][2] - m[0][0] - m[1][1]) * 2;
    qw = (m[1][0] - m[0][1]) / s; qx = (m[0][2] + m[2][0]) / s; qy = (m[1][2] + m[2][1]) / s; qz = s / 4;
  }
  return [qx, qy, qz, qw];
}
const face = (name, frame, role, origin, normal, xAxis) => ({ name, frame, role, pose: [...origin, ...quatFromAxes(xAxis, normal)] });
const moduleType = {
  name: 'M2rBot',
  edge: 0.1,
  frames: [
    { boxes: [{ center: [0, 0.025, 0], size: [0.08, 0.05, 0.1] }] },
    { boxes: [
      { center: [0, -0.045, 0], size: [0.08, 0.01, 0.1] },
      { center: [-0.045, 0, 0], size: [0.01, 0.07, 0.07] },
      { center: [0.045, 0, 0], size: [0.01, 0.07, 0.07] },
    ] },
  ],
  faces: [
    face('C0', 0, 'active', [0, 0.05, 0], [0, 1, 0], [1, 0, 0]),
    face('C1', 1, 'passive', [-0.05, 0, 0], [-1, 0, 0], [0, -1, 0]),
    face('C2', 1, 'passive', [0, -0.05, 0], [0, -1, 0], [1, 0, 0]),
    face('C3', 1, 'passive', [0.05, 0, 0], [1, 0, 0], [0, 1, 0]),
  ],
  sensors: { ultrasonic: { half_angle: 0.2618, max_range: 0.5 }, infrared: { receiver_half_angle: 0.5, max_range: 0.3 } },
};

// Distinct colours: a fixed palette far apart in RGB for small N (the colour-share oracle), then hues.
const PALETTE = ['#e41a1c', '#377eb8', '#4daf4a', '#984ea3', '#ff7f00', '#ffff33', '#a65628', '#f781bf', '#00ced1', '#000080', '#556b2f', '#ff00ff'];
function colour(k) {
  if (n * 2 <= PALETTE.length) return PALETTE[k];
  const h = (k * 137.508) % 360, s = 0.65, l = 0.5;
  const f = (q) => {
    const kk = (q + h / 30) % 12, a = s * Math.min(l, 1 - l);
    return Math.round(255 * (l - a * Math.max(-1, Math.min(kk - 3, 9 - kk, 1)))).toString(16).padStart(2, '0');
  };
  return `#${f(0)}${f(8)}${f(4)}`;
}
const modules = Array.from({ length: n }, (_, i) => ({ id: `m${i}`, color_a: colour(2 * i), color_b: colour(2 * i + 1) }));
const cols = Math.ceil(Math.sqrt(n));
const Z = 0.052; // the origin's height: the wheels' floor contact points are at z = -0.052 in U_a (modules/m2rbot.yaml)
const home = (i) => [(i % cols - (cols - 1) / 2) * spacing, (Math.floor(i / cols) - (Math.ceil(n / cols) - 1) / 2) * spacing];
const qz = (yaw) => [0, 0, Math.sin(yaw / 2), Math.cos(yaw / 2)];
const qmul = (a, b) => [
  a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
  a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
  a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
  a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
];
const qx = (a) => [Math.sin(a / 2), 0, 0, Math.cos(a / 2)];
// Both bodies of module i at (x, y, Z) with yaw and joint angle alpha (U_b = U_a rotated about x).
function bodies(x, y, yaw, alpha) {
  const qa = qz(yaw);
  return [[x, y, Z, ...qa], [x, y, Z, ...qmul(qa, qx(alpha))]];
}
const floorSize = Math.max(1, (cols + 1) * spacing);
const base = {
  format: 'm2r-view', version: 1, kind, title: `${n} free modules (${kind})`, source: 'tests/apps/viewer/make_data.mjs',
  module_type: moduleType, modules, floor: { size: [floorSize, floorSize] }, obstacles: [], docks: [],
};

function restPoses(alphaOf) {
  const p = [];
  for (let i = 0; i < n; ++i) {
    const [x, y] = home(i);
    for (const b of bodies(x, y, 0, alphaOf(i))) p.push(...b);
  }
  return p;
}
const contacts = () => {
  const c = [];
  for (let i = 0; i < n; ++i) {
    const [x, y] = home(i);
    for (const [dx, dy] of [[-0.035, 0.025], [0.035, 0.025], [-0.035, -0.025], [0.035, -0.025]])
      c.push({ point: [x + dx, y + dy, 0], force: [0, 0, 9.81 / 4] });
  }
  return c;
};

function track(poseAt, times) {
  const floats = [], offsets = [], keys = [0];
  let last = null;
  times.forEach((t, k) => {
    offsets.push(floats.length);
    const p = poseAt(t);
    for (let b = 0; b < 2 * n; ++b) {
      const pose = p.slice(7 * b, 7 * b + 7);
      if (k > 0 && last && pose.every((v, c) => Math.fround(v) === Math.fround(last[7 * b + c]))) continue;
      floats.push(b, ...pose);
    }
    last = p;
  });
  const buf = Buffer.from(new Float32Array(floats).buffer);
  return { t: times, keys, offsets, data: buf.toString('base64') };
}

let data;
const samples = [-90, -60, -30, 0, 30, 60, 90].map((d) => (d * Math.PI) / 180);
if (kind === 'assembly') {
  const joints = modules.map((_, i) => ({ module: i, lower: -Math.PI / 2, upper: Math.PI / 2, value: 0, samples }));
  const state = (alphaOf) => ({ poses: restPoses(alphaOf), stable: true, load_ratio: 0, contacts: contacts() });
  data = { ...base, assemblies: [
    { name: 'free modules', source: 'make_data.mjs', support: 'floor', docks: [], joints, rest: state(() => 0),
      table: joints.map((_, j) => samples.map((a) => state((i) => (i === j ? a : 0)))) },
    { name: 'free modules, joints at 90 deg', source: 'make_data.mjs', support: 'floor', docks: [], joints: [], rest: state(() => Math.PI / 2), table: [] },
  ] };
} else if (kind === 'plan') {
  // Action 0: every module drives 0.1 m forward (+y) in 2 s; action 1: every joint to 60 deg in 2 s.
  const times = Array.from({ length: 41 }, (_, k) => k * 0.1);
  const poseAt = (t) => {
    const p = [];
    for (let i = 0; i < n; ++i) {
      const [x, y] = home(i);
      const d = 0.1 * Math.min(t, 2) / 2, a = (Math.PI / 3) * Math.max(0, Math.min(t - 2, 2)) / 2;
      for (const b of bodies(x, y + d, 0, a)) p.push(...b);
    }
    return p;
  };
  const tt = Array.from({ length: 21 }, (_, k) => 2 + k * 0.1);
  data = { ...base, track: track(poseAt, times), events: [],
    plan: { duration: 4, verdict: 'planned', actions: [
      { type: 'drive', t_start: 0, duration: 2, text: 'every module drives 0.1 m forward', modules: modules.map((_, i) => i) },
      { type: 'set_joints', t_start: 2, duration: 2, text: 'every joint turns to 60 deg', modules: modules.map((_, i) => i) },
    ],
    paths: modules.map((_, i) => ({ action: 0, points: [[...home(i), 0], [home(i)[0], home(i)[1] + 0.1, 0]] })),
    torque: [{ action: 1, joints: modules.map((m) => m.id), t: tt, load: modules.map(() => tt.map((t) => 0.2 + 0.3 * (t - 2) / 2)) }] } };
} else if (kind === 'recording' || kind === 'bad-track' || kind === 'bad-body') {
  const times = Array.from({ length: frames }, (_, k) => k * 0.1);
  const poseAt = (t) => {
    const p = [];
    for (let i = 0; i < n; ++i) {
      const [x, y] = home(i);
      const yaw = 0.5 * t + i, r = 0.03;
      for (const b of bodies(x + r * Math.cos(yaw), y + r * Math.sin(yaw), yaw, 0)) p.push(...b);
    }
    return p;
  };
  const tr = track(poseAt, times);
  if (kind === 'bad-track') tr.data = tr.data.slice(0, tr.data.length - 8 * 12); // cut in the last frame
  if (kind === 'bad-body') {
    // The last entry names body 2n, one past the last body.
    const buf = Buffer.from(tr.data, 'base64');
    buf.writeFloatLE(2 * n, buf.length - 32);
    tr.data = buf.toString('base64');
  }
  const tEnd = times[times.length - 1];
  data = { ...base, kind: 'recording', track: tr,
    // Events at the module's side, a little outside its box (the markers are spheres of 0.012 m).
    events: [{ t: tEnd / 2, type: 'dock', active: 0, passive: Math.min(1, n - 1), face: 'C2', orientation: 0, at: [home(0)[0], home(0)[1] - 0.09, Z] },
      { t: tEnd * 0.75, type: 'dock_failed', active: Math.min(2, n - 1), passive: -1, face: '', orientation: 0, at: [home(Math.min(2, n - 1))[0], home(Math.min(2, n - 1))[1] - 0.09, Z] }],
    recording: { physics: 'kinematic', seed: 1, duration: tEnd, deaths: Array.from({ length: Math.max(1, Math.floor(n / 50)) }, (_, k) => ({ t: tEnd / 2, module: n - 1 - k })), end: { result: 'ok' } } };
} else if (kind === 'bad-version') {
  data = { ...base, kind: 'assembly', version: 2, assemblies: [] };
} else if (kind === 'bad-format') {
  data = { ...base, kind: 'assembly', format: 'm2r-scene', assemblies: [] };
} else {
  console.error(`make_data.mjs: unknown KIND ${kind}`);
  process.exit(2);
}
writeFileSync(out, JSON.stringify(data));
