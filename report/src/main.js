// The interactive report of an nbv exploration run. Bundled with three.js and OrbitControls into
// one classic script (esbuild, IIFE) and inlined into the HTML by writeReport(), so the file opens
// from disk with no network and no server.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { loadEmbeddedData, expandRle, deltaDecode, MapFrames, UNKNOWN, FREE, OCCUPIED } from './data.js';
import { buildPlots } from './plots.js';
import { withThinkTimes, liveSession, pendingIteration, attachHumanPanel } from './human.js';

const COLORS = {
  occupied: 0xe04545, free: 0x3cc35f, unknown: 0xff9a2e, expected: 0x3d6bff, realized: 0xd25bff,
  chosen: 0x2dff6a, path: 0xffd54a, exploration: 0xaab3c0, filter: 0xf0c674, mesh: 0xc9ced8, start: 0xffffff,
};
// Cluster colours: distinct from the state colours (no pure red/green/orange).
const PALETTE = [0xff5cc8, 0x29d8ff, 0xa58bff, 0xc6ff4a, 0x00c2a8, 0xffd21f, 0xff8f8f, 0x7fb2ff, 0xe6b3ff, 0xfff099,
  0x4affd2, 0xff6ef0];
// A display budget per voxel layer; the writer keeps every voxel, the view subsamples above it.
const MAX_INSTANCES = 400000;

const $ = (id) => document.getElementById(id);

function fmtNum(v, digits = 3) {
  if (v === null || v === undefined) return '–';
  if (typeof v !== 'number') return String(v);
  if (Number.isInteger(v)) return v.toLocaleString('en-US');
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(2);
  return Number(v.toPrecision(digits)).toString();
}

/** Blue (u = 0, best) through cyan, green, yellow to red (u = 1, worst), as the paper's Fig. 7. */
function scoreColor(u) {
  const stops = [[0.17, 0.31, 1.0], [0.0, 0.82, 1.0], [0.19, 0.88, 0.38], [1.0, 0.88, 0.0], [1.0, 0.16, 0.0]];
  const x = Math.min(1, Math.max(0, u)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x)), f = x - i;
  const c = stops[i].map((v, k) => v + (stops[i + 1][k] - v) * f);
  return new THREE.Color(c[0], c[1], c[2]);
}

// ---------------------------------------------------------------------------------------- header

function buildHeader(data) {
  const s = data.summary;
  $('title').textContent = `nbv report — ${s.scene ?? 'run'}`;
  const badge = $('status-badge');
  badge.textContent = s.status === 'failed' ? `failed${s.error ? ': ' + s.error : ''}` : (s.status ?? 'unknown');
  badge.className = `badge ${s.status === 'failed' ? 'failed' : 'ok'}`;
  const pct = (v) => (typeof v === 'number' ? `${fmtNum(100 * v)} %` : null);
  const withUnit = (v, unit) => (typeof v === 'number' ? `${fmtNum(v, 4)} ${unit}` : null);
  // views_to_X is null when the level was never reached (or no coverage oracle judged the run).
  const hasOracle = typeof s.observable_known_fraction === 'number';
  const viewsTo = (v) => (typeof v === 'number' ? v : (hasOracle && v === null ? 'not reached' : null));
  const figs = [
    ['scene', s.scene], ['seed', s.seed], ['resolution', s.resolution_m !== undefined ? `${fmtNum(s.resolution_m * 1000)} mm` : null],
    ['iterations', s.iterations], ['views', s.views], ['stop reason', s.stop_reason],
    ['final best score', s.final_best_score],
    ['known', pct(s.known_fraction)], ['observable known', pct(s.observable_known_fraction)],
    ['observable voxels', s.observable_voxels],
    ['views to 95 %', viewsTo(s.views_to_95)], ['views to 99 %', viewsTo(s.views_to_99)],
    ['pose distance', withUnit(s.pose_distance_m, 'm')], ['camera path', withUnit(s.camera_path_m, 'm')],
    ['joint distance', withUnit(s.joint_distance_rad, 'rad')], ['camera rotation', withUnit(s.camera_rotation_rad, 'rad')],
    ['prediction precision', pct(s.precision)], ['prediction recall', pct(s.recall)],
    ['planning failures', s.planning_failures], ['collisions', s.collisions],
    ['total time', s.total_time_s !== undefined ? `${fmtNum(s.total_time_s)} s` : null], ['stop threshold', s.threshold],
    ['volume', s.exploration_volume_m3 !== undefined ? `${fmtNum(s.exploration_volume_m3)} m³` : null],
  ];
  // What each figure means (hover).
  const hints = {
    iterations: 'loop iterations, including a last one that decided to stop before moving',
    views: 'views visited: the poses the arm moved to (the paper\'s Table 1 "iterations")',
    'pose distance': 'sum of straight-line distances between successive visited camera poses, from the start pose (Table 1)',
    'camera path': 'distance the camera optical centre travelled along the executed paths',
    'views to 95 %': 'views visited until 95 % of the observable voxels were known (0: the start frame reached it)',
    'views to 99 %': 'views visited until 99 % of the observable voxels were known (0: the start frame reached it)',
    'prediction precision': 'over the visited views: voxels predicted and revealed / voxels predicted',
    'prediction recall': 'over the visited views: voxels predicted and revealed / voxels revealed',
  };
  const box = $('figures');
  for (const [k, v] of figs) {
    if (v === null || v === undefined) continue;
    const d = document.createElement('div');
    d.className = 'figure';
    d.innerHTML = '<span class="k"></span><span class="v"></span>';
    d.children[0].textContent = k;
    d.children[1].textContent = typeof v === 'number' ? fmtNum(v, 4) : String(v);
    d.dataset.key = k;
    if (hints[k]) d.title = hints[k];
    box.appendChild(d);
  }
  const body = $('params-body');
  const flat = [];
  const walk = (o, prefix) => {
    if (o !== null && typeof o === 'object' && !Array.isArray(o)) {
      for (const [k, v] of Object.entries(o)) walk(v, prefix ? `${prefix}.${k}` : k);
    } else {
      flat.push([prefix, Array.isArray(o) ? JSON.stringify(o) : String(o)]);
    }
  };
  walk(s.config ?? {}, '');
  if (flat.length === 0) flat.push(['(none)', 'summary.json has no config']);
  for (const [k, v] of flat) {
    const d = document.createElement('div');
    d.innerHTML = '<span class="pk"></span> <span class="mono"></span>';
    d.children[0].textContent = `${k}:`;
    d.children[1].textContent = v;
    body.appendChild(d);
  }
  const notes = $('notes');
  for (const n of data.notes ?? []) {
    const d = document.createElement('div');
    d.textContent = n;
    notes.appendChild(d);
  }
}

/** Per-iteration rows for the plots: summary.per_iteration, else what the iteration files give. */
function plotRows(data) {
  const rows = data.summary.per_iteration;
  if (Array.isArray(rows) && rows.length > 0) return withThinkTimes(rows, data.summary.think_time_s);
  return data.iterations.map((it) => ({
    iteration: it.iteration, best_score: it.best_score, predicted_voxels: it.expected_d.length, realized_voxels: it.realized_d.length,
  }));
}

// -------------------------------------------------------------------------------------- 3D scene

class Viewer {
  constructor(data) {
    this.data = data;
    const g = data.grid;
    this.grid = g;
    this.res = g.resolution_m;
    this.maps = new MapFrames(data.frames, g.count);
    const s = data.summary;
    const ev = s.exploration_volume ?? {
      min: g.min_index.map((m) => m * this.res), max: g.min_index.map((m, a) => (m + g.dims[a]) * this.res) };
    this.ev = ev;
    const diag = Math.hypot(...ev.max.map((v, a) => v - ev.min[a]));
    this.diag = diag;
    // What the default view frames: the volume, every candidate and the camera path.
    this.bounds = new THREE.Box3(new THREE.Vector3(...ev.min), new THREE.Vector3(...ev.max));
    for (const it of data.iterations) {
      for (const c of it.candidates) if (c.position) this.bounds.expandByPoint(new THREE.Vector3(...c.position));
      for (const p of it.camera_path) this.bounds.expandByPoint(new THREE.Vector3(...p));
    }
    this.frustumLen = Math.max(0.03 * diag, 2 * this.res);

    const container = $('viewer');
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x1a1e26);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, diag * 0.005, diag * 60);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.screenSpacePanning = true;
    this.controls.addEventListener('change', () => this.requestRender());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404855, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.4, -0.6, 1.0);
    this.scene.add(sun);

    this.layers = {};
    this.dynamic = new THREE.Group();
    this.scene.add(this.dynamic);
    this.buildStatic();
    this.resize();
    this.resetView();
    new ResizeObserver(() => this.resize()).observe(container);
  }

  centre(n) {
    const g = this.grid, nx = g.dims[0], ny = g.dims[1];
    const i = n % nx, j = Math.floor(n / nx) % ny, k = Math.floor(n / (nx * ny));
    return [(g.min_index[0] + i + 0.5) * this.res, (g.min_index[1] + j + 0.5) * this.res, (g.min_index[2] + k + 0.5) * this.res];
  }

  resetView() {
    const c = this.ev.min.map((v, a) => 0.5 * (v + this.ev.max[a]));
    this.controls.target.set(c[0], c[1], c[2]);
    // Far enough that every corner of what matters (volume, candidates, path) is in view: start
    // from the bounding sphere and rescale the distance by the corners' projected extent.
    const sphere = this.bounds.getBoundingSphere(new THREE.Sphere());
    let d = (sphere.radius + sphere.center.distanceTo(new THREE.Vector3(...c))) / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    const dir = new THREE.Vector3(-0.55, -0.75, 0.55).normalize();
    const b = this.bounds, corners = [];
    for (let k = 0; k < 8; ++k) corners.push(new THREE.Vector3(k & 1 ? b.max.x : b.min.x, k & 2 ? b.max.y : b.min.y, k & 4 ? b.max.z : b.min.z));
    for (let pass = 0; pass < 4; ++pass) {
      this.camera.position.set(c[0] + dir.x * d, c[1] + dir.y * d, c[2] + dir.z * d);
      this.camera.lookAt(c[0], c[1], c[2]);
      this.camera.updateMatrixWorld();
      let m = 0;
      for (const p of corners) {
        const v = p.clone().project(this.camera);
        if (v.z > 1 || v.z < -1) { m = 2; break; }  // behind the camera or clipped: back off
        m = Math.max(m, Math.abs(v.x), Math.abs(v.y));
      }
      d *= Math.min(2, Math.max(0.5, m / 0.88));
    }
    this.camera.position.set(c[0] + dir.x * d, c[1] + dir.y * d, c[2] + dir.z * d);
    this.controls.update();
    this.requestRender();
  }

  resize() {
    const w = this.container.clientWidth || 800, h = this.container.clientHeight || 600;
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
      this.renderCount = (this.renderCount || 0) + 1;
      document.body.dataset.renders = String(this.renderCount);
    });
  }

  /** Things that do not change with the iteration: volumes, mesh, floor grid, start pose. */
  buildStatic() {
    const s = this.data.summary;
    const box = (v, color, dashed) => {
      const min = new THREE.Vector3(...v.min), max = new THREE.Vector3(...v.max);
      const geo = new THREE.EdgesGeometry(new THREE.BoxGeometry(max.x - min.x, max.y - min.y, max.z - min.z));
      const mat = dashed ? new THREE.LineDashedMaterial({ color, dashSize: this.diag * 0.02, gapSize: this.diag * 0.012 })
        : new THREE.LineBasicMaterial({ color });
      const l = new THREE.LineSegments(geo, mat);
      l.position.copy(min.clone().add(max).multiplyScalar(0.5));
      if (dashed) l.computeLineDistances();
      return l;
    };
    const vols = new THREE.Group();
    if (s.exploration_volume) vols.add(box(s.exploration_volume, COLORS.exploration, false));
    if (s.filter_volume) vols.add(box(s.filter_volume, COLORS.filter, true));
    this.scene.add(vols);
    this.layers.volumes = vols;

    const bsize = this.bounds.getSize(new THREE.Vector3());
    const floor = new THREE.GridHelper(Math.max(bsize.x, bsize.y) * 1.6, 32, 0x3a4250, 0x2a303a);
    floor.rotation.x = Math.PI / 2;
    floor.position.set(0.5 * (this.ev.min[0] + this.ev.max[0]), 0.5 * (this.ev.min[1] + this.ev.max[1]), Math.min(0, this.ev.min[2]));
    this.scene.add(floor);

    // Ground truth. Parts reaching well beyond the filter volume (a room's walls, floor and
    // ceiling) get their own layer, hidden by default: they would veil everything else.
    const mesh = this.data.mesh;
    const meshGroup = new THREE.Group(), roomGroup = new THREE.Group();
    if (mesh) {
      const mat = new THREE.MeshStandardMaterial({ color: COLORS.mesh, transparent: true, opacity: 0.32, depthWrite: false,
        side: THREE.FrontSide, roughness: 0.8, metalness: 0.0 });
      const fv = s.filter_volume ?? s.exploration_volume ?? this.ev;
      const inner = new THREE.Box3(new THREE.Vector3(...fv.min), new THREE.Vector3(...fv.max));
      inner.expandByScalar(0.1 * this.diag);
      for (const m of mesh.meshes) {
        const geo = new THREE.BufferGeometry();
        geo.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(m.positions_e4, (v) => v * 1e-4), 3));
        geo.setIndex(m.indices);
        geo.computeVertexNormals();
        geo.computeBoundingBox();
        const obj = new THREE.Mesh(geo, mat);
        obj.name = m.name;
        obj.renderOrder = 10;
        (inner.containsBox(geo.boundingBox) ? meshGroup : roomGroup).add(obj);
      }
    }
    this.scene.add(meshGroup, roomGroup);
    this.layers.mesh = meshGroup;
    this.layers.room = roomGroup;
    this.roomParts = roomGroup.children.length;

    const start = s.start_camera_pose;
    if (start && start.position) {
      const f = this.frustumLines([start], () => new THREE.Color(COLORS.start), 1.3);
      this.scene.add(f);
      this.layers.start = f;
    }
  }

  /** Pyramid edges (apex at the optical centre, base along +z) for each pose, one LineSegments. */
  frustumLines(poses, colorOf, scale = 1) {
    const L = this.frustumLen * scale, a = L * 0.55, b = L * 0.42;
    const corners = [[a, b, L], [-a, b, L], [-a, -b, L], [a, -b, L]].map((c) => new THREE.Vector3(...c));
    const pos = [], col = [];
    const m = new THREE.Matrix4(), q = new THREE.Quaternion(), p = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1);
    poses.forEach((pose, n) => {
      const qq = pose.quaternion ?? [1, 0, 0, 0];
      q.set(qq[1], qq[2], qq[3], qq[0]).normalize();
      p.set(...pose.position);
      m.compose(p, q, one);
      const w = corners.map((c) => c.clone().applyMatrix4(m));
      const c = colorOf(n);
      for (let e = 0; e < 4; ++e) {
        pos.push(p.x, p.y, p.z, w[e].x, w[e].y, w[e].z);
        pos.push(w[e].x, w[e].y, w[e].z, w[(e + 1) % 4].x, w[(e + 1) % 4].y, w[(e + 1) % 4].z);
        for (let r = 0; r < 4; ++r) col.push(c.r, c.g, c.b);
      }
    });
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
    geo.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
    return new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ vertexColors: true }));
  }

  /** A solid (pickable) pyramid of the same shape as frustumLines, for an InstancedMesh. */
  frustumGeometry(scale = 1) {
    const L = this.frustumLen * scale, a = L * 0.55, b = L * 0.42;
    const v = [0, 0, 0, a, b, L, -a, b, L, -a, -b, L, a, -b, L];
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
    geo.setIndex([0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1, 1, 3, 2, 1, 4, 3]);
    geo.computeVertexNormals();
    return geo;
  }

  labels(it) {
    if (!it.labels_rle) return null;
    // One iteration at a time: at 10 mm a label array is 14 MB.
    if (this.labelIteration !== it.iteration) {
      this.labelArray = expandRle(it.labels_rle, this.grid.count, Int32Array);
      this.labelIteration = it.iteration;
    }
    return this.labelArray;
  }

  /** Voxels of `state` with a face not hidden by a neighbour of the same state (the rest cannot be seen). */
  exposedVoxels(map, state, skip) {
    const [nx, ny, nz] = this.grid.dims, sxy = nx * ny;
    const out = [];
    for (let k = 0, n = 0; k < nz; ++k)
      for (let j = 0; j < ny; ++j)
        for (let i = 0; i < nx; ++i, ++n) {
          if (map[n] !== state || (skip && skip.has(n))) continue;
          if (i === 0 || i === nx - 1 || j === 0 || j === ny - 1 || k === 0 || k === nz - 1 ||
              map[n - 1] !== state || map[n + 1] !== state || map[n - nx] !== state || map[n + nx] !== state ||
              map[n - sxy] !== state || map[n + sxy] !== state) out.push(n);
        }
    return out;
  }

  voxelMesh(indices, size, material, colorOf = null) {
    let list = indices, stride = 1;
    if (list.length > MAX_INSTANCES) {
      stride = Math.ceil(list.length / MAX_INSTANCES);
      list = list.filter((_, n) => n % stride === 0);
    }
    const geo = new THREE.BoxGeometry(size, size, size);
    const mesh = new THREE.InstancedMesh(geo, material, Math.max(1, list.length));
    mesh.count = list.length;
    const m = new THREE.Matrix4();
    list.forEach((v, n) => {
      const c = this.centre(v);
      m.makeTranslation(c[0], c[1], c[2]);
      mesh.setMatrixAt(n, m);
      if (colorOf) mesh.setColorAt(n, colorOf(v));
    });
    mesh.instanceMatrix.needsUpdate = true;
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
    mesh.userData.stride = stride;
    mesh.userData.total = indices.length;
    return mesh;
  }

  clearDynamic() {
    for (const obj of [...this.dynamic.children]) {
      this.dynamic.remove(obj);
      obj.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => m.dispose());
      });
    }
    this.pickables = [];
  }

  /** Builds everything that depends on the slider: f = iteration (f = N: the final map). */
  show(f, toggles) {
    this.clearDynamic();
    const iters = this.data.iterations, N = iters.length;
    const it = f < N ? iters[f] : null;
    const map = this.maps.get(f);
    const info = { stride: [] };
    const add = (name, obj) => { obj.name = name; this.dynamic.add(obj); this.layers[name] = obj; return obj; };

    const expected = it ? deltaDecode(it.expected_d) : new Uint32Array(0);
    const realized = it ? deltaDecode(it.realized_d) : new Uint32Array(0);
    const highlighted = new Set();
    if (toggles.expected) expected.forEach((v) => highlighted.add(v));
    if (toggles.realized) realized.forEach((v) => highlighted.add(v));

    const r = this.res;
    const lambert = (color, extra = {}) => new THREE.MeshLambertMaterial({ color, ...extra });
    const occ = add('occupied', this.voxelMesh(this.exposedVoxels(map, OCCUPIED), r * 0.94, lambert(COLORS.occupied)));
    const free = add('free', this.voxelMesh(this.exposedVoxels(map, FREE), r * 0.9,
      lambert(COLORS.free, { transparent: true, opacity: 0.18, depthWrite: false })));
    free.renderOrder = 5;
    const labels = it && toggles.clusters ? this.labels(it) : null;
    const white = new THREE.Color(0xffffff);
    const unk = add('unknown', this.voxelMesh(this.exposedVoxels(map, UNKNOWN, highlighted), r * 0.94, lambert(0xffffff),
      (v) => (labels && labels[v] >= 0 ? white.clone().setHex(PALETTE[labels[v] % PALETTE.length]) : white.clone().setHex(COLORS.unknown))));
    const exp = add('expected', this.voxelMesh(Array.from(expected), r * 0.62, lambert(COLORS.expected)));
    const rea = add('realized', this.voxelMesh(Array.from(realized), r * 0.92,
      lambert(COLORS.realized, { transparent: true, opacity: 0.45, depthWrite: false })));
    rea.renderOrder = 6;
    for (const m of [occ, free, unk, exp, rea]) if (m.userData.stride > 1) info.stride.push(`${m.name} 1/${m.userData.stride}`);
    info.counts = { occupied: occ.userData.total, free: free.userData.total, unknown: unk.userData.total };

    // Cluster centroids.
    const cents = new THREE.Group();
    if (it) {
      const sph = new THREE.SphereGeometry(Math.max(1.2 * r, 0.012 * this.diag), 16, 12);
      for (const c of it.clusters) {
        if (!c.centroid) continue;
        const m = new THREE.Mesh(sph, new THREE.MeshLambertMaterial({ color: PALETTE[Math.max(0, c.id) % PALETTE.length], emissive: 0x222222 }));
        m.position.set(...c.centroid);
        cents.add(m);
      }
    }
    add('centroids', cents);

    // Candidates coloured by score, the chosen one larger and green.
    const candGroup = new THREE.Group();
    if (it && it.candidates.length) {
      const scores = it.candidates.map((c) => c.score).filter((s) => typeof s === 'number');
      const hi = Math.max(...scores), lo = Math.min(...scores);
      info.scoreRange = scores.length ? [lo, hi] : null;  // none shown: the blind condition of nbv human
      const colorOf = (n) => {
        const s = it.candidates[n].score;
        if (typeof s !== 'number') return new THREE.Color(0x777777);
        return scoreColor(hi > lo ? (hi - s) / (hi - lo) : 0);
      };
      const others = it.candidates.map((c, n) => n).filter((n) => n !== it.chosen);
      const inst = new THREE.InstancedMesh(this.frustumGeometry(1), new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.55,
        side: THREE.DoubleSide, depthWrite: false }), Math.max(1, others.length));
      inst.count = others.length;
      const m = new THREE.Matrix4(), q = new THREE.Quaternion(), p = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1);
      others.forEach((ci, n) => {
        const c = it.candidates[ci], qq = c.quaternion ?? [1, 0, 0, 0];
        q.set(qq[1], qq[2], qq[3], qq[0]).normalize();
        inst.setMatrixAt(n, m.compose(p.set(...c.position), q, one));
        inst.setColorAt(n, colorOf(ci));
      });
      inst.instanceMatrix.needsUpdate = true;
      if (inst.instanceColor) inst.instanceColor.needsUpdate = true;
      inst.userData.pick = (instanceId) => others[instanceId];
      candGroup.add(inst);
      this.pickables.push(inst);
      candGroup.add(this.frustumLines(others.map((n) => it.candidates[n]), (n) => colorOf(others[n])));
      if (it.chosen !== null && it.chosen !== undefined) {
        const c = it.candidates[it.chosen], qq = c.quaternion ?? [1, 0, 0, 0];
        const chosen = new THREE.Mesh(this.frustumGeometry(2), new THREE.MeshBasicMaterial({ color: COLORS.chosen, transparent: true,
          opacity: 0.7, side: THREE.DoubleSide }));
        chosen.position.set(...c.position);
        chosen.quaternion.set(qq[1], qq[2], qq[3], qq[0]).normalize();
        chosen.userData.pick = () => it.chosen;
        candGroup.add(chosen);
        this.pickables.push(chosen);
        candGroup.add(this.frustumLines([c], () => new THREE.Color(0xffffff), 2));
      }
    }
    add('candidates', candGroup);

    // The camera path so far (iterations 0..f) and the frames integrated on the way.
    const pathGroup = new THREE.Group();
    const upto = Math.min(f, N - 1);
    const pts = [];
    const start = this.data.summary.start_camera_pose;
    if (start && start.position) pts.push(start.position);
    const sensing = [];
    for (let n = 0; n <= upto; ++n) {
      for (const p of iters[n].camera_path) pts.push(p);
      for (const s of iters[n].sensing_poses) if (s && s.position) sensing.push(s);
    }
    if (pts.length > 1) {
      const geo = new THREE.BufferGeometry().setFromPoints(pts.map((p) => new THREE.Vector3(...p)));
      pathGroup.add(new THREE.Line(geo, new THREE.LineBasicMaterial({ color: COLORS.path })));
    }
    if (sensing.length) {
      const geo = new THREE.BufferGeometry().setFromPoints(sensing.map((s) => new THREE.Vector3(...s.position)));
      pathGroup.add(new THREE.Points(geo, new THREE.PointsMaterial({ color: COLORS.path, size: 6, sizeAttenuation: false })));
    }
    add('path', pathGroup);

    this.applyToggles(toggles);
    this.requestRender();
    return info;
  }

  applyToggles(t) {
    const vis = { occupied: t.occupied, free: t.free, unknown: t.unknown, expected: t.expected, realized: t.realized,
      centroids: t.centroids, candidates: t.candidates, path: t.path, volumes: t.volumes, mesh: t.mesh, room: t.room };
    for (const [k, v] of Object.entries(vis)) if (this.layers[k]) this.layers[k].visible = v;
    this.requestRender();
  }

  pick(event) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const vis = (this.pickables || []).filter((o) => this.layers.candidates && this.layers.candidates.visible);
    const hits = ray.intersectObjects(vis, false);
    if (!hits.length) return null;
    const h = hits[0];
    return h.object.userData.pick(h.instanceId);
  }
}

// ------------------------------------------------------------------------------------------ app

const TOGGLES = [
  ['Voxels'],
  ['occupied', 'occupied', COLORS.occupied, true],
  ['free', 'free (translucent)', COLORS.free, false],
  ['unknown', 'unknown', COLORS.unknown, true],
  ['clusters', 'unknown clusters coloured', 'palette', true],
  ['centroids', 'cluster centroids', PALETTE[0], true],
  ['Chosen view'],
  ['expected', 'expected to reveal', COLORS.expected, true],
  ['realized', 'really revealed', COLORS.realized, true],
  ['Poses'],
  ['candidates', 'candidates by score', 'grad', true],
  ['path', 'camera path', COLORS.path, true],
  ['Scene'],
  ['volumes', 'exploration / filter volume', COLORS.exploration, true],
  ['mesh', 'ground-truth mesh', COLORS.mesh, true],
  ['room', 'room shell (walls, floor…)', 0x8a919c, false],
];

function hex(c) { return '#' + c.toString(16).padStart(6, '0'); }

function buildLegend(toggles, onChange, hasMesh, roomParts) {
  const box = document.createElement('div');
  const details = document.createElement('details');
  details.open = true;
  const summary = document.createElement('summary');
  summary.textContent = 'Layers';
  details.append(summary, box);
  $('overlay-legend').appendChild(details);
  for (const t of TOGGLES) {
    if (t.length === 1) {
      const h = document.createElement('h3');
      h.textContent = t[0];
      box.appendChild(h);
      continue;
    }
    const [key, label, color, def] = t;
    if (key === 'room' && !roomParts) continue;
    toggles[key] = key === 'mesh' ? def && hasMesh : def;
    const l = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = toggles[key];
    cb.id = `toggle-${key}`;
    if (key === 'mesh' && !hasMesh) { cb.disabled = true; l.title = 'the scene could not be loaded (see the notes above)'; }
    cb.addEventListener('change', () => { toggles[key] = cb.checked; onChange(key); });
    const sw = document.createElement('span');
    sw.className = 'sw' + (color === 'grad' ? ' grad' : '');
    if (color === 'palette') sw.style.background = `linear-gradient(90deg, ${PALETTE.slice(0, 4).map(hex).join(', ')})`;
    else if (color !== 'grad') sw.style.background = hex(color);
    const tx = document.createElement('span');
    tx.textContent = label + (key === 'mesh' && !hasMesh ? ' (not available)' : '');
    l.append(cb, sw, tx);
    box.appendChild(l);
    if (key === 'candidates') {
      const sub = document.createElement('div');
      sub.className = 'sub';
      sub.textContent = 'blue best → red worst; chosen NBV: large green. Hover or click a pose for its score.';
      box.appendChild(sub);
      const range = document.createElement('div');
      range.className = 'sub mono';
      range.id = 'score-range';
      box.appendChild(range);
    }
  }
}

async function main() {
  const data = await loadEmbeddedData();
  // Served by `nbv human`: the iteration waiting for the person's choice is shown last.
  const live = await liveSession();
  if (live && live.proposal) data.iterations.push(pendingIteration(live.proposal));
  buildHeader(data);
  const N = data.iterations.length;
  const setPlotCursor = buildPlots($('plots'), plotRows(data), { threshold: data.summary.threshold });

  const viewer = new Viewer(data);
  const toggles = {};
  let current = 0;
  const slider = $('slider');
  slider.max = String(live ? Math.max(0, N - 1) : N);  // live: no 'final map' frame, the pending one is last
  const info = $('iter-info');
  const render = () => {
    const f = Number(slider.value);
    current = f;
    const r = viewer.show(f, toggles);
    const it = f < N ? data.iterations[f] : null;
    $('slider-label').textContent = it ? `iteration ${f} / ${N - 1}` : `final map (${N} iterations)`;
    const kept = viewer.maps.keptIndex(f);
    let text;
    if (it) {
      const c = it.chosen !== null && it.chosen !== undefined ? it.candidates[it.chosen] : null;
      text = `${it.candidates.length} candidates, ${it.clusters.length} clusters; ` +
        (c ? `chosen #${it.chosen}${it.visited === false ? ' (not visited)' : ''}: score ${fmtNum(c.score)}, ` +
          `n_first ${fmtNum(c.n_first)}, n_posterior ${fmtNum(c.n_posterior)}; `
          : 'no view chosen; ') +
        `expected ${it.expected_d.length.toLocaleString('en-US')}, revealed ${it.realized_d.length.toLocaleString('en-US')} voxels`;
    } else {
      text = 'the map after the last iteration; the whole camera path';
    }
    text += ` · map: ${r.counts.occupied.toLocaleString('en-US')} occupied, ${r.counts.unknown.toLocaleString('en-US')} unknown surface voxels`;
    if (kept !== f) text += ` (map of iteration ${kept}: reduced in this file)`;
    if (r.stride.length) text += ` · shown subsampled: ${r.stride.join(', ')}`;
    info.textContent = text;
    $('score-range').textContent = r.scoreRange ? `this iteration: ${fmtNum(r.scoreRange[1], 3)} (blue) … ${fmtNum(r.scoreRange[0], 3)} (red)` : '';
    setPlotCursor(it ? it.iteration : null);
    hideTooltip();
  };
  buildLegend(toggles, (key) => {
    if (key === 'clusters' || key === 'expected' || key === 'realized') render();
    else viewer.applyToggles(toggles);
  }, !!data.mesh, viewer.roomParts);

  slider.addEventListener('input', render);
  const step = (d) => { slider.value = String(Math.min(N, Math.max(0, Number(slider.value) + d))); render(); };
  $('btn-prev').addEventListener('click', () => step(-1));
  $('btn-next').addEventListener('click', () => step(1));
  let timer = null;
  const play = $('btn-play');
  const stop = () => { clearInterval(timer); timer = null; play.innerHTML = '&#9654; Play'; };
  play.addEventListener('click', () => {
    if (timer) return stop();
    if (Number(slider.value) >= N) slider.value = '0', render();
    play.innerHTML = '&#10074;&#10074; Pause';
    timer = setInterval(() => { if (Number(slider.value) >= N) stop(); else step(1); }, 1200);
  });
  $('btn-reset').addEventListener('click', () => viewer.resetView());

  // Hover shows a candidate's figures; a click pins them until the next click.
  const tip = $('tooltip');
  let pinned = false;
  function hideTooltip() { tip.classList.add('hidden'); pinned = false; tip.classList.remove('pinned'); }
  const showTip = (ev, ci) => {
    const it = data.iterations[current];
    const c = it.candidates[ci];
    tip.innerHTML = '';
    const rows = [[ci === it.chosen ? `candidate #${ci} (chosen NBV)` : `candidate #${ci}`, ''], ['score', fmtNum(c.score, 4)],
      ['n_first', fmtNum(c.n_first)], ['n_posterior', fmtNum(c.n_posterior)], ['cluster', fmtNum(c.cluster)], ['plan', c.plan_status ?? '–']];
    if (c.metric !== undefined) rows.splice(2, 0, ['metric', fmtNum(c.metric, 4)]);  // metric evaluations only
    for (const [k, v] of rows) {
      const d = document.createElement('div');
      if (!v) { d.innerHTML = '<b></b>'; d.firstChild.textContent = k; } else d.textContent = `${k}: ${v}`;
      tip.appendChild(d);
    }
    const rect = viewer.container.getBoundingClientRect();
    tip.style.left = `${ev.clientX - rect.left + 14}px`;
    tip.style.top = `${ev.clientY - rect.top + 14}px`;
    tip.classList.remove('hidden');
  };
  const canvas = viewer.renderer.domElement;
  canvas.addEventListener('pointermove', (ev) => {
    if (pinned || current >= N) return;
    const ci = viewer.pick(ev);
    if (ci === null || ci === undefined) tip.classList.add('hidden');
    else showTip(ev, ci);
  });
  canvas.addEventListener('click', (ev) => {
    if (current >= N) return;
    const ci = viewer.pick(ev);
    if (ci === null || ci === undefined) return hideTooltip();
    showTip(ev, ci);
    pinned = true;
    tip.classList.add('pinned');
  });

  if (live) {
    slider.value = slider.max;
    attachHumanPanel({ live, viewer, pending: live.proposal ? N - 1 : null, current: () => current });
  }
  render();
  $('loading').classList.add('hidden');
  // For scripts driving the page (the browser test): world point -> canvas pixel (CSS units).
  window.nbvReport = {
    iterations: N,
    project(p) {
      const v = new THREE.Vector3(p[0], p[1], p[2]).project(viewer.camera);
      const c = viewer.renderer.domElement;
      return [(v.x + 1) / 2 * c.clientWidth, (1 - v.y) / 2 * c.clientHeight];
    },
  };
  // The browser test waits for this (and reads the canvas itself).
  requestAnimationFrame(() => requestAnimationFrame(() => { document.body.dataset.ready = '1'; }));
}

main().catch((e) => {
  const l = $('loading');
  l.classList.add('error');
  l.textContent = `The report could not be shown: ${e && e.message ? e.message : e}`;
  console.error(e);
});
