// The report served live by `nbv human` (docs/HUMAN.md): the same page, plus the candidates of
// the iteration waiting for a person's choice (drawn by the report's own Viewer as the last
// iteration), the live depth image, a choose button and Stop. A report opened from a file has
// no server: liveSession() returns null and nothing here runs.
//
// Two ways to choose: pick one of the sampled candidates, or place a view of one's own by
// dragging a camera gizmo (three.js TransformControls on the report's own 3D view), which the
// server checks live against the engine (IK, the camera and the arm against the map, the
// exploration workspace) and refuses with the reason.
import * as THREE from 'three';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';

/** The server's state ({phase, condition, proposal?}), or null when the page is not served. */
export async function liveSession() {
  if (!location.protocol.startsWith('http')) return null;
  try {
    const r = await fetch('/api/state', { cache: 'no-store' });
    return r.ok ? await r.json() : null;
  } catch (e) {
    return null;
  }
}

/** The proposal as a report iteration: candidates only (without scores in the blind condition). */
export function pendingIteration(p) {
  return { iteration: p.iteration, pending: true, candidates: p.candidates, clusters: [], chosen: null, visited: false,
    expected_d: [], realized_d: [], camera_path: [], sensing_poses: [] };
}

/** Per-iteration plot rows with the person's think time (summary think_time_s: iteration n's is the n-th). */
export function withThinkTimes(rows, thinkTimes) {
  if (!Array.isArray(thinkTimes) || thinkTimes.length === 0) return rows;
  return rows.map((r, n) => (n < thinkTimes.length ? { ...r, think_time_s: thinkTimes[n] } : r));
}

async function post(body, url = '/api/choose') {
  const r = await fetch(url, { method: 'POST', body: JSON.stringify(body), headers: { 'Content-Type': 'application/json' } });
  return r.json();
}

// How long the pose must rest before the server checks it while the person drags.
const CHECK_DEBOUNCE_MS = 150;

/**
 * Place mode: a camera frustum with a TransformControls gizmo in the viewer's scene (not in the
 * per-iteration layers, which the slider rebuilds). `onPose(pose)` gets every pose the person
 * leaves the gizmo at (debounced); `pose()` is the current one as the server takes it.
 */
// onMove: the gizmo left the pose last checked (its answer is stale at once, before the debounce).
function cameraGizmo(viewer, onPose, onMove) {
  const body = new THREE.Group();
  const lines = viewer.frustumLines([{ position: [0, 0, 0], quaternion: [1, 0, 0, 0] }], () => new THREE.Color(0xffffff), 2);
  body.add(lines);
  const solid = new THREE.Mesh(viewer.frustumGeometry(2), new THREE.MeshBasicMaterial({ color: 0xffffff, transparent: true,
    opacity: 0.45, side: THREE.DoubleSide, depthWrite: false }));
  body.add(solid);
  body.visible = false;
  viewer.scene.add(body);
  const tc = new TransformControls(viewer.camera, viewer.renderer.domElement);
  tc.setSpace('world');
  const helper = tc.getHelper();
  helper.visible = false;
  viewer.scene.add(helper);
  tc.addEventListener('change', () => viewer.requestRender());
  tc.addEventListener('dragging-changed', (e) => { viewer.controls.enabled = !e.value; });
  let timer = null;
  const pose = () => ({ position: body.position.toArray(),
    quaternion: [body.quaternion.w, body.quaternion.x, body.quaternion.y, body.quaternion.z] });
  tc.addEventListener('objectChange', () => {
    clearTimeout(timer);
    onMove();
    timer = setTimeout(() => onPose(pose()), CHECK_DEBOUNCE_MS);
  });
  return {
    tc, body, pose,
    show(p) {
      body.position.set(...p.position);
      const q = p.quaternion;
      body.quaternion.set(q[1], q[2], q[3], q[0]).normalize();
      body.visible = true;
      helper.visible = true;
      tc.attach(body);
      // The view turns about the gizmo, which comes to the middle of the canvas (clear of the panels).
      const shift = body.position.clone().sub(viewer.controls.target);
      viewer.controls.target.add(shift);
      viewer.camera.position.add(shift);
      viewer.controls.update();
      viewer.requestRender();
      onPose(pose());
    },
    hide() { tc.detach(); body.visible = false; helper.visible = false; viewer.requestRender(); },
    setColor(hex) { solid.material.color.setHex(hex); viewer.requestRender(); },
    /** Canvas pixel (CSS units) of a point on the gizmo's `axis` ('X', 'Y', 'Z') translate handle. */
    handle(axis) {
      const cam = viewer.camera;
      const factor = body.position.distanceTo(cam.position) * Math.min(1.9 * Math.tan(Math.PI * cam.fov / 360) / cam.zoom, 7);
      const dir = { X: [1, 0, 0], Y: [0, 1, 0], Z: [0, 0, 1] }[axis];
      const p = body.position.clone().add(new THREE.Vector3(...dir).multiplyScalar(0.45 * factor * tc.size / 4));
      const v = p.project(cam), c = viewer.renderer.domElement;
      return [(v.x + 1) / 2 * c.clientWidth, (1 - v.y) / 2 * c.clientHeight];
    },
  };
}

/**
 * The person's panel. A click on a candidate of the pending iteration selects it; "Go" sends
 * the choice; the page reloads when the engine has moved and the next candidates wait.
 */
export function attachHumanPanel({ live, viewer, pending, current }) {
  const panel = document.createElement('div');
  panel.id = 'human-panel';
  panel.className = 'panel human';
  panel.innerHTML = `<div class="row"><b>nbv human</b> · <span id="human-condition"></span> · <span id="human-phase"></span></div>
    <img id="human-depth" alt="live depth image" width="320">
    <div class="row"><button id="human-mode-pick" class="on">Pick a candidate</button> <button id="human-mode-place">Place a view</button></div>
    <div class="row" id="human-pick-row"><span id="human-selected">click a candidate in the view, or</span> <select id="human-list"></select></div>
    <div class="row hidden" id="human-place-row"><span>drag the gizmo; </span><button id="human-gizmo-mode">rotate (R)</button>
      <span id="human-place-status" class="mono"></span></div>
    <div class="row"><button id="human-go" disabled>Go to this view</button> <button id="human-stop">Stop: explored</button></div>
    <div id="human-message" class="mono"></div>`;
  document.getElementById('viewer-pane').appendChild(panel);
  const $ = (id) => document.getElementById(id);
  $('human-condition').textContent = live.condition === 'assisted' ? 'assisted (scores shown)' : 'blind (scores hidden)';
  const depth = $('human-depth');
  depth.src = `/api/depth.png?v=${live.report_version}`;
  depth.style.filter = 'brightness(20)';  // 16-bit millimetres: a few metres are dark as they come
  let selected = null;
  const phase = (p) => { $('human-phase').textContent = p; document.body.dataset.humanPhase = p; };
  phase(pending === null ? live.phase : 'choose');
  const select = (ci) => {
    selected = ci;
    $('human-selected').textContent = `candidate #${ci} selected`;
    $('human-list').value = String(ci);
    $('human-go').disabled = false;
  };
  // The list: candidates by number (with their score when assisted), for those a click cannot
  // separate in the view.
  const list = $('human-list');
  list.appendChild(new Option('pick from the list', ''));
  (live.proposal ? live.proposal.candidates : []).forEach((c, n) => {
    list.appendChild(new Option(typeof c.score === 'number' ? `#${n}: score ${c.score.toPrecision(3)}` : `#${n}`, String(n)));
  });
  list.disabled = pending === null;
  list.addEventListener('change', () => { if (list.value !== '') select(Number(list.value)); });
  // Place mode: the gizmo starts at the selected candidate, else where the camera is now.
  let mode = 'pick';
  let placed = null;  // {pose, ok, reason} of the last pose the server checked
  let checks = 0;     // stale answers (the person dragged on) are dropped
  const gizmo = cameraGizmo(viewer, async (pose) => {
    const n = ++checks;
    placed = { pose, ok: false, reason: 'checking' };
    $('human-place-status').textContent = 'checking…';
    document.body.dataset.humanCheck = 'checking';
    gizmo.setColor(0xffffff);
    $('human-go').disabled = true;
    let r;
    try {
      r = await post(pose, '/api/check');
    } catch (e) {
      r = { ok: false, reason: 'the server has ended' };
    }
    if (n !== checks || mode !== 'place') return;
    placed = { pose, ok: r.ok, reason: r.reason };
    $('human-place-status').textContent = r.ok ? 'reachable: Go to place the camera here' : `refused: ${r.reason}`;
    document.body.dataset.humanCheck = r.ok ? 'ok' : 'refused';
    gizmo.setColor(r.ok ? 0x2dff6a : 0xff3b3b);
    $('human-go').disabled = !r.ok;
  }, () => {
    ++checks;  // an answer still on its way is for a pose the person has left
    $('human-place-status').textContent = 'moving…';
    document.body.dataset.humanCheck = 'moving';
    $('human-go').disabled = true;
  });
  const setMode = (m) => {
    mode = m;
    $('human-mode-pick').classList.toggle('on', m === 'pick');
    $('human-mode-place').classList.toggle('on', m === 'place');
    $('human-pick-row').classList.toggle('hidden', m !== 'pick');
    $('human-place-row').classList.toggle('hidden', m !== 'place');
    document.body.dataset.humanMode = m;
    if (m === 'place') {
      const c = live.proposal.candidates;
      gizmo.show(selected !== null ? c[selected] : live.proposal.camera);
    } else {
      gizmo.hide();
      $('human-go').disabled = selected === null;
    }
  };
  const canChoose = pending !== null && live.proposal;
  $('human-mode-pick').disabled = !canChoose;
  $('human-mode-place').disabled = !canChoose;
  $('human-mode-pick').addEventListener('click', () => setMode('pick'));
  $('human-mode-place').addEventListener('click', () => setMode('place'));
  const gizmoMode = (m) => {
    gizmo.tc.setMode(m);
    $('human-gizmo-mode').textContent = m === 'translate' ? 'rotate (R)' : 'move (T)';
  };
  $('human-gizmo-mode').addEventListener('click', () => gizmoMode(gizmo.tc.mode === 'translate' ? 'rotate' : 'translate'));
  window.addEventListener('keydown', (ev) => {
    if (mode !== 'place') return;
    if (ev.key === 'r' || ev.key === 'R') gizmoMode('rotate');
    if (ev.key === 't' || ev.key === 'T') gizmoMode('translate');
  });
  viewer.renderer.domElement.addEventListener('click', (ev) => {
    if (mode !== 'pick' || pending === null || current() !== pending) return;
    const ci = viewer.pick(ev);
    if (ci !== null && ci !== undefined) select(ci);
  });
  const send = async (body) => {
    $('human-go').disabled = true;
    const r = await post(body);
    if (!r.ok) { $('human-message').textContent = `refused: ${r.error}`; return; }
    pending = null;
    gizmo.tc.enabled = false;
    phase(body.stop ? 'stopping' : 'moving');
  };
  $('human-go').addEventListener('click', () => {
    if (mode === 'place') { if (placed && placed.ok) send({ place: placed.pose }); } else if (selected !== null) send({ candidate: selected });
  });
  $('human-stop').addEventListener('click', () => send({ stop: true }));
  // The poll keeps the session alive (a closed tab stops it) and reloads on the next iteration.
  const version = live.report_version;
  // `shown`: the iteration on screen, from which the server times the person's think time.
  const shown = pending === null ? -1 : live.proposal.iteration;
  const poll = async () => {
    let s = null;
    try {
      s = await (await fetch(`/api/state?shown=${shown}`, { cache: 'no-store' })).json();
    } catch (e) {
      phase('the server has ended');
      return;
    }
    // Finished: the server ends soon after; the run's report.html in its directory is the record.
    if (s.phase === 'finished') return phase('finished: the run directory holds the report');
    if (s.report_version !== version && s.proposal) location.reload();
    setTimeout(poll, 500);
  };
  poll();
  // For the browser test: the pending candidates' positions and the choose call.
  window.nbvHuman = { pending, candidates: live.proposal ? live.proposal.candidates : [], condition: live.condition,
    selected: () => selected, gizmoHandle: (axis) => gizmo.handle(axis),
    gizmo: () => ({ axis: gizmo.tc.axis, dragging: gizmo.tc.dragging, pose: gizmo.pose(), placed }) };
}
