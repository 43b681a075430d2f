#!/usr/bin/env node
// The hypotheses' lines of docs/planning.md's example ("An example: the default study at the
// paper's N = 24"): the first lines of `trustaware power`'s text for the command the doc shows,
// written between the `power-example` markers; and the design check of the default study ("The
// design check"): `trustaware check`'s whole text for the command the doc shows, between the
// `check-example` markers. tests/e2e/docs-numbers.test.mjs makes both again with the binary and
// compares.
//
//   bash scripts/build && node scripts/planning-example.mjs
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
export const DOC = join(ROOT, 'docs', 'planning.md');

/** The flags of the example, run in docs/planning/ as the doc shows it. */
export const EXAMPLE = ['power', '--study', '../../web/studies/default.json', '--participants', '6:6:24',
  '--replications', '400', '--seed', '1', '--quiet'];

/** The text output's hypothesis lines (the header line and one per hypothesis). */
export function exampleLines(bin) {
  const out = execFileSync(bin, EXAMPLE, { cwd: join(ROOT, 'docs', 'planning'), encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 });
  const lines = out.split('\n');
  const start = lines.findIndex((l) => l.startsWith('Hypotheses'));
  if (start < 0) throw new Error('trustaware power printed no hypotheses');
  const end = lines.findIndex((l, i) => i > start && !l.startsWith('  '));
  return lines.slice(start, end);
}

export const block = (lines) => `<!-- power-example:begin (written by scripts/planning-example.mjs) -->\n\`\`\`text\n${lines.join('\n')}\n\`\`\`\n<!-- power-example:end -->`;
const PATTERN = /<!-- power-example:begin [^]*?<!-- power-example:end -->/;

/** The design check of the default study with `trustaware check`'s defaults, run in docs/planning/. */
export const CHECK_EXAMPLE = ['check', '--study', '../../web/studies/default.json'];

/** Its text, line by line. */
export function checkLines(bin) {
  const out = execFileSync(bin, CHECK_EXAMPLE, { cwd: join(ROOT, 'docs', 'planning'), encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 });
  return out.replace(/\n$/, '').split('\n');
}

export const checkBlock = (lines) => `<!-- check-example:begin (written by scripts/planning-example.mjs) -->\n\`\`\`text\n${lines.join('\n')}\n\`\`\`\n<!-- check-example:end -->`;
const CHECK_PATTERN = /<!-- check-example:begin [^]*?<!-- check-example:end -->/;

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const bin = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
  const doc = readFileSync(DOC, 'utf8');
  if (!PATTERN.test(doc)) throw new Error('docs/planning.md has no power-example markers');
  if (!CHECK_PATTERN.test(doc)) throw new Error('docs/planning.md has no check-example markers');
  writeFileSync(DOC, doc.replace(PATTERN, block(exampleLines(bin))).replace(CHECK_PATTERN, checkBlock(checkLines(bin))));
  console.error('planning-example: docs/planning.md written');
}
