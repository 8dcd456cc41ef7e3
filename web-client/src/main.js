// Entry point. URL parameters (all optional): ws=ws://host:port/ (default: this page's host),
// token=VIEWER_TOKEN, rate=60 (frames/s wanted), format=binary|json (coils),
// mesh=int16|float32, webgl=0 (force the 2D-only mode).
import './style.css';
import { App } from './app.js';

const q = new URLSearchParams(location.search);
const viewerToken = q.get('token') || '';
let wsUrl = q.get('ws') || `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/`;
if (viewerToken) { const u = new URL(wsUrl); u.searchParams.set('token', viewerToken); wsUrl = u.toString(); }
const httpBase = q.get('ws') ? new URL(q.get('ws')).toString().replace(/^ws/, 'http') : location.href;
const options = {
  rate: Math.max(1, Number(q.get('rate')) || 60),
  format: q.get('format') === 'json' ? 'json' : 'binary',
  meshEncoding: q.get('mesh') === 'float32' ? 'float32' : 'int16',
};

async function start() {
  let Scene3D = null, webglError = '';
  if (q.get('webgl') === '0') webglError = 'WebGL was turned off for this page (webgl=0).';
  else {
    const mod = await import('./view/scene3d.js');
    const probe = mod.probeWebgl();
    if (probe.ok) Scene3D = class extends mod.Scene3D { constructor(el) { super(el, { software: probe.software }); } };
    else webglError = 'This browser cannot create a WebGL context (no GPU, or WebGL disabled).';
  }
  new App({ wsUrl, httpBase, viewerToken, options, Scene3D, webglError });
}
start();
