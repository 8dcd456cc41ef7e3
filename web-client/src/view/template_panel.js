// The "Template" group of the biofeedback column (docs/biofeedback.md "The template tongue"): a
// recording below the server's recording folder (e.g. 0001.amp), loop, Start / Stop sending
// template_start / template_stop (acked like every command, with the control token when the
// server needs one); the ack or the server's error as it is; the template's time / duration.
import { templateStartArgs, parseTemplateStatus } from '../protocol/template.js';

export class TemplatePanel {
  constructor(app) {
    this.app = app;
    const $ = (id) => document.getElementById(id);
    this.el = { file: $('tpl-file'), loop: $('tpl-loop'), start: $('tpl-start'), stop: $('tpl-stop'), time: $('tpl-time'), result: $('tpl-result') };
    this.el.start.onclick = () => this.start();
    this.el.stop.onclick = () => this.stop();
    this.el.file.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') { ev.preventDefault(); this.start(); } });
    this.shown = '';
  }

  fromHello(hello) {
    const on = hello.streams.includes('template');
    for (const e of [this.el.file, this.el.loop, this.el.start, this.el.stop]) e.disabled = !on;
    this.status(on ? '' : 'this server offers no template stream');
    this.el.time.textContent = '–';
  }

  async start() {
    let args;
    try { args = templateStartArgs(this.el.file.value, this.el.loop.checked); }
    catch (e) { this.status('enter a recording below the server\'s recording folder, e.g. 0001.amp', true); this.el.file.focus(); return { ok: false, error: e.message }; }
    this.status('starting…');
    const ack = await this.app.command('template_start', args);
    if (ack.ok) {
      const t = parseTemplateStatus(ack.result) || { active: true, file: args.file, durationS: NaN, loop: args.loop };
      this.app.templateFromAck(t);
      this.status(`playing ${t.file || args.file}${Number.isFinite(t.durationS) ? ` · ${t.durationS.toFixed(2)} s` : ''}${t.loop === false ? ' · once' : ' · looping'}`);
    } else this.refused('template_start', ack);
    return ack;
  }

  async stop() {
    this.status('stopping…');
    const ack = await this.app.command('template_stop', {});
    if (ack.ok) { this.app.templateFromAck(parseTemplateStatus(ack.result) || { active: false }); this.status('template stopped'); }
    else this.refused('template_stop', ack);
    return ack;
  }

  refused(name, ack) {
    const err = String(ack.error || ack.code || 'refused');
    this.status(err.startsWith(`${name}:`) ? err : `${name}: ${err}`, true); // the server's text often names the command already
  }

  // a few times a second: t_template / duration (the newest template message, else the status)
  render() {
    const T = this.app.tpl;
    let text = '–';
    if (T.status?.active) {
      const t = T.visible && T.sample ? T.sample.tTemplate : T.status.tTemplate;
      const d = T.status.durationS;
      const loops = T.visible && T.sample ? T.sample.loop : T.status.loops || 0;
      text = `${Number.isFinite(t) ? t.toFixed(2) : '–'} / ${Number.isFinite(d) ? d.toFixed(2) : '–'} s${loops ? ` · loop ${loops + 1}` : ''}${T.visible ? '' : ' · not shown (no template frames)'}`;
    }
    if (text !== this.shown) { this.shown = text; this.el.time.textContent = text; }
  }

  status(text, error = false) { this.el.result.textContent = text; this.el.result.classList.toggle('error', error); }
}
