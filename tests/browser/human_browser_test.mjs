// `nbv human` driven by a scripted person (docs/HUMAN.md): headless chromium on the page the CLI
// serves. Usage: node human_browser_test.mjs NPM_DIR NBV SCENE CONFIG OUT_DIR CHROMIUM [SCREENSHOT]
//   1. assisted: at the first iteration the script places a view by dragging the camera gizmo
//      with the mouse (place mode): first far out, which the page refuses with the server's reason,
//      then a few pixels from the best candidate, which it accepts; after that it picks, each
//      iteration, the candidate of highest utility shown, by clicking it in the 3D view (the list
//      when another candidate covers it). The run directory must be the one `nbv explore --place`
//      writes visiting the same placed view (same_runs.py, timings and the chooser's own keys
//      aside), and record think times, the choices and the condition;
//   2. blind: the page shows no scores; a bad choice is refused with its reason; the tab is closed
//      at the second iteration: the run ends interrupted, and `nbv explore --resume` finishes it.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium } from './harness.mjs';

const [npmDir, nbv, scene, config, outDir, chromium, screenshot] = process.argv.slice(2);
const repo = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const failures = [];
const check = (ok, text) => {
  console.log(`${ok ? 'PASS' : 'FAIL'}: ${text}`);
  if (!ok) failures.push(text);
};
const env = { ...process.env, NBV_CACHE_DIR: path.join(outDir, 'oracle_cache') };
fs.rmSync(outDir, { recursive: true, force: true });
fs.mkdirSync(outDir, { recursive: true });

const children = [];
process.on('exit', () => { for (const c of children) if (c.exitCode === null) c.kill('SIGKILL'); });

/** Starts `nbv human` and resolves with the child and its URL once it prints it. */
function startHuman(dir, condition, port, extra = []) {
  const child = spawn(nbv, ['human', '--scene', scene, '--config', config, '--out', dir, '--condition', condition,
    '--port', String(port), ...extra], { env, stdio: ['ignore', 'pipe', 'pipe'] });
  children.push(child);
  let out = '';
  const exited = new Promise((resolve) => child.on('exit', (code) => resolve(code)));
  child.stderr.on('data', (d) => process.stderr.write(d));
  const url = new Promise((resolve, reject) => {
    child.stdout.on('data', (d) => {
      out += d.toString();
      const m = out.match(/open (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    child.on('exit', (code) => reject(new Error(`nbv human exited (${code}) before serving: ${out}`)));
  });
  return { child, url, exited, output: () => out };
}

/** Waits until the page shows candidates to choose from ('choose') or the run has ended ('finished'). */
async function waitChoice(page, exited) {
  const choose = page.waitForFunction(() => document.body.dataset.ready === '1' &&
    (document.body.dataset.humanPhase === 'choose' || (document.body.dataset.humanPhase || '').startsWith('finished')),
  { timeout: 300000, polling: 250 }).then(() => page.evaluate(() => document.body.dataset.humanPhase.split(':')[0]));
  return Promise.race([choose, exited.then(() => 'finished')]);
}

/** Selects candidate `ci` by a click on its projection; the list when the click hits another. */
async function selectCandidate(page, ci) {
  const [x, y] = await page.evaluate((n) => window.nbvReport.project(window.nbvHuman.candidates[n].position), ci);
  const box = await (await page.$('#viewer canvas')).boundingBox();
  await page.mouse.click(box.x + x, box.y + y);
  let got = await page.evaluate(() => window.nbvHuman.selected());
  const clicked = got === ci;
  if (!clicked) {
    await page.select('#human-list', String(ci));
    got = await page.evaluate(() => window.nbvHuman.selected());
  }
  return { clicked, ok: got === ci };
}

/** Drags the gizmo's translate handle along `axis` by (dx, dy) pixels with the mouse. */
async function dragGizmo(page, axis, dx, dy) {
  const box = await (await page.$('#viewer canvas')).boundingBox();
  const [x, y] = await page.evaluate((a) => window.nbvHuman.gizmoHandle(a), axis);
  await page.mouse.move(box.x + x, box.y + y);
  const hover = await page.evaluate(([px, py]) => {
    const e = document.elementFromPoint(px, py);
    return window.nbvHuman.gizmo().axis ?? `none at (${px.toFixed(0)}, ${py.toFixed(0)}): ${e ? e.tagName + '#' + e.id : 'nothing'}`;
  }, [box.x + x, box.y + y]);
  await page.mouse.down();
  await page.mouse.move(box.x + x + dx, box.y + y + dy, { steps: 8 });
  await page.mouse.up();
  return hover;
}

/** The gizmo's axis whose translate handle is longest on screen, and its on-screen direction. */
async function longestAxis(page) {
  return page.evaluate(() => {
    const o = window.nbvReport.project(window.nbvHuman.gizmo().pose.position);
    let best = null;
    for (const a of ['X', 'Y', 'Z']) {
      const h = window.nbvHuman.gizmoHandle(a), d = [h[0] - o[0], h[1] - o[1]], n = Math.hypot(d[0], d[1]);
      if (!best || n > best.n) best = { axis: a, n, dir: [d[0] / n, d[1] / n] };
    }
    return best;
  });
}

/** Waits for the live check of the pose the gizmo rests at: 'ok' or 'refused'. */
async function checked(page) {
  await page.waitForFunction(() => ['ok', 'refused'].includes(document.body.dataset.humanCheck), { timeout: 60000, polling: 100 });
  return page.evaluate(() => ({ state: document.body.dataset.humanCheck, text: document.getElementById('human-place-status').textContent,
    go: !document.getElementById('human-go').disabled, placed: window.nbvHuman.gizmo().placed }));
}

/**
 * Place mode at the selected candidate: one drag far out (refused, with its reason on the page),
 * then back at the candidate and a short drag (accepted). Returns the accepted pose.
 */
async function placeByDragging(page) {
  await page.click('#human-mode-place');
  check((await checked(page)).state === 'ok', 'place mode: the gizmo starts at the selected candidate, accepted');
  // A long drag along the longest handle, forward then backward: where the candidate lies, one
  // of the two leaves the workspace (which one depends on the scene and the candidate).
  const a = await longestAxis(page);
  let far = null;
  for (const sign of [1, -1]) {
    if (sign < 0) {
      await page.click('#human-mode-pick');
      await page.click('#human-mode-place');
      await checked(page);
    }
    const hovered = await dragGizmo(page, a.axis, sign * a.dir[0] * 500, sign * a.dir[1] * 500);
    check(hovered === a.axis, `the mouse is on the gizmo's ${a.axis} handle (${hovered})`);
    far = await checked(page);
    if (far.state === 'refused') break;
  }
  if (screenshot) await page.screenshot({ path: screenshot.replace(/\.png$/, '_refused.png') });
  check(far.state === 'refused' && /^refused: (outside the exploration workspace|no IK solution|camera in collision|arm in collision)/.test(far.text) &&
    !far.go, `a placement out of reach is refused with its reason on the page: "${far.text}"`);
  // Back at the candidate, then a few pixels along each handle in turn until one is accepted.
  for (const [axis, sign] of [['X', 1], ['Y', 1], ['Z', 1], ['X', -1], ['Y', -1], ['Z', -1]]) {
    await page.click('#human-mode-pick');
    await page.click('#human-mode-place');
    await checked(page);
    const before = await page.evaluate(() => window.nbvHuman.gizmo().pose);
    const [hx, hy] = await page.evaluate((x) => window.nbvHuman.gizmoHandle(x), axis);
    const [ox, oy] = await page.evaluate((p) => window.nbvReport.project(p), before.position);
    const n = Math.hypot(hx - ox, hy - oy) || 1;
    await dragGizmo(page, axis, sign * 12 * (hx - ox) / n, sign * 12 * (hy - oy) / n);
    const r = await checked(page);
    const moved = await page.evaluate(() => window.nbvHuman.gizmo().pose);
    const d = Math.hypot(...moved.position.map((v, k) => v - before.position[k]));
    if (r.state === 'ok' && d > 1e-4) {
      check(r.go && /^reachable/.test(r.text), `a placement dragged ${(100 * d).toFixed(1)} cm along ${axis} is accepted: "${r.text}"`);
      return moved;
    }
  }
  check(false, 'a short drag from the candidate is accepted along some handle');
  return null;
}

async function go(page) {
  await Promise.all([page.waitForFunction(() => document.body.dataset.humanPhase !== 'choose', { timeout: 60000 }),
    page.click('#human-go')]);
}

const { browser, userDataDir } = await launchChromium({ npmDir, chromium, width: 1500, height: 950 });
let code = 0;
try {
  // ---------------------------------------------------------------- 1. assisted, best utility
  const assisted = path.join(outDir, 'human_assisted');
  const h = startHuman(assisted, 'assisted', 18481);
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(await h.url, { waitUntil: 'load' });
  let picks = 0, clicks = 0, placedPose = null;
  for (;;) {
    if ((await waitChoice(page, h.exited)) === 'finished') break;
    const c = await page.evaluate(() => window.nbvHuman.candidates);
    check(c.every((x) => typeof x.score === 'number' && typeof x.utility === 'number'), `iteration ${picks}: assisted shows scores`);
    let best = 0;
    c.forEach((x, n) => { if (x.utility > c[best].utility) best = n; });
    const s = await selectCandidate(page, best);
    check(s.ok, `iteration ${picks}: candidate #${best} selected`);
    clicks += s.clicked ? 1 : 0;
    if (picks === 0) {
      placedPose = await placeByDragging(page);
      if (screenshot) await page.screenshot({ path: screenshot });  // place mode, the placement accepted
    }
    await go(page);
    ++picks;
  }
  check(clicks > 0, `candidates picked by clicking in the 3D view (${clicks} of ${picks})`);
  check(placedPose !== null, 'a view was placed by dragging the gizmo');
  check((await h.exited) === 0, 'nbv human (assisted) exits 0');
  const sa = JSON.parse(fs.readFileSync(path.join(assisted, 'summary.json'), 'utf8'));
  check(sa.explorer === 'human' && sa.condition === 'assisted', 'summary.json: explorer human, condition assisted');
  check(Array.isArray(sa.choices) && sa.choices.length === picks && sa.choices[0] === 'place' &&
    sa.choices.slice(1).every((c) => c === 'pick'), `summary.json: choices place, then pick (${sa.choices})`);
  check(Array.isArray(sa.placed_views) && sa.placed_views.length === 1 && sa.placed_views[0].iteration === 0 &&
    JSON.stringify(sa.placed_views[0].position) === JSON.stringify(placedPose.position),
  `summary.json: the placed view as the gizmo left it (${JSON.stringify(sa.placed_views)})`);
  const it0 = JSON.parse(fs.readFileSync(path.join(assisted, 'iterations', 'iter_000.json'), 'utf8'));
  check(it0.chosen === it0.candidates.length - 1 && it0.candidates[it0.chosen].cluster === -1 && it0.visited,
    `iteration 0 visited the placed view (candidate ${it0.chosen} of ${it0.candidates.length}, cluster ${it0.candidates[it0.chosen]?.cluster})`);
  check(Array.isArray(sa.think_time_s) && sa.think_time_s.length === picks && sa.think_time_s.every((t) => t > 0),
    `summary.json: a positive think time per choice (${sa.think_time_s}; ${picks} choices, ${sa.views} views)`);
  check(Math.abs(sa.think_time_total_s - sa.think_time_s.reduce((a, b) => a + b, 0)) < 1e-9 &&
    sa.think_time_total_s < sa.total_time_s, 'think_time_total_s is their sum, part of total_time_s');
  const report = fs.readFileSync(path.join(assisted, 'report.html'), 'utf8');
  check(report.length > 1000, 'the human run has its report.html');
  check(errors.length === 0, `no page errors (${errors.slice(0, 3).join(' | ')})`);
  await page.close();

  // The CLI run that visits the same poses: the placed view, then the engine's own best, which
  // is what the script picked.
  const cli = path.join(outDir, 'cli');
  const e = spawnSync(nbv, ['explore', '--scene', scene, '--config', config, '--out', cli, '--quiet', '--place',
    path.join(assisted, 'summary.json')], { env, encoding: 'utf8' });
  check(e.status === 0, `nbv explore exits 0 ${e.stderr}`);
  const same = spawnSync('python3', [path.join(repo, 'scripts/same_runs.py'), '--ignore', 'explorer', '--ignore', 'condition',
    '--ignore', 'think_time_total_s', '--ignore', 'choices', '--ignore', 'placed_views', assisted, cli], { encoding: 'utf8' });
  check(same.status === 0, `the page's run directory is the CLI's run: ${same.stdout.trim()} ${same.stderr.trim()}`);

  // ------------------------------------------------- 2. blind, a refused choice, a closed tab
  const blind = path.join(outDir, 'human_blind');
  const b = startHuman(blind, 'blind', 18482, ['--idle-timeout', '6']);
  const page2 = await browser.newPage();
  await page2.goto(await b.url, { waitUntil: 'load' });
  check((await waitChoice(page2, b.exited)) === 'choose', 'blind: candidates to choose from');
  const c0 = await page2.evaluate(() => window.nbvHuman.candidates);
  check(c0.length > 0 && c0.every((x) => x.score === undefined && x.utility === undefined), 'blind: no scores on the page');
  const refused = await page2.evaluate(async () => (await fetch('/api/choose', { method: 'POST', body: '{"candidate": 100000}' })).json());
  check(refused.ok === false && /candidate must be an index/.test(refused.error), `an invalid choice is refused: ${refused.error}`);
  // The first candidate in sampling order: a rule a person might follow.
  check((await selectCandidate(page2, 0)).ok, 'blind: candidate #0 selected');
  await go(page2);
  check((await waitChoice(page2, b.exited)) === 'choose', 'blind: the second iteration waits');
  await page2.close();  // the tab closes; the server notices the silence
  const bc = await b.exited;
  const sb = JSON.parse(fs.readFileSync(path.join(blind, 'summary.json'), 'utf8'));
  check(bc !== 0 && sb.status === 'interrupted', `a closed tab leaves status interrupted (${sb.status}, exit ${bc})`);
  check(sb.condition === 'blind' && sb.think_time_s.length === 1, 'blind: one think time recorded');
  const r = spawnSync(nbv, ['explore', '--resume', blind, '--quiet'], { env, encoding: 'utf8' });
  const sr = JSON.parse(fs.readFileSync(path.join(blind, 'summary.json'), 'utf8'));
  check(r.status === 0 && sr.status === 'ok' && sr.iterations > sb.iterations,
    `nbv explore --resume continues it autonomously (${sr.status}, ${sb.iterations} -> ${sr.iterations} iterations)`);
} catch (err) {
  console.error(`FAIL: ${err.stack || err}`);
  code = 1;
} finally {
  await browser.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) console.error(`${failures.length} check(s) failed`);
process.exit(failures.length || code ? 1 : 0);
