// Opens a viewer page (docs/viewer.md) in headless Chromium (Debian's /usr/bin/chromium, driven by
// puppeteer-core; software WebGL by SwiftShader) with every network request blocked and counted, and checks
// it. Usage:
//   node run_page.mjs PAGE.html OUT_DIR [checks...]
// Checks (each prints what it measured; any failure makes the exit status 1):
//   --expect-error TEXT   the page must refuse its data: an on-screen message containing TEXT and exactly one
//                         console.error; no ready marker. (Without it: the page must become ready, with no
//                         console error and no failed script.)
//   --top-areas           the colour-share oracle: seen from straight above (orthographic, flat colours, floor
//                         and markers hidden) each module colour covers the area of its boxes' projections;
//                         valid when no two boxes overlap seen from above (free upright modules on a grid).
//   --colours             every module's two colours are visible in the 3-D view (flat colours).
//   --move joint:J:K      setJoint(J, K) must change >= 100 pixels; --move seek:T  likewise for seek(T).
//   --fps SECONDS         play the track at 1x and log measureFps(SECONDS) (logged, never a failure).
//   --query Q             open PAGE.html?Q (the page's rendering options, docs/viewer.md).
//   --fragment F          open PAGE.html#F (#K: assembly K; #t=SECONDS: a plan or recording at that time), and
//   --expect assembly:K | time:T   the page opened there (m2rViewer.assembly() / time()).
//   --save-png            the "Save PNG" button downloads a PNG of the canvas's size.
//   --keys                (plan, recording) -> -> steps to frame 2, <- back to frame 1, space plays, space pauses.
// A move may also be assembly:K (selectAssembly(K)), toggle:NAME:0|1 (toggle(NAME, on)) or step-action:±1.
//   --text T:SELECTOR:TEXT  after seek(T), the element SELECTOR's text contains TEXT (e.g. the current action).
// Screenshots (the WebGL canvas as the page's "Save PNG" gets it) stay in OUT_DIR.
import { createRequire } from 'node:module';
import { mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve, basename } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, '../../../apps/viewer/package.json'));
const puppeteer = require('puppeteer-core');
const { PNG } = require('pngjs');

const argv = process.argv.slice(2);
if (argv.length < 2) {
  console.error('usage: node run_page.mjs PAGE.html OUT_DIR [--expect-error TEXT] [--top-areas] [--colours] [--move joint:J:K|seek:T]... [--fps S]');
  process.exit(2);
}
const [pagePath, outDir] = argv;
const checks = { moves: [] };
for (let i = 2; i < argv.length; ++i) {
  const a = argv[i];
  if (a === '--expect-error') checks.error = argv[++i];
  else if (a === '--top-areas') checks.topAreas = true;
  else if (a === '--colours') checks.colours = true;
  else if (a === '--move') checks.moves.push(argv[++i]);
  else if (a === '--fps') checks.fps = Number(argv[++i]);
  else if (a === '--query') checks.query = argv[++i];
  else if (a === '--fragment') checks.fragment = argv[++i];
  else if (a === '--expect') checks.expect = argv[++i];
  else if (a === '--save-png') checks.savePng = true;
  else if (a === '--keys') checks.keys = true;
  else if (a === '--text') (checks.texts = checks.texts || []).push(argv[++i]);
  else {
    console.error(`run_page: unknown argument ${a}`);
    process.exit(2);
  }
}
mkdirSync(outDir, { recursive: true });
const name = basename(pagePath, '.html');
let failures = 0;
const fail = (msg) => {
  console.log(`run_page: ${name}: FAIL: ${msg}`);
  failures++;
};
const log = (msg) => console.log(`run_page: ${name}: ${msg}`);

const W = 900, H = 700;
const browser = await puppeteer.launch({
  executablePath: process.env.M2R_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
    '--disable-quic', `--window-size=${W},${H}`],
});
let exitCode = 0;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: W, height: H, deviceScaleFactor: 1 });
  const fileUrl = pathToFileURL(resolve(pagePath)).href;
  const url = fileUrl + (checks.query ? `?${checks.query}` : '') + (checks.fragment ? `#${checks.fragment}` : '');
  const blocked = [];
  await page.setRequestInterception(true);
  page.on('request', (req) => {
    if (req.url().split(/[?#]/)[0] === fileUrl && req.isNavigationRequest()) req.continue();
    else {
      blocked.push(req.url().slice(0, 120));
      req.abort();
    }
  });
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load', timeout: 30000 });
  const state = await page
    .waitForFunction(() => document.documentElement.dataset.m2rReady || document.documentElement.dataset.m2rError, { timeout: 30000 })
    .then(() => page.evaluate(() => (document.documentElement.dataset.m2rReady ? 'ready' : 'error')))
    .catch(() => 'timeout');
  log(`${state} after ${Date.now() - t0} ms`);

  const canvasPng = async (file) => {
    // Two animation frames, so that a change made just before is drawn.
    const b64 = await page.evaluate(
      () =>
        new Promise((res) =>
          requestAnimationFrame(() =>
            requestAnimationFrame(() => res(document.querySelector('#m2r-view canvas').toDataURL('image/png').split(',')[1])),
          ),
        ),
    );
    const buf = Buffer.from(b64, 'base64');
    writeFileSync(join(outDir, file), buf);
    return PNG.sync.read(buf);
  };

  if (checks.error !== undefined) {
    const text = await page.evaluate(() => (document.getElementById('m2r-error') || {}).textContent || '');
    if (state !== 'error') fail(`expected the page to refuse its data, got ${state}`);
    if (!text.includes(checks.error)) fail(`the on-screen message ${JSON.stringify(text)} lacks ${JSON.stringify(checks.error)}`);
    if (errors.length !== 1) fail(`expected exactly one console error, got ${errors.length}: ${JSON.stringify(errors)}`);
    else log(`refused its data: ${JSON.stringify(text.split('\n').pop())}`);
    await page.screenshot({ path: join(outDir, `${name}.png`) });
  } else if (state !== 'ready') {
    fail(`no ready marker (${state}); console: ${JSON.stringify(errors)}`);
  } else {
    const data = await page.evaluate(() => JSON.parse(document.getElementById('m2r-data').textContent));
    // 1. Not blank: the default 3-D view shows many colours and content away from the background.
    const img = await canvasPng(`${name}.png`);
    const st = stats(img);
    log(`3-D view ${img.width}x${img.height}: ${st.unique} colours, ${(100 * st.content).toFixed(1)}% not background`);
    if (st.unique < 40) fail(`only ${st.unique} colours: blank or flat`);
    if (!(st.content > 0.01)) fail(`only ${(100 * st.content).toFixed(2)}% of the picture differs from the background`);

    if (checks.expect) {
      const [what, v] = checks.expect.split(':');
      const got = await page.evaluate((w) => (w === 'assembly' ? window.m2rViewer.assembly() : window.m2rViewer.time()), what);
      log(`opened at ${what} ${got} (fragment ${JSON.stringify(checks.fragment || '')})`);
      if (Math.abs(got - Number(v)) > 1e-9) fail(`expected the page to open at ${what} ${v}, got ${got}`);
    }
    if (checks.keys) {
      const t = data.track.t, time = () => page.evaluate(() => window.m2rViewer.time());
      await page.evaluate(() => window.m2rViewer.seek(0));
      await page.keyboard.press('ArrowRight');
      await page.keyboard.press('ArrowRight');
      const t2 = await time();
      await page.keyboard.press('ArrowLeft');
      const t1 = await time();
      await page.keyboard.press(' ');
      await new Promise((r) => setTimeout(r, 500));
      await page.keyboard.press(' ');
      const tp = await time();
      await new Promise((r) => setTimeout(r, 300));
      const tq = await time();
      log(`keys: -> -> ${t2} s, <- ${t1} s, space 0.5 s space: ${tp.toFixed(3)} s, then ${tq.toFixed(3)} s`);
      if (t2 !== t[2] || t1 !== t[1]) fail(`arrow keys: expected frames 2 and 1 (${t[2]} s, ${t[1]} s), got ${t2} s and ${t1} s`);
      if (!(tp > t1) || tq !== tp) fail(`space: expected playing, then paused; time ${t1} -> ${tp} -> ${tq}`);
      await page.evaluate(() => window.m2rViewer.seek(0));
    }
    if (checks.savePng) {
      const dir = join(resolve(outDir), `${name}-download`);
      mkdirSync(dir, { recursive: true });
      const cdp = await page.createCDPSession();
      await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: dir });
      await page.click('#m2r-save');
      let files = [];
      for (let k = 0; k < 50 && !files.some((f) => f.endsWith('.png')); ++k) {
        await new Promise((r) => setTimeout(r, 100));
        files = readdirSync(dir);
      }
      const png = files.find((f) => f.endsWith('.png'));
      if (!png) fail(`"Save PNG" downloaded nothing (${JSON.stringify(files)})`);
      else {
        const img = PNG.sync.read(readFileSync(join(dir, png)));
        const cw = await page.evaluate(() => document.querySelector('#m2r-view canvas').width);
        log(`"Save PNG" downloaded ${png}: ${img.width}x${img.height}, ${stats(img).unique} colours`);
        if (img.width !== cw || stats(img).unique < 40) fail(`"Save PNG" wrote a ${img.width}-px-wide picture of ${stats(img).unique} colours (canvas ${cw} px)`);
      }
    }
    // Moves and texts first, in the default 3-D view with every overlay as the page starts.
    for (const mv of checks.moves) {
      const before = await canvasPng(`${name}-before-${mv.replace(/[^\w.]/g, '_')}.png`);
      const [what, a, b] = mv.split(':');
      if (what === 'joint') await page.evaluate((j, k) => window.m2rViewer.setJoint(j, k), Number(a), Number(b));
      else if (what === 'seek') await page.evaluate((t) => window.m2rViewer.seek(t), Number(a));
      else if (what === 'assembly') await page.evaluate((k) => window.m2rViewer.selectAssembly(k), Number(a));
      else if (what === 'step-action') await page.evaluate((d) => window.m2rViewer.stepAction(d), Number(a));
      else if (what === 'toggle') await page.evaluate((t, on) => window.m2rViewer.toggle(t, on), a, b === '1');
      else fail(`unknown move ${mv}`);
      const after = await canvasPng(`${name}-after-${mv.replace(/[^\w.]/g, '_')}.png`);
      // The page draws deterministically (an unchanged scene gives the same pixels), so any change counts;
      // 100 pixels is a fraction of the smallest overlay here (the contact dots, a drive path).
      const d = diffFraction(before, after), px = Math.round(d * before.width * before.height);
      log(`${mv}: ${px} px (${(100 * d).toFixed(2)}%) changed`);
      if (!(px >= 100)) fail(`${mv} changed only ${px} pixels of the picture`);
    }
    for (const spec of checks.texts || []) {
      const [t, sel, ...rest] = spec.split(':');
      const want = rest.join(':');
      const got = await page.evaluate(
        (s, q) => {
          window.m2rViewer.seek(s);
          const e = document.querySelector(q);
          return e ? e.textContent : null;
        },
        Number(t),
        sel,
      );
      log(`at ${t} s, ${sel}: ${JSON.stringify(got)}`);
      if (got === null || !got.includes(want)) fail(`at ${t} s, ${sel} holds ${JSON.stringify(got)}, not ${JSON.stringify(want)}`);
    }
    // Back to the state the oracles expect: the first assembly at rest, or a track's frame 0.
    await page.evaluate((kind) => (kind === 'assembly' ? window.m2rViewer.selectAssembly(0) : window.m2rViewer.seek(0)), data.kind);
    const colours = [];
    data.modules.forEach((m, i) => colours.push({ hex: m.color_a, module: i, frame: 0 }, { hex: m.color_b, module: i, frame: 1 }));
    if (checks.colours) {
      await page.evaluate(hideOverlays);
      const flat = await canvasPng(`${name}-flat.png`);
      const counts = countNear(flat, colours.map((c) => c.hex), 3);
      const missing = colours.filter((c, k) => counts[k] < 30);
      log(`3-D view, flat colours: every module colour has >= 30 px: ${missing.length === 0} (min ${Math.min(...counts)} px)`);
      if (missing.length) fail(`colours not visible: ${missing.map((c) => `module ${c.module} frame ${c.frame} ${c.hex}`).join(', ')}`);
      await page.evaluate(() => window.m2rViewer.toggle('flat', false));
    }
    if (data.kind === 'recording' && (data.recording.deaths || []).length) {
      // Dead modules are drawn grey (#8a8a8a): none at the start, some once every death has happened.
      const grey = async (t, file) => {
        await page.evaluate((s) => {
          window.m2rViewer.toggle('flat', true);
          window.m2rViewer.seek(s);
        }, t);
        return countNear(await canvasPng(file), ['#8a8a8a'], 2)[0];
      };
      const g0 = await grey(0, `${name}-alive.png`);
      const g1 = await grey(Math.max(...data.recording.deaths.map((x) => x.t)), `${name}-dead.png`);
      log(`grey (dead) pixels: ${g0} at the start, ${g1} after the deaths`);
      if (g0 !== 0 || g1 < 5) fail(`dead modules: expected no grey pixel at the start and some after the deaths, got ${g0} and ${g1}`);
      await page.evaluate(() => {
        window.m2rViewer.toggle('flat', false);
        window.m2rViewer.seek(0);
      });
    }
    if (checks.topAreas) topAreas(data, colours, await topView(page, canvasPng));
    if (checks.fps) {
      const measure = (s, boxes) =>
        page.evaluate(
          async (sec, b) => {
            const v = window.m2rViewer;
            if (b !== null) v.toggle('boxes', b);
            v.setSpeed(1);
            v.seek(0);
            v.play();
            const f = await v.measureFps(sec);
            v.pause();
            return f;
          },
          s,
          boxes,
        );
      const n = data.modules.length;
      const hasBoxesToggle = await page.evaluate(() => !!document.getElementById('m2r-toggle-boxes'));
      const fps = await measure(checks.fps, hasBoxesToggle ? false : null);
      log(`frame rate: ${fps.toFixed(1)} fps with ${n} modules playing, default view (${W}x${H}, measureFps over ${checks.fps} s)`);
      if (hasBoxesToggle) {
        const fpsBoxes = await measure(checks.fps, true);
        log(`frame rate: ${fpsBoxes.toFixed(1)} fps with ${n} modules playing as instanced boxes ("boxes when far" on)`);
        await page.evaluate(() => window.m2rViewer.toggle('boxes', false));
      }
      const after = stats(await canvasPng(`${name}-after-play.png`));
      if (after.unique < 40) fail('blank after playing');
    }
    if (errors.length) fail(`console errors: ${JSON.stringify(errors)}`);
  }
  if (blocked.length) fail(`${blocked.length} network request(s) beyond the page itself: ${blocked.slice(0, 5).join(', ')}`);
  else log('no network request beyond the page itself');
} catch (e) {
  fail(`${e.stack || e}`);
} finally {
  await browser.close();
}
if (failures) exitCode = 1;
log(failures ? `${failures} failure(s); screenshots in ${outDir}` : `all checks passed; screenshots in ${outDir}`);
process.exit(exitCode);

// Flat colours, and everything but the modules' boxes hidden (markers, cones, paths, labels, the floor).
function hideOverlays() {
  const v = window.m2rViewer;
  for (const t of ['floor', 'docks', 'labels', 'contacts', 'events', 'paths', 'sensors']) {
    try {
      v.toggle(t, false);
    } catch (e) {
      /* a toggle this kind of page lacks */
    }
  }
  v.toggle('flat', true);
}

function stats(img) {
  const { data, width, height } = img;
  const bg = [data[0], data[1], data[2]];
  const set = new Set();
  let diff = 0;
  for (let i = 0; i < width * height; ++i) {
    const r = data[4 * i], g = data[4 * i + 1], b = data[4 * i + 2];
    set.add((r << 16) | (g << 8) | b);
    if (r !== bg[0] || g !== bg[1] || b !== bg[2]) diff++;
  }
  return { unique: set.size, content: diff / (width * height) };
}

function countNear(img, hexes, tol) {
  const cs = hexes.map((h) => [parseInt(h.slice(1, 3), 16), parseInt(h.slice(3, 5), 16), parseInt(h.slice(5, 7), 16)]);
  const counts = new Array(cs.length).fill(0);
  const { data, width, height } = img;
  for (let i = 0; i < width * height; ++i) {
    const r = data[4 * i], g = data[4 * i + 1], b = data[4 * i + 2];
    for (let k = 0; k < cs.length; ++k) {
      const c = cs[k];
      if (Math.abs(r - c[0]) <= tol && Math.abs(g - c[1]) <= tol && Math.abs(b - c[2]) <= tol) {
        counts[k]++;
        break;
      }
    }
  }
  return counts;
}

function diffFraction(a, b) {
  let d = 0;
  for (let i = 0; i < a.width * a.height; ++i)
    if (a.data[4 * i] !== b.data[4 * i] || a.data[4 * i + 1] !== b.data[4 * i + 1] || a.data[4 * i + 2] !== b.data[4 * i + 2]) d++;
  return d / (a.width * a.height);
}

async function topView(page, canvasPng) {
  await page.evaluate(hideOverlays);
  const ppm = await page.evaluate(() => window.m2rViewer.view('top'));
  return { ppm, img: await canvasPng(`${name}-top.png`) };
}

// The oracle: the pixel count of each colour against the area of its boxes seen from above (the convex hull of
// each box's 8 corners projected on the floor, at the poses the page shows: assemblies[0].rest or the track's
// frame 0), in pixels at the top view's scale. Antialiasing blends the pixels on a box's outline, so a
// colour may gain or lose up to one pixel per pixel of outline: the tolerance is the outline's length in
// pixels plus 2% of the area.
function topAreas(data, colours, { ppm, img }) {
  const poses = data.kind === 'assembly' ? data.assemblies[0].rest.poses : trackFrame0(data);
  const area = new Array(colours.length).fill(0), perim = new Array(colours.length).fill(0);
  data.modules.forEach((m, i) => {
    for (let f = 0; f < 2; ++f) {
      const p = poses.slice(7 * (2 * i + f), 7 * (2 * i + f) + 7);
      for (const b of data.module_type.frames[f].boxes) {
        const pts = [];
        for (const sx of [-1, 1]) for (const sy of [-1, 1]) for (const sz of [-1, 1]) {
          const c = [b.center[0] + (sx * b.size[0]) / 2, b.center[1] + (sy * b.size[1]) / 2, b.center[2] + (sz * b.size[2]) / 2];
          const w = rotate(p.slice(3), c);
          pts.push([(p[0] + w[0]) * ppm, (p[1] + w[1]) * ppm]);
        }
        const hull = convexHull(pts);
        area[2 * i + f] += polyArea(hull);
        perim[2 * i + f] += polyPerimeter(hull);
      }
    }
  });
  const counts = countNear(img, colours.map((c) => c.hex), 3);
  let worst = 0;
  colours.forEach((c, k) => {
    const tol = perim[k] + 0.02 * area[k];
    const err = Math.abs(counts[k] - area[k]);
    worst = Math.max(worst, err / tol);
    if (err > tol) fail(`top view: module ${c.module} frame ${c.frame} ${c.hex}: ${counts[k]} px, expected ${area[k].toFixed(0)} +- ${tol.toFixed(0)}`);
  });
  const total = counts.reduce((s, v) => s + v, 0), totalArea = area.reduce((s, v) => s + v, 0);
  log(`top view at ${ppm.toFixed(0)} px/m: ${colours.length} colours, ${total} px against ${totalArea.toFixed(0)} px of box area; worst error ${(100 * worst).toFixed(0)}% of its tolerance`);
}

function trackFrame0(data) {
  const buf = Buffer.from(data.track.data, 'base64');
  const f = new Float32Array(buf.buffer, buf.byteOffset, buf.length / 4);
  const n = 2 * data.modules.length, out = new Array(7 * n).fill(0);
  const end = data.track.offsets.length > 1 ? data.track.offsets[1] : f.length;
  for (let e = 0; e < end; e += 8) for (let c = 0; c < 7; ++c) out[7 * f[e] + c] = f[e + 1 + c];
  return out;
}

function rotate(q, v) {
  const [x, y, z, w] = q;
  const [vx, vy, vz] = v;
  const tx = 2 * (y * vz - z * vy), ty = 2 * (z * vx - x * vz), tz = 2 * (x * vy - y * vx);
  return [vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz), vz + w * tz + (x * ty - y * tx)];
}

function convexHull(points) {
  const p = points.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [], upper = [];
  for (const q of p) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 1e-12) lower.pop();
    lower.push(q);
  }
  for (const q of p.reverse()) {
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 1e-12) upper.pop();
    upper.push(q);
  }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

function polyArea(h) {
  let s = 0;
  for (let i = 0; i < h.length; ++i) {
    const a = h[i], b = h[(i + 1) % h.length];
    s += a[0] * b[1] - a[1] * b[0];
  }
  return Math.abs(s) / 2;
}

function polyPerimeter(h) {
  let s = 0;
  for (let i = 0; i < h.length; ++i) {
    const a = h[i], b = h[(i + 1) % h.length];
    s += Math.hypot(a[0] - b[0], a[1] - b[1]);
  }
  return s;
}
