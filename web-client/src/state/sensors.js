// Sensor roles and colours, derived from hello.sensors (name, role) and reference_sensors.
// DOM-free. Colours: Okabe–Ito (colour-blind safe) for articulators, grey for references.
const PALETTE = ['#e69f00', '#56b4e9', '#009e73', '#f0e442', '#cc79a7', '#d55e00', '#0072b2', '#b3de69', '#fb8072', '#80b1d3', '#bebada', '#fdb462'];

export function classifySensors(sensors, referenceNames = []) {
  const refs = new Set(referenceNames);
  let c = 0;
  return sensors.map((s, index) => {
    const text = `${s.role} ${s.name}`.toLowerCase();
    let group = 'other';
    if (refs.has(s.name) || /\breference\b|^ref|nose|nasion|mastoid|upper_incisor|\bui\b/.test(text)) group = 'reference';
    else if (/tongue|^t\d/.test(text) || /^t\d/i.test(s.name)) group = 'tongue';
    else if (/lip|^ul$|^ll$/.test(text) || /^(ul|ll)$/i.test(s.name)) group = 'lip';
    else if (/jaw|lower_incisor|mandible|\bli\b/.test(text)) group = 'jaw';
    else if (/unused|spare/.test(text)) group = 'unused';
    const upper = group === 'lip' && /upper|^ul/.test(`${s.role} ${s.name}`.toLowerCase());
    const color = group === 'reference' || group === 'unused' ? '#8b949e' : PALETTE[c++ % PALETTE.length];
    return { index, name: s.name, role: s.role, group, upper, color };
  });
}

// Default sensors to plot: the tongue coils, else the first three articulators.
export function defaultPlotSensors(info) {
  const t = info.filter((s) => s.group === 'tongue').slice(0, 3);
  if (t.length) return t.map((s) => s.index);
  return info.filter((s) => s.group !== 'reference' && s.group !== 'unused').slice(0, 3).map((s) => s.index);
}
