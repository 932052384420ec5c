// The page: controls and the canvas. Decoding and the play loop run in a
// Web Worker (worker.js, which loads the wasm module). Open a stream with
// the file picker or ?url=stream.mmv. Lattice streams: drag on the picture
// to move the viewpoint (vertical: face, horizontal: t along its edge).
const $ = (id) => document.getElementById(id);
const canvas = $('screen'), ctx2d = canvas.getContext('2d');
const worker = new Worker('worker.js');
let info = null, playing = false, shown = -1, view = null;
const waiters = [];  // {test, resolve, reject}: promises on the worker's messages

function wait(test) { return new Promise((resolve, reject) => waiters.push({ test, resolve, reject })); }

function draw(m) {
  if (canvas.width !== m.width || canvas.height !== m.height) {
    canvas.width = m.width; canvas.height = m.height;
  }
  ctx2d.putImageData(new ImageData(new Uint8ClampedArray(m.rgba), m.width, m.height), 0, 0);
}

function label() {
  if (!info) return;
  $('counter').textContent = view
    ? `view: face ${view.face}, t ${(view.t / 65536).toFixed(3)}`
    : `frame ${shown + 1} / ${info.frames}`;
  $('play').textContent = playing ? 'Pause' : 'Play';
}

worker.onmessage = (e) => {
  const m = e.data;
  if (m.type === 'info') {
    info = m.info;
    $('seek').max = Math.max(0, info.frames - 1);
    $('seek').disabled = $('play').disabled = false;
    canvas.classList.toggle('lattice', info.lattice);
    $('status').textContent = '';
  } else if (m.type === 'frame') {
    draw(m); shown = m.index; view = null;
    $('seek').value = m.index;
  } else if (m.type === 'view') {
    draw(m); view = { face: m.face, t: m.t };
  } else if (m.type === 'state') {
    playing = m.playing;
  } else if (m.type === 'error') {
    $('status').textContent = m.message;
  }
  label();
  for (let i = waiters.length - 1; i >= 0; i--) {
    const w = waiters[i];
    if (m.type === 'error') { waiters.splice(i, 1); w.reject(new Error(m.message)); }
    else if (w.test(m)) { waiters.splice(i, 1); w.resolve(m); }
  }
};

// Opens a stream from its bytes; resolves with its info once frame 0 is
// shown (show false: at once, nothing decoded).
function openBytes(bytes, alpha = true, show = true) {
  info = null; shown = -1; view = null;
  const done = wait((m) => (show && m.type === 'frame') || (m.type === 'info' && (!show || m.info.frames === 0)));
  worker.postMessage({ type: 'open', bytes, alpha, show }, [bytes]);
  return done.then(() => info);
}

async function openUrl(url, show = true) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return openBytes(await r.arrayBuffer(), true, show);
}

function seek(index) {
  const done = wait((m) => m.type === 'frame' && m.index === index);
  worker.postMessage({ type: 'seek', index });
  return done;
}

$('file').onchange = async () => {
  const f = $('file').files[0];
  if (f) openBytes(await f.arrayBuffer()).catch((e) => { $('status').textContent = e.message; });
};
$('play').onclick = () => worker.postMessage({ type: playing ? 'pause' : 'play' });
$('seek').oninput = () => worker.postMessage({ type: 'seek', index: Number($('seek').value) });
canvas.onpointermove = (e) => {
  if (!info || !info.lattice || !(e.buttons & 1)) return;
  if (playing) worker.postMessage({ type: 'pause' });
  const r = canvas.getBoundingClientRect();
  const x = Math.min(Math.max((e.clientX - r.left) / r.width, 0), 1);
  const y = Math.min(Math.max((e.clientY - r.top) / r.height, 0), 1);
  const face = Math.min(info.faces - 1, Math.floor(y * info.faces));
  worker.postMessage({ type: 'view', face, t: Math.round(x * 65536) });
};
canvas.onpointerdown = canvas.onpointermove;

// For scripts (tests, benchmarks): the page's state and a few promises.
window.mmPlayer = {
  openUrl, seek,
  get info() { return info; },
  get shown() { return shown; },
  get playing() { return playing; },
  get view() { return view; },  // {face, t} of the view shown, or null
  // Resolves once the worker has answered every message sent before.
  sync() {
    const id = Math.random();
    const done = wait((m) => m.type === 'pong' && m.id === id);
    worker.postMessage({ type: 'ping', id });
    return done;
  },
  // Every frame decoded in the worker: {md5s, ms}; md5 false: decode only.
  md5s(md5 = true) {
    const id = Math.random();
    const done = wait((m) => m.type === 'md5s' && m.id === id);
    worker.postMessage({ type: 'md5s', md5, id });
    return done;
  },
  synthesize(face, t) {  // {width, height, md5}, drawn too
    const done = wait((m) => m.type === 'view');
    worker.postMessage({ type: 'view', face, t });
    return done;
  },
};

const url = new URLSearchParams(location.search).get('url');
if (url) openUrl(url).catch((e) => { $('status').textContent = e.message; });
