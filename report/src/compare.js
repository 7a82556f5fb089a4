// The comparison page of `nbv compare` (docs/COMPARE.md): per scene, summary.md's table, then
// observable known fraction vs views and vs metres, one curve per strategy (mean over seeds) with a band (min..max over the
// seeds). Drawn with the report's own plot frame, line and band (plots.js); data decoded as the
// report's (data.js). Bundled into one classic script and inlined by writeComparePage().
import { loadEmbeddedData } from './data.js';
import { frame, line, band } from './plots.js';

// Distinguishable colours, one per strategy of the grid in its order, fixed across scenes.
const COLORS = ['#4da3ff', '#f0a030', '#b3de69', '#e5534b', '#d25bff', '#8dd3c7', '#ffd21f', '#ff8fc8', '#3d6bff',
  '#00c2a8', '#c9ced8', '#a58bff', '#ff6f3c', '#7fc97f', '#e0a0ff', '#9ab0c8'];

const AXES = [
  { key: 'views', title: 'Observable known vs views', xLabel: 'views visited', integerX: true, points: true },
  { key: 'camera_path_m', title: 'Observable known vs camera path', xLabel: 'camera path travelled, cumulative [m]' },
  { key: 'pose_distance_m', title: 'Observable known vs pose distance', xLabel: 'distance between visited poses, cumulative [m]' },
];

const finite = (a) => (a || []).filter((v) => typeof v === 'number' && Number.isFinite(v));
const nums = (a) => (a || []).map((v) => (typeof v === 'number' ? v : NaN));

function legend(strategies, colorOf) {
  const box = document.createElement('div');
  box.className = 'compare-legend';
  for (const s of strategies) {
    const item = document.createElement('span');
    item.className = 'item';
    item.dataset.strategy = s.name;
    const sw = document.createElement('span');
    sw.className = 'sw';
    sw.style.background = colorOf(s.name);
    item.appendChild(sw);
    item.appendChild(document.createTextNode(`${s.name} (${s.seeds.length} seed${s.seeds.length === 1 ? '' : 's'})`));
    box.appendChild(item);
  }
  return box;
}

// The scene's table of summary.md (the same cells), so the page reads like the table.
function summaryTable(table) {
  const t = document.createElement('table');
  t.className = 'compare-summary';
  const head = t.createTHead().insertRow();
  for (const c of table.columns) {
    const th = document.createElement('th');
    th.textContent = c;
    head.appendChild(th);
  }
  const body = t.createTBody();
  for (const row of table.rows) {
    const tr = body.insertRow();
    tr.dataset.strategy = row[0];
    for (const c of row) tr.insertCell().textContent = c;
  }
  return t;
}

function buildScene(root, scene, colorOf) {
  const sec = document.createElement('section');
  sec.className = 'scene';
  sec.dataset.scene = scene.name;
  const h = document.createElement('h2');
  h.className = 'scene-title';
  h.textContent = scene.name;
  sec.appendChild(h);
  root.appendChild(sec);
  if (scene.table && scene.table.rows.length) sec.appendChild(summaryTable(scene.table));
  if (!scene.strategies.length) {
    const p = document.createElement('p');
    p.className = 'notes';
    p.textContent = 'no finished runs';
    sec.appendChild(p);
    return;
  }
  sec.appendChild(legend(scene.strategies, colorOf));
  const grid = document.createElement('div');
  grid.className = 'compare-plots';
  sec.appendChild(grid);
  const lows = scene.strategies.flatMap((s) => AXES.flatMap((a) => finite(s[a.key].lo)));
  const y0 = lows.length ? Math.max(0, Math.floor(Math.min(...lows) * 10) / 10) : 0;
  for (const axis of AXES) {
    const xmax = Math.max(axis.integerX ? 1 : 0.1, ...scene.strategies.flatMap((s) => finite(s[axis.key].x)));
    const f = frame(grid, { id: `plot-${scene.name}-${axis.key}`, title: axis.title, xLabel: axis.xLabel,
      yLabel: 'observable known', xDomain: [0, xmax], yDomain: [y0, 1], integerX: !!axis.integerX });
    f.box.dataset.axis = axis.key;
    f.cursor.remove();  // no iteration slider on this page
    for (const s of scene.strategies) {
      const c = s[axis.key], color = colorOf(s.name);
      band(f.svg, f.sx, f.sy, nums(c.x), nums(c.lo), nums(c.hi), color, `strategy-${s.name}`);
    }
    for (const s of scene.strategies) {
      const c = s[axis.key], color = colorOf(s.name);
      const g = line(f.svg, f.sx, f.sy, nums(c.x), nums(c.mean), color, `strategy-${s.name}`);
      g.dataset.strategy = s.name;
      if (!axis.points) g.querySelectorAll('circle').forEach((p) => p.remove());
      else g.querySelectorAll('circle title').forEach((t, n) => { t.textContent = `${s.name}, ${c.x[n]} views: ${t.textContent.split(': ')[1]}`; });
    }
  }
}

async function main() {
  const data = await loadEmbeddedData();
  if (data.format !== 'nbv-compare/1') throw new Error(`unknown data format ${data.format}`);
  document.getElementById('title').textContent = data.title;
  const order = data.strategies || [];
  const colorOf = (name) => COLORS[Math.max(0, order.indexOf(name)) % COLORS.length];
  const root = document.getElementById('scenes');
  for (const scene of data.scenes) buildScene(root, scene, colorOf);
  document.getElementById('loading').classList.add('hidden');
  document.body.dataset.ready = '1';
}

main().catch((e) => {
  const l = document.getElementById('loading');
  l.textContent = `Cannot show the comparison: ${e.message}`;
  l.classList.add('error');
  // Visible in the test's console check too.
  console.error(e);
});
