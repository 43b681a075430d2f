// Figures of a simulation sweep as standalone SVG strings, laid out as the paper lays them out:
// pure functions of the rows (`CellSummary[]`, the same fields as `trustaware simulate --format
// json`), no DOM, so the page renders them and `scripts/figures.mjs` writes the same pictures
// under node. docs/reproduction.md ("The figures") describes what each shows.
//
//   heatmapFigure   end-of-mission trust over the robot's weight w^r_h (x) and the human's
//                   w^h_h (y), one panel per threat level d (and strategy, if several), a
//                   colour bar below (the paper's weight-sweep figure)
//   lineFigure      trust against d (kind 'threat': one panel per human weight) or against
//                   w^h_h (kind 'strategies': one panel per d), one line per strategy and robot
//                   weight, +/- 1 SD bands (the paper's trust-vs-d and adaptive-vs-non-adaptive
//                   figures)
//   figuresFor      the figures a sweep's axes support: a figure is drawn only from axes that
//                   vary, with at most MAX_PANELS panels and MAX_LINES lines a panel
//   forRaster       the same SVG sized in pixels for a PNG at a given dpi
//
// Sizes are physical (SIZES): the SVG's user unit is the point (1/72 in) and its width is given
// in inches, so the font sizes below are the printed sizes at that width. Axes are linear in the
// values: an uneven grid (0, 0.1, 0.5, 1) is drawn uneven, and ticks sit at real values. Strategy
// order and labels are the core's (`strategies` from the wasm module, which the caller
// initializes: main.js in the page, scripts/figures.mjs under node).
import { strategies } from '../pkg-analysis/analysis.js';

export const METRICS = {
  end_trust: { mean: 'end_trust_mean', sd: 'end_trust_sd', label: 'End-of-mission trust' },
  avg_trust: { mean: 'avg_trust_mean', sd: 'avg_trust_sd', label: 'Average trust' },
};

/**
 * Output sizes: a journal's single column (3.4 in) and double column (7 in) with text in points
 * at that width (7-8 pt ticks, as journals ask for at least 6-7 pt), and a larger one for the
 * screen.
 */
export const SIZES = {
  screen: { label: 'screen (10 in)', widthIn: 10, tick: 10, text: 11, maxCols: 3, maxPanelIn: 3.4, line: 1.8, dot: 2.4, aspect: 0.72 },
  single: { label: 'journal single column (3.4 in)', widthIn: 3.4, tick: 7, text: 8, maxCols: 2, maxPanelIn: Infinity, line: 1.1, dot: 1.5, aspect: 0.95 },
  double: { label: 'journal double column (7 in)', widthIn: 7, tick: 8, text: 9, maxCols: 4, maxPanelIn: 3.2, line: 1.3, dot: 1.9, aspect: 0.72 },
};

/** More panels than this in one figure, or lines in one panel, is not a readable figure. */
export const MAX_PANELS = 4;
export const MAX_LINES = 4;

// Okabe-Ito: distinguishable for the common colour-vision deficiencies.
const PALETTE = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000'];
// Later strategies dashed, so where two strategies agree both lines still show.
const DASHES = [null, '4 2', '1.5 1.5'];
// Viridis, 10 stops: perceptually uniform and readable in greyscale.
const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779',
  '#6ece58', '#b5de2b', '#fde725'];
const FONT = 'font-family="Helvetica, Arial, sans-serif"';
const INK = '#222';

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
/** The rows' strategies, in the paper's order. */
const strategyOrder = (rows) => {
  const order = strategies().map((s) => s.name);
  return [...new Set(rows.map((r) => r.strategy))].sort((a, b) => order.indexOf(a) - order.indexOf(b));
};

/** The row field of each axis. */
const FIELD = { s: 'strategy', d: 'threat_level', wr: 'robot_health_weight', wh: 'human_health_weight' };

/** Axis values the rows span. */
export function axes(rows) {
  return {
    s: strategyOrder(rows),
    d: uniq(rows.map((r) => r.threat_level)),
    wr: uniq(rows.map((r) => r.robot_health_weight)),
    wh: uniq(rows.map((r) => r.human_health_weight)),
  };
}

/** About `count` round tick values covering [lo, hi]. */
export function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    out.push(Number(v.toFixed(10)));
  }
  return out;
}

/** Approximate width of a label in points (Helvetica averages about 0.55 em a character; a
 * typeset weight such as w^r_h takes about two). */
export function textWidth(content, size) {
  return String(content).replace(/w\^[rh]_h/g, 'ww').length * size * 0.55;
}

/** The first of `variants` that fits in `room` points at `size` (else the shortest). */
function fit(variants, room, size) {
  return variants.find((v) => textWidth(v, size) <= room) ?? variants[variants.length - 1];
}

/** A linear scale: value -> position. */
const linear = ([d0, d1], [r0, r1]) => (v) => (d1 > d0 ? r0 + ((v - d0) / (d1 - d0)) * (r1 - r0) : (r0 + r1) / 2);

/**
 * Ticks for an axis holding `values` drawn over `domain` by `scale`: at the values themselves
 * when there are one to six (so an uneven grid shows where its points are), else at round
 * values; ticks whose labels would overlap the previous one are left out.
 */
export function axisTicks(values, domain, scale, size, room) {
  const count = Math.max(2, Math.floor(room / (size * 3.2)));
  const candidates = values.length && values.length <= 6 ? values : niceTicks(domain[0], domain[1], count);
  const out = [];
  for (const v of candidates) {
    if (v < domain[0] - 1e-9 || v > domain[1] + 1e-9) continue;
    const pos = scale(v);
    const last = out[out.length - 1];
    if (last && Math.abs(pos - last.pos) < (textWidth(fmt(v), size) + textWidth(fmt(last.v), size)) / 2 + size * 0.5) continue;
    out.push({ v, pos });
  }
  return out;
}

function svgOpen(size, width, height, title) {
  const w = width.toFixed(1);
  const h = height.toFixed(1);
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${w} ${h}" width="${(width / 72).toFixed(3)}in" height="${(height / 72).toFixed(3)}in" role="img" data-size="${size}" ${FONT}>`
    + `<title>${esc(title)}</title><rect width="${w}" height="${h}" fill="#ffffff"/>`;
}

/**
 * A text element at (x, y) in points.
 * @param {number} x
 * @param {number} y
 * @param {string} content
 * @param {{size: number, anchor?: string, weight?: string, rotate?: number | null, fill?: string, cls?: string | null}} options
 */
function text(x, y, content, { size, anchor = 'middle', weight = 'normal', rotate = null, fill = INK, cls = null }) {
  const rot = rotate === null ? '' : ` transform="rotate(${rotate} ${x.toFixed(2)} ${y.toFixed(2)})"`;
  const c = cls ? ` class="${cls}"` : '';
  return `<text${c} x="${x.toFixed(2)}" y="${y.toFixed(2)}" font-size="${size}" text-anchor="${anchor}" font-weight="${weight}" fill="${fill}"${rot}>${rich(content)}</text>`;
}

/**
 * Escapes `content` and typesets the paper's weights: `w^r_h` and `w^h_h` become w with a
 * superscript and a subscript (tspans), so exported SVGs need no special font.
 */
export function rich(content) {
  return esc(content).replace(/w\^([rh])_h/g, (_, who) => 'w<tspan baseline-shift="super" font-size="70%">'
    + `${who}</tspan><tspan baseline-shift="sub" font-size="70%" dx="-0.35em">h</tspan>`);
}

/** A tick mark and its label on the bottom (`x`) or left (`y`) of a panel. */
function tick(axis, { v, pos }, edge, sz, label = true) {
  const len = sz.tick * 0.4;
  if (axis === 'x') {
    return `<line class="tick-x" data-value="${v}" x1="${pos.toFixed(2)}" y1="${edge}" x2="${pos.toFixed(2)}" y2="${edge + len}" stroke="${INK}" stroke-width="0.6"/>`
      + (label ? text(pos, edge + len + sz.tick * 1.05, fmt(v), { size: sz.tick }) : '');
  }
  return `<line class="tick-y" data-value="${v}" x1="${edge - len}" y1="${pos.toFixed(2)}" x2="${edge}" y2="${pos.toFixed(2)}" stroke="${INK}" stroke-width="0.6"/>`
    + (label ? text(edge - len - sz.tick * 0.3, pos + sz.tick * 0.35, fmt(v), { size: sz.tick, anchor: 'end' }) : '');
}

/** The paper's label for a strategy, capitalized for a title or a legend. */
export const strategyLabel = (name) => {
  const label = strategies().find((s) => s.name === name)?.label ?? name;
  return label.charAt(0).toUpperCase() + label.slice(1);
};

/**
 * The panel grid of a figure: `n` panels of `pw` x `ph` points in up to `sz.maxCols` columns
 * across the size's width, after `left` and `right` margins and `gap` between columns.
 */
function grid(n, sz, { left, right, gap, aspect }) {
  const cols = Math.min(n, sz.maxCols);
  const rowsN = Math.ceil(n / cols);
  const full = sz.widthIn * 72;
  const pw = Math.min((full - left - right - (cols - 1) * gap) / cols, sz.maxPanelIn * 72);
  return { cols, rowsN, pw, ph: pw * aspect, width: Math.min(full, left + cols * pw + (cols - 1) * gap + right) };
}

/** Cell edges of a heatmap axis: halfway between neighbouring values, half a step beyond the ends. */
function cellEdges(values) {
  const n = values.length;
  const edges = [values[0] - (values[1] - values[0]) / 2];
  for (let i = 1; i < n; i++) edges.push((values[i - 1] + values[i]) / 2);
  edges.push(values[n - 1] + (values[n - 1] - values[n - 2]) / 2);
  return edges;
}

/**
 * The weight-sweep heatmap as the paper draws it: x = the robot's health weight w^r_h, y = the
 * human's w^h_h (so the top left is a risk-averse human with a risk-taking robot), colour =
 * trust in [0, 1]; one panel per (strategy, d) and one colour bar below.
 */
export function heatmapFigure(rows, { metric = 'end_trust', tooltips = true, size = 'screen' } = {}) {
  const m = METRICS[metric];
  const sz = SIZES[size];
  const ax = axes(rows);
  const panels = [];
  for (const s of ax.s) for (const d of ax.d) panels.push({ s, d });
  const left = sz.text * 1.5 + textWidth('0.75', sz.tick) + sz.tick * 0.8;
  const g = grid(panels.length, sz, { left, right: sz.tick * 1.2, gap: sz.tick * 1.6, aspect: 1 });
  const titleH = sz.text * 1.7;
  const belowPanel = sz.tick * 1.9;
  const rowH = titleH + g.ph + belowPanel;
  const blockW = g.cols * g.pw + (g.cols - 1) * sz.tick * 1.6;
  const xLabelY = g.rowsN * rowH + sz.text * 0.9;
  const barY = xLabelY + sz.text * 1.1;
  const barH = sz.text * 0.75;
  const height = barY + barH + sz.tick * 1.5 + sz.text * 1.5;
  const byKey = new Map(rows.map((r) => [`${r.strategy}|${r.threat_level}|${r.robot_health_weight}|${r.human_health_weight}`, r]));
  const xe = cellEdges(ax.wr);
  const ye = cellEdges(ax.wh);
  let out = svgOpen(size, g.width, height, `${m.label} over the robot's (x) and the human's (y) health weights`);
  panels.forEach(({ s, d }, p) => {
    const x0 = left + (p % g.cols) * (g.pw + sz.tick * 1.6);
    const y0 = Math.floor(p / g.cols) * rowH + titleH;
    const sx = linear([xe[0], xe[xe.length - 1]], [x0, x0 + g.pw]);
    const sy = linear([ye[0], ye[ye.length - 1]], [y0 + g.ph, y0]);
    const dText = [`Threat level d = ${fmt(d)}`, `d = ${fmt(d)}`];
    const variants = ax.s.length > 1 ? dText.map((t) => `${strategyLabel(s)}, ${t}`).concat(dText.slice(1)) : dText;
    out += `<g class="panel" data-strategy="${esc(s)}" data-threat-level="${d}">`;
    out += text(x0 + g.pw / 2, y0 - sz.text * 0.55, fit(variants, g.pw, sz.text), { size: sz.text, weight: 'bold', cls: 'panel-title' });
    out += '<g class="heatmap-cells" shape-rendering="crispEdges">';
    ax.wh.forEach((wh, j) => {
      ax.wr.forEach((wr, i) => {
        const r = byKey.get(`${s}|${d}|${wr}|${wh}`);
        const v = r ? r[m.mean] : NaN;
        const fill = Number.isFinite(v) ? viridis(v) : '#dddddd';
        const [xa, xb] = [sx(xe[i]), sx(xe[i + 1])];
        const [ya, yb] = [sy(ye[j + 1]), sy(ye[j])];
        // Slightly oversized so no hairline gaps show between neighbours.
        const rect = `<rect class="cell" data-wr="${wr}" data-wh="${wh}" x="${xa.toFixed(2)}" y="${ya.toFixed(2)}" width="${(xb - xa + 0.2).toFixed(2)}" height="${(yb - ya + 0.2).toFixed(2)}" fill="${fill}"`;
        const tip = `w_r = ${fmt(wr)}, w_h = ${fmt(wh)}: ${fmt(v)} ± ${fmt(r ? r[m.sd] : NaN)} (n = ${r ? r.sims : 0})`;
        out += tooltips ? `${rect}><title>${esc(tip)}</title></rect>` : `${rect}/>`;
      });
    });
    out += '</g>';
    out += `<rect x="${x0.toFixed(2)}" y="${y0.toFixed(2)}" width="${g.pw.toFixed(2)}" height="${g.ph.toFixed(2)}" fill="none" stroke="${INK}" stroke-width="0.6"/>`;
    for (const t of axisTicks(ax.wr, [xe[0], xe[xe.length - 1]], sx, sz.tick, g.pw)) out += tick('x', t, y0 + g.ph, sz);
    const yTicks = axisTicks(ax.wh, [ye[0], ye[ye.length - 1]], sy, sz.tick, g.ph);
    for (const t of yTicks) out += tick('y', t, x0, sz, p % g.cols === 0);
    out += '</g>';
  });
  const blockH = g.rowsN * rowH;
  out += text(left + blockW / 2, xLabelY, fit(["Robot's health weight w^r_h (risk-taking \u2192 risk-averse)", "Robot's health weight w^r_h", 'w^r_h'], blockW, sz.text), { size: sz.text, cls: 'x-label' });
  out += text(sz.text * 0.9, titleH + (blockH - titleH - belowPanel) / 2, fit(["Human's health weight w^h_h", "Human's weight w^h_h", 'w^h_h'], blockH - titleH, sz.text), { size: sz.text, rotate: -90, cls: 'y-label' });
  // Colour bar, shared by every panel (the scale is fixed to [0, 1] so panels compare).
  const barW = Math.min(blockW, 72 * 3);
  const bx = left + (blockW - barW) / 2;
  const stops = VIRIDIS.map((c, k) => `<stop offset="${(k / (VIRIDIS.length - 1)).toFixed(4)}" stop-color="${c}"/>`).join('');
  out += '<g class="colour-bar">';
  out += `<defs><linearGradient id="trustaware-viridis" x1="0" y1="0" x2="1" y2="0">${stops}</linearGradient></defs>`;
  out += `<rect x="${bx.toFixed(2)}" y="${barY.toFixed(2)}" width="${barW.toFixed(2)}" height="${barH.toFixed(2)}" fill="url(#trustaware-viridis)" stroke="${INK}" stroke-width="0.6"/>`;
  const sb = linear([0, 1], [bx, bx + barW]);
  for (const t of axisTicks([], [0, 1], sb, sz.tick, barW)) out += tick('x', t, barY + barH, sz);
  out += text(bx + barW / 2, height - sz.text * 0.45, `${m.label} (0-1)`, { size: sz.text });
  out += '</g></svg>';
  return out;
}

/** Row fields and the labels of the two line-figure kinds. */
const LINE_KINDS = {
  threat: {
    x: 'd', panel: 'wh',
    xLabel: ['Threat level d (prior probability of a threat at a site)', 'Threat level d'],
    panelTitle: (v) => [`Human's health weight w^h_h = ${fmt(v)}`, `Human w^h_h = ${fmt(v)}`, `w^h_h = ${fmt(v)}`],
  },
  strategies: {
    x: 'wh', panel: 'd',
    xLabel: ["Human's health weight w^h_h (risk-taking \u2192 risk-averse)", "Human's health weight w^h_h", 'w^h_h'],
    panelTitle: (v) => [`Threat level d = ${fmt(v)}`, `d = ${fmt(v)}`],
  },
};

/** The lines of a line figure: one per (strategy, robot weight), labelled by what varies. */
function lineSeries(ax) {
  const out = [];
  ax.s.forEach((s, k) => {
    for (const wr of ax.wr) {
      const parts = [];
      if (ax.s.length > 1 || ax.wr.length === 1) parts.push(strategyLabel(s));
      if (ax.wr.length > 1) parts.push(`w^r_h = ${fmt(wr)}`);
      out.push({ s, wr, label: parts.join(', '), colour: PALETTE[out.length % PALETTE.length], dash: DASHES[k % DASHES.length] });
    }
  });
  return out;
}

/** Legend items flowed into rows across `width`: [{item, x, y}] and the height used. */
function flowLegend(items, width, left, sz) {
  const swatch = sz.tick * 2.4;
  const rowH = sz.tick * 1.5;
  const placed = [];
  let x = left;
  let y = 0;
  for (const item of items) {
    const w = swatch + sz.tick * 0.5 + textWidth(item.label, sz.tick) + sz.tick * 1.4;
    if (x > left && x + w > width) { x = left; y += rowH; }
    placed.push({ item, x, y });
    x += w;
  }
  return { placed, height: y + rowH, swatch };
}

/**
 * Trust against d (kind 'threat') or against w^h_h (kind 'strategies'): one panel per value of
 * the other axis (human weight, or d), one line per (strategy, robot weight), a shared legend
 * below naming the strategies by the paper's labels.
 * @param {object[]} rows
 * @param {{kind: 'threat' | 'strategies', metric?: string, size?: string, bands?: boolean}} options
 */
export function lineFigure(rows, { kind, metric = 'end_trust', size = 'screen', bands = true }) {
  const k = LINE_KINDS[kind];
  const m = METRICS[metric];
  const sz = SIZES[size];
  const ax = axes(rows);
  const xs = ax[k.x];
  const panelValues = ax[k.panel];
  const series = lineSeries(ax);
  const left = sz.text * 1.5 + textWidth('0.75', sz.tick) + sz.tick * 0.8;
  const gap = sz.tick * 1.6;
  const g = grid(panelValues.length, sz, { left, right: sz.tick * 1.2, gap, aspect: sz.aspect });
  const titleH = panelValues.length > 1 ? sz.text * 1.7 : sz.text * 0.6;
  const belowPanel = sz.tick * 1.9;
  const rowH = titleH + g.ph + belowPanel;
  const blockW = g.cols * g.pw + (g.cols - 1) * gap;
  const blockH = g.rowsN * rowH;
  const xLabelY = blockH + sz.text * 0.9;
  /** @type {{label: string, line?: {colour: string, dash: string | null}, band?: boolean}[]} */
  const legendItems = series.map((l) => ({ label: l.label, line: l }));
  if (bands) legendItems.push({ label: '\u00b1 1 SD across simulated humans', band: true });
  const legend = flowLegend(legendItems, g.width - sz.tick, left, sz);
  const legendY = xLabelY + sz.text * 1.2;
  const height = legendY + legend.height;
  const x0d = xs[0];
  const x1d = xs[xs.length - 1];
  const title = `${m.label} against ${kind === 'threat' ? 'the threat level' : "the human's health weight"}`;
  let out = svgOpen(size, g.width, height, title);
  panelValues.forEach((pv, p) => {
    const ox = left + (p % g.cols) * (g.pw + gap);
    const oy = Math.floor(p / g.cols) * rowH + titleH;
    const sx = linear([x0d, x1d], [ox, ox + g.pw]);
    const sy = linear([0, 1], [oy + g.ph, oy]);
    out += `<g class="panel" data-panel="${pv}">`;
    if (panelValues.length > 1) out += text(ox + g.pw / 2, oy - sz.text * 0.55, fit(k.panelTitle(pv), g.pw, sz.text), { size: sz.text, weight: 'bold', cls: 'panel-title' });
    const yTicks = axisTicks([], [0, 1], sy, sz.tick, g.ph);
    for (const t of yTicks) {
      out += `<line x1="${ox.toFixed(2)}" y1="${t.pos.toFixed(2)}" x2="${(ox + g.pw).toFixed(2)}" y2="${t.pos.toFixed(2)}" stroke="#e3e3e3" stroke-width="0.5"/>`;
      out += tick('y', t, ox, sz, p % g.cols === 0);
    }
    for (const t of axisTicks(xs, [x0d, x1d], sx, sz.tick, g.pw)) out += tick('x', t, oy + g.ph, sz);
    out += `<path d="M${ox.toFixed(2)} ${oy.toFixed(2)} V${(oy + g.ph).toFixed(2)} H${(ox + g.pw).toFixed(2)}" fill="none" stroke="${INK}" stroke-width="0.6"/>`;
    const pointsOf = (l) => rows
      .filter((r) => r.strategy === l.s && r.robot_health_weight === l.wr && r[FIELD[k.panel]] === pv && Number.isFinite(r[m.mean]))
      .sort((a, b) => a[FIELD[k.x]] - b[FIELD[k.x]])
      .map((r) => ({ x: r[FIELD[k.x]], mean: r[m.mean], sd: r[m.sd] }));
    const clampY = (y) => sy(Math.min(1, Math.max(0, y)));
    // Bands under every line.
    for (const l of series) {
      const pts = pointsOf(l);
      if (bands && pts.length > 1 && pts.some((q) => q.sd > 0)) {
        const upper = pts.map((q) => `${sx(q.x).toFixed(2)},${clampY(q.mean + q.sd).toFixed(2)}`);
        const lower = pts.slice().reverse().map((q) => `${sx(q.x).toFixed(2)},${clampY(q.mean - q.sd).toFixed(2)}`);
        out += `<polygon class="band" points="${upper.concat(lower).join(' ')}" fill="${l.colour}" fill-opacity="0.14" stroke="none"/>`;
      }
    }
    for (const l of series) {
      const pts = pointsOf(l);
      const dash = l.dash ? ` stroke-dasharray="${l.dash}"` : '';
      out += `<g class="series" data-label="${esc(l.label)}">`;
      if (pts.length > 1) out += `<path d="${pts.map((q, i) => `${i ? 'L' : 'M'}${sx(q.x).toFixed(2)} ${clampY(q.mean).toFixed(2)}`).join(' ')}" fill="none" stroke="${l.colour}" stroke-width="${sz.line}"${dash}/>`;
      for (const q of pts) {
        out += `<circle cx="${sx(q.x).toFixed(2)}" cy="${clampY(q.mean).toFixed(2)}" r="${sz.dot}" fill="${l.colour}"><title>${esc(`${l.label}, ${fmt(q.x)}: ${fmt(q.mean)} ± ${fmt(q.sd)}`)}</title></circle>`;
      }
      out += '</g>';
    }
    out += '</g>';
  });
  out += text(left + blockW / 2, xLabelY, fit(k.xLabel, blockW, sz.text), { size: sz.text, cls: 'x-label' });
  out += text(sz.text * 0.9, titleH + (blockH - titleH - belowPanel) / 2, fit([`${m.label} (0-1)`, m.label, 'Trust'], g.ph, sz.text), { size: sz.text, rotate: -90, cls: 'y-label' });
  out += '<g class="legend">';
  for (const { item, x, y } of legend.placed) {
    const cy = legendY + y + sz.tick * 0.5;
    out += `<g class="legend-item" data-label="${esc(item.label)}">`;
    if (item.band) {
      out += `<rect x="${x.toFixed(2)}" y="${(cy - sz.tick * 0.4).toFixed(2)}" width="${legend.swatch.toFixed(2)}" height="${(sz.tick * 0.8).toFixed(2)}" fill="#888" fill-opacity="0.3"/>`;
    } else {
      const dash = item.line.dash ? ` stroke-dasharray="${item.line.dash}"` : '';
      out += `<line x1="${x.toFixed(2)}" y1="${cy.toFixed(2)}" x2="${(x + legend.swatch).toFixed(2)}" y2="${cy.toFixed(2)}" stroke="${item.line.colour}" stroke-width="${sz.line}"${dash}/>`;
      out += `<circle cx="${(x + legend.swatch / 2).toFixed(2)}" cy="${cy.toFixed(2)}" r="${sz.dot}" fill="${item.line.colour}"/>`;
    }
    out += text(x + legend.swatch + sz.tick * 0.5, cy + sz.tick * 0.35, item.label, { size: sz.tick, anchor: 'start' });
    out += '</g>';
  }
  out += '</g></svg>';
  return out;
}

/** The axes held fixed (one value), as caption text. */
function fixedText(ax) {
  const parts = [];
  if (ax.s.length === 1) parts.push(strategyLabel(ax.s[0]));
  if (ax.d.length === 1) parts.push(`threat level d = ${fmt(ax.d[0])}`);
  if (ax.wr.length === 1) parts.push(`robot's health weight w_r = ${fmt(ax.wr[0])}`);
  if (ax.wh.length === 1) parts.push(`human's health weight w_h = ${fmt(ax.wh[0])}`);
  const joined = parts.join('; ');
  return parts.length ? `${joined.charAt(0).toUpperCase()}${joined.slice(1)}. ` : '';
}

/**
 * The figures the sweep's axes support: [{id, title, caption, svg, widthIn, heightIn}].
 *   heatmap      three or more values on both weight axes, at most MAX_PANELS (strategy, d)
 *   threat       three or more threat levels, at most MAX_PANELS human weights and MAX_LINES
 *                (strategy, robot weight) lines
 *   strategies   three or more human weights, at most MAX_PANELS threat levels and MAX_LINES
 *                lines, and several strategies or a single robot weight
 * `size` is a key of SIZES; `tooltips: false` leaves out the heatmap's per-cell <title>s
 * (smaller files for the docs).
 */
export function figuresFor(rows, { metric = 'end_trust', tooltips = true, size = 'screen' } = {}) {
  if (!rows.length) return [];
  const ax = axes(rows);
  const m = METRICS[metric];
  const sims = `Mean over ${rows[0].sims} simulated humans per cell`;
  const lines = ax.s.length * ax.wr.length;
  const out = [];
  const add = (id, title, caption, svg) => {
    const [, w, h] = svg.match(/width="([\d.]+)in" height="([\d.]+)in"/);
    out.push({ id, title, caption, svg, widthIn: Number(w), heightIn: Number(h) });
  };
  if (ax.wr.length >= 3 && ax.wh.length >= 3 && ax.s.length * ax.d.length <= MAX_PANELS) {
    add('heatmap', `${m.label} over the two health weights`,
      `${fixedText(ax)}${sims}; x: the robot's health weight, y: the human's. Hover a cell for mean ± SD.`,
      heatmapFigure(rows, { metric, tooltips, size }));
  }
  if (ax.d.length >= 3 && ax.wh.length <= MAX_PANELS && lines <= MAX_LINES) {
    add('threat', `${m.label} against the threat level`,
      `${fixedText(ax)}${sims}; ${ax.wh.length > 1 ? 'one panel per human weight, ' : ''}one line per ${ax.s.length > 1 ? 'strategy' : 'robot weight'}; bands ± 1 SD across humans.`,
      lineFigure(rows, { kind: 'threat', metric, size }));
  }
  if (ax.wh.length >= 3 && ax.d.length <= MAX_PANELS && lines <= MAX_LINES && (ax.s.length >= 2 || ax.wr.length === 1)) {
    add('strategies', `${m.label} against the human's health weight`,
      `${fixedText(ax)}${sims}; ${ax.d.length > 1 ? 'one panel per threat level, ' : ''}one line per strategy; bands ± 1 SD across humans.`,
      lineFigure(rows, { kind: 'strategies', metric, size }));
  }
  return out;
}

/**
 * A figure's SVG sized in pixels for a raster image at `dpi` (300 for print): the same drawing,
 * `widthIn * dpi` pixels wide. Returns {svg, width, height}.
 */
export function forRaster(figure, dpi = 300) {
  const width = Math.round(figure.widthIn * dpi);
  const height = Math.round(figure.heightIn * dpi);
  const svg = figure.svg.replace(/width="[\d.]+in" height="[\d.]+in"/, `width="${width}" height="${height}"`);
  return { svg, width, height };
}
