// Browser test of names from files, run by crates/hexabot-cli/tests/view_browser.rs.
//
// A leg file whose first frame is named `<img src=x onerror=…>`: the served page and the
// exported file (opened from disk, under its own Content-Security-Policy) show the name
// as text, create no element from it and run nothing of it, and the export still starts
// (its policy lets its own scripts run).
//
// Environment: HEXABOT_BIN, LEG_FILE, HOSTILE_NAME, OUT_DIR, EXPORT_FILE, CHROMIUM
// (optional). Prints one line `NAMES_BROWSER_RESULT {json}`; exits 1 on any failure.
import { pathToFileURL } from 'node:url';
import { env, fail, startServer, launch, newPage, loadApp, runTest } from './driver.mjs';

const bin = env('HEXABOT_BIN');
const legFile = env('LEG_FILE');
const name = env('HOSTILE_NAME');
const outDir = env('OUT_DIR');
const exportFile = env('EXPORT_FILE');

await runTest('NAMES_BROWSER_RESULT', outDir, async (result, own) => {
  const server = (own.server = await startServer(bin, ['view', '--port', '0', '--leg', legFile]));
  const { browser, context } = await launch();
  own.browser = browser;
  const problems = [];
  // What the name would do if it ran: set a flag, open a dialog, or load the image x.
  const ran = [];
  for (const [what, url] of [['served', server.url], ['export', pathToFileURL(exportFile).href]]) {
    const page = await newPage(context, problems, what, /Content Security Policy|ERR_FILE_NOT_FOUND|favicon/);
    page.on('dialog', (d) => { ran.push(what + ' dialog: ' + d.message()); d.dismiss().catch(() => {}); });
    page.on('request', (r) => { if (/\/x$/.test(r.url())) ran.push(what + ' requested ' + r.url()); });
    await loadApp(page, url);
    const seen = await page.evaluate((n) => ({
      imgs: document.querySelectorAll('img').length,
      text: document.body.textContent.includes(n),
    }), name);
    if (seen.imgs !== 0) fail(what + ': the name became ' + seen.imgs + ' <img> element(s)');
    if (!seen.text) fail(what + ': the name is not shown as text');
    result[what] = seen;
  }
  if (ran.length) fail('the name ran: ' + ran.join('; '));
  if (problems.length) fail(problems.join('\n'));
});
