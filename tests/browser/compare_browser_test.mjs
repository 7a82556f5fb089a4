// Browser test of the comparison page (`nbv compare`'s compare.html), in the report test's
// harness (harness.mjs): Debian's chromium, headless, loads DIR/compare.html from file:// and
// checks, each independently able to fail:
//   1. no console errors, no page errors, no request leaving the file (no network, no server);
//   2. one section per scene of DIR/results.csv, each with summary.md's table above the three
//      coverage plots;
//   3. each plot has one curve per strategy of that scene in results.csv, and a band per strategy
//      that ran more than one seed; the views plot has a point per view count with a value;
//   4. what the page draws is not one colour: the plots, rendered by chromium, read back as pixels
//      through a canvas have many distinct colours, and the strategies' curves differ in colour.
// Writes SCREENSHOT (a PNG of the page) as a test artifact.
// usage: node compare_browser_test.mjs NPM_DIR COMPARE_DIR SCREENSHOT [CHROMIUM]
import fs from 'node:fs';
import path from 'node:path';
import { runBrowserTest } from './harness.mjs';

const [npmDir, compareDir, screenshot, chromium = '/usr/bin/chromium'] = process.argv.slice(2);
if (!screenshot) {
  console.error('usage: node compare_browser_test.mjs NPM_DIR COMPARE_DIR SCREENSHOT [CHROMIUM]');
  process.exit(2);
}
const page_file = path.resolve(compareDir, 'compare.html');
if (!fs.existsSync(page_file)) {
  console.error(`FAIL: ${page_file} does not exist`);
  process.exit(1);
}
// scene -> strategy -> finished seeds, from results.csv.
const [header, ...rows] = fs.readFileSync(path.join(compareDir, 'results.csv'), 'utf8').trim().split('\n').map((l) => l.split(','));
const col = (name) => header.indexOf(name);
const expected = {};
for (const r of rows) {
  if (r[col('status')] === 'error') continue;
  ((expected[r[col('scene')]] ??= {})[r[col('strategy')]] ??= []).push(Number(r[col('seed')]));
}
console.log(`compare page ${page_file}: ${fs.statSync(page_file).size} bytes; ${rows.length} runs in results.csv`);

await runBrowserTest({ npmDir, file: page_file, chromium, width: 1400, height: 1000, what: 'page' }, async (page, check) => {
  const shown = await page.evaluate(() => [...document.querySelectorAll('section.scene')].map((sec) => ({
    scene: sec.dataset.scene,
    table: [...sec.querySelectorAll('table.compare-summary tbody tr')].map((tr) => tr.dataset.strategy),
    // DOCUMENT_POSITION_FOLLOWING (4): the plots come after the table.
    tableAbove: !!sec.querySelector('table.compare-summary') &&
      (sec.querySelector('table.compare-summary').compareDocumentPosition(sec.querySelector('.compare-plots')) & 4) !== 0,
    plots: [...sec.querySelectorAll('.plot')].map((p) => ({
      axis: p.dataset.axis,
      curves: Object.fromEntries([...p.querySelectorAll('g.series')].map((g) => [g.dataset.strategy, {
        points: g.querySelectorAll('circle.pt').length,
        lines: g.querySelectorAll('polyline').length,
        color: g.querySelector('polyline')?.getAttribute('stroke') ?? null,
      }])),
      bands: p.querySelectorAll('g.band polygon').length,
    })),
  })));
  check(JSON.stringify(shown.map((s) => s.scene).sort()) === JSON.stringify(Object.keys(expected).sort()),
    `one section per scene of results.csv (${shown.map((s) => s.scene).join(', ')})`);
  for (const s of shown) {
    const want = expected[s.scene] ?? {};
    const names = Object.keys(want).sort();
    check(JSON.stringify(s.plots.map((p) => p.axis)) === JSON.stringify(['views', 'camera_path_m', 'pose_distance_m']),
      `${s.scene}: plots of coverage vs views, camera path and pose distance`);
    check(JSON.stringify([...s.table].sort()) === JSON.stringify(names) && s.tableAbove,
      `${s.scene}: summary.md's table, one row per strategy, above the plots (${s.table.join(', ')})`);
    const multiSeed = names.filter((n) => want[n].length > 1).length;
    for (const p of s.plots) {
      check(JSON.stringify(Object.keys(p.curves).sort()) === JSON.stringify(names),
        `${s.scene} ${p.axis}: one curve per strategy (${Object.keys(p.curves).join(', ')})`);
      check(Object.values(p.curves).every((c) => c.lines === 1), `${s.scene} ${p.axis}: every curve is drawn`);
      check(p.bands >= multiSeed, `${s.scene} ${p.axis}: a band per strategy with several seeds (${p.bands} for ${multiSeed})`);
      if (p.axis === 'views') check(Object.values(p.curves).every((c) => c.points >= 1), `${s.scene}: the views plot has points`);
      const colours = new Set(Object.values(p.curves).map((c) => c.color));
      check(colours.size === names.length, `${s.scene} ${p.axis}: each strategy has its own colour`);
    }
  }

  // What chromium drew, read back as pixels: a screenshot of the first scene's plots drawn into
  // a canvas in the page.
  const box = await page.$('section.scene .compare-plots');
  const png = box ? await box.screenshot({ encoding: 'base64' }) : null;
  const pixels = png === null ? null : await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    for (let n = 0; n < d.length && colours.size < 5000; n += 4) colours.add((d[n] << 16) | (d[n + 1] << 8) | d[n + 2]);
    return { w: c.width, h: c.height, colours: colours.size };
  }, png);
  check(pixels !== null && pixels.w > 300 && pixels.h > 100, `the plots have a size (${pixels ? `${pixels.w}x${pixels.h}` : 'none'})`);
  check(pixels !== null && pixels.colours > 20, `the plots' pixels are not uniform: ${pixels ? pixels.colours : 0} distinct colours`);

  fs.mkdirSync(path.dirname(path.resolve(screenshot)), { recursive: true });
  await page.screenshot({ path: screenshot, fullPage: true });
  console.log(`screenshot: ${screenshot}`);
});
