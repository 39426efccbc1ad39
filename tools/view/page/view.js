// efgsim view's page: shows the live frames (multipart JPEG), forwards pointer, wheel and key
// events to the Dear ImGui panel drawn inside them (POST /input), runs inspect command lines
// (POST /command) and shows the session's notices (GET /view), downloading what the panel made.
'use strict';
const token = new URLSearchParams(location.search).get('token') || '';
const client = (crypto.randomUUID ? crypto.randomUUID() : String(Math.random()).slice(2));
const img = document.getElementById('live');
const statusLine = document.getElementById('status');
const log = document.getElementById('log');
const lineInput = document.getElementById('line');

function api(path, options = {}) {
  options.headers = Object.assign({'x-efgsim-token': token, 'x-efgsim-client': client},
                                  options.headers || {});
  return fetch(path, options);
}

function say(text, kind) {
  const span = document.createElement('span');
  if (kind) span.className = kind;
  span.textContent = text.endsWith('\n') ? text : text + '\n';
  log.appendChild(span);
  log.scrollTop = log.scrollHeight;
}

// ---- frames ----
// A multipart stream's <img> may fire no load event before the stream ends: a frame has arrived
// once the image has a size.
let frameSeen = false;
function checkFrame() {
  if (!frameSeen && img.naturalWidth > 0) {
    frameSeen = true;
    document.body.dataset.live = '1';
  }
  if (!frameSeen) requestAnimationFrame(checkFrame);
}
img.addEventListener('load', checkFrame);
requestAnimationFrame(checkFrame);
img.addEventListener('error', () => { statusLine.textContent = 'the stream ended'; });
img.src = '/stream.mjpg?token=' + encodeURIComponent(token);

// ---- input for the panel ----
let pending = [];
let timer = null;
let role = '';
function framePoint(e) {
  const r = img.getBoundingClientRect();
  const w = img.naturalWidth || r.width, h = img.naturalHeight || r.height;
  return {x: (e.clientX - r.left) * w / r.width, y: (e.clientY - r.top) * h / r.height};
}
async function flush() {
  clearTimeout(timer);
  timer = null;
  if (pending.length === 0) return;
  const events = pending;
  pending = [];
  const r = await api('/input', {method: 'POST', headers: {'content-type': 'application/json'},
                                 body: JSON.stringify({events})});
  if (r.status === 409) role = 'watching (another client drives)';
  else if (!r.ok) say('input: ' + (await r.text()), 'error');
}
function send(event, now) {
  // Moves are coalesced: only the last of a burst matters.
  if (event.type === 'move' && pending.length && pending[pending.length - 1].type === 'move')
    pending[pending.length - 1] = event;
  else
    pending.push(event);
  if (now) flush(); else if (!timer) timer = setTimeout(flush, 16);
}
img.addEventListener('pointermove', e => send(Object.assign({type: 'move'}, framePoint(e))));
img.addEventListener('pointerdown', e => {
  img.focus();
  img.setPointerCapture(e.pointerId);
  send(Object.assign({type: 'down', button: Math.min(e.button, 2)}, framePoint(e)), true);
  e.preventDefault();
});
img.addEventListener('pointerup', e => {
  send(Object.assign({type: 'up', button: Math.min(e.button, 2)}, framePoint(e)), true);
  e.preventDefault();
});
img.addEventListener('pointerleave', () => send({type: 'leave'}));
img.addEventListener('contextmenu', e => e.preventDefault());
img.addEventListener('wheel', e => {
  send({type: 'wheel', dx: -e.deltaX / 100, dy: -e.deltaY / 100});
  e.preventDefault();
}, {passive: false});
const keys = new Set(['Tab', 'ArrowLeft', 'ArrowRight', 'ArrowUp', 'ArrowDown', 'PageUp',
                      'PageDown', 'Home', 'End', 'Insert', 'Delete', 'Backspace', ' ', 'Enter',
                      'Escape', 'a', 'c', 'v', 'x', 'y', 'z']);
function key(e, down) {
  const name = e.key.length === 1 ? e.key.toLowerCase() : e.key;
  if (keys.has(name))
    send({type: 'key', key: name, down, ctrl: e.ctrlKey, shift: e.shiftKey, alt: e.altKey}, true);
  if (down && e.key.length === 1 && !e.ctrlKey && !e.altKey) send({type: 'char', text: e.key});
  e.preventDefault();
}
img.addEventListener('keydown', e => key(e, true));
img.addEventListener('keyup', e => key(e, false));

// ---- the command line ----
const history = [];
let back = 0;
document.getElementById('prompt').addEventListener('submit', async e => {
  e.preventDefault();
  const line = lineInput.value;
  if (!line.trim()) return;
  history.push(line);
  back = 0;
  lineInput.value = '';
  say('> ' + line, 'command');
  const r = await api('/command', {method: 'POST', body: line});
  const text = await r.text();
  if (r.status === 409) role = 'watching (another client drives)';
  say(text, r.ok ? '' : 'error');
  lastOwn = line;
});
lineInput.addEventListener('keydown', e => {
  if (e.key !== 'ArrowUp' && e.key !== 'ArrowDown') return;
  back = Math.max(0, Math.min(history.length, back + (e.key === 'ArrowUp' ? 1 : -1)));
  lineInput.value = back ? history[history.length - back] : '';
  e.preventDefault();
});

// ---- notices, downloads, status ----
let since = 0;
let lastOwn = null;
async function fetchDownload(name) {
  const r = await api('/download/' + name);
  if (!r.ok) return say('download ' + name + ': ' + (await r.text()), 'error');
  const a = document.createElement('a');
  a.href = URL.createObjectURL(await r.blob());
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 10000);
}
async function poll() {
  try {
    const r = await api('/view?since=' + since + '&client=' + encodeURIComponent(client));
    if (r.ok) {
      const v = await r.json();
      for (const n of v.notices) {
        since = Math.max(since, n.id);
        if (n.source === 'command' && n.line === lastOwn) { lastOwn = null; continue; }
        say((n.source === 'panel' ? '[panel] ' : '[' + n.source + '] ') + n.line, 'command');
        if (n.text) say(n.text, n.ok ? '' : 'error');
        if (n.download) fetchDownload(n.download);
      }
      if (v.driving) role = 'driving';
      else if (!role) role = 'watching';
      const s = await (await api('/state')).json();
      statusLine.textContent = `t = ${s.t.toFixed(4)}, step ${s.step}, ` +
          `${v.playing ? 'playing' : 'paused'} at ${v.speed.toPrecision(3)}x` +
          `${v.recording ? ', recording' : ''}${v.busy ? ', running a command' : ''} — ${role}` +
          (frameSeen ? '' : ' — waiting for the first frame');
    } else if (r.status === 403) {
      statusLine.textContent = 'refused: open the address efgsim view printed (with its token)';
    }
  } catch (err) {
    statusLine.textContent = 'the session is gone (' + err + ')';
  }
  setTimeout(poll, 250);
}
poll();
