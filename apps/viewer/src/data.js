// The page's data (docs/viewer.md "Data"): reading, checking and decoding it. Every check throws a
// DataError whose message names the key and the offending value; the page shows it on screen.

export class DataError extends Error {}

function fail(msg) {
  throw new DataError(msg);
}

function isNum(v) {
  return typeof v === 'number' && Number.isFinite(v);
}

function checkNumbers(v, n, what) {
  if (!Array.isArray(v) || v.length !== n || !v.every(isNum)) fail(`${what}: expected ${n} numbers, got ${JSON.stringify(v)}`);
}

function checkColor(c, what) {
  if (typeof c !== 'string' || !/^#[0-9a-fA-F]{6}$/.test(c)) fail(`${what}: expected "#rrggbb", got ${JSON.stringify(c)}`);
}

/// The data object of the page: reads the <script id="m2r-data"> element, parses and checks it.
export function readPageData(doc) {
  const el = doc.getElementById('m2r-data');
  if (!el) fail('the page holds no <script id="m2r-data"> element');
  let data;
  try {
    data = JSON.parse(el.textContent);
  } catch (e) {
    fail(`the page's data is not JSON: ${e.message}`);
  }
  return checkData(data);
}

export function frameIndex(f, what) {
  if (f === 0 || f === 'a') return 0;
  if (f === 1 || f === 'b') return 1;
  fail(`${what}: frame must be 0, 1, "a" or "b", got ${JSON.stringify(f)}`);
}

export function checkData(d) {
  if (d === null || typeof d !== 'object' || Array.isArray(d)) fail('the data is not a JSON object');
  if (d.format !== 'm2r-view') fail(`format: expected "m2r-view", got ${JSON.stringify(d.format)}`);
  if (d.version !== 1) fail(`version: this viewer plays version 1, got ${JSON.stringify(d.version)}`);
  if (!['assembly', 'plan', 'recording'].includes(d.kind)) fail(`kind: expected "assembly", "plan" or "recording", got ${JSON.stringify(d.kind)}`);
  const mt = d.module_type;
  if (!mt || !Array.isArray(mt.frames) || mt.frames.length !== 2) fail('module_type.frames: expected 2 frames');
  mt.frames.forEach((fr, f) => {
    if (!Array.isArray(fr.boxes)) fail(`module_type.frames[${f}].boxes: expected a list`);
    fr.boxes.forEach((b, i) => {
      checkNumbers(b.center, 3, `module_type.frames[${f}].boxes[${i}].center`);
      checkNumbers(b.size, 3, `module_type.frames[${f}].boxes[${i}].size`);
    });
  });
  if (!Array.isArray(mt.faces)) fail('module_type.faces: expected a list');
  mt.faces.forEach((fc, i) => {
    frameIndex(fc.frame, `module_type.faces[${i}]`);
    checkNumbers(fc.pose, 7, `module_type.faces[${i}].pose`);
  });
  if (!Array.isArray(d.modules) || d.modules.length === 0) fail('modules: expected a non-empty list');
  d.modules.forEach((m, i) => {
    checkColor(m.color_a, `modules[${i}].color_a`);
    checkColor(m.color_b, `modules[${i}].color_b`);
  });
  if (d.floor !== null && d.floor !== undefined) checkNumbers(d.floor.size, 2, 'floor.size');
  (d.obstacles || []).forEach((o, i) => {
    checkNumbers(o.center, 3, `obstacles[${i}].center`);
    checkNumbers(o.size, 3, `obstacles[${i}].size`);
  });
  const n = d.modules.length;
  const checkDocks = (docks, what) =>
    (docks || []).forEach((k, i) => {
      if (!Number.isInteger(k.active) || k.active < 0 || k.active >= n) fail(`${what}[${i}].active: not a module index: ${JSON.stringify(k.active)}`);
      if (!Number.isInteger(k.passive) || k.passive < 0 || k.passive >= n) fail(`${what}[${i}].passive: not a module index: ${JSON.stringify(k.passive)}`);
    });
  checkDocks(d.docks, 'docks');
  const checkState = (s, what, na = n) => {
    if (!s || !Array.isArray(s.poses) || s.poses.length !== 14 * na || !s.poses.every(isNum))
      fail(`${what}.poses: expected ${14 * na} numbers (7 per body, 2 bodies per module)`);
  };
  if (d.kind === 'assembly') {
    if (!Array.isArray(d.assemblies) || d.assemblies.length === 0) fail('assemblies: expected a non-empty list');
    d.assemblies.forEach((a, ai) => {
      const w = `assemblies[${ai}]`;
      // An assembly's own modules (docs/viewer.md): at most the top-level list, the largest assembly's.
      const na = Array.isArray(a.modules) ? a.modules.length : n;
      if (na < 1 || na > n) fail(`${w}.modules: expected 1 to ${n} modules, got ${na}`);
      checkDocks(a.docks, `${w}.docks`);
      checkState(a.rest, `${w}.rest`, na);
      if (!Array.isArray(a.joints) || !Array.isArray(a.table) || a.table.length !== a.joints.length)
        fail(`${w}: expected one table row per joint`);
      a.joints.forEach((j, ji) => {
        if (!Array.isArray(j.samples) || j.samples.length === 0 || !j.samples.every(isNum)) fail(`${w}.joints[${ji}].samples: expected numbers`);
        if (!Array.isArray(a.table[ji]) || a.table[ji].length !== j.samples.length)
          fail(`${w}.table[${ji}]: expected ${j.samples.length} states, one per sample`);
        a.table[ji].forEach((s, k) => checkState(s, `${w}.table[${ji}][${k}]`, na));
      });
    });
  } else {
    d.decodedTrack = decodeTrack(d.track, 2 * n, 'track');
    if (d.kind === 'plan' && (!d.plan || !Array.isArray(d.plan.actions))) fail('plan.actions: expected a list');
    if (d.kind === 'recording' && !d.recording) fail('recording: missing');
    (d.events || []).forEach((e, i) => {
      if (!isNum(e.t)) fail(`events[${i}].t: not a number`);
      if (!['dock', 'undock', 'dock_failed'].includes(e.type)) fail(`events[${i}].type: unknown ${JSON.stringify(e.type)}`);
    });
  }
  return d;
}

function base64Bytes(s, what) {
  if (typeof s !== 'string' || s.length % 4 !== 0 || !/^[A-Za-z0-9+/]*={0,2}$/.test(s)) fail(`${what}.data: not base64`);
  const bin = atob(s);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

/// A track (docs/viewer.md "tracks") decoded and checked: {t, keys, offsets, f32, bodies}.
export function decodeTrack(tr, bodies, what) {
  if (!tr || typeof tr !== 'object') fail(`${what}: missing`);
  const { t, keys, offsets } = tr;
  if (!Array.isArray(t) || t.length === 0 || !t.every(isNum)) fail(`${what}.t: expected a non-empty list of times`);
  for (let k = 1; k < t.length; ++k) if (!(t[k] >= t[k - 1])) fail(`${what}.t[${k}] = ${t[k]} is before t[${k - 1}] = ${t[k - 1]}`);
  if (!Array.isArray(offsets) || offsets.length !== t.length) fail(`${what}.offsets: expected ${t.length} offsets, one per frame`);
  if (!Array.isArray(keys) || keys[0] !== 0) fail(`${what}.keys: frame 0 must be a key frame`);
  const bytes = base64Bytes(tr.data, what);
  if (bytes.length % 32 !== 0) fail(`${what}.data: ${bytes.length} bytes is not a whole number of 8-float entries (truncated?)`);
  const f32 = new Float32Array(bytes.buffer, 0, bytes.length / 4);
  const total = f32.length;
  for (let k = 0; k < offsets.length; ++k) {
    const o = offsets[k];
    if (!Number.isInteger(o) || o % 8 !== 0 || o < 0 || o > total || (k > 0 && o < offsets[k - 1]))
      fail(`${what}.offsets[${k}] = ${JSON.stringify(o)}: not a multiple of 8 within the ${total} numbers of data, ascending`);
  }
  if (offsets[0] !== 0) fail(`${what}.offsets[0] = ${offsets[0]}: frame 0 must start the data`);
  for (let e = 0; e < total; e += 8) {
    const b = f32[e];
    if (!Number.isInteger(b) || b < 0 || b >= bodies) fail(`${what}.data: entry ${e / 8} names body ${b}, not one of 0..${bodies - 1}`);
  }
  const isKey = new Uint8Array(t.length);
  const seen = new Uint8Array(bodies);
  for (const k of keys) {
    if (!Number.isInteger(k) || k < 0 || k >= t.length) fail(`${what}.keys: ${JSON.stringify(k)} is not a frame index`);
    isKey[k] = 1;
    seen.fill(0);
    const end = k + 1 < t.length ? offsets[k + 1] : total;
    for (let e = offsets[k]; e < end; e += 8) seen[f32[e]] = 1;
    const missing = seen.indexOf(0);
    if (missing >= 0) fail(`${what}: key frame ${k} lacks body ${missing}`);
  }
  return { t, keys, offsets, f32, bodies, isKey, total };
}

/// Writes into `poses` (7 per body) the poses at frame k; `from` is the frame `poses` holds (-1: none).
export function applyTrack(tr, poses, from, k) {
  let start;
  if (from >= 0 && from <= k) {
    start = from + 1;
    for (let j = start; j <= k; ++j) if (tr.isKey[j]) start = j;
  } else {
    start = k;
    while (!tr.isKey[start]) --start;
  }
  const { f32, offsets, t, total } = tr;
  for (let j = start; j <= k; ++j) {
    const end = j + 1 < t.length ? offsets[j + 1] : total;
    for (let e = offsets[j]; e < end; e += 8) {
      const b = f32[e] * 7;
      for (let c = 0; c < 7; ++c) poses[b + c] = f32[e + 1 + c];
    }
  }
}

/// The frame shown at time s: the last frame at or before s (frame 0 before the start).
export function frameAt(tr, s) {
  const t = tr.t;
  let lo = 0, hi = t.length - 1;
  if (s >= t[hi]) return hi;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (t[mid] <= s) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}
