// The player's decoder: loads the wasm module (mmdec.js, built by
// scripts/build-wasm), holds one stream and runs the play loop, posting
// each picture to the page as RGBA (a transferred ArrayBuffer).
importScripts('mmdec.js');

let M = null;        // the module
let h = 0;           // its handle (mmdec_web.cpp), 0: no stream
let info = null;
let frame = 0;       // the next frame to show
let playing = false, timer = 0;
const ready = createMmdec().then((m) => { M = m; });

function u32s(n, fill) {  // the n uint32 values fill(pointer) writes, or null if it fails
  const p = M._malloc(4 * n);
  try { const r = fill(p); return r < 0 ? null : Array.from(new Uint32Array(M.HEAPU8.buffer, p, n)); }
  finally { M._free(p); }
}

function open(bytes, alpha) {
  close();
  const p = M._malloc(bytes.length);
  M.HEAPU8.set(bytes, p);
  h = M._mmw_open(p, bytes.length, alpha ? 1 : 0);
  M._free(p);
  if (!M._mmw_ok(h)) { const e = M.UTF8ToString(M._mmw_error(h)); close(); throw new Error(e); }
  const v = u32s(10, (p) => M._mmw_info(h, p));
  info = { width: v[0], height: v[1], frames: v[2], fpsNum: v[3], fpsDen: v[4], nodes: v[5],
           faces: v[6], version: v[7] + '.' + v[8], alpha: v[9] };
  // A lattice (paper Figure 10): not the nodes - 1 faces of a path through
  // the nodes. The C API gives no t2, so the mouse picks a face and a t on
  // its edge from source 0 to 1.
  info.lattice = info.faces > 0 && info.faces !== info.nodes - 1;
  frame = 0;
  return info;
}

function close() {
  stop();
  if (h) M._mmw_close(h);
  h = 0; info = null;
}

function check(r) { if (r < 0) throw new Error(M.UTF8ToString(M._mmw_error(h))); }

// Decodes (or synthesises) one picture; flags: 1 RGBA, 2 MD5.
function picture(r, flags) {
  check(r);
  const w = M._mmw_width(h), ht = M._mmw_height(h);
  const out = { width: w, height: ht };
  if (flags & 2) out.md5 = M.UTF8ToString(M._mmw_md5(h));
  if (flags & 1) out.rgba = M.HEAPU8.slice(M._mmw_rgba(h), M._mmw_rgba(h) + w * ht * 4).buffer;
  return out;
}

function show(i) {
  const p = picture(M._mmw_decode(h, i, 3), 3);
  postMessage({ type: 'frame', index: i, ...p }, [p.rgba]);
}

function tick() {
  timer = 0;
  if (!playing || !info) return;
  if (frame >= info.frames) { stop(); return; }
  const t0 = performance.now();
  try { show(frame++); } catch (err) { stop(); postMessage({ type: 'error', message: String(err.message || err) }); return; }
  const period = 1000 * (info.fpsDen || 1) / (info.fpsNum || 30);
  timer = setTimeout(tick, Math.max(0, period - (performance.now() - t0)));
}

function stop() {
  playing = false;
  if (timer) clearTimeout(timer);
  timer = 0;
  postMessage({ type: 'state', playing: false });
}

onmessage = async (e) => {
  await ready;
  const m = e.data;
  try {
    switch (m.type) {
      case 'open':
        postMessage({ type: 'info', info: open(new Uint8Array(m.bytes), m.alpha) });
        if (info.frames && m.show !== false) show(0), frame = 1;  // show: false (benchmarks) decodes nothing yet
        break;
      case 'play':
        if (!info || playing) break;
        if (frame >= info.frames) frame = 0;
        playing = true;
        postMessage({ type: 'state', playing: true });
        tick();
        break;
      case 'pause': stop(); break;
      case 'ping': postMessage({ type: 'pong', id: m.id }); break;  // after every earlier message
      case 'seek':  // shows frame m.index; playing goes on from there
        if (!info) break;
        frame = Math.min(Math.max(0, m.index | 0), info.frames - 1);
        show(frame++);
        break;
      case 'view': {  // any viewpoint: face m.face at t = m.t / 65536
        if (!info) break;
        const p = picture(M._mmw_synthesize(h, m.face, m.t, 3), 3);
        postMessage({ type: 'view', face: m.face, t: m.t, ...p }, [p.rgba]);
        break;
      }
      case 'md5s': {  // every frame's MD5 (tests, benchmarks); pixels not copied
        if (!info) break;
        stop();
        const md5s = [], flags = m.md5 === false ? 0 : 2, t0 = performance.now();
        for (let i = 0; i < info.frames; i++) md5s.push(picture(M._mmw_decode(h, i, flags), flags).md5);
        postMessage({ type: 'md5s', md5s, ms: performance.now() - t0, id: m.id });
        break;
      }
    }
  } catch (err) {
    postMessage({ type: 'error', message: String(err.message || err), id: m.id });
  }
};
