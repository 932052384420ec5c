#!/usr/bin/env node
// Frame rate of the browser player's decoder: headless Chromium decodes
// every frame of STREAM in the page's worker (wasm, one thread), REPEAT
// times (each on the stream just opened), and prints frames per second, with the frames' MD5s (as native
// mmdec --md5 computes them) and without. Not a test: web/bench.sh runs it.
// Usage: bench.js WWW_DIR STREAM [REPEAT]
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');
const puppeteer = require('puppeteer-core');

const [www, stream, repeat = '3'] = process.argv.slice(2);
const types = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm' };
const server = http.createServer((req, res) => {
  const u = new URL(req.url, 'http://x').pathname;
  const file = u === '/stream.mmv' ? stream : path.join(www, path.basename(u) || 'index.html');
  if (!fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});

server.listen(0, '127.0.0.1', async () => {
  const browser = await puppeteer.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true, args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'] });
  try {
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${server.address().port}/index.html`);
    await page.waitForFunction(() => window.mmPlayer);
    const r = await page.evaluate(async (n) => {
      // Each run on a stream just opened: no keyframe decoded before it.
      let info;
      const best = { md5: Infinity, plain: Infinity };
      for (let i = 0; i < n; i++) {
        info = await mmPlayer.openUrl('/stream.mmv', false);
        best.md5 = Math.min(best.md5, (await mmPlayer.md5s(true)).ms);
        info = await mmPlayer.openUrl('/stream.mmv', false);
        best.plain = Math.min(best.plain, (await mmPlayer.md5s(false)).ms);
      }
      return { info, best, ua: navigator.userAgent };
    }, Number(repeat));
    const f = r.info.frames;
    console.log(`browser (${r.ua.match(/Chrome\/[0-9.]+/)[0]}, wasm, 1 thread): ${r.info.width}x${r.info.height}, ${f} frames: ` +
      `${(1000 * f / r.best.md5).toFixed(1)} fps with MD5s (${(r.best.md5 / f).toFixed(2)} ms/frame), ` +
      `${(1000 * f / r.best.plain).toFixed(1)} fps decode only (${(r.best.plain / f).toFixed(2)} ms/frame); best of ${repeat}`);
  } finally {
    await browser.close();
    server.close();
  }
});
