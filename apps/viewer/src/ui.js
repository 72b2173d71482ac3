// Small DOM helpers and the torque-margin plot (a 2-D canvas beside the 3-D view).

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'style') e.style.cssText = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

export const CSS = `
#m2r-view{position:absolute;left:0;top:0;right:0;bottom:0}
#m2r-bar{position:absolute;left:0;right:0;top:0;padding:6px 10px;background:rgba(255,255,255,.92);
 border-bottom:1px solid #d6d6d6;display:flex;flex-wrap:wrap;gap:6px 14px;align-items:center;z-index:2}
#m2r-bar h1{font-size:14px;margin:0 8px 0 0}
#m2r-bar label{white-space:nowrap}
#m2r-side{position:absolute;right:0;top:44px;bottom:0;width:340px;overflow:auto;background:rgba(255,255,255,.92);
 border-left:1px solid #d6d6d6;padding:8px 10px;z-index:2;box-sizing:border-box}
#m2r-side h2{font-size:13px;margin:10px 0 4px}
#m2r-side ol{padding-left:22px;margin:0}
#m2r-side li{cursor:pointer;padding:1px 2px}
#m2r-side li.current{background:#dbeafe}
.m2r-joint{display:grid;grid-template-columns:70px 1fr 62px;gap:4px;align-items:center}
.m2r-joint input{width:100%}
#m2r-status{font-variant-numeric:tabular-nums}
#m2r-error{position:absolute;left:10%;right:10%;top:30%;padding:18px;background:#fee2e2;border:2px solid #b91c1c;
 color:#7f1d1d;font-size:15px;z-index:5;white-space:pre-wrap}
`;

/// The torque-margin plot of one set_joints action at a time (the one under way, else the last one before the
/// current time, else the first): each joint's |tau| / rating over the action's plan time, a dashed line
/// at 1 (the rating), and a vertical line at the current time. `null` loads (no equilibrium) leave gaps.
export class TorquePlot {
  constructor(parent, torque, actions) {
    this.torque = (torque || []).filter((a) => Array.isArray(a.t) && a.t.length > 1);
    this.actions = actions || [];
    this.title = el('div', { id: 'm2r-torque-title' });
    this.canvas = el('canvas', { width: 320, height: 170, id: 'm2r-torque' });
    this.legend = el('div', { id: 'm2r-torque-legend', style: 'font-size:11px' });
    parent.append(this.title, this.canvas, this.legend);
    this.t = 0;
    this.current = -2; // none shown yet (-1: the plan has no set_joints action)
    if (this.torque.length === 0) this.canvas.style.display = 'none';
    this.setTime(0);
  }

  pick(t) {
    let best = this.torque.length ? 0 : -1;
    this.torque.forEach((a, i) => {
      if (a.t[0] <= t + 1e-9) best = i;
    });
    return best;
  }

  setTime(t) {
    this.t = t;
    const k = this.pick(t);
    if (k !== this.current) {
      this.current = k;
      const a = this.torque[k];
      const act = a ? this.actions[a.action] : null;
      this.title.textContent = a ? `action ${a.action + 1}${act ? `: ${act.text || act.type}` : ''}` : 'no set_joints action in this plan';
      this.legend.replaceChildren(...(a ? a.joints.map((j, i) => el('span', { style: `color:${PALETTE[i % PALETTE.length]};margin-right:8px` }, `\u25a0 ${j}`)) : []));
    }
    this.draw();
  }

  draw() {
    const c = this.canvas, g = c.getContext('2d');
    const W = c.width, H = c.height, L = 34, R = 6, T = 8, B = 20;
    g.fillStyle = '#fff';
    g.fillRect(0, 0, W, H);
    const a = this.torque[this.current];
    if (!a) return;
    const t0 = a.t[0], t1 = a.t[a.t.length - 1];
    let ymax = 1.1;
    for (const row of a.load || []) for (const v of row || []) if (v !== null && v > ymax) ymax = v;
    ymax = Math.min(ymax * 1.05, 10);
    const X = (t) => L + ((W - L - R) * (t - t0)) / Math.max(t1 - t0, 1e-9);
    const Y = (v) => H - B - ((H - T - B) * Math.min(v, ymax)) / ymax;
    g.strokeStyle = '#999';
    g.strokeRect(L, T, W - L - R, H - T - B);
    g.fillStyle = '#333';
    g.font = '10px sans-serif';
    g.fillText('0', L - 10, H - B + 3);
    g.fillText(ymax.toFixed(1), 2, T + 8);
    g.fillText('1', L - 10, Y(1) + 3);
    g.fillText(`${t0.toFixed(2)} s`, L, H - 5);
    g.fillText(`${t1.toFixed(2)} s`, W - 44, H - 5);
    g.fillText('|\u03c4| / rating', L + 4, T + 10);
    g.setLineDash([4, 3]);
    g.strokeStyle = '#b91c1c';
    g.beginPath();
    g.moveTo(L, Y(1));
    g.lineTo(W - R, Y(1));
    g.stroke();
    g.setLineDash([]);
    (a.load || []).forEach((row, j) => {
      g.strokeStyle = PALETTE[j % PALETTE.length];
      g.beginPath();
      let pen = false;
      (row || []).forEach((v, k) => {
        if (v === null || v === undefined) {
          pen = false;
          return;
        }
        if (pen) g.lineTo(X(a.t[k]), Y(v));
        else g.moveTo(X(a.t[k]), Y(v));
        pen = true;
      });
      g.stroke();
    });
    if (this.t >= t0 && this.t <= t1) {
      g.strokeStyle = '#111';
      g.beginPath();
      g.moveTo(X(this.t), T);
      g.lineTo(X(this.t), H - B);
      g.stroke();
    }
  }
}

const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
