// What the analysis page (web/analyze.html) and the researcher's console (web/admin.html) share:
// the report of `trustaware analyze --format html` computed by the analysis module
// (web/pkg-analysis, crate/src/wasm_analysis.rs) and shown in a frame that runs no script, and
// requests to a collector's admin endpoints with the admin token as a Bearer header, their
// refusals told in the collector's own words (docs/analysis.md "In the browser",
// docs/collector.md "The console"). Nothing is computed here.
import init, { ExportFile } from '../pkg-analysis/analysis.js';

/** @type {Promise<unknown> | null} */
let ready = null;

/**
 * An export read from `stream` (a file's or a response's body) into the analysis module's
 * memory chunk by chunk, never whole in JS (docs/analysis.md "In the browser"); `size` its
 * length when known. The caller frees it (`free()`) when done. Rejects with the module's
 * message when it is too large for the browser.
 * @param {ReadableStream<Uint8Array>} stream @param {number} [size]
 */
export async function readExport(stream, size = 0) {
  ready ??= init();
  await ready;
  const exported = new ExportFile(size);
  try {
    const reader = stream.getReader();
    for (let r = await reader.read(); !r.done; r = await reader.read()) exported.push(r.value);
  } catch (e) {
    exported.free();
    throw e;
  }
  return exported;
}

/**
 * The collector's whole export (`/api/v1/export?format=json` at `base`, with the admin `token`),
 * read as readExport reads it; rejects as adminFetch does.
 * @param {string} base @param {string} token
 */
export async function fetchExport(base, token) {
  const res = await adminFetch(base, '/api/v1/export?format=json', token);
  return readExport(/** @type {ReadableStream<Uint8Array>} */ (res.body), Number(res.headers.get('content-length')) || 0);
}

/**
 * The report of the export `exported` (readExport's) under `options` (the CLI's flags), shown
 * in `frame`; resolves to its HTML. Rejects with the module's message when the export or an
 * option is wrong.
 * @param {HTMLIFrameElement} frame @param {ExportFile} exported @param {object} options
 */
export async function showReport(frame, exported, options) {
  const html = exported.analyze(options);
  frame.onload = () => { frame.style.height = `${frame.contentDocument.documentElement.scrollHeight + 24}px`; };
  frame.srcdoc = html;
  frame.hidden = false;
  return html;
}

/**
 * Why a fetch from `base` failed, which the browser does not say: a request that needs no
 * permission (mode no-cors, its answer unreadable) tells a collector that answered but does not
 * allow this page's origin from one that could not be reached at all.
 * @param {string} base
 */
async function unreachable(base) {
  const origin = window.location.origin;
  try {
    await fetch(`${base}/healthz`, { mode: 'no-cors', cache: 'no-store' });
  } catch {
    return `Could not reach ${base}: is the address right and the collector running?`;
  }
  return `The collector at ${base} answered but does not allow this page's origin (${origin}): start it with --allow-origin ${origin}.`;
}

/** A refused or failed request to the collector; `status` 0 when it could not be reached. */
export class CollectorError extends Error {
  /** @param {string} message @param {number} status */
  constructor(message, status) {
    super(message);
    this.status = status;
  }

  /** The admin token was missing or wrong. */
  get refused() { return this.status === 401 || this.status === 403; }
}

/**
 * `path` of the collector at `base` with the admin `token` as a Bearer header; resolves to the
 * response when it is a 2xx, else rejects with a CollectorError in the collector's words.
 * @param {string} base @param {string} path @param {string} token @param {RequestInit} [init]
 */
export async function adminFetch(base, path, token, init = {}) {
  let res;
  try {
    res = await fetch(`${base}${path}`, { ...init, headers: { ...init.headers, authorization: `Bearer ${token}` }, cache: 'no-store' });
  } catch {
    throw new CollectorError(await unreachable(base), 0);
  }
  if (res.ok) return res;
  const body = await res.json().catch(() => null);
  const why = typeof body?.error === 'string' ? body.error : res.statusText;
  const refused = res.status === 401 || res.status === 403;
  throw new CollectorError(refused ? `The collector refused the token (HTTP ${res.status}): ${why}` : `The collector answered HTTP ${res.status}: ${why}`, res.status);
}
