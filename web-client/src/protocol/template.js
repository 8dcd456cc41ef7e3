// The template tongue (docs/biofeedback.md "The template tongue"): the per-frame `template`
// message, the `template` part of `status` and of the template_start / template_stop acks, and
// the command arguments. (Its mesh, binary kind 3, is decoded by MeshDecoder with
// { kind: KIND_TEMPLATE_MESH }.) No DOM dependency; a parser returns a normalised copy or throws
// a ProtocolError naming the field; keys the viewer does not use are ignored.
import { ProtocolError } from './errors.js';
import { STATUS_NAMES } from './coils_decoder.js';

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
function fail(what, field, expected, found) {
  let s = found === undefined ? 'nothing' : JSON.stringify(found);
  if (s === undefined) s = String(found);
  if (s.length > 40) s = `${s.slice(0, 37)}...`;
  throw new ProtocolError(`'${field}': expected ${expected}, found ${s}`, { what });
}
// [x, y, z] of numbers; null (a failed or missing sensor) or null components become NaN
function vec3(what, field, v) {
  if (v === null || v === undefined) return [NaN, NaN, NaN];
  if (!Array.isArray(v) || v.length !== 3 || !v.every((c) => c === null || isNum(c))) fail(what, field, '[x, y, z] of numbers or null', v);
  return v.map((c) => (c === null ? NaN : c));
}

// `{"type":"template","seq":N,"t_device":s,"t_template":s,"sample":k,"loops":n,
//   "sensors":[{"name","pos","axis","status"}, …]}` → {seq, tDevice, tTemplate, sample, loop,
// sensors: [{name, pos, axis, status (0 ok … 3 missing, as the coils decoder numbers them)}]}
export function parseTemplateMessage(msg) {
  const what = 'template';
  if (!isNum(msg.seq) || msg.seq < 0) fail(what, 'seq', 'a sequence number', msg.seq);
  if (!isNum(msg.t_template) || msg.t_template < 0) fail(what, 't_template', 'a time in seconds, ≥ 0', msg.t_template);
  if (!Array.isArray(msg.sensors)) fail(what, 'sensors', 'an array', msg.sensors);
  const sensors = msg.sensors.map((s, i) => {
    const f = (k) => `sensors[${i}].${k}`;
    if (!s || typeof s !== 'object' || Array.isArray(s)) fail(what, `sensors[${i}]`, 'an object', s);
    if (typeof s.name !== 'string' || !s.name) fail(what, f('name'), 'a sensor name', s.name);
    const st = s.status === undefined ? 0 : STATUS_NAMES.indexOf(s.status);
    if (st < 0) fail(what, f('status'), `one of ${STATUS_NAMES.join(', ')}`, s.status);
    const pos = vec3(what, f('pos'), s.pos), axis = vec3(what, f('axis'), s.axis);
    return { name: s.name, pos, axis, status: pos.every(Number.isFinite) ? st : Math.max(st, 2) };
  });
  const opt = (k, d) => { const v = msg[k]; if (v === undefined || v === null) return d; if (!isNum(v)) fail(what, k, 'a number', v); return v; };
  return { seq: msg.seq, tDevice: opt('t_device', NaN), tTemplate: msg.t_template, sample: opt('sample', 0), loop: opt('loops', 0), sensors };
}

// `status.template` and the result of the template acks: {"active", "file", "duration_s",
// "t_template", "loop", "loops"} (loop: whether it loops; loops: how many it played, status only).
// null when absent (a server without a template player).
export function parseTemplateStatus(s) {
  if (!s || typeof s !== 'object' || Array.isArray(s)) return null;
  return {
    active: s.active === true,
    file: typeof s.file === 'string' ? s.file : '',
    durationS: isNum(s.duration_s) ? s.duration_s : NaN,
    tTemplate: isNum(s.t_template) ? s.t_template : NaN,
    loop: typeof s.loop === 'boolean' ? s.loop : null,
    loops: isNum(s.loops) ? s.loops : 0,
  };
}

// The arguments of template_start: the file relative to the server's recording folder (the
// server refuses `..` and absolute paths itself and names the file in its error).
export function templateStartArgs(file, loop = true) {
  const f = String(file ?? '').trim();
  if (!f) throw new ProtocolError("'file': expected a recording below the server's recording folder, e.g. 0001.amp", { what: 'template_start' });
  return { file: f, loop: Boolean(loop) };
}
