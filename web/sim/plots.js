// Figures of a simulation sweep as standalone SVG strings: pure functions of the rows
// (`CellSummary[]`, the same fields as `trustaware simulate --format json`), no DOM, so the
// page renders them and `scripts/figures` writes the same pictures under node.
//
//   heatmapFigure   end-of-mission trust over (w^h_h, w^r_h), one panel per (strategy, d),
//                   with a colour scale (the paper's weight-sweep figure)
//   threatFigure    trust against the threat level d, one line per (strategy, w^r_h, w^h_h),
//                   with +/- 1 SD bands (the paper's trust-vs-d figure)
//   strategyFigure  trust against w^h_h, one panel per d, one line per (strategy, w^r_h), with
//                   +/- 1 SD bands (the paper's adaptive-vs-non-adaptive figure)
//   figuresFor      the figures a sweep's axes support, in that order
//
// Strategy order and labels are the core's (`strategies` from the wasm module, which the caller
// initializes: main.js in the page, scripts/figures.mjs under node).
import { strategies } from '../pkg/trustaware.js';

export const METRICS = {
  end_trust: { mean: 'end_trust_mean', sd: 'end_trust_sd', label: 'End-of-mission trust' },
  avg_trust: { mean: 'avg_trust_mean', sd: 'avg_trust_sd', label: 'Average trust' },
};

// Okabe-Ito: distinguishable for the common colour-vision deficiencies.
const PALETTE = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442'];
// Viridis, 10 stops: perceptually uniform and readable in greyscale.
const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779',
  '#6ece58', '#b5de2b', '#fde725'];
const FONT = 'font-family="Helvetica, Arial, sans-serif"';
/** More lines than this in one panel is not a readable figure. */
export const MAX_LINES = 8;

/** Escapes text for SVG/XML content and attributes. */
export function esc(text) {
  return String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

/** A number for a label: at most 3 decimals, no trailing zeros. */
export function fmt(v) {
  return Number.isFinite(v) ? String(Number(v.toFixed(3))) : 'n/a';
}

/** Viridis colour for t in [0, 1] (clamped), linear in RGB between stops. */
export function viridis(t) {
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(x));
  const f = x - i;
  const a = hex(VIRIDIS[i]);
  const b = hex(VIRIDIS[i + 1]);
  const c = a.map((v, k) => Math.round(v + (b[k] - v) * f));
  return `#${c.map((v) => v.toString(16).padStart(2, '0')).join('')}`;
}

function hex(h) {
  return [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
}

const uniq = (xs) => [...new Set(xs)].sort((a, b) => a - b);
const uniqStr = (xs) => [...new Set(xs)];
/** The rows' strategies, in the paper's order. */
const strategyOrder = (rows) => {
  const order = strategies().map((s) => s.name);
  return uniqStr(rows.map((r) => r.strategy)).sort((a, b) => order.indexOf(a) - order.indexOf(b));
};

/** Axis values the rows span. */
export function axes(rows) {
  return {
    strategies: strategyOrder(rows),
    d: uniq(rows.map((r) => r.threat_level)),
    wr: uniq(rows.map((r) => r.robot_health_weight)),
    wh: uniq(rows.map((r) => r.human_health_weight)),
  };
}

/** About `count` round tick values covering [lo, hi]. */
export function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    out.push(Number(v.toFixed(10)));
  }
  return out;
}

function svgOpen(width, height, title) {
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${width} ${height}" width="${width}" height="${height}" role="img" ${FONT}>`
    + `<title>${esc(title)}</title><rect width="${width}" height="${height}" fill="#ffffff"/>`;
}

function text(x, y, content, { size = 12, anchor = 'middle', weight = 'normal', rotate = null, fill = '#222' } = {}) {
  const rot = rotate === null ? '' : ` transform="rotate(${rotate} ${x} ${y})"`;
  return `<text x="${x}" y="${y}" font-size="${size}" text-anchor="${anchor}" font-weight="${weight}" fill="${fill}"${rot}>${rich(content)}</text>`;
}

/**
 * Escapes `content` and typesets the paper's weights: `w^r_h` and `w^h_h` become w with a
 * superscript and a subscript (tspans), so exported SVGs need no special font.
 */
export function rich(content) {
  return esc(content).replace(/w\^([rh])_h/g, (_, who) => 'w<tspan baseline-shift="super" font-size="70%">'
    + `${who}</tspan><tspan baseline-shift="sub" font-size="70%" dx="-0.35em">h</tspan>`);
}

/** Where value `v` of a categorical axis of `n` values sits: cell i spans [i, i+1) * size / n. */
function catTicks(values) {
  const n = values.length;
  const every = Math.max(1, Math.ceil((n - 1) / 5));
  return values.map((v, i) => ({ v, i })).filter(({ i }) => i % every === 0 || (n <= 6));
}

/** The paper's label for a strategy, capitalized for a title or a legend. */
const strategyLabel = (name) => {
  const label = strategies().find((s) => s.name === name)?.label ?? name;
  return label.charAt(0).toUpperCase() + label.slice(1);
};

/**
 * The weight-sweep heatmap: x = the human's health weight, y = the robot's, colour = trust in
 * [0, 1]; one panel per (strategy, d) and a colour bar.
 */
export function heatmapFigure(rows, { metric = 'end_trust', tooltips = true } = {}) {
  const m = METRICS[metric];
  const ax = axes(rows);
  const panels = [];
  for (const s of ax.strategies) for (const d of ax.d) panels.push({ s, d });
  const size = 280;
  const left = 64;
  const top = 48;
  const gap = 36;
  const bottom = 54;
  const barW = 16;
  const barGap = 28;
  const cols = Math.min(panels.length, 3);
  const rowsN = Math.ceil(panels.length / cols);
  const width = left + cols * size + (cols - 1) * gap + barGap + barW + 56;
  const height = top + rowsN * (size + bottom) + (rowsN - 1) * 12 + 4;
  const title = `${m.label} over the robot's and the human's health weights`;
  const byKey = new Map(rows.map((r) => [`${r.strategy}|${r.threat_level}|${r.robot_health_weight}|${r.human_health_weight}`, r]));
  const nx = ax.wh.length;
  const ny = ax.wr.length;
  const cw = size / nx;
  const ch = size / ny;
  let out = svgOpen(width, height, title);
  panels.forEach(({ s, d }, p) => {
    const x0 = left + (p % cols) * (size + gap);
    const y0 = top + Math.floor(p / cols) * (size + bottom + 12);
    const label = ax.strategies.length > 1 ? `${strategyLabel(s)}, d = ${fmt(d)}` : `Threat level d = ${fmt(d)}`;
    out += text(x0 + size / 2, y0 - 12, label, { size: 14, weight: 'bold' });
    out += `<g class="heatmap-cells" data-strategy="${esc(s)}" data-threat-level="${d}" shape-rendering="crispEdges">`;
    ax.wr.forEach((wr, j) => {
      ax.wh.forEach((wh, i) => {
        const r = byKey.get(`${s}|${d}|${wr}|${wh}`);
        const v = r ? r[m.mean] : NaN;
        const fill = Number.isFinite(v) ? viridis(v) : '#dddddd';
        // y grows upwards: the first robot weight is at the bottom.
        const y = y0 + size - (j + 1) * ch;
        const tip = `w_r = ${fmt(wr)}, w_h = ${fmt(wh)}: ${fmt(v)} ± ${fmt(r ? r[m.sd] : NaN)} (n = ${r ? r.sims : 0})`;
        // Slightly oversized so no hairline gaps show between neighbours.
        const rect = `<rect class="cell" x="${(x0 + i * cw).toFixed(1)}" y="${y.toFixed(1)}" width="${(cw + 0.3).toFixed(1)}" height="${(ch + 0.3).toFixed(1)}" fill="${fill}"`;
        out += tooltips ? `${rect}><title>${esc(tip)}</title></rect>` : `${rect}/>`;
      });
    });
    out += '</g>';
    out += `<rect x="${x0}" y="${y0}" width="${size}" height="${size}" fill="none" stroke="#222" stroke-width="1"/>`;
    for (const { v, i } of catTicks(ax.wh)) {
      const x = x0 + (i + 0.5) * cw;
      out += `<line x1="${x}" y1="${y0 + size}" x2="${x}" y2="${y0 + size + 5}" stroke="#222"/>`;
      out += text(x, y0 + size + 18, fmt(v), { size: 11 });
    }
    for (const { v, i } of catTicks(ax.wr)) {
      const y = y0 + size - (i + 0.5) * ch;
      out += `<line x1="${x0 - 5}" y1="${y}" x2="${x0}" y2="${y}" stroke="#222"/>`;
      out += text(x0 - 8, y + 4, fmt(v), { size: 11, anchor: 'end' });
    }
    out += text(x0 + size / 2, y0 + size + 38, "Human's health weight w^h_h (risk-taking \u2192 risk-averse)", { size: 12 });
    if (p % cols === 0) {
      out += text(x0 - 44, y0 + size / 2, "Robot's health weight w^r_h", { size: 12, rotate: -90 });
    }
  });
  // Colour bar, shared by every panel (the scale is fixed to [0, 1] so panels compare).
  const bx = left + cols * size + (cols - 1) * gap + barGap;
  const by = top;
  const stops = VIRIDIS.map((c, k) => `<stop offset="${(k / (VIRIDIS.length - 1)).toFixed(4)}" stop-color="${c}"/>`).join('');
  out += '<g class="colour-bar">';
  out += `<defs><linearGradient id="trustaware-viridis" x1="0" y1="1" x2="0" y2="0">${stops}</linearGradient></defs>`;
  out += `<rect x="${bx}" y="${by}" width="${barW}" height="${size}" fill="url(#trustaware-viridis)" stroke="#222"/>`;
  for (const t of [0, 0.2, 0.4, 0.6, 0.8, 1]) {
    const y = by + size - t * size;
    out += `<line x1="${bx + barW}" y1="${y}" x2="${bx + barW + 4}" y2="${y}" stroke="#222"/>`;
    out += text(bx + barW + 7, y + 4, fmt(t), { size: 11, anchor: 'start' });
  }
  out += text(bx + barW + 44, by + size / 2, `${m.label} (0-1)`, { size: 12, rotate: 90 });
  out += '</g></svg>';
  return out;
}

/**
 * One line chart panel set. `panels`: [{title, lines: [{label, points: [{x, mean, sd}]}]}];
 * y is trust in [0, 1].
 */
function lineFigure({ title, panels, xLabel, yLabel, xDomain, bands = true }) {
  const pw = 340;
  const ph = 260;
  const left = 62;
  const top = 44;
  const gap = 40;
  const bottom = 52;
  const labels = uniqStr(panels.flatMap((p) => p.lines.map((l) => l.label)));
  // Label widths at 11 px (about 6 px a character; a typeset weight takes two).
  const legendW = 40 + Math.max(...labels.map((l) => l.replace(/w\^[rh]_h/g, 'ww').length), 10) * 6;
  const cols = Math.min(panels.length, 2);
  const rowsN = Math.ceil(panels.length / cols);
  const width = left + cols * pw + (cols - 1) * gap + 24 + legendW;
  const height = Math.max(top + rowsN * (ph + bottom) + (rowsN - 1) * 16, top + 20 * labels.length + 20);
  const [x0d, x1d] = xDomain;
  // A line may choose its colour and dash (`colour`, `dash`); by default colours cycle.
  const style = new Map();
  for (const p of panels) {
    for (const l of p.lines) {
      if (style.has(l.label)) continue;
      const i = style.size;
      style.set(l.label, { colour: l.colour ?? PALETTE[i % PALETTE.length], dash: l.dash ?? (i >= PALETTE.length ? '5 3' : null) });
    }
  }
  const colour = new Map([...style].map(([l, st]) => [l, st.colour]));
  const dashOf = (label) => style.get(label).dash;
  const dash = (i) => (dashOf(labels[i]) ? ` stroke-dasharray="${dashOf(labels[i])}"` : '');
  let out = svgOpen(width, height, title);
  panels.forEach((panel, p) => {
    const ox = left + (p % cols) * (pw + gap);
    const oy = top + Math.floor(p / cols) * (ph + bottom + 16);
    const sx = (x) => ox + (x1d > x0d ? ((x - x0d) / (x1d - x0d)) * pw : pw / 2);
    const sy = (y) => oy + ph - Math.min(1, Math.max(0, y)) * ph;
    if (panel.title) out += text(ox + pw / 2, oy - 12, panel.title, { size: 14, weight: 'bold' });
    // Grid and axes.
    for (const t of [0, 0.2, 0.4, 0.6, 0.8, 1]) {
      out += `<line x1="${ox}" y1="${sy(t)}" x2="${ox + pw}" y2="${sy(t)}" stroke="#e3e3e3"/>`;
      out += `<line x1="${ox - 5}" y1="${sy(t)}" x2="${ox}" y2="${sy(t)}" stroke="#222"/>`;
      out += text(ox - 8, sy(t) + 4, fmt(t), { size: 11, anchor: 'end' });
    }
    for (const t of niceTicks(x0d, x1d, 5)) {
      out += `<line x1="${sx(t)}" y1="${oy + ph}" x2="${sx(t)}" y2="${oy + ph + 5}" stroke="#222"/>`;
      out += text(sx(t), oy + ph + 18, fmt(t), { size: 11 });
    }
    out += `<path d="M${ox} ${oy} V${oy + ph} H${ox + pw}" fill="none" stroke="#222"/>`;
    out += text(ox + pw / 2, oy + ph + 38, xLabel, { size: 12 });
    if (p % cols === 0) out += text(ox - 42, oy + ph / 2, yLabel, { size: 12, rotate: -90 });
    // Bands under lines.
    panel.lines.forEach((line) => {
      const c = colour.get(line.label);
      const pts = line.points.filter((q) => Number.isFinite(q.mean));
      if (bands && pts.length > 1 && pts.some((q) => q.sd > 0)) {
        const upper = pts.map((q) => `${sx(q.x).toFixed(2)},${sy(q.mean + q.sd).toFixed(2)}`);
        const lower = pts.slice().reverse().map((q) => `${sx(q.x).toFixed(2)},${sy(q.mean - q.sd).toFixed(2)}`);
        out += `<polygon class="band" points="${upper.concat(lower).join(' ')}" fill="${c}" fill-opacity="0.13" stroke="none"/>`;
      }
    });
    panel.lines.forEach((line) => {
      const i = labels.indexOf(line.label);
      const c = colour.get(line.label);
      const pts = line.points.filter((q) => Number.isFinite(q.mean));
      const d = pts.map((q, k) => `${k ? 'L' : 'M'}${sx(q.x).toFixed(2)} ${sy(q.mean).toFixed(2)}`).join(' ');
      out += `<g class="series" data-label="${esc(line.label)}">`;
      if (pts.length > 1) out += `<path d="${d}" fill="none" stroke="${c}" stroke-width="2"${dash(i)}/>`;
      for (const q of pts) {
        out += `<circle cx="${sx(q.x).toFixed(2)}" cy="${sy(q.mean).toFixed(2)}" r="3" fill="${c}"><title>${esc(`${line.label}, ${fmt(q.x)}: ${fmt(q.mean)} ± ${fmt(q.sd)}`)}</title></circle>`;
      }
      out += '</g>';
    });
  });
  // Legend.
  const lx = left + cols * pw + (cols - 1) * gap + 20;
  labels.forEach((l, i) => {
    const y = top + 8 + i * 20;
    out += `<line x1="${lx}" y1="${y}" x2="${lx + 22}" y2="${y}" stroke="${colour.get(l)}" stroke-width="2"${dash(i)}/>`;
    out += `<circle cx="${lx + 11}" cy="${y}" r="3" fill="${colour.get(l)}"/>`;
    out += text(lx + 28, y + 4, l, { size: 11, anchor: 'start' });
  });
  if (bands) out += text(lx, top + 8 + labels.length * 20 + 8, 'bands: \u00b1 1 SD across humans', { size: 10, anchor: 'start', fill: '#555' });
  out += '</svg>';
  return out;
}

const side = (w) => (w <= 0.5 ? 'risk-taking' : 'risk-averse');
/** Which of the paper's regions a weight pair falls in (0.5 counts as risk-taking, as the
 * planner's tie rule makes it behave). */
export function regionLabel(wr, wh) {
  if (wr === 1 && wh > 0.5) return 'both extremely risk-averse';
  return side(wr) === side(wh) ? `aligned, ${side(wr)}` : `${side(wh)} human, ${side(wr)} robot`;
}

/** Trust against d: one line per (strategy, w^r_h, w^h_h). */
export function threatFigure(rows, { metric = 'end_trust' } = {}) {
  const m = METRICS[metric];
  const ax = axes(rows);
  const lines = [];
  for (const s of ax.strategies) {
    for (const wr of ax.wr) {
      for (const wh of ax.wh) {
        const pts = rows
          .filter((r) => r.strategy === s && r.robot_health_weight === wr && r.human_health_weight === wh)
          .sort((a, b) => a.threat_level - b.threat_level)
          .map((r) => ({ x: r.threat_level, mean: r[m.mean], sd: r[m.sd] }));
        const who = ax.strategies.length > 1 ? `${strategyLabel(s)}: ` : '';
        const line = { label: `${who}w^r_h = ${fmt(wr)}, w^h_h = ${fmt(wh)} (${regionLabel(wr, wh)})`, points: pts };
        // Every strategy after the first is dashed, so where two strategies agree the lines
        // coincide and both still show.
        const k = ax.strategies.indexOf(s);
        if (k > 0) line.dash = ['7 4', '2 3'][(k - 1) % 2];
        lines.push(line);
      }
    }
  }
  return lineFigure({
    title: `${m.label} against the threat level`,
    panels: [{ title: '', lines }],
    xLabel: 'Threat level d (prior probability of a threat at a site)',
    yLabel: `${m.label} (0-1)`,
    xDomain: [ax.d[0], ax.d[ax.d.length - 1]],
  });
}

/** Trust against w^h_h: one panel per d, one line per (strategy, w^r_h). */
export function strategyFigure(rows, { metric = 'end_trust' } = {}) {
  const m = METRICS[metric];
  const ax = axes(rows);
  const panels = ax.d.map((d) => {
    const lines = [];
    for (const s of ax.strategies) {
      for (const wr of ax.wr) {
        const pts = rows
          .filter((r) => r.strategy === s && r.threat_level === d && r.robot_health_weight === wr)
          .sort((a, b) => a.human_health_weight - b.human_health_weight)
          .map((r) => ({ x: r.human_health_weight, mean: r[m.mean], sd: r[m.sd] }));
        const weight = ax.wr.length > 1 ? ` (w^r_h = ${fmt(wr)})` : '';
        const k = ax.strategies.indexOf(s);
        // Later strategies dashed: where the learners agree both lines still show.
        lines.push({ label: `${strategyLabel(s)}${weight}`, points: pts, dash: k > 0 ? ['7 4', '2 3'][(k - 1) % 2] : null });
      }
    }
    return { title: `Threat level d = ${fmt(d)}`, lines };
  });
  const wr = ax.wr.length === 1 ? `, robot's health weight w^r_h = ${fmt(ax.wr[0])}` : '';
  return lineFigure({
    title: `${m.label} against the human's health weight${wr}`,
    panels,
    xLabel: "Human's health weight w^h_h",
    yLabel: `${m.label} (0-1)`,
    xDomain: [ax.wh[0], ax.wh[ax.wh.length - 1]],
  });
}

/**
 * The figures the sweep's axes support: [{id, title, caption, svg}]. A heatmap needs two or more
 * values on both weight axes; trust-vs-d two or more threat levels and at most MAX_LINES lines;
 * the strategy comparison two or more human weights, at most MAX_LINES lines per panel, and
 * either several strategies or a single robot weight. `tooltips: false` leaves out the
 * heatmap's per-cell <title>s (smaller files for the docs).
 */
export function figuresFor(rows, { metric = 'end_trust', tooltips = true } = {}) {
  if (!rows.length) return [];
  const ax = axes(rows);
  const m = METRICS[metric];
  const out = [];
  if (ax.wr.length >= 2 && ax.wh.length >= 2) {
    out.push({
      id: 'heatmap',
      title: `${m.label} over the two health weights`,
      caption: `Mean over ${rows[0].sims} simulated humans per cell. Hover a cell for mean ± SD.`,
      svg: heatmapFigure(rows, { metric, tooltips }),
    });
  }
  const threatLines = ax.strategies.length * ax.wr.length * ax.wh.length;
  if (ax.d.length >= 2 && threatLines <= MAX_LINES) {
    out.push({
      id: 'threat',
      title: `${m.label} against the threat level`,
      caption: 'One line per weight pair; the label names its region of the heatmap.',
      svg: threatFigure(rows, { metric }),
    });
  }
  const strategyLines = ax.strategies.length * ax.wr.length;
  if (ax.wh.length >= 2 && strategyLines <= MAX_LINES && (ax.strategies.length >= 2 || ax.wr.length === 1)) {
    out.push({
      id: 'strategies',
      title: `${m.label} against the human's health weight`,
      caption: 'One panel per threat level; one line per strategy.',
      svg: strategyFigure(rows, { metric }),
    });
  }
  return out;
}
