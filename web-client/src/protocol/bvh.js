// BVH stream parser (docs/protocol.md "bvh"; spec rig.md "BVH"). Handles any number of ROOTs
// (the EMA multi-root convention: one ROOT per coil, six channels, End Site = unit axis) and the
// single-root variant (a channel-less ROOT with the coils as JOINTs). Channel names are matched
// case-insensitively (`XPosition` and `Xposition` alike). No DOM dependency.
//
// Transform of a joint: parent · T(OFFSET) · T(position channels) · R, with R composed left to
// right in the order the rotation channels are listed (Z X Y → Rz·Rx·Ry), degrees.
import { ProtocolError } from './errors.js';

const CHANNEL_KINDS = {
  xposition: 0, yposition: 1, zposition: 2, xrotation: 3, yrotation: 4, zrotation: 5,
};

// Parses the header message (HIERARCHY … Frame Time). Also accepts a whole BVH file: any
// motion lines after `Frame Time` are returned in `motionLines` (for files and tests).
export function parseBvhHeader(text, { firstLine = 1 } = {}) {
  const lines = text.split(/\r?\n/);
  let li = 0;
  const tokens = []; // [token, line]
  // Tokenise only up to MOTION; the motion section is line-based.
  let motionAt = -1;
  for (; li < lines.length; li++) {
    const raw = lines[li].trim();
    if (/^MOTION$/i.test(raw)) { motionAt = li; break; }
    if (raw === '') continue;
    for (const t of raw.split(/\s+/)) {
      // braces glued to names ("Site{") are split off
      const parts = t.split(/([{}])/).filter((s) => s !== '');
      for (const p of parts) tokens.push([p, li + firstLine]);
    }
  }
  if (motionAt < 0) {
    let last = lines.length - 1;
    while (last > 0 && lines[last].trim() === '') last--;
    throw new ProtocolError("no 'MOTION' line after the hierarchy", { line: last + firstLine, what: 'bvh' });
  }

  let ti = 0;
  const lastLine = () => (tokens.length ? tokens[Math.min(ti, tokens.length - 1)][1] : firstLine);
  const next = (expected) => {
    if (ti >= tokens.length) throw new ProtocolError(`unexpected end of hierarchy, expected ${expected}`, { line: lastLine(), what: 'bvh' });
    return tokens[ti++];
  };
  const expect = (word) => {
    const [t, line] = next(`'${word}'`);
    if (t.toUpperCase() !== word.toUpperCase()) throw new ProtocolError(`expected '${word}', found '${t}'`, { line, what: 'bvh' });
  };
  const number = () => {
    const [t, line] = next('a number');
    const v = Number(t);
    if (!Number.isFinite(v)) throw new ProtocolError(`expected a number, found '${t}'`, { line, what: 'bvh' });
    return v;
  };

  expect('HIERARCHY');
  const joints = [];
  let channelCount = 0;

  const parseJoint = (parent, lineOfKeyword) => {
    // name: every token up to '{' (names may contain spaces in some exporters)
    const nameParts = [];
    for (;;) {
      const [t, line] = next("'{'");
      if (t === '{') break;
      if (line !== lineOfKeyword) throw new ProtocolError(`expected '{' after the joint name`, { line, what: 'bvh' });
      nameParts.push(t);
    }
    if (nameParts.length === 0) throw new ProtocolError('joint without a name', { line: lineOfKeyword, what: 'bvh' });
    const joint = {
      name: nameParts.join(' '), parent, offset: [0, 0, 0], channels: [], channelNames: [],
      channelOffset: channelCount, endSite: null, line: lineOfKeyword,
    };
    const index = joints.length;
    joints.push(joint);
    for (;;) {
      const [t, line] = next("'OFFSET', 'CHANNELS', 'JOINT', 'End Site' or '}'");
      const u = t.toUpperCase();
      if (u === 'OFFSET') joint.offset = [number(), number(), number()];
      else if (u === 'CHANNELS') {
        const n = number();
        if (!Number.isInteger(n) || n < 0 || n > 6) throw new ProtocolError(`channel count ${n} is not 0..6`, { line, what: 'bvh' });
        for (let c = 0; c < n; c++) {
          const [cn, cl] = next('a channel name');
          const kind = CHANNEL_KINDS[cn.toLowerCase()];
          if (kind === undefined) throw new ProtocolError(`unknown channel '${cn}'`, { line: cl, what: 'bvh' });
          joint.channels.push(kind);
          joint.channelNames.push(cn);
        }
        channelCount += n;
      } else if (u === 'JOINT') parseJoint(index, line);
      else if (u === 'END') {
        expect('Site'); expect('{'); expect('OFFSET');
        joint.endSite = [number(), number(), number()];
        expect('}');
      } else if (t === '}') return;
      else throw new ProtocolError(`unexpected '${t}' in joint '${joint.name}'`, { line, what: 'bvh' });
    }
  };

  while (ti < tokens.length) {
    const [t, line] = next("'ROOT'");
    if (t.toUpperCase() !== 'ROOT') throw new ProtocolError(`expected 'ROOT', found '${t}'`, { line, what: 'bvh' });
    parseJoint(-1, line);
  }
  if (joints.length === 0) throw new ProtocolError('hierarchy has no ROOT', { line: motionAt + firstLine, what: 'bvh' });

  // Frames: N / Frame Time: T
  const framesLine = (lines[motionAt + 1] || '').trim();
  const fm = /^Frames:\s*(\d+)$/i.exec(framesLine);
  if (!fm) throw new ProtocolError(`expected 'Frames: N', found '${framesLine}'`, { line: motionAt + 2 + firstLine - 1, what: 'bvh' });
  const timeLine = (lines[motionAt + 2] || '').trim();
  const tm = /^Frame\s+Time:\s*(\S+)$/i.exec(timeLine);
  const frameTime = tm ? Number(tm[1]) : NaN;
  if (!tm || !(frameTime > 0)) throw new ProtocolError(`expected 'Frame Time: T' with T > 0, found '${timeLine}'`, { line: motionAt + 3 + firstLine - 1, what: 'bvh' });

  const motionLines = [];
  for (let k = motionAt + 3; k < lines.length; k++) if (lines[k].trim() !== '') motionLines.push(lines[k]);
  return {
    joints,
    roots: joints.map((j, i) => i).filter((i) => joints[i].parent < 0),
    channelCount,
    frames: Number(fm[1]),
    frameTime,
    motionLines,
    motionFirstLine: motionAt + 4 + firstLine - 1,
  };
}

// Parses one motion line into `out` (Float64Array of channelCount). Throws on a wrong count or a
// value that is not a finite number. `line` is only used in messages.
export function parseMotionLine(text, out, line = null) {
  const n = out.length;
  let count = 0;
  let i = 0;
  const len = text.length;
  while (i < len) {
    while (i < len && (text.charCodeAt(i) <= 32)) i++;
    if (i >= len) break;
    let j = i;
    while (j < len && text.charCodeAt(j) > 32) j++;
    if (count >= n) throw new ProtocolError(`more than ${n} values on a motion line`, { line, what: 'bvh motion' });
    const tok = text.slice(i, j);
    // 'nan' is accepted (a sensor without a pose in a live stream; not valid in BVH files),
    // anything else that is not a finite number is an error
    const isNan = tok === 'nan' || tok === 'NaN' || tok === '-nan';
    const v = isNan ? NaN : Number(tok);
    if (!isNan && !Number.isFinite(v)) throw new ProtocolError(`value ${count + 1} '${tok}' is not a finite number`, { line, what: 'bvh motion' });
    out[count++] = v;
    i = j;
  }
  if (count !== n) throw new ProtocolError(`${count} values on a motion line, the hierarchy has ${n} channels`, { line, what: 'bvh motion' });
  return out;
}

// Evaluates every joint's world transform for one frame of channel values.
// Writes into `pose`: {pos: Float64Array(J*3), rot: Float64Array(J*9) row-major,
// axis: Float64Array(J*3) = normalised world direction of the End Site (NaN without one)}.
export function evaluatePose(header, values, pose = makePose(header)) {
  const { joints } = header;
  const R = new Float64Array(9);
  for (let j = 0; j < joints.length; j++) {
    const jt = joints[j];
    let tx = jt.offset[0], ty = jt.offset[1], tz = jt.offset[2];
    identity(R);
    for (let c = 0; c < jt.channels.length; c++) {
      const v = values[jt.channelOffset + c];
      const k = jt.channels[c];
      if (k === 0) tx += v; else if (k === 1) ty += v; else if (k === 2) tz += v;
      else rotateAxis(R, k - 3, v * Math.PI / 180);
    }
    const o3 = j * 3, o9 = j * 9;
    if (jt.parent < 0) {
      pose.pos[o3] = tx; pose.pos[o3 + 1] = ty; pose.pos[o3 + 2] = tz;
      pose.rot.set(R, o9);
    } else {
      const p3 = jt.parent * 3, P = pose.rot.subarray(jt.parent * 9, jt.parent * 9 + 9);
      pose.pos[o3] = pose.pos[p3] + P[0] * tx + P[1] * ty + P[2] * tz;
      pose.pos[o3 + 1] = pose.pos[p3 + 1] + P[3] * tx + P[4] * ty + P[5] * tz;
      pose.pos[o3 + 2] = pose.pos[p3 + 2] + P[6] * tx + P[7] * ty + P[8] * tz;
      mul3(P, R, pose.rot.subarray(o9, o9 + 9));
    }
    if (jt.endSite) {
      const W = pose.rot.subarray(o9, o9 + 9), e = jt.endSite;
      const ax = W[0] * e[0] + W[1] * e[1] + W[2] * e[2];
      const ay = W[3] * e[0] + W[4] * e[1] + W[5] * e[2];
      const az = W[6] * e[0] + W[7] * e[1] + W[8] * e[2];
      const norm = Math.hypot(ax, ay, az);
      pose.axis[o3] = ax / norm; pose.axis[o3 + 1] = ay / norm; pose.axis[o3 + 2] = az / norm;
    } else {
      pose.axis[o3] = pose.axis[o3 + 1] = pose.axis[o3 + 2] = NaN;
    }
  }
  return pose;
}

export function makePose(header) {
  const n = header.joints.length;
  return { pos: new Float64Array(n * 3), rot: new Float64Array(n * 9), axis: new Float64Array(n * 3) };
}

// Stateful consumer of the `bvh` stream: the header message, then one motion line per message.
export class BvhStream {
  constructor() { this.reset(); }
  reset() {
    this.header = null; this.values = null; this.pose = null; this.lines = 0; this.headerText = '';
  }
  // Returns 'header' or 'frame'. A motion line before any header is an error.
  push(text) {
    if (/^\s*HIERARCHY/i.test(text)) {
      this.header = parseBvhHeader(text);
      this.headerText = text;
      this.values = new Float64Array(this.header.channelCount);
      this.pose = makePose(this.header);
      this.lines = 0;
      return 'header';
    }
    if (!this.header) throw new ProtocolError('motion line before the BVH header', { what: 'bvh stream' });
    this.lines++;
    parseMotionLine(text, this.values, this.lines);
    evaluatePose(this.header, this.values, this.pose);
    return 'frame';
  }
}

function identity(M) { M.fill(0); M[0] = M[4] = M[8] = 1; }

// M := M · R_axis(angle)  (axis 0 = x, 1 = y, 2 = z): channels compose left to right.
function rotateAxis(M, axis, a) {
  const c = Math.cos(a), s = Math.sin(a);
  for (let r = 0; r < 3; r++) {
    const m0 = M[r * 3], m1 = M[r * 3 + 1], m2 = M[r * 3 + 2];
    if (axis === 0) { M[r * 3 + 1] = m1 * c + m2 * s; M[r * 3 + 2] = -m1 * s + m2 * c; }
    else if (axis === 1) { M[r * 3] = m0 * c - m2 * s; M[r * 3 + 2] = m0 * s + m2 * c; }
    else { M[r * 3] = m0 * c + m1 * s; M[r * 3 + 1] = -m0 * s + m1 * c; }
  }
}

function mul3(A, B, out) {
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) {
    out[r * 3 + c] = A[r * 3] * B[c] + A[r * 3 + 1] * B[3 + c] + A[r * 3 + 2] * B[6 + c];
  }
}
