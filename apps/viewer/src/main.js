// The viewer's entry point (docs/viewer.md): reads the page's data, builds the scene and the controls of
// its kind (assembly, plan, recording), and exposes the test API window.m2rViewer.
import { DataError, readPageData, applyTrack, frameAt } from './data.js';
import { Scene3D, MAX_LABELLED_MODULES } from './scene.js';
import { el, CSS, TorquePlot } from './ui.js';
import * as THREE from 'three';

function showError(message) {
  const root = document.getElementById('m2r-root') || document.body;
  root.append(el('div', { id: 'm2r-error' }, `m2r viewer: cannot show this page's data.\n${message}`));
  console.error(`m2r viewer: ${message}`);
  document.documentElement.dataset.m2rError = '1';
}

function deg(rad) {
  return `${((rad * 180) / Math.PI).toFixed(1)}\u00b0`;
}

class Viewer {
  constructor(data) {
    this.data = data;
    const root = document.getElementById('m2r-root') || document.body;
    root.append(el('style', {}, CSS));
    this.view = el('div', { id: 'm2r-view' });
    this.bar = el('div', { id: 'm2r-bar' }, el('h1', {}, data.title || 'm2r view'));
    root.append(this.view, this.bar);
    this.scene = new Scene3D(this.view, data);
    this.toggles = {};
    this.time = 0;
    this.speed = 1;
    this.playing = false;
    this.frame = -1;
    this.buildCommon();
    if (data.kind === 'assembly') this.buildAssembly();
    else this.buildTrack();
    this.scene.fit('iso');
    this.scene.onFrame = (now) => this.tick(now);
  }

  addToggle(name, label, on, apply) {
    const box = el('input', { type: 'checkbox', id: `m2r-toggle-${name}` });
    box.checked = on;
    box.addEventListener('change', () => this.toggle(name, box.checked));
    this.toggles[name] = { box, apply };
    this.bar.append(el('label', {}, box, ` ${label}`));
    apply(on);
  }

  toggle(name, on) {
    const t = this.toggles[name];
    if (!t) throw new Error(`no toggle "${name}"; there are ${Object.keys(this.toggles).join(', ')}`);
    t.box.checked = on;
    const ok = t.apply(on);
    return ok !== false;
  }

  buildCommon() {
    const s = this.scene;
    const big = s.n > MAX_LABELLED_MODULES;
    this.addToggle('labels', big ? `labels (off above ${MAX_LABELLED_MODULES} modules)` : 'face labels', false, (on) => {
      const ok = s.setLabels(on);
      if (!ok) this.toggles.labels.box.checked = false;
      return ok;
    });
    this.addToggle('docks', 'docks', true, (on) => {
      s.group('docks').visible = on;
      s.requestRender();
    });
    this.addToggle('flat', 'flat colours', false, (on) => s.setFlat(on));
    if (s.points)
      this.addToggle('boxes', 'boxes when far', false, (on) => {
        s.forceBoxes = on;
        s.requestRender();
      });
    this.addToggle('floor', 'floor', true, (on) => {
      s.group('floor').visible = on;
      s.requestRender();
    });
    const viewSel = el('select', { id: 'm2r-camera' }, el('option', { value: 'iso' }, '3-D view'), el('option', { value: 'top' }, 'top (orthographic)'));
    viewSel.addEventListener('change', () => s.fit(viewSel.value));
    this.bar.append(viewSel);
    this.bar.append(el('button', { id: 'm2r-fit', onclick: () => s.fit(viewSel.value) }, 'fit'));
    this.bar.append(el('button', { id: 'm2r-save', onclick: () => s.savePng(`${(this.data.title || 'm2r-view').replace(/[^\w.-]+/g, '_').replace(/^_+|_+$/g, '')}.png`) }, 'Save PNG'));
    this.status = el('span', { id: 'm2r-status' });
    this.bar.append(this.status);
  }

  // The side panel; the 3-D view keeps the rest of the window.
  addSide() {
    this.side = el('div', { id: 'm2r-side' });
    document.getElementById('m2r-root').append(this.side);
    this.view.style.right = '340px';
    this.scene.resize();
  }

  // kind "assembly": a selector of assemblies and one slider per joint, playing the sampled table.
  buildAssembly() {
    const d = this.data;
    this.addSide();
    this.addToggle('contacts', 'contacts and forces', true, (on) => {
      this.scene.group('contacts').visible = on;
      this.scene.requestRender();
    });
    if (d.assemblies.length > 1) {
      const sel = el('select', { id: 'm2r-assembly' });
      d.assemblies.forEach((a, k) => sel.append(el('option', { value: String(k) }, `${k}: ${a.name}`)));
      sel.addEventListener('change', () => this.selectAssembly(Number(sel.value)));
      this.assemblySelect = sel;
      this.bar.insertBefore(sel, this.bar.children[1]);
    }
    const fromHash = () => {
      const m = /^#(\d+)$/.exec(location.hash);
      const k = m ? Number(m[1]) : 0;
      return k < d.assemblies.length ? k : 0;
    };
    window.addEventListener('hashchange', () => this.selectAssembly(fromHash()));
    this.selectAssembly(fromHash());
  }

  selectAssembly(k) {
    const a = this.data.assemblies[k];
    if (!a) throw new Error(`no assembly ${k}; the page holds ${this.data.assemblies.length}`);
    this.assembly = k;
    if (this.assemblySelect) this.assemblySelect.value = String(k);
    this.side.replaceChildren(el('h2', {}, `${a.name}`), el('div', {}, `${a.source || ''} \u00b7 support: ${a.support}`), el('h2', {}, 'joints'));
    this.sliders = a.joints.map((j, ji) => {
      const rest = Math.max(0, j.samples.indexOf(j.value));
      const input = el('input', { type: 'range', min: '0', max: String(j.samples.length - 1), step: '1', id: `m2r-joint-${ji}` });
      input.value = String(rest);
      const out = el('span', {}, deg(j.value));
      input.addEventListener('input', () => this.setJoint(ji, Number(input.value)));
      this.side.append(el('div', { class: 'm2r-joint' }, el('span', {}, `${this.data.modules[j.module] ? this.data.modules[j.module].id : j.module}`), input, out));
      return { input, out, rest };
    });
    this.scene.setShown(Array.isArray(a.modules) ? a.modules.length : this.data.modules.length);
    this.scene.setDocks(a.docks || this.data.docks || []);
    this.showState(a.rest, 'rest');
    this.scene.fit(this.scene.camera === this.scene.ortho ? 'top' : 'iso');
  }

  showState(s, what) {
    this.scene.setPoses(s.poses);
    this.scene.setContacts(s.contacts);
    const lr = s.load_ratio === null || s.load_ratio === undefined ? '\u2013' : s.load_ratio.toFixed(2);
    this.status.textContent = `${what}: ${s.stable === false ? 'does not stand' : 'stands'}, max |\u03c4|/rating ${lr}`;
  }

  /// Joint j's slider at sample k; every other joint back at its value (docs/viewer.md).
  setJoint(j, k) {
    const a = this.data.assemblies[this.assembly];
    if (!a.joints[j]) throw new Error(`no joint ${j}`);
    if (!(k >= 0 && k < a.joints[j].samples.length)) throw new Error(`joint ${j} has no sample ${k}`);
    this.sliders.forEach((s, i) => {
      const v = i === j ? k : s.rest;
      s.input.value = String(v);
      s.out.textContent = deg(a.joints[i].samples[v]);
    });
    this.showState(a.table[j][k], `joint ${j} at ${deg(a.joints[j].samples[k])}`);
  }

  // kinds "plan" and "recording": a time slider, play/pause, speed, and the kind's own panels.
  buildTrack() {
    const d = this.data, tr = d.decodedTrack;
    this.duration = Math.max(tr.t[tr.t.length - 1], d.kind === 'plan' ? d.plan.duration || 0 : d.recording.duration || 0);
    this.playBtn = el('button', { id: 'm2r-play', onclick: () => (this.playing ? this.pause() : this.play()) }, 'play');
    this.slider = el('input', { type: 'range', min: '0', max: String(this.duration), step: String(this.duration / 2000 || 0.001), id: 'm2r-time', style: 'width:260px' });
    this.slider.value = '0';
    this.slider.addEventListener('input', () => this.seek(Number(this.slider.value)));
    const speeds = [0.1, 0.25, 0.5, 1, 2, 4, 8, 16];
    this.speedSel = el('select', { id: 'm2r-speed' });
    for (const s of speeds) this.speedSel.append(el('option', { value: String(s) }, `${s}\u00d7`));
    this.speedSel.value = '1';
    this.speedSel.addEventListener('change', () => this.setSpeed(Number(this.speedSel.value)));
    this.clock = el('span', { id: 'm2r-clock' });
    this.bar.insertBefore(el('span', {}, this.playBtn, ' ', this.slider, ' ', this.speedSel, ' ', this.clock), this.bar.children[1]);
    this.poses = new Float32Array(14 * this.scene.n);
    this.events = (d.events || []).slice().sort((x, y) => x.t - y.t);
    this.baseDocks = d.docks || [];
    this.addToggle('events', 'dock events', true, (on) => {
      this.scene.group('events').visible = on;
      this.scene.requestRender();
    });
    this.buildEventMarkers();
    if (d.kind === 'recording') {
      this.addToggle('sensors', 'sensor cones', false, (on) => {
        this.scene.group('sensors', false).visible = on;
        if (on) this.scene.setPoses(this.poses);
        this.scene.requestRender();
      });
      this.deaths = (d.recording.deaths || []).slice().sort((x, y) => x.t - y.t);
    } else {
      this.buildPlanPanel();
    }
    // Keys: space plays or pauses, the arrows step one frame back or forth (as a video player).
    document.addEventListener('keydown', (e) => {
      // Controls keep their own keys (a checkbox's space, a list's arrows), except the time slider.
      const tag = e.target && e.target.tagName;
      if (['INPUT', 'SELECT', 'BUTTON', 'TEXTAREA'].includes(tag) && e.target !== this.slider) return;
      if (e.key === ' ') {
        e.preventDefault();
        if (this.playing) this.pause();
        else this.play();
      } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
        e.preventDefault();
        this.stepFrame(e.key === 'ArrowRight' ? 1 : -1);
      }
    });
    const fromHash = () => {
      const m = /^#t=([0-9.eE+-]+)$/.exec(location.hash);
      return m && Number.isFinite(Number(m[1])) ? Number(m[1]) : 0;
    };
    window.addEventListener('hashchange', () => this.seek(fromHash()));
    this.seek(fromHash());
  }

  /// One track frame forward (+1) or back (-1) from the one shown.
  stepFrame(dir) {
    const t = this.data.decodedTrack.t;
    const k = Math.min(Math.max(this.frame + dir, 0), t.length - 1);
    this.pause();
    this.seek(t[k]);
  }

  /// The plan's next (+1) or previous (-1) action start.
  stepAction(dir) {
    const starts = this.data.plan.actions.map((a) => a.t_start);
    const t = this.time;
    const next = dir > 0 ? starts.find((s) => s > t + 1e-6) : [...starts].reverse().find((s) => s < t - 1e-6);
    this.pause();
    this.seek(next === undefined ? (dir > 0 ? this.duration : 0) : next);
  }

  buildEventMarkers() {
    const g = this.scene.group('events');
    const colors = { dock: '#16a34a', undock: '#ea580c', dock_failed: '#dc2626' };
    const geo = new THREE.SphereGeometry((this.data.module_type.edge || 0.1) * 0.12, 12, 8);
    const mats = {};
    this.eventMarkers = this.events.map((e) => {
      mats[e.type] = mats[e.type] || new THREE.MeshBasicMaterial({ color: colors[e.type] });
      const s = new THREE.Mesh(geo, mats[e.type]);
      if (Array.isArray(e.at)) s.position.set(...e.at);
      s.visible = false;
      g.add(s);
      return s;
    });
  }

  buildPlanPanel() {
    const p = this.data.plan;
    this.addSide();
    this.actionNow = el('div', { id: 'm2r-action' });
    this.side.append(el('h2', {}, `plan: ${p.verdict || 'planned'}, ${(p.duration || this.duration).toFixed(2)} s`), this.actionNow, el('h2', {}, 'joint load'));
    this.plot = new TorquePlot(this.side, p.torque, p.actions);
    this.side.append(
      el('h2', {}, 'actions '),
      el('button', { id: 'm2r-prev-action', onclick: () => this.stepAction(-1) }, '\u25c0 previous'),
      ' ',
      el('button', { id: 'm2r-next-action', onclick: () => this.stepAction(1) }, 'next \u25b6'),
    );
    const ol = el('ol', { id: 'm2r-actions' });
    this.actionItems = p.actions.map((a) => {
      const li = el('li', { onclick: () => this.seek(a.t_start) }, `${a.t_start.toFixed(2)} s: ${a.text || a.type}`);
      ol.append(li);
      return li;
    });
    this.side.append(ol);
    const g = this.scene.group('paths');
    const mat = new THREE.LineBasicMaterial({ color: '#7c3aed' });
    for (const path of p.paths || []) {
      const pts = (path.points || []).map((q) => new THREE.Vector3(q[0], q[1], (q[2] || 0) + 0.002));
      if (pts.length > 1) g.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), mat));
    }
    this.addToggle('paths', 'drive paths', true, (on) => {
      g.visible = on;
      this.scene.requestRender();
    });
  }

  currentAction(t) {
    const acts = this.data.plan.actions;
    let cur = -1;
    acts.forEach((a, i) => {
      if (t >= a.t_start - 1e-9 && t <= a.t_start + a.duration + 1e-9) cur = i;
    });
    return cur;
  }

  /// Shows the track at time t (s, clamped to [0, duration]).
  seek(t) {
    if (!Number.isFinite(t)) throw new Error(`seek: not a time: ${t}`);
    t = Math.min(Math.max(t, 0), this.duration);
    this.time = t;
    const tr = this.data.decodedTrack;
    const k = frameAt(tr, t);
    if (k !== this.frame) {
      applyTrack(tr, this.poses, this.frame, k);
      this.frame = k;
      this.scene.setPoses(this.poses);
    }
    // Docks at t: the initial docks plus the dock events up to t minus the undock ones.
    const docks = this.baseDocks.map((x) => ({ ...x }));
    const key = (x) => `${x.active}/${x.passive}/${x.face}`;
    this.events.forEach((e, i) => {
      const past = e.t <= t;
      this.eventMarkers[i].visible = past && t - e.t < Math.max(2, this.duration / 20);
      if (!past) return;
      if (e.type === 'dock' && e.passive >= 0) docks.push(e);
      else if (e.type === 'undock') {
        const j = docks.findIndex((x) => x.active === e.active && (e.passive < 0 || x.passive === e.passive) && (!e.face || key(x) === key(e)));
        if (j >= 0) docks.splice(j, 1);
      }
    });
    this.scene.setDocks(docks);
    if (this.deaths) {
      const dead = new Uint8Array(this.scene.n);
      for (const x of this.deaths) if (x.t <= t && x.module >= 0 && x.module < dead.length) dead[x.module] = 1;
      this.scene.setDead(dead);
      const nd = dead.reduce((s, v) => s + v, 0);
      this.status.textContent = `${this.scene.n} modules, ${nd} dead`;
    }
    if (this.plot) {
      this.plot.setTime(t);
      const a = this.currentAction(t);
      this.actionItems.forEach((li, i) => li.classList.toggle('current', i === a));
      this.actionNow.textContent = a >= 0 ? `now: ${this.data.plan.actions[a].text || this.data.plan.actions[a].type}` : 'now: (between actions)';
      this.status.textContent = a >= 0 ? `action ${a + 1}/${this.data.plan.actions.length}` : '';
    }
    this.slider.value = String(t);
    this.clock.textContent = `${t.toFixed(2)} / ${this.duration.toFixed(2)} s`;
    this.scene.requestRender();
  }

  play() {
    if (this.time >= this.duration) this.seek(0);
    this.playing = true;
    this.lastNow = null;
    if (this.playBtn) this.playBtn.textContent = 'pause';
  }

  pause() {
    this.playing = false;
    if (this.playBtn) this.playBtn.textContent = 'play';
  }

  setSpeed(x) {
    if (!(x > 0)) throw new Error(`setSpeed: not a positive factor: ${x}`);
    this.speed = x;
    if (this.speedSel) this.speedSel.value = String(x);
  }

  tick(now) {
    if (!this.playing || this.data.kind === 'assembly') return;
    if (this.lastNow !== null) {
      const t = this.time + ((now - this.lastNow) / 1000) * this.speed;
      this.seek(t);
      if (t >= this.duration) this.pause();
    }
    this.lastNow = now;
  }

  /// requestAnimationFrame callbacks per second over `seconds`, drawing every frame.
  measureFps(seconds = 3) {
    const s = this.scene;
    return new Promise((resolve) => {
      s.continuous = true;
      const f0 = s.frameCount;
      const t0 = performance.now();
      setTimeout(() => {
        const fps = ((s.frameCount - f0) * 1000) / (performance.now() - t0);
        s.continuous = false;
        resolve(fps);
      }, seconds * 1000);
    });
  }
}

function start() {
  let data;
  try {
    data = readPageData(document);
  } catch (e) {
    showError(e instanceof DataError ? e.message : `unexpected: ${e.stack || e}`);
    return;
  }
  let viewer;
  try {
    viewer = new Viewer(data);
  } catch (e) {
    showError(`${e.message || e}`);
    return;
  }
  const api = {
    kind: data.kind,
    setJoint: (j, k) => viewer.setJoint(j, k),
    selectAssembly: (k) => viewer.selectAssembly(k),
    assembly: () => viewer.assembly,
    seek: (t) => viewer.seek(t),
    stepFrame: (d) => viewer.stepFrame(d),
    stepAction: (d) => viewer.stepAction(d),
    play: () => viewer.play(),
    pause: () => viewer.pause(),
    setSpeed: (x) => viewer.setSpeed(x),
    toggle: (name, on) => viewer.toggle(name, on),
    view: (v) => viewer.scene.fit(v),
    time: () => viewer.time,
    frames: () => viewer.scene.frameCount,
    measureFps: (s) => viewer.measureFps(s),
  };
  window.m2rViewer = api;
  viewer.scene.start(() => {
    document.documentElement.dataset.m2rReady = '1';
  });
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
