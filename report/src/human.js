// The report served live by `nbv human` (docs/HUMAN.md): the same page, plus the candidates of
// the iteration waiting for a person's choice (drawn by the report's own Viewer as the last
// iteration), the live depth image, a choose button and Stop. A report opened from a file has
// no server: liveSession() returns null and nothing here runs.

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

async function post(body) {
  const r = await fetch('/api/choose', { method: 'POST', body: JSON.stringify(body), headers: { 'Content-Type': 'application/json' } });
  return r.json();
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
    <div class="row"><span id="human-selected">click a candidate in the view, or</span> <select id="human-list"></select></div>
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
  viewer.renderer.domElement.addEventListener('click', (ev) => {
    if (pending === null || current() !== pending) return;
    const ci = viewer.pick(ev);
    if (ci !== null && ci !== undefined) select(ci);
  });
  const send = async (body) => {
    $('human-go').disabled = true;
    const r = await post(body);
    if (!r.ok) { $('human-message').textContent = `refused: ${r.error}`; return; }
    pending = null;
    phase(body.stop ? 'stopping' : 'moving');
  };
  $('human-go').addEventListener('click', () => { if (selected !== null) send({ candidate: selected }); });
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
    selected: () => selected };
}
