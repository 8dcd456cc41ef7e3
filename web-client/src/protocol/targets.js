// The biofeedback messages (docs/biofeedback.md): `target_set`, the per-frame `targets` scores and
// `target_event`, and the outgoing `targets` control message. No DOM dependency. Each parser
// returns a normalised copy or throws a ProtocolError naming the field and what was expected;
// keys the viewer does not use are ignored (additions keep the protocol version).
import { ProtocolError } from './errors.js';

export const TARGET_SHAPES = ['sphere', 'path', 'contour'];
export const SEQUENCE_STATES = ['none', 'ready', 'running', 'paused', 'done'];
export const TARGET_EVENTS = ['enter', 'leave', 'hit', 'trial_start', 'trial_end', 'sequence_end'];

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
const fail = (what, field, expected, found) => {
  throw new ProtocolError(`'${field}': expected ${expected}, found ${describe(found)}`, { what });
};
function describe(v) {
  if (v === undefined) return 'nothing';
  const s = JSON.stringify(v);
  return s === undefined ? String(v) : s.length > 40 ? `${s.slice(0, 37)}...` : s;
}
function vec3(what, field, v) {
  if (!Array.isArray(v) || v.length !== 3 || !v.every(isNum)) fail(what, field, '[x, y, z] of finite numbers', v);
  return [v[0], v[1], v[2]];
}
function optNum(what, field, v, dflt) {
  if (v === undefined || v === null) return dflt;
  if (!isNum(v)) fail(what, field, 'a finite number', v);
  return v;
}

// A target set (`target_set.set`, a file the editor loads, the editor's own set): null (no set)
// or {targets: [...], sequence: {...} | null}. Contours come back as flat [x0, z0, x1, z1, ...]
// segment arrays whichever of points_mm / segments_mm the set used.
export function parseTargetSet(set, what = 'target_set') {
  if (set === null || set === undefined) return null;
  if (typeof set !== 'object' || Array.isArray(set)) fail(what, 'set', 'an object or null', set);
  if (!Array.isArray(set.targets)) fail(what, 'set.targets', 'an array', set.targets);
  const names = new Set();
  const targets = set.targets.map((t, i) => {
    const f = (k) => `set.targets[${i}].${k}`;
    if (!t || typeof t !== 'object' || Array.isArray(t)) fail(what, `set.targets[${i}]`, 'an object', t);
    if (typeof t.name !== 'string' || !t.name) fail(what, f('name'), 'a non-empty string', t.name);
    if (names.has(t.name)) fail(what, f('name'), 'a name unique in the set', t.name);
    names.add(t.name);
    const shape = t.shape ?? 'sphere';
    if (!TARGET_SHAPES.includes(shape)) fail(what, f('shape'), `one of ${TARGET_SHAPES.join(', ')}`, t.shape);
    const out = {
      name: t.name, shape,
      sensor: typeof t.sensor === 'string' ? t.sensor : '',
      radiusMm: optNum(what, f('radius_mm'), t.radius_mm, 3),
      outerMm: optNum(what, f('outer_mm'), t.outer_mm, 8),
      dwellMs: optNum(what, f('dwell_ms'), t.dwell_ms, 200),
      center: null, path: null, segments: null,
    };
    if (shape === 'sphere') out.center = vec3(what, f('center_mm'), t.center_mm);
    if (shape === 'path') {
      const p = t.path;
      if (!p || typeof p !== 'object') fail(what, f('path'), 'an object', p);
      if (p.kind === 'oscillate') {
        out.path = { kind: 'oscillate', from: vec3(what, f('path.from_mm'), p.from_mm), to: vec3(what, f('path.to_mm'), p.to_mm),
          frequencyHz: optNum(what, f('path.frequency_hz'), p.frequency_hz, 0) };
      } else if (p.kind === 'recording') {
        out.path = { kind: 'recording', file: String(p.file ?? ''), sensor: String(p.sensor ?? ''), loop: p.loop !== false };
      } else fail(what, f('path.kind'), "'oscillate' or 'recording'", p.kind);
    }
    if (shape === 'contour') out.segments = contourSegments(what, f, t);
    return out;
  });
  let sequence = null;
  if (set.sequence !== undefined && set.sequence !== null) {
    const q = set.sequence;
    if (typeof q !== 'object' || Array.isArray(q)) fail(what, 'set.sequence', 'an object or null', q);
    const order = q.order === undefined ? targets.map((t) => t.name) : q.order;
    if (!Array.isArray(order) || !order.every((n) => typeof n === 'string')) fail(what, 'set.sequence.order', 'an array of target names', q.order);
    sequence = { order: order.slice(), trials: optNum(what, 'set.sequence.trials', q.trials, 1),
      trialS: optNum(what, 'set.sequence.trial_s', q.trial_s, 4), restS: optNum(what, 'set.sequence.rest_s', q.rest_s, 1),
      interleave: q.interleave !== false };
  }
  return { targets, sequence };
}

function contourSegments(what, f, t) {
  const out = [];
  if (t.segments_mm !== undefined) {
    const s = t.segments_mm;
    if (!Array.isArray(s)) fail(what, f('segments_mm'), 'an array of [x0, z0, x1, z1]', s);
    // nested [[x0, z0, x1, z1], ...] (what the server echoes) or flat [x0, z0, x1, z1, ...]
    const flat = Array.isArray(s[0]) ? s : [s];
    flat.forEach((seg, k) => {
      if (!Array.isArray(seg) || seg.length % 4 || !seg.length || !seg.every(isNum)) fail(what, f(`segments_mm[${k}]`), '[x0, z0, x1, z1] of finite numbers', seg);
      out.push(...seg);
    });
  } else if (t.points_mm !== undefined) {
    const p = t.points_mm;
    if (!Array.isArray(p) || p.length < 2) fail(what, f('points_mm'), 'an array of at least two [x, z]', p);
    p.forEach((q, k) => { if (!Array.isArray(q) || q.length !== 2 || !q.every(isNum)) fail(what, f(`points_mm[${k}]`), '[x, z] of finite numbers', q); });
    for (let k = 1; k < p.length; k++) out.push(p[k - 1][0], p[k - 1][1], p[k][0], p[k][1]);
  } else fail(what, f('points_mm'), 'points_mm or segments_mm for a contour', undefined);
  return out;
}

// `{"type":"target_set","set":{…}|null,"state":"ready"}`
export function parseTargetSetMessage(msg) {
  return { set: parseTargetSet(msg.set, 'target_set'), state: parseState('target_set', msg.state) };
}

function parseState(what, s) {
  if (s === undefined) return 'none';
  if (typeof s !== 'string') fail(what, 'state', `one of ${SEQUENCE_STATES.join(', ')}`, s);
  return s; // an unknown newer state is shown as it is
}

// The per-frame scores: `{"type":"targets","seq":N,"t_device":s,"state":…,"trial":k,
// "targets":[{name, distance_mm (null: no pose), score, inside, active, centre_mm | max_mm}]}`.
export function parseTargetsFrame(msg) {
  const what = 'targets';
  if (!isNum(msg.seq) || msg.seq < 0) fail(what, 'seq', 'a sequence number', msg.seq);
  if (!Array.isArray(msg.targets)) fail(what, 'targets', 'an array', msg.targets);
  return {
    seq: msg.seq, tDevice: optNum(what, 't_device', msg.t_device, NaN),
    state: parseState(what, msg.state), trial: optNum(what, 'trial', msg.trial, 0),
    targets: msg.targets.map((t, i) => {
      const f = (k) => `targets[${i}].${k}`;
      if (!t || typeof t !== 'object') fail(what, `targets[${i}]`, 'an object', t);
      if (typeof t.name !== 'string') fail(what, f('name'), 'a string', t.name);
      const d = t.distance_mm;
      if (d !== null && d !== undefined && !isNum(d)) fail(what, f('distance_mm'), 'a number or null', d);
      if (!isNum(t.score) || t.score < 0 || t.score > 1) fail(what, f('score'), 'a number in [0, 1]', t.score);
      return {
        name: t.name, distanceMm: isNum(d) ? d : NaN, score: t.score, inside: Boolean(t.inside), active: t.active !== false,
        centre: t.centre_mm === undefined || t.centre_mm === null ? null : vec3(what, f('centre_mm'), t.centre_mm),
        maxMm: optNum(what, f('max_mm'), t.max_mm, NaN),
      };
    }),
  };
}

// `{"type":"target_event","event":"hit","target":"alveolar","seq":N,"t_device":s,"trial":k}`;
// trial_end adds hit, time_to_hit_s (null without a hit), score, peak_score, stopped.
export function parseTargetEvent(msg) {
  const what = 'target_event';
  if (typeof msg.event !== 'string' || !msg.event) fail(what, 'event', `one of ${TARGET_EVENTS.join(', ')}`, msg.event);
  if (msg.target !== null && msg.target !== undefined && typeof msg.target !== 'string') fail(what, 'target', 'a target name or null', msg.target);
  if (!isNum(msg.seq)) fail(what, 'seq', 'a sequence number', msg.seq);
  const ev = { event: msg.event, target: msg.target ?? null, seq: msg.seq, tDevice: optNum(what, 't_device', msg.t_device, NaN), trial: optNum(what, 'trial', msg.trial, 0) };
  if (msg.event === 'trial_end') {
    if (typeof msg.hit !== 'boolean') fail(what, 'hit', 'true or false', msg.hit);
    const tth = msg.time_to_hit_s;
    if (tth !== null && tth !== undefined && !isNum(tth)) fail(what, 'time_to_hit_s', 'a number or null', tth);
    if (!isNum(msg.score)) fail(what, 'score', 'a number', msg.score);
    Object.assign(ev, { hit: msg.hit, timeToHitS: isNum(tth) ? tth : null, score: msg.score,
      peakScore: optNum(what, 'peak_score', msg.peak_score, NaN), stopped: Boolean(msg.stopped) });
  }
  return ev;
}

// The summary in acks of targets_* commands and in status.targets:
// {"active":true,"targets":2,"state":"running","trial":1,"trials":10}
export function parseTargetsSummary(s) {
  if (!s || typeof s !== 'object') return null;
  return { active: Boolean(s.active), targets: isNum(s.targets) ? s.targets : 0, state: typeof s.state === 'string' ? s.state : 'none',
    trial: isNum(s.trial) ? s.trial : 0, trials: isNum(s.trials) ? s.trials : 0 };
}

// A normalised set (parseTargetSet's shape) back into the protocol's JSON (the `set` of a
// `targets` message, the editor's Save file).
export function targetSetToJson(set) {
  if (!set) return null;
  const v3 = (v) => v.slice(); // as they are: the editor rounds what it places to 0.01 mm
  const json = {
    targets: set.targets.map((t) => {
      const o = { name: t.name, shape: t.shape };
      if (t.shape !== 'contour' && t.sensor) o.sensor = t.sensor;
      if (t.shape === 'sphere') o.center_mm = v3(t.center);
      if (t.shape === 'path') {
        o.path = t.path.kind === 'oscillate'
          ? { kind: 'oscillate', from_mm: v3(t.path.from), to_mm: v3(t.path.to), frequency_hz: t.path.frequencyHz }
          : { kind: 'recording', file: t.path.file, ...(t.path.sensor ? { sensor: t.path.sensor } : {}), loop: t.path.loop };
      }
      if (t.shape === 'contour') {
        const s = [];
        for (let i = 0; i + 3 < t.segments.length; i += 4) s.push(Array.from(t.segments.slice(i, i + 4)));
        o.segments_mm = s;
      }
      o.radius_mm = t.radiusMm; o.outer_mm = t.outerMm; o.dwell_ms = t.dwellMs;
      return o;
    }),
  };
  if (set.sequence) {
    const q = set.sequence;
    json.sequence = { order: q.order.slice(), trials: q.trials, trial_s: q.trialS, rest_s: q.restS, interleave: q.interleave };
  }
  return json;
}

// `{"type":"targets","id":…,"token":…,"set":{…}|null}`: acked like a command.
export function targetsMessage(id, setJson, token = undefined) {
  const m = { type: 'targets', id, set: setJson };
  if (token) m.token = token;
  return JSON.stringify(m);
}
