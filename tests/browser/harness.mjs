// The browser tests' harness: Debian's chromium, headless, driven by puppeteer-core from the
// report's npm install (no browser download). runBrowserTest opens a page from file://, records
// console errors, page errors and every request that leaves the file (aborted: no network, no
// server), runs the test's own checks, then checks those two and exits 0 or 1.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';

/** Debian's chromium, headless, through the report's puppeteer-core; its profile in a temporary directory. */
export async function launchChromium({ npmDir, chromium = '/usr/bin/chromium', width = 1600, height = 1000 }) {
  const require = createRequire(path.join(path.resolve(npmDir), 'package.json'));
  const puppeteer = require('puppeteer-core');
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'nbv-chromium-'));
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    userDataDir,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking',
      `--user-data-dir=${userDataDir}`, `--window-size=${width},${height}`],
    defaultViewport: { width, height },
    protocolTimeout: 120000,
  });
  return { browser, userDataDir };
}

/**
 * Opens `file` in chromium (window `width` x `height`), waits until the page sets
 * document.body.dataset.ready = '1' or shows `.loading.error`, calls body(page, check) and exits.
 * check(ok, what) prints PASS/FAIL; any FAIL or exception makes the exit code 1.
 */
export async function runBrowserTest({ npmDir, file, chromium = '/usr/bin/chromium', width = 1600, height = 1000, what = 'page' },
  body) {
  const failures = [];
  const check = (ok, text) => {
    console.log(`${ok ? 'PASS' : 'FAIL'}: ${text}`);
    if (!ok) failures.push(text);
  };
  const { browser, userDataDir } = await launchChromium({ npmDir, chromium, width, height });
  let exitCode = 0;
  try {
    const page = await browser.newPage();
    const consoleErrors = [];
    const external = [];
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
    await page.setRequestInterception(true);
    page.on('request', (r) => {
      const u = r.url();
      if (u.startsWith('file:') || u.startsWith('data:') || u.startsWith('blob:')) r.continue();
      else { external.push(u); r.abort(); }
    });
    await page.goto(pathToFileURL(path.resolve(file)).href, { waitUntil: 'load', timeout: 120000 });
    await page.waitForFunction(() => document.body.dataset.ready === '1' || document.querySelector('.loading.error'),
      { timeout: 120000 });
    const loadError = await page.evaluate(() => document.querySelector('.loading.error')?.textContent ?? null);
    check(loadError === null, `the ${what} loads${loadError ? ': ' + loadError : ''}`);
    await body(page, check);
    check(external.length === 0, `no network requests (${external.slice(0, 3).join(', ')})`);
    check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ': ' + consoleErrors.slice(0, 5).join(' | ') : ''}`);
  } catch (e) {
    console.error(`FAIL: ${e.stack || e}`);
    exitCode = 1;
  } finally {
    await browser.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  if (failures.length) {
    console.error(`${failures.length} check(s) failed`);
    exitCode = 1;
  }
  process.exit(exitCode);
}
