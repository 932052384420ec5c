#!/usr/bin/env node
// The browser player in a real browser: headless Chromium (Debian's) driven
// by puppeteer-core. Serves the site scripts/build-wasm assembled
// (build-wasm/www) and the conformance suite from a local HTTP server of its
// own, then, in the page (the worker's wasm decoder):
//  0. opens a stream given as ?url=, then one from the file picker;
//  1. decodes every conformance stream and compares each frame's MD5 with
//     conformance/md5/NAME.md5;
//  2. plays and pauses (the frame counter must advance, then stop);
//  3. seeks with the slider to an in-between frame and compares a
//     screenshot of the canvas, pixel for pixel (tolerance 0: the canvas
//     shows the picture 1:1, opaque, sRGB), with the PNG native mmdec writes;
//  4. on the lattice stream, drags the mouse over the picture and compares
//     the view shown (MD5 and screenshot) with mmdec --face F --t T.
// Usage: web_test.js WWW_DIR CONFORMANCE_DIR MMDEC WORK_DIR
// Exit 0: pass, 1: fail, 77: skipped (no wasm build, browser or node modules).
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');
const { execFileSync } = require('child_process');

const [www, conformance, mmdec, work] = process.argv.slice(2);
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
function skip(why) { console.log(`web_test: SKIP: ${why}`); process.exit(77); }
if (!www || !work) { console.error('usage: web_test.js WWW_DIR CONFORMANCE_DIR MMDEC WORK_DIR'); process.exit(2); }
if (!fs.existsSync(path.join(www, 'mmdec.wasm'))) skip(`${www}/mmdec.wasm missing (bash scripts/build-wasm)`);
if (!fs.existsSync(chromium)) skip(`${chromium} missing (scripts/install-deps)`);
if (!fs.existsSync(mmdec)) skip(`${mmdec} missing`);
let puppeteer, PNG;
try { puppeteer = require('puppeteer-core'); PNG = require('pngjs').PNG; }
catch (e) { skip(`node modules missing (scripts/build-wasm runs npm ci): ${e.message}`); }

const types = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css',
                '.wasm': 'application/wasm', '.mmv': 'application/octet-stream' };
// '/' is the site, '/conformance/' the suite; nothing outside them.
function serve() {
  const server = http.createServer((req, res) => {
    const u = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const [dir, rel] = u.startsWith('/conformance/') ? [conformance, u.slice(13)] : [www, u.slice(1) || 'index.html'];
    const file = path.resolve(dir, rel);
    if (!file.startsWith(path.resolve(dir) + path.sep) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
      res.writeHead(404); res.end(); return;
    }
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

function readPng(buf) { return PNG.sync.read(buf); }
// Pixels of a screenshot (RGBA) against a PNG of mmdec's (RGB or RGBA):
// the number of pixels whose R, G or B differs.
function diffPixels(shot, ref, what) {
  if (shot.width !== ref.width || shot.height !== ref.height)
    throw new Error(`${what}: screenshot ${shot.width}x${shot.height}, mmdec ${ref.width}x${ref.height}`);
  let bad = 0;
  for (let i = 0; i < shot.width * shot.height * 4; i += 4)
    if (shot.data[i] !== ref.data[i] || shot.data[i + 1] !== ref.data[i + 1] || shot.data[i + 2] !== ref.data[i + 2]) bad++;
  return bad;
}

(async () => {
  const t0 = Date.now();
  fs.mkdirSync(work, { recursive: true });
  const server = await serve();
  const base = `http://127.0.0.1:${server.address().port}`;
  const browser = await puppeteer.launch({
    executablePath: chromium, headless: true,
    args: ['--no-sandbox', '--force-color-profile=srgb', '--disable-gpu', '--disable-dev-shm-usage'],
    defaultViewport: { width: 1024, height: 768, deviceScaleFactor: 1 },
  });
  let failures = 0;
  const fail = (msg) => { failures++; console.log(`FAIL ${msg}`); };
  try {
    const page = await browser.newPage();
    page.on('pageerror', (e) => fail(`page error: ${e.message}`));
    page.on('console', (m) => { if (m.type() === 'error') console.log(`console: ${m.text()}`); });
    // 0. ?url= opens a stream and shows its first frame.
    await page.goto(`${base}/index.html?url=/conformance/streams/planar_walk_av1.mmv`, { waitUntil: 'load' });
    await page.waitForFunction(() => window.mmPlayer && mmPlayer.shown === 0, { timeout: 20000 });
    console.log(`ok   ?url=: ${await page.$eval('#counter', (el) => el.textContent)}`);
    // ... and so does the file picker.
    await (await page.$('#file')).uploadFile(path.join(conformance, 'streams', 'lossless_slide_linear.mmv'));
    await page.waitForFunction(() => mmPlayer.info && mmPlayer.info.width === 96 && mmPlayer.shown === 0, { timeout: 20000 });
    console.log(`ok   file picker: ${await page.$eval('#counter', (el) => el.textContent)}`);

    // 1. Every conformance stream, every frame's MD5.
    const streams = fs.readdirSync(path.join(conformance, 'streams')).filter((f) => f.endsWith('.mmv')).sort();
    let frames = 0;
    for (const s of streams) {
      const name = s.slice(0, -4);
      const expected = fs.readFileSync(path.join(conformance, 'md5', `${name}.md5`), 'utf8')
        .split('\n').filter((l) => l.trim()).map((l) => l.trim().split(/\s+/));
      let got;
      try {
        got = await page.evaluate(async (u) => {
          const info = await mmPlayer.openUrl(u);
          return { info, md5s: (await mmPlayer.md5s()).md5s };
        }, `/conformance/streams/${s}`);
      } catch (e) { fail(`${name}: ${e.message}`); continue; }
      let bad = got.md5s.length === expected.length ? 0 : 1;
      for (const [md5, frame] of expected) if (got.md5s[Number(frame)] !== md5) bad++;
      frames += got.md5s.length;
      if (bad) fail(`${name}: ${bad} of ${expected.length} frames differ (got ${got.md5s.length} frames)`);
      else console.log(`ok   ${name}: ${expected.length} frames (${got.info.width}x${got.info.height}, version ${got.info.version})`);
    }
    console.log(`web_test: ${streams.length} streams, ${frames} frames decoded in the browser`);

    // 2. Play, pause.
    const shotStream = 'planar_walk_av1';
    const info = await page.evaluate((u) => mmPlayer.openUrl(u), `/conformance/streams/${shotStream}.mmv`);
    await page.click('#play');
    await page.waitForFunction(() => mmPlayer.shown >= 3, { timeout: 20000 });
    await page.click('#play');
    await page.waitForFunction(() => !mmPlayer.playing, { timeout: 5000 });
    const stopped = await page.evaluate(() => mmPlayer.shown);
    await new Promise((r) => setTimeout(r, 300));
    if ((await page.evaluate(() => mmPlayer.shown)) !== stopped) fail('pause: the frame counter still moves');
    else console.log(`ok   play/pause: played to frame ${stopped}, then stopped`);

    // 3. Seek with the slider; the canvas against mmdec's PNG of that frame.
    const k = Math.floor(info.frames / 2) + 1;
    await page.$eval('#seek', (el, v) => { el.value = v; el.dispatchEvent(new Event('input')); }, k);
    await page.waitForFunction((v) => mmPlayer.shown === v, { timeout: 10000 }, k);
    const counter = await page.$eval('#counter', (el) => el.textContent);
    if (counter !== `frame ${k + 1} / ${info.frames}`) fail(`counter says "${counter}" at frame ${k}`);
    const pngDir = path.join(work, shotStream);
    fs.rmSync(pngDir, { recursive: true, force: true });
    execFileSync(mmdec, [path.join(conformance, 'streams', `${shotStream}.mmv`), '-o', pngDir, '--frames', `${k}:${k}`], { stdio: "pipe" });
    const refFile = path.join(pngDir, `${String(k).padStart(6, '0')}.png`);
    const shotBuf = await (await page.$('#screen')).screenshot({ type: 'png' });
    fs.writeFileSync(path.join(work, 'screenshot.png'), shotBuf);
    const bad = diffPixels(readPng(shotBuf), readPng(fs.readFileSync(refFile)), 'seek');
    if (bad) fail(`screenshot of frame ${k} of ${shotStream}: ${bad} pixels differ from ${refFile}`);
    else console.log(`ok   screenshot of frame ${k} of ${shotStream} (${info.width}x${info.height}) = mmdec's PNG, every pixel`);

    // 4. The lattice: the mouse moves the viewpoint.
    const lattice = await page.evaluate((u) => mmPlayer.openUrl(u), '/conformance/streams/planar_lattice.mmv');
    if (!lattice.lattice) fail('planar_lattice is not seen as a lattice');
    const box = await (await page.$('#screen')).boundingBox();
    await page.mouse.move(box.x + box.width * 0.2, box.y + box.height * 0.7);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.63, box.y + box.height * 0.7, { steps: 4 });
    await page.mouse.up();
    await page.evaluate(() => mmPlayer.sync());  // every view the drag asked for is drawn
    const shown = await page.evaluate(() => mmPlayer.view);
    const counterView = await page.$eval('#counter', (el) => el.textContent);
    if (!shown || shown.t === 0) fail(`after the drag: view ${JSON.stringify(shown)}, counter "${counterView}"`);
    else {
      const { face, t } = shown;
      const shot = readPng(await (await page.$('#screen')).screenshot({ type: 'png' }));
      const T = (t / 65536).toPrecision(17);
      const lat = path.join(conformance, 'streams', 'planar_lattice.mmv');
      const viewPng = path.join(work, 'view.png');
      execFileSync(mmdec, [lat, '--face', String(face), '--t', T, '-o', viewPng], { stdio: "pipe" });
      const native = execFileSync(mmdec, [lat, '--face', String(face), '--t', T, '--md5']).toString().trim().split(/\s+/)[0];
      const inPage = (await page.evaluate((f, tt) => mmPlayer.synthesize(f, tt), face, t)).md5;
      const badView = diffPixels(shot, readPng(fs.readFileSync(viewPng)), 'view');
      if (inPage !== native) fail(`view face ${face} t ${t}: page MD5 ${inPage}, mmdec ${native}`);
      else if (badView) fail(`view face ${face} t ${t}: ${badView} pixels of the screenshot differ from mmdec's`);
      else console.log(`ok   lattice: the drag moved the viewpoint to face ${face}, t ${t}/65536 ("${counterView}"): = mmdec --face ${face} --t ${T} (MD5, every pixel)`);
    }
  } catch (e) {
    fail(e.stack || String(e));
  } finally {
    await browser.close();
    server.close();
  }
  console.log(`web_test: ${failures ? 'FAILED' : 'passed'} in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  process.exit(failures ? 1 : 0);
})();
