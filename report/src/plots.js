// Hand-written SVG plots (no chart library: a few line and bar charts do not justify one). Every
// chart has a dashed cursor at the iteration the slider shows. frame, line and band are shared
// with the comparison page (compare.js).

const NS = 'http://www.w3.org/2000/svg';
const W = 560, H = 210, M = { l: 52, r: 12, t: 22, b: 34 };

function el(tag, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function niceTicks(lo, hi, n = 5) {
  if (!(hi > lo)) { hi = lo + 1; }
  const span = hi - lo, step0 = span / n, mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 2.5, 5, 10].map((s) => s * mag).find((s) => span / s <= n) || 10 * mag;
  const ticks = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * span; v += step) ticks.push(Number(v.toPrecision(12)));
  return ticks;
}

function fmt(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-3) return v.toExponential(0);
  if (a >= 100) return v.toFixed(0);
  return Number(v.toPrecision(3)).toString();
}

/** A chart frame: scales, axes, grid, legend; returns helpers to draw into it. */
export function frame(container, { id, title, xLabel, yLabel, xDomain, yDomain, yLog = false, integerX = false, legend = [] }) {
  const box = document.createElement('div');
  box.className = 'plot';
  box.id = id;
  const h = document.createElement('h2');
  h.textContent = title;
  box.appendChild(h);
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': title });
  box.appendChild(svg);
  container.appendChild(box);

  let [x0, x1] = xDomain;
  if (x1 === x0) { x0 -= 0.5; x1 += 0.5; }
  let [y0, y1] = yDomain;
  if (yLog) { y0 = Math.log10(y0); y1 = Math.log10(y1); }
  if (y1 === y0) { y0 -= 0.5; y1 += 0.5; }
  const pw = W - M.l - M.r, ph = H - M.t - M.b;
  const sx = (x) => M.l + ((x - x0) / (x1 - x0)) * pw;
  const sy = (y) => M.t + ph - (((yLog ? Math.log10(Math.max(y, 1e-300)) : y) - y0) / (y1 - y0)) * ph;

  const grid = el('g', { class: 'grid' }, svg);
  const axis = el('g', { class: 'axis' }, svg);
  let yt;
  if (yLog) {
    yt = [];
    for (let e = Math.floor(y0); e <= Math.ceil(y1); ++e) if (e >= y0 - 1e-9 && e <= y1 + 1e-9) yt.push(Math.pow(10, e));
    if (yt.length < 2) yt = [Math.pow(10, y0), Math.pow(10, y1)];
  } else {
    yt = niceTicks(y0, y1);
  }
  for (const v of yt) {
    const y = sy(v);
    el('line', { x1: M.l, x2: W - M.r, y1: y, y2: y }, grid);
    el('text', { x: M.l - 5, y: y + 3, 'text-anchor': 'end' }, axis).textContent = fmt(v);
  }
  let xt = niceTicks(x0, x1, 8);
  if (integerX) xt = xt.filter((v) => Number.isInteger(v));
  for (const v of xt) {
    const x = sx(v);
    el('line', { x1: x, x2: x, y1: M.t, y2: M.t + ph }, grid);
    el('text', { x, y: H - M.b + 13, 'text-anchor': 'middle' }, axis).textContent = fmt(v);
  }
  el('path', { d: `M${M.l},${M.t} V${M.t + ph} H${W - M.r}`, fill: 'none' }, axis);
  el('text', { x: M.l + pw / 2, y: H - 4, 'text-anchor': 'middle' }, axis).textContent = xLabel;
  el('text', { x: 11, y: M.t + ph / 2, 'text-anchor': 'middle', transform: `rotate(-90 11 ${M.t + ph / 2})` }, axis).textContent = yLabel;

  const lg = el('g', { class: 'lg' }, svg);
  let lx = M.l + 4;
  for (const item of legend) {
    if (item.dashed) el('line', { x1: lx, x2: lx + 14, y1: 10, y2: 10, stroke: item.color, 'stroke-width': 2, 'stroke-dasharray': '4 3' }, lg);
    else el('rect', { x: lx, y: 5, width: 14, height: 9, fill: item.color, rx: 2 }, lg);
    const t = el('text', { x: lx + 18, y: 13 }, lg);
    t.textContent = item.name;
    lx += 26 + 6.2 * item.name.length;
  }
  const cursor = el('line', { class: 'cursor', x1: -10, x2: -10, y1: M.t, y2: M.t + ph }, svg);
  return { svg, sx, sy, pw, ph, cursor, box };
}

export function line(svg, sx, sy, xs, ys, color, cls, dashed = false, iters = null) {
  const pts = [];
  for (let n = 0; n < xs.length; ++n) if (Number.isFinite(xs[n]) && Number.isFinite(ys[n])) pts.push([sx(xs[n]), sy(ys[n]), n]);
  const g = el('g', { class: `series ${cls}` }, svg);
  if (pts.length > 1)
    el('polyline', { points: pts.map((p) => `${p[0].toFixed(1)},${p[1].toFixed(1)}`).join(' '), fill: 'none', stroke: color, 'stroke-width': 2,
      ...(dashed ? { 'stroke-dasharray': '5 4' } : {}) }, g);
  for (const [x, y, n] of pts) {
    const c = el('circle', { class: 'pt', cx: x.toFixed(1), cy: y.toFixed(1), r: 3, fill: color, 'data-iteration': iters ? iters[n] : n }, g);
    el('title', {}, c).textContent = `iteration ${iters ? iters[n] : n}: ${fmt(ys[n])}`;
  }
  return g;
}

/** A filled band between lo and hi (e.g. the spread over seeds); gaps split it into pieces. */
export function band(svg, sx, sy, xs, lo, hi, color, cls, opacity = 0.18) {
  const g = el('g', { class: `band ${cls}` }, svg);
  let piece = [];
  const flush = () => {
    if (piece.length > 1) {
      const up = piece.map(([x, , h]) => `${sx(x).toFixed(1)},${sy(h).toFixed(1)}`);
      const down = piece.slice().reverse().map(([x, l]) => `${sx(x).toFixed(1)},${sy(l).toFixed(1)}`);
      el('polygon', { points: up.concat(down).join(' '), fill: color, 'fill-opacity': opacity, stroke: 'none' }, g);
    }
    piece = [];
  };
  for (let n = 0; n < xs.length; ++n) {
    if (Number.isFinite(xs[n]) && Number.isFinite(lo[n]) && Number.isFinite(hi[n])) piece.push([xs[n], lo[n], hi[n]]);
    else flush();
  }
  flush();
  return g;
}

const num = (v) => (typeof v === 'number' && Number.isFinite(v) ? v : NaN);

/**
 * Builds all plots from the per-iteration rows and returns setIteration(i) that moves the cursors.
 * rows: [{iteration, known_fraction, observable_known_fraction, pose_distance_m, camera_path_m, best_score,
 * predicted_voxels, realized_voxels, precision, recall, sample_ms, eval_ms, plan_ms, move_ms, capture_ms,
 * integrate_ms, think_time_s} (think_time_s only for runs a person chose, nbv human; capture_ms, the camera's frames, is absent from runs written before it existed)]
 */
export function buildPlots(container, rows, { threshold = null } = {}) {
  container.innerHTML = '';
  container.dataset.iterations = String(rows.length);
  const it = rows.map((r, n) => (Number.isInteger(r.iteration) ? r.iteration : n));
  const xDom = [Math.min(0, ...it), Math.max(1, ...it)];
  const cursors = [];

  // Known fraction vs iteration and vs distance.
  const kf = rows.map((r) => num(r.known_fraction)), okf = rows.map((r) => num(r.observable_known_fraction));
  const fracLegend = [{ name: 'known', color: '#4da3ff' }, { name: 'observable known', color: '#f0a030' }];
  {
    const f = frame(container, { id: 'plot-known-iter', title: 'Known fraction vs iteration', xLabel: 'iteration', yLabel: 'fraction',
      xDomain: xDom, yDomain: [0, 1], integerX: true, legend: fracLegend });
    line(f.svg, f.sx, f.sy, it, kf, '#4da3ff', 'known', false, it);
    line(f.svg, f.sx, f.sy, it, okf, '#f0a030', 'observable', false, it);
    cursors.push({ f, x: (i) => i });
  }
  // Known fraction vs distance, the x axis selectable: the paper's Table 1 distance (straight
  // lines between the visited poses) or the path the camera travelled. Both charts are built; the
  // selector shows one.
  {
    const dists = [
      ['pose_distance_m', 'pose distance', 'distance between visited poses, cumulative [m]'],
      ['camera_path_m', 'camera path', 'camera path travelled, cumulative [m]'],
    ].map(([key, name, label]) => ({ key, name, label, xs: rows.map((r) => num(r[key])) }))
      .filter((d) => d.xs.some(Number.isFinite));
    if (dists.length > 0) {
      const group = document.createElement('div');
      group.id = 'plot-known-dist';
      group.className = 'plot-group';
      container.appendChild(group);
      const bar = document.createElement('label');
      bar.className = 'plot-select';
      bar.textContent = 'distance axis: ';
      const sel = document.createElement('select');
      sel.id = 'dist-axis';
      for (const d of dists) {
        const o = document.createElement('option');
        o.value = d.key;
        o.textContent = d.name;
        sel.appendChild(o);
      }
      bar.appendChild(sel);
      group.appendChild(bar);
      const boxes = {};
      for (const d of dists) {
        const finite = d.xs.filter(Number.isFinite);
        const f = frame(group, { id: `plot-known-${d.key}`, title: `Known fraction vs ${d.name}`, xLabel: d.label,
          yLabel: 'fraction', xDomain: [0, Math.max(0.1, ...finite)], yDomain: [0, 1], legend: fracLegend });
        line(f.svg, f.sx, f.sy, d.xs, kf, '#4da3ff', 'known', false, it);
        line(f.svg, f.sx, f.sy, d.xs, okf, '#f0a030', 'observable', false, it);
        cursors.push({ f, x: (i) => d.xs[it.indexOf(i)] });
        boxes[d.key] = f.box;
      }
      const show = () => { for (const [k, b] of Object.entries(boxes)) b.style.display = k === sel.value ? '' : 'none'; };
      sel.addEventListener('change', show);
      show();
    }
  }
  // A person's think time per view (nbv human: summary think_time_s, on the visited rows).
  {
    const tt = rows.map((r) => num(r.think_time_s));
    if (tt.some(Number.isFinite)) {
      const f = frame(container, { id: 'plot-think-time', title: 'Think time per view (nbv human)', xLabel: 'iteration',
        yLabel: 'seconds', xDomain: xDom, yDomain: [0, Math.max(1, ...tt.filter(Number.isFinite)) * 1.1], integerX: true,
        legend: [{ name: 'page shown to choice', color: '#c6ff4a' }] });
      line(f.svg, f.sx, f.sy, it, tt, '#c6ff4a', 'think', false, it);
      cursors.push({ f, x: (i) => i });
    }
  }
  // Best score with the stop threshold (log scale when the scores span decades).
  {
    const bs = rows.map((r) => num(r.best_score));
    const vals = bs.filter(Number.isFinite).concat(Number.isFinite(threshold) ? [threshold] : []);
    const pos = vals.filter((v) => v > 0);
    const lo = Math.min(...vals, 0), hi = Math.max(...vals, 1e-9);
    const yLog = pos.length === vals.length && pos.length > 0 && Math.max(...pos) / Math.min(...pos) > 50;
    const yDomain = yLog ? [Math.min(...pos) / 1.5, Math.max(...pos) * 1.5] : [Math.min(0, lo), hi * 1.1];
    const legend = [{ name: 'best score', color: '#4da3ff' }];
    if (Number.isFinite(threshold)) legend.push({ name: `stop threshold ${fmt(threshold)}`, color: '#e5534b', dashed: true });
    const f = frame(container, { id: 'plot-score', title: 'Best score per iteration', xLabel: 'iteration', yLabel: yLog ? 'score (log)' : 'score',
      xDomain: xDom, yDomain, yLog, integerX: true, legend });
    if (Number.isFinite(threshold))
      line(f.svg, f.sx, f.sy, xDom, [threshold, threshold], '#e5534b', 'threshold', true).querySelectorAll('circle').forEach((c) => c.remove());
    line(f.svg, f.sx, f.sy, it, bs, '#4da3ff', 'best', false, it);
    cursors.push({ f, x: (i) => i });
  }
  // Predicted vs realised voxels.
  {
    const pv = rows.map((r) => num(r.predicted_voxels)), rv = rows.map((r) => num(r.realized_voxels));
    const hi = Math.max(1, ...pv.filter(Number.isFinite), ...rv.filter(Number.isFinite));
    const f = frame(container, { id: 'plot-voxels', title: 'Predicted vs realised voxels of the chosen view', xLabel: 'iteration', yLabel: 'voxels',
      xDomain: xDom, yDomain: [0, hi * 1.08], integerX: true,
      legend: [{ name: 'predicted (expected)', color: '#3d6bff' }, { name: 'realised', color: '#d25bff' }] });
    line(f.svg, f.sx, f.sy, it, pv, '#3d6bff', 'predicted', false, it);
    line(f.svg, f.sx, f.sy, it, rv, '#d25bff', 'realized', false, it);
    cursors.push({ f, x: (i) => i });
  }
  // Precision and recall of the chosen view's prediction (visited iterations only).
  {
    const pr = rows.map((r) => num(r.precision)), rc = rows.map((r) => num(r.recall));
    if (pr.some(Number.isFinite) || rc.some(Number.isFinite)) {
      const f = frame(container, { id: 'plot-prediction', title: 'Prediction precision and recall of the chosen view', xLabel: 'iteration',
        yLabel: 'fraction', xDomain: xDom, yDomain: [0, 1], integerX: true,
        legend: [{ name: 'precision (revealed / predicted)', color: '#3d6bff' }, { name: 'recall (predicted / revealed)', color: '#d25bff' }] });
      line(f.svg, f.sx, f.sy, it, pr, '#3d6bff', 'precision', false, it);
      line(f.svg, f.sx, f.sy, it, rc, '#d25bff', 'recall', false, it);
      cursors.push({ f, x: (i) => i });
    }
  }
  // Time per stage (stacked bars).
  {
    const stages = [['sample_ms', 'sample', '#8dd3c7'], ['eval_ms', 'evaluate', '#4da3ff'], ['plan_ms', 'plan', '#f0a030'],
      ['move_ms', 'move', '#b3de69'], ['capture_ms', 'capture (render)', '#fb8072'], ['integrate_ms', 'integrate', '#d25bff']];
    const totals = rows.map((r) => stages.reduce((s, [k]) => s + (Number.isFinite(num(r[k])) ? r[k] : 0), 0));
    const f = frame(container, { id: 'plot-time', title: 'Time per stage per iteration', xLabel: 'iteration', yLabel: 'time [ms]',
      xDomain: [xDom[0] - 0.5, xDom[1] + 0.5], yDomain: [0, Math.max(1, ...totals) * 1.08], integerX: true,
      legend: stages.map(([, name, color]) => ({ name, color })) });
    const bw = Math.max(2, Math.min(36, (f.pw / (xDom[1] - xDom[0] + 1)) * 0.7));
    const g = el('g', { class: 'series bars' }, f.svg);
    rows.forEach((r, n) => {
      let acc = 0;
      const bar = el('g', { class: 'bar', 'data-iteration': it[n] }, g);
      for (const [k, name, color] of stages) {
        const v = num(r[k]);
        if (!Number.isFinite(v) || v <= 0) continue;
        const y1 = f.sy(acc), y2 = f.sy(acc + v);
        el('rect', { x: (f.sx(it[n]) - bw / 2).toFixed(1), y: y2.toFixed(1), width: bw.toFixed(1), height: Math.max(0.5, y1 - y2).toFixed(1), fill: color }, bar);
        acc += v;
      }
      el('title', {}, bar).textContent = `iteration ${it[n]}: ` + stages.map(([k, name]) => `${name} ${fmt(num(r[k]) || 0)} ms`).join(', ');
    });
    cursors.push({ f, x: (i) => i });
  }

  return function setIteration(i) {
    for (const { f, x } of cursors) {
      const v = i === null ? NaN : x(i);
      const px = Number.isFinite(v) ? f.sx(v) : -10;
      f.cursor.setAttribute('x1', px);
      f.cursor.setAttribute('x2', px);
    }
  };
}
