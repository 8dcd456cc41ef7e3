// Time-series plots (uPlot): the chosen coordinate of the chosen sensors over the last N
// seconds, and its velocity; a readout table with the newest frame's values.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

const AXIS_NAMES = ['x', 'y', 'z'];

export class Plots {
  constructor(container, readoutTable) {
    this.container = container;
    this.readout = readoutTable;
    this.selected = [];
    this.axis = 2;
    this.windowS = 5;
    this.plots = [];
    this.buf = null;
    new ResizeObserver(() => this.resize()).observe(container);
  }

  configure(info, history, selected) {
    this.info = info; this.history = history; this.selected = selected;
    const cap = history.capacity;
    this.buf = { t: new Float64Array(cap), v: selected.map(() => new Float64Array(cap)), w: selected.map(() => new Float64Array(cap)) };
    this.rebuild();
  }

  rebuild() {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.container.replaceChildren();
    if (!this.info) return;
    const a = AXIS_NAMES[this.axis];
    const mk = (title, unit) => {
      const el = document.createElement('div');
      this.container.appendChild(el);
      const opts = {
        width: 300, height: 100, title: undefined, legend: { show: false }, cursor: { show: false },
        scales: { x: { time: false } },
        axes: [
          { stroke: '#7d8896', grid: { stroke: '#1e2731', width: 1 }, ticks: { stroke: '#273140', size: 4 }, gap: 3, space: 80, values: (u, v) => v.map((x) => `${x.toFixed(x % 1 ? 1 : 0)} s`), size: 24, font: '10.5px system-ui' },
          { stroke: '#7d8896', grid: { stroke: '#1e2731', width: 1 }, ticks: { stroke: '#273140' }, size: 46, space: 14, font: '10.5px system-ui', label: `${title} (${unit})`, labelSize: 14, labelFont: '10.5px system-ui' },
        ],
        series: [{}, ...this.selected.map((i) => ({ label: this.info[i].name, stroke: this.info[i].color, width: 1.5, spanGaps: false }))],
      };
      const data = [[], ...this.selected.map(() => [])];
      return new uPlot(opts, data, el);
    };
    this.plots.push(mk(`${a}`, 'mm'), mk(`v${a}`, 'mm/s'));
    this.resize();
    this.renderReadout(true);
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (!w || !h) return;
    for (const p of this.plots) p.setSize({ width: w, height: Math.max(60, Math.floor(h / this.plots.length) - 2) });
  }

  update(coils, statusNames) {
    if (!this.history || !this.plots.length || !this.buf) return;
    const b = this.buf;
    let n = 0;
    this.selected.forEach((s, k) => { n = this.history.series(this.windowS, s, this.axis, b.t, b.v[k], b.w[k]); });
    this.lastN = n;
    const t = b.t.subarray(0, n);
    this.plots[0].setData([t, ...b.v.map((x) => x.subarray(0, n))], false);
    this.plots[1].setData([t, ...b.w.map((x) => x.subarray(0, n))], false);
    for (const p of this.plots) { p.setScale('x', { min: -this.windowS, max: 0 }); }
    this.renderReadout(false, coils, statusNames);
  }

  // newest values: x y z, velocity of the plotted coordinate, rms, status
  renderReadout(rebuild, coils, statusNames) {
    if (rebuild || !this.rows) {
      const head = `<tr><th>sensor</th><th>x mm</th><th>y mm</th><th>z mm</th><th>v${AXIS_NAMES[this.axis]} mm/s</th><th>rms</th><th>status</th></tr>`;
      this.readout.innerHTML = head + this.selected.map((i) => `<tr data-i="${i}"><td style="color:${this.info[i].color}">${this.info[i].name}</td>${'<td></td>'.repeat(6)}</tr>`).join('');
      this.rows = [...this.readout.querySelectorAll('tr[data-i]')].map((r) => [...r.children]);
    }
    if (!coils) return;
    this.selected.forEach((i, k) => {
      const cells = this.rows[k];
      if (!cells || i >= coils.count) return;
      const f = (x) => (Number.isFinite(x) ? x.toFixed(2) : '—');
      cells[1].textContent = f(coils.pos[i * 3]); cells[2].textContent = f(coils.pos[i * 3 + 1]); cells[3].textContent = f(coils.pos[i * 3 + 2]);
      const w = this.buf && this.buf.w[k];
      const n = this.lastN ?? 0;
      cells[4].textContent = w && n ? f(w[n - 1]) : '—';
      cells[5].textContent = f(coils.rms[i]);
      cells[6].textContent = statusNames[coils.status[i]];
    });
  }
}
