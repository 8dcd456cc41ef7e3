// What the viewer knows of the server's biofeedback state (docs/biofeedback.md): the set in force,
// the newest per-frame scores, the hit cues still showing, the trial log of this run and the
// running summary per target. DOM-free. The server scores; this only keeps and counts what it
// sent, so the screen shows the numbers the trial log on disk has.
export const HIT_CUE_MS = 700;
const MAX_TRIALS = 500;

export class TargetState {
  constructor() { this.reset(); }

  reset() {
    this.set = null; this.setKey = '';
    this.state = 'none'; this.trial = 0; this.trials = 0; this.currentTarget = null;
    this.frame = null; this.frameNew = false; this.byName = new Map();
    this.cues = new Map(); // target name → performance.now() of its last hit
    this.trialRows = []; this.summary = new Map(); this.events = 0;
    this.version = 0; // bumped on every change the views must redraw for
  }

  // target_set: the set in force changed (or only the sequence state did: the server sends the
  // same set again then, which keeps the log and the summary)
  applySet({ set, state }) {
    const key = JSON.stringify(set);
    if (key !== this.setKey) {
      this.set = set; this.setKey = key;
      this.trialRows = []; this.summary = new Map(); this.cues.clear(); this.frame = null; this.byName.clear();
      for (const t of set?.targets || []) this.summary.set(t.name, emptySummary());
      this.trials = set?.sequence ? set.sequence.trials * set.sequence.order.length : 0;
      this.trial = 0; this.currentTarget = null;
    }
    this.state = state;
    this.version++;
  }

  // the per-frame scores (the newest wins: frames are state, not events)
  applyFrame(frame) {
    this.frame = frame; this.frameNew = true;
    this.byName.clear();
    for (const t of frame.targets) this.byName.set(t.name, t);
    this.state = frame.state;
    if (frame.trial) this.trial = frame.trial;
    this.version++;
  }

  // every event (never decimated by the server): cues, the trial log, the summary
  applyEvent(ev, now) {
    this.events++;
    const sum = ev.target ? this.summaryOf(ev.target) : null;
    switch (ev.event) {
      case 'hit': this.cues.set(ev.target, now); if (!this.set?.sequence && sum) sum.hits++; break;
      case 'enter': if (!this.set?.sequence && sum) sum.entries++; break;
      case 'trial_start':
        if (ev.trial === 1) { this.trialRows = []; for (const s of this.summary.values()) Object.assign(s, emptySummary()); } // a new run
        this.trial = ev.trial; this.currentTarget = ev.target; this.state = 'running';
        break;
      case 'trial_end': {
        this.trialRows.push({ trial: ev.trial, target: ev.target, hit: ev.hit, timeToHitS: ev.timeToHitS, score: ev.score, peakScore: ev.peakScore, stopped: ev.stopped });
        if (this.trialRows.length > MAX_TRIALS) this.trialRows.shift();
        if (sum) { sum.trials++; if (ev.hit) sum.hits++; sum.scoreSum += ev.score; if (Number.isFinite(ev.peakScore)) sum.peakSum += ev.peakScore; }
        this.currentTarget = null;
        break;
      }
      case 'sequence_end': this.state = 'done'; this.currentTarget = null; break;
      default: break; // newer events: ignored
    }
    this.version++;
  }

  // the summary of an ack or status message (trial k of n, state)
  applySummary(s) {
    if (!s) return;
    if (s.active) { this.state = s.state; this.trial = s.trial; if (s.trials) this.trials = s.trials; }
    this.version++;
  }

  summaryOf(name) {
    let s = this.summary.get(name);
    if (!s) { s = emptySummary(); this.summary.set(name, s); }
    return s;
  }

  // 0..1 of the hit cue still showing for a target (1 right at the hit), 0 when none
  cue(name, now) {
    const t = this.cues.get(name);
    if (t === undefined) return 0;
    const f = 1 - (now - t) / HIT_CUE_MS;
    if (f <= 0) { this.cues.delete(name); return 0; }
    return f;
  }
  anyCue(now) { for (const n of [...this.cues.keys()]) if (this.cue(n, now) > 0) return true; return false; }
}

const emptySummary = () => ({ trials: 0, hits: 0, scoreSum: 0, peakSum: 0, entries: 0 });
export const meanScore = (s) => (s.trials ? s.scoreSum / s.trials : NaN);
