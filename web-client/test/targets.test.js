// The biofeedback messages (docs/biofeedback.md): target_set, targets, target_event parsed from the
// shapes the server sends, malformed ones refused with a ProtocolError naming the field; the
// outgoing targets message; the viewer's bookkeeping of events into trials and summaries.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseTargetSetMessage, parseTargetSet, parseTargetsFrame, parseTargetEvent, parseTargetsSummary, targetSetToJson, targetsMessage } from '../src/protocol/targets.js';
import { ProtocolError } from '../src/protocol/errors.js';
import { classify } from '../src/protocol/messages.js';
import { TargetState, HIT_CUE_MS, meanScore } from '../src/state/targets.js';

// as the server sends them (captured from emalive serve)
const SET = '{"set":{"sequence":{"interleave":true,"order":["a","k"],"rest_s":0.5,"trial_s":1,"trials":1},"targets":[{"center_mm":[-15.756172,-0.280644,-26.26804],"dwell_ms":200,"name":"a","outer_mm":8,"radius_mm":3,"sensor":"T1","shape":"sphere"},{"dwell_ms":200,"name":"k","outer_mm":8,"radius_mm":3,"segments_mm":[[0,0,-10,5],[-10,5,-20,0]],"shape":"contour"},{"dwell_ms":200,"name":"osc","outer_mm":8,"path":{"frequency_hz":0.5,"from_mm":[40,0,5],"kind":"oscillate","to_mm":[30,0,12]},"radius_mm":3,"sensor":"T2","shape":"path"}]},"state":"ready","type":"target_set"}';
const FRAME = '{"seq":7974,"state":"running","t_device":39.87,"targets":[{"active":true,"centre_mm":[-15.756,-0.281,-26.268],"distance_mm":11.947860295209368,"inside":false,"name":"a","score":0},{"active":false,"distance_mm":36.73791973412576,"inside":false,"max_mm":73.18475632135801,"name":"k","score":0}],"trial":1,"type":"targets"}';
const END = '{"event":"trial_end","hit":false,"peak_score":1,"score":0.09452612044871167,"seq":8155,"stopped":false,"t_device":40.775,"target":"a","time_to_hit_s":null,"trial":1,"type":"target_event"}';

test('target_set, targets and target_event as the server sends them', () => {
  const s = parseTargetSetMessage(classify(SET).msg);
  assert.equal(s.state, 'ready');
  assert.deepEqual(s.set.targets.map((t) => [t.name, t.shape]), [['a', 'sphere'], ['k', 'contour'], ['osc', 'path']]);
  assert.deepEqual(s.set.targets[0].center, [-15.756172, -0.280644, -26.26804]);
  assert.deepEqual(s.set.targets[1].segments, [0, 0, -10, 5, -10, 5, -20, 0]);
  assert.deepEqual(s.set.targets[2].path, { kind: 'oscillate', from: [40, 0, 5], to: [30, 0, 12], frequencyHz: 0.5 });
  assert.deepEqual(s.set.sequence, { order: ['a', 'k'], trials: 1, trialS: 1, restS: 0.5, interleave: true });
  assert.equal(parseTargetSetMessage({ type: 'target_set', set: null, state: 'none' }).set, null);

  const f = parseTargetsFrame(classify(FRAME).msg);
  assert.equal(f.seq, 7974); assert.equal(f.trial, 1); assert.equal(f.state, 'running');
  assert.deepEqual(f.targets[0].centre, [-15.756, -0.281, -26.268]);
  assert.equal(f.targets[1].centre, null); assert.equal(f.targets[1].active, false); assert.ok(Math.abs(f.targets[1].maxMm - 73.18) < 0.01);
  assert.ok(Number.isNaN(parseTargetsFrame({ seq: 1, targets: [{ name: 'a', distance_mm: null, score: 0 }] }).targets[0].distanceMm), 'null distance: no pose');

  const e = parseTargetEvent(classify(END).msg);
  assert.deepEqual([e.event, e.target, e.hit, e.timeToHitS, e.peakScore, e.stopped, e.trial], ['trial_end', 'a', false, null, 1, false, 1]);
  assert.equal(parseTargetEvent({ event: 'sequence_end', target: null, seq: 3, trial: 2 }).target, null);
  assert.deepEqual(parseTargetsSummary({ active: true, state: 'running', targets: 2, trial: 1, trials: 10 }), { active: true, state: 'running', targets: 2, trial: 1, trials: 10 });
});

test('points_mm contours become segments; defaults of radius, outer, dwell', () => {
  const s = parseTargetSet({ targets: [{ name: 'c', shape: 'contour', points_mm: [[55, 5], [45, 10], [30, 14]] }, { name: 's', sensor: 'T1', center_mm: [1, 2, 3] }] });
  assert.deepEqual(s.targets[0].segments, [55, 5, 45, 10, 45, 10, 30, 14]);
  assert.deepEqual([s.targets[1].shape, s.targets[1].radiusMm, s.targets[1].outerMm, s.targets[1].dwellMs], ['sphere', 3, 8, 200]);
});

const malformed = [
  ['target_set: set not an object', () => parseTargetSetMessage({ set: [1] }), "'set'"],
  ['target_set: targets missing', () => parseTargetSetMessage({ set: {} }), "'set.targets': expected an array, found nothing"],
  ['target_set: name missing', () => parseTargetSetMessage({ set: { targets: [{ center_mm: [0, 0, 0] }] } }), "'set.targets[0].name'"],
  ['target_set: duplicate name', () => parseTargetSet({ targets: [{ name: 'a', center_mm: [0, 0, 0] }, { name: 'a', center_mm: [0, 0, 0] }] }), "'set.targets[1].name': expected a name unique"],
  ['target_set: unknown shape', () => parseTargetSet({ targets: [{ name: 'a', shape: 'cube' }] }), "'set.targets[0].shape': expected one of sphere, path, contour, found \"cube\""],
  ['target_set: center of two numbers', () => parseTargetSet({ targets: [{ name: 'a', center_mm: [1, 2] }] }), "'set.targets[0].center_mm': expected [x, y, z] of finite numbers, found [1,2]"],
  ['target_set: center with a string', () => parseTargetSet({ targets: [{ name: 'a', center_mm: [1, '2', 3] }] }), "center_mm"],
  ['target_set: radius a string', () => parseTargetSet({ targets: [{ name: 'a', center_mm: [0, 0, 0], radius_mm: '3' }] }), "'set.targets[0].radius_mm': expected a finite number"],
  ['target_set: path kind', () => parseTargetSet({ targets: [{ name: 'a', shape: 'path', path: { kind: 'spiral' } }] }), "'set.targets[0].path.kind'"],
  ['target_set: oscillate without to', () => parseTargetSet({ targets: [{ name: 'a', shape: 'path', path: { kind: 'oscillate', from_mm: [0, 0, 0] } }] }), "'set.targets[0].path.to_mm'"],
  ['target_set: contour without points', () => parseTargetSet({ targets: [{ name: 'c', shape: 'contour' }] }), "points_mm or segments_mm"],
  ['target_set: segment of 3 numbers', () => parseTargetSet({ targets: [{ name: 'c', shape: 'contour', segments_mm: [[0, 0, 1]] }] }), "'set.targets[0].segments_mm[0]'"],
  ['target_set: point of 3 numbers', () => parseTargetSet({ targets: [{ name: 'c', shape: 'contour', points_mm: [[0, 0], [1, 2, 3]] }] }), "'set.targets[0].points_mm[1]'"],
  ['target_set: sequence order', () => parseTargetSet({ targets: [], sequence: { order: 'a' } }), "'set.sequence.order'"],
  ['targets: seq missing', () => parseTargetsFrame({ targets: [] }), "'seq': expected a sequence number, found nothing"],
  ['targets: targets not an array', () => parseTargetsFrame({ seq: 1, targets: {} }), "'targets': expected an array"],
  ['targets: score above 1', () => parseTargetsFrame({ seq: 1, targets: [{ name: 'a', score: 1.5 }] }), "'targets[0].score': expected a number in [0, 1], found 1.5"],
  ['targets: score missing', () => parseTargetsFrame({ seq: 1, targets: [{ name: 'a' }] }), "'targets[0].score'"],
  ['targets: distance a string', () => parseTargetsFrame({ seq: 1, targets: [{ name: 'a', score: 0, distance_mm: 'far' }] }), "'targets[0].distance_mm': expected a number or null"],
  ['targets: centre of 2', () => parseTargetsFrame({ seq: 1, targets: [{ name: 'a', score: 0, centre_mm: [1, 2] }] }), "'targets[0].centre_mm'"],
  ['targets: name missing', () => parseTargetsFrame({ seq: 1, targets: [{ score: 0 }] }), "'targets[0].name'"],
  ['target_event: event missing', () => parseTargetEvent({ target: 'a', seq: 1 }), "'event'"],
  ['target_event: target a number', () => parseTargetEvent({ event: 'hit', target: 3, seq: 1 }), "'target': expected a target name or null"],
  ['target_event: seq missing', () => parseTargetEvent({ event: 'hit', target: 'a' }), "'seq'"],
  ['target_event: trial_end without hit', () => parseTargetEvent({ event: 'trial_end', target: 'a', seq: 1, score: 0.5 }), "'hit': expected true or false"],
  ['target_event: trial_end score a string', () => parseTargetEvent({ event: 'trial_end', target: 'a', seq: 1, hit: true, score: 'x' }), "'score': expected a number"],
  ['target_event: time_to_hit a string', () => parseTargetEvent({ event: 'trial_end', target: 'a', seq: 1, hit: true, score: 1, time_to_hit_s: 'soon' }), "'time_to_hit_s'"],
];
for (const [name, fn, contains] of malformed) {
  test(`malformed ${name} → ProtocolError`, () => {
    assert.throws(fn, (err) => {
      assert.ok(err instanceof ProtocolError, `not a ProtocolError: ${err}`);
      assert.ok(err.message.includes(contains), `'${err.message}' lacks '${contains}'`);
      return true;
    });
  });
}

test('targetSetToJson round-trips through parseTargetSet; targets message carries the token only when given', () => {
  const set = parseTargetSetMessage(classify(SET).msg).set;
  const json = targetSetToJson(set);
  assert.deepEqual(json.targets[1].segments_mm, [[0, 0, -10, 5], [-10, 5, -20, 0]]);
  assert.equal(json.targets[1].sensor, undefined, 'contours have no sensor');
  assert.deepEqual(parseTargetSet(json), set);
  assert.deepEqual(JSON.parse(targetsMessage('t1', json, 'tok')), { type: 'targets', id: 't1', set: json, token: 'tok' });
  assert.deepEqual(JSON.parse(targetsMessage('t2', null)), { type: 'targets', id: 't2', set: null });
});

test('TargetState: trials and per-target summary from events; hit cues fade; a new run clears; same set keeps', () => {
  const T = new TargetState();
  const msg = parseTargetSetMessage(classify(SET).msg);
  T.applySet(msg);
  assert.equal(T.trials, 2, 'trials × order');
  T.applyFrame(parseTargetsFrame(classify(FRAME).msg));
  assert.equal(T.byName.get('a').distanceMm, 11.947860295209368);
  const ev = (o) => T.applyEvent(parseTargetEvent({ seq: 1, ...o }), 1000);
  ev({ event: 'trial_start', target: 'a', trial: 1 });
  assert.equal(T.currentTarget, 'a'); assert.equal(T.state, 'running');
  ev({ event: 'hit', target: 'a', trial: 1 });
  assert.ok(T.cue('a', 1000) === 1 && T.cue('a', 1000 + HIT_CUE_MS / 2) > 0.4 && T.cue('a', 1000 + HIT_CUE_MS + 1) === 0);
  ev({ event: 'trial_end', target: 'a', trial: 1, hit: true, time_to_hit_s: 0.4, score: 0.8, peak_score: 1 });
  ev({ event: 'trial_start', target: 'k', trial: 2 });
  ev({ event: 'trial_end', target: 'k', trial: 2, hit: false, time_to_hit_s: null, score: 0.2, peak_score: 0.5 });
  ev({ event: 'sequence_end', target: null, trial: 2 });
  assert.equal(T.state, 'done');
  assert.deepEqual(T.trialRows.map((r) => [r.trial, r.target, r.hit, r.timeToHitS]), [[1, 'a', true, 0.4], [2, 'k', false, null]]);
  assert.deepEqual([T.summary.get('a').trials, T.summary.get('a').hits, meanScore(T.summary.get('a'))], [1, 1, 0.8]);
  T.applySet({ set: msg.set, state: 'done' }); // the same set again (a state change): log kept
  assert.equal(T.trialRows.length, 2);
  ev({ event: 'trial_start', target: 'a', trial: 1 }); // started over
  assert.equal(T.trialRows.length, 0); assert.equal(T.summary.get('a').trials, 0);
  T.applySet({ set: null, state: 'none' });
  assert.equal(T.set, null); assert.equal(T.summary.size, 0);
});

test('TargetState without a sequence counts entries and hits', () => {
  const T = new TargetState();
  T.applySet({ set: parseTargetSet({ targets: [{ name: 's', sensor: 'T1', center_mm: [0, 0, 0] }] }), state: 'none' });
  for (const e of ['enter', 'hit', 'leave', 'enter', 'leave']) T.applyEvent({ event: e, target: 's', seq: 1 }, 0);
  assert.deepEqual([T.summary.get('s').entries, T.summary.get('s').hits, T.summary.get('s').trials], [2, 1, 0]);
});
