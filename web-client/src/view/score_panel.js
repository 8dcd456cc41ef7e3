// The score panel of the biofeedback column: the live score per target (distance, score bar,
// inside), the sequence state and trial k/n, one row per finished trial (from trial_end: target,
// hit, time to hit, mean score, peak) and the running summary per target (trials, hits, mean
// score; without a sequence: entries and hits). Re-rendered a few times a second, not per frame.
import { scoreColor } from './target_style.js';
import { meanScore } from '../state/targets.js';

export class ScorePanel {
  constructor(targets) {
    this.targets = targets;
    const $ = (id) => document.getElementById(id);
    this.el = { state: $('bio-state'), live: $('bio-live'), trials: $('bio-trials'), summary: $('bio-summary'), trialsWrap: $('bio-trials-wrap') };
    // the column folds to a narrow strip for more room to the 3D and midsagittal views
    const fold = $('btn-bio-collapse'), layout = $('layout');
    fold.onclick = () => {
      const folded = layout.classList.toggle('bio-collapsed');
      fold.setAttribute('aria-expanded', String(!folded)); fold.textContent = folded ? '«' : '»';
    };
    this.liveKey = null; this.rows = new Map(); this.eventsSeen = -1; this.tableKey = null; this.renderedVersion = -1;
  }

  render(now) {
    const T = this.targets;
    if (T.version === this.renderedVersion && !T.anyCue(now)) return;
    this.renderedVersion = T.version;
    const seq = T.set?.sequence;
    let st = !T.set ? 'no targets' : T.state === 'none' ? 'scoring all targets' : T.state;
    if (seq && (T.state === 'running' || T.state === 'paused' || T.state === 'done')) st += ` · trial ${T.trial}/${T.trials || '–'}`;
    if (seq && T.currentTarget) st += ` · ${T.currentTarget}`;
    this.el.state.textContent = st;

    // live scores: the rows are rebuilt when the set changes, their text updated otherwise
    const key = T.setKey;
    if (key !== this.liveKey) {
      this.liveKey = key; this.rows.clear();
      const head = '<tr><th>target</th><th>sensor</th><th>dist mm</th><th>score</th></tr>';
      this.el.live.innerHTML = T.set ? head : '<tr><td class="dim">no target set (place one below, or load a set)</td></tr>';
      for (const t of T.set?.targets || []) {
        const tr = document.createElement('tr');
        tr.innerHTML = `<td class="name"></td><td class="dim"></td><td class="dist"></td><td><span class="bar"><i></i></span> <span class="val"></span></td>`;
        tr.cells[0].textContent = t.name; tr.cells[1].textContent = t.shape === 'contour' ? 'contour' : t.sensor;
        this.el.live.appendChild(tr);
        this.rows.set(t.name, { tr, dist: tr.querySelector('.dist'), bar: tr.querySelector('.bar i'), val: tr.querySelector('.val') });
      }
    }
    for (const [name, r] of this.rows) {
      const live = T.byName.get(name);
      const active = live ? live.active : !seq;
      const score = live ? live.score : NaN;
      r.dist.textContent = live && Number.isFinite(live.distanceMm) ? live.distanceMm.toFixed(1) : '–';
      r.val.textContent = Number.isFinite(score) ? score.toFixed(2) : '–';
      r.bar.style.width = `${Math.round(100 * (Number.isFinite(score) ? score : 0))}%`;
      r.bar.style.background = scoreColor(score, active);
      r.tr.classList.toggle('inactive', !active);
      r.tr.classList.toggle('inside', Boolean(live?.inside));
      r.tr.classList.toggle('hit', T.cue(name, now) > 0);
    }

    // trials, newest first, and the summary: rebuilt only when an event or the set came
    if (T.events !== this.eventsSeen || key !== this.tableKey) {
      this.eventsSeen = T.events; this.tableKey = key;
      const f = (x, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : '–');
      const rows = T.trialRows.slice().reverse().map((r) =>
        `<tr class="${r.hit ? 'ok' : 'miss'}"><td>${r.trial}</td><td>${esc(r.target ?? '')}</td><td>${r.hit ? 'hit' : r.stopped ? 'stopped' : 'miss'}</td>` +
        `<td>${r.timeToHitS === null ? '–' : f(r.timeToHitS)}</td><td>${f(r.score)}</td><td>${f(r.peakScore)}</td></tr>`).join('');
      this.el.trials.innerHTML = '<tr><th>#</th><th>target</th><th>result</th><th>t hit s</th><th>score</th><th>peak</th></tr>' +
        (rows || `<tr><td colspan="6" class="dim">${seq ? 'no trial yet (Start runs the sequence)' : 'no sequence: every target is scored all the time'}</td></tr>`);
      const sums = [...T.summary.entries()];
      this.el.summary.innerHTML = seq
        ? '<tr><th>target</th><th>trials</th><th>hits</th><th>mean score</th></tr>' + sums.map(([n, s]) =>
          `<tr><td>${esc(n)}</td><td>${s.trials}</td><td>${s.hits}</td><td>${f(meanScore(s))}</td></tr>`).join('')
        : '<tr><th>target</th><th>entries</th><th>hits</th><th></th></tr>' + sums.map(([n, s]) =>
          `<tr><td>${esc(n)}</td><td>${s.entries}</td><td>${s.hits}</td><td></td></tr>`).join('');
    }
  }
}

function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c])); }
