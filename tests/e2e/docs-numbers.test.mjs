// The numbers the docs quote from a simulation are the binary's: the design table in
// docs/planning.md ("How the default design was chosen") and docs/planning/design-candidates.csv
// are re-made for the shipped default study's rows by running `trustaware check` again, with the
// settings scripts/design-table.mjs uses, and compared cell for cell; and the shipped default is
// the candidate the docs say it is; docs/planning.md's statement on the null design's error
// rates is checked by running its command; and the tables of docs/reproduction.md are made again
// from their sections' commands (scripts/reproduction-tables.mjs) and compared, and every number
// the sentences of its sections quote is a cell of a table the section draws on, as the binary
// makes it today (`proseMismatches`); and the memory tables of docs/planning.md ("Memory between
// missions") and docs/planning/memory.csv are re-made for two memories and compared, and the
// binary's default memory is the one the calibration picks.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, ROOT, tempDir } from './harness.mjs';
import {
  CANDIDATES, CHOSEN, CSV_HEADER, POPULATIONS, candidateConfig, csvRows, runCheck, tableRow,
} from '../../scripts/design-table.mjs';
import {
  DOC as REPRODUCTION, SECTIONS, block, proseMismatches, proseQuotes, tables,
} from '../../scripts/reproduction-tables.mjs';
import { block as planningBlock, checkBlock, checkLines, exampleLines } from '../../scripts/planning-example.mjs';
import {
  CSV as MEMORY_CSV, CSV_HEADER as MEMORY_HEADER, binaryDefault, calibrationCsv, calibrationLine, calibrationRow,
  chosenMemory, paperProtocol, powerCsv, powerLine, powerRows,
} from '../../scripts/memory-table.mjs';

const DEFAULT = join(ROOT, 'web', 'studies', 'default.json');
const base = JSON.parse(readFileSync(DEFAULT, 'utf8'));
const csv = readFileSync(join(ROOT, 'docs', 'planning', 'design-candidates.csv'), 'utf8').trim().split('\n');
const planning = readFileSync(join(ROOT, 'docs', 'planning.md'), 'utf8');

test('the shipped default study is the chosen candidate, setting for setting', () => {
  const chosen = CANDIDATES.find(([id]) => id === CHOSEN);
  assert.ok(chosen, `${CHOSEN} is a candidate`);
  assert.deepEqual(candidateConfig(base, chosen), base, 'default.json has exactly the chosen candidate\'s settings');
  assert.equal(csv[0], CSV_HEADER);
  assert.match(planning, new RegExp(`\\| ${CHOSEN} \\*\\*\\(default\\)\\*\\* \\|`), 'the table marks the default');
});

test('the default\'s rows of the design table are what the binary gives today', () => {
  const dir = tempDir('trustaware-docs-');
  const file = join(dir, 'default.json');
  writeFileSync(file, JSON.stringify(base));
  for (const pop of POPULATIONS) {
    const check = runCheck(file, pop, BIN);
    for (const row of csvRows(CHOSEN, pop, check)) {
      assert.ok(csv.includes(row), `docs/planning/design-candidates.csv holds the binary's row\n${row}`);
    }
    const line = tableRow(CHOSEN, pop, check);
    assert.ok(planning.includes(line), `docs/planning.md holds the binary's row\n${line}`);
    // The claim the docs make of the default: every hypothesis in the paper's direction.
    for (const h of check.measures) assert.ok(h.in_direction, `${pop}: ${h.measure} in the paper's direction`);
  }
});

test('docs/planning/default-n24.csv is what `trustaware power` gives for the default study today', () => {
  const dir = join(ROOT, 'docs', 'planning');
  const out = execFileSync(BIN, ['power', '--study', '../../web/studies/default.json', '--participants', '6:6:24',
    '--replications', '400', '--seed', '1', '--format', 'csv', '--quiet'], { cwd: dir, encoding: 'utf8', maxBuffer: 1 << 26 });
  assert.equal(out, readFileSync(join(dir, 'default-n24.csv'), 'utf8'));
});

/** docs/reproduction.md's tables as the binary makes them today, made once for the tests below. */
let made;
const reproductionTables = () => (made ??= tables(BIN));

test('docs/planning.md\'s example starts with the hypotheses\' lines `trustaware power` prints today', () => {
  const lines = exampleLines(BIN);
  assert.equal(lines.length, 15, `a header and the paper's fourteen hypotheses:\n${lines.join('\n')}`);
  assert.ok(planning.includes(planningBlock(lines)), `docs/planning.md holds the binary's lines:\n${lines.join('\n')}`);
});

test('docs/planning.md\'s design check of the default study is what `trustaware check` prints today, and its reading holds', () => {
  const lines = checkLines(BIN);
  assert.ok(lines[0].startsWith('Design check of ../../web/studies/default.json'), lines[0]);
  assert.ok(planning.includes(checkBlock(lines)), `docs/planning.md holds the binary's check:\n${lines.join('\n')}`);
  // "the paper's fourteen hypotheses are checked ...; each simulated one runs the paper's way,
  // and the warnings name those whose power at the planned N is below the target".
  const claim = 'each simulated one runs the paper\'s way, and the warnings name those whose power at the planned N is below the target';
  assert.ok(planning.replace(/\s+/g, ' ').includes(claim), `docs/planning.md says "${claim}"`);
  const check = JSON.parse(execFileSync(BIN, ['check', '--study', DEFAULT, '--format', 'json'], { encoding: 'utf8', maxBuffer: 1 << 26 }));
  assert.equal(check.hypotheses_source, 'paper');
  // "in the default study over half the people judge fewer than three recommendations a failure".
  const fitClaim = 'in the default study over half the people judge fewer than three recommendations a failure';
  assert.ok(planning.replace(/\s+/g, ' ').includes(fitClaim), `docs/planning.md says "${fitClaim}"`);
  assert.ok(check.few_failures > 0.5, `few_failures ${check.few_failures}`);
  assert.equal(check.warnings[0].field, 'mission', 'the first warning is the fit\'s');
  assert.equal(check.hypotheses.length, 14);
  const simulated = check.hypotheses.filter((h) => h.simulated);
  for (const h of simulated) assert.ok(h.in_direction, `${h.hypothesis} runs the paper's way`);
  const below = simulated.filter((h) => h.power_at_planned < check.target).map((h) => h.hypothesis);
  const warned = check.warnings.map((w) => w.message.match(/^`([^`]+)`/)?.[1]).filter(Boolean);
  assert.deepEqual(warned, below);
});

test('docs/planning.md\'s null design: with its command and 600 replications each measure\'s omnibus rejects in fewer null studies than 5%', () => {
  const claim = 'with the command above and `--replications 600`, each measure\'s omnibus rejects in fewer null studies than its 5% level';
  assert.ok(planning.replace(/\s+/g, ' ').includes(claim), `docs/planning.md says "${claim}"`);
  const out = execFileSync(BIN, ['power', '--study', DEFAULT, '--null', 'adaptive', '--participants', '12', '--replications', '600',
    '--seed', '1', '--format', 'csv', '--quiet'], { encoding: 'utf8', maxBuffer: 1 << 26 });
  const [head, ...rows] = out.trim().split('\n').map((l) => l.split(','));
  const col = (name) => head.indexOf(name);
  const omnibus = rows.filter((r) => r[col('test')] === 'omnibus');
  assert.equal(omnibus.length, 4, 'one omnibus per measure');
  for (const r of omnibus) assert.ok(Number(r[col('power')]) < 0.05, `${r[col('measure')]}: the omnibus' null rejection rate ${r[col('power')]} is below 5%`);
});

test('docs/reproduction.md\'s tables (One mechanism, sections 1, 2, 3a, 3b, the sensitivity notes) are what the binary gives today', () => {
  const doc = readFileSync(REPRODUCTION, 'utf8');
  for (const [name, lines] of Object.entries(reproductionTables())) {
    assert.ok(doc.includes(block(name, lines)), `docs/reproduction.md holds the binary's table ${name}:\n${lines.join('\n')}`);
  }
});

test('every number the verdicts of docs/reproduction.md quote is a cell of a table the binary gives today', () => {
  const doc = readFileSync(REPRODUCTION, 'utf8');
  // The rule reads numbers at all: each checked section quotes some.
  const quotes = proseQuotes(doc);
  for (const { heading } of SECTIONS) {
    assert.ok(quotes.filter((q) => q.section === heading).length >= 5, `the rule finds the numbers of "${heading}"`);
  }
  const bad = proseMismatches(doc, reproductionTables());
  assert.deepEqual(bad, [], `numbers in docs/reproduction.md's sentences that no table of their section holds (reword them from the tables \`node scripts/reproduction-tables.mjs\` writes):\n${bad.map((b) => `${b.part}: ${b.value} is no cell of ${b.tables.join(', ')}: "...${b.context}..."`).join('\n')}`);
  // And it can fail: each section's first quoted number, changed to one no table holds, is reported.
  for (const { heading } of SECTIONS) {
    const { offset, value } = quotes.find((q) => q.section === heading);
    const changed = doc.slice(0, offset) + '0.999' + doc.slice(offset + value.length);
    assert.deepEqual(proseMismatches(changed, reproductionTables()).map((b) => [b.section, b.value, b.offset]), [[heading, '0.999', offset]],
      `a changed number in "${heading}" is caught`);
  }
});

test('docs/reproduction.md 2.3: the row `w_h = 0.9` of its `w_h = 1` table is figure 2\'s (1, 0.9), cell for cell', () => {
  const row = (name, prefix) => reproductionTables()[name].find((l) => l.startsWith(prefix)).split('|').slice(-12, -1).map((c) => c.trim());
  assert.deepEqual(row('extreme', '| 1 | 0.9 |'), row('pairs', '| 1 | 0.9 | both extremely risk-averse |'));
});

test('docs/reproduction.md\'s sensitivity tables, docs/sensitivity/cells.csv and its figure are what the binary gives today', { timeout: 600000 }, () => {
  const r = spawnSync(process.execPath, [join(ROOT, 'scripts', 'sensitivity.mjs'), '--check'],
    { encoding: 'utf8', env: { ...process.env, TRUSTAWARE_BIN: BIN }, maxBuffer: 1 << 26 });
  assert.equal(r.status, 0, r.stderr);
});

test('docs/planning.md\'s memory tables are what the binary gives today, and the default memory is the calibration\'s pick', { timeout: 300000 }, () => {
  const memoryCsv = readFileSync(MEMORY_CSV, 'utf8').trim().split('\n');
  assert.equal(memoryCsv[0], MEMORY_HEADER);
  // The calibration rows as written pick the binary's default.
  const rows = memoryCsv.filter((l) => l.startsWith('calibration,') && l.split(',')[2] === 'average_trust')
    .map((l) => ({ memory: Number(l.split(',')[1]), ratio: Number(l.split(',')[6]) }));
  assert.ok(rows.length >= 5, `${rows.length} calibration rows`);
  const chosen = chosenMemory(rows);
  assert.equal(binaryDefault(BIN), chosen, 'the binary\'s default trust memory is the calibration\'s pick');
  const dir = tempDir('trustaware-memory-');
  const file = paperProtocol(dir);
  for (const m of [chosen, 0.5]) {
    const r = calibrationRow(file, m, BIN);
    for (const line of calibrationCsv(r)) assert.ok(memoryCsv.includes(line), `docs/planning/memory.csv holds the binary's row\n${line}`);
    const md = calibrationLine(r, chosen);
    assert.ok(planning.includes(md), `docs/planning.md holds the binary's row\n${md}`);
  }
  const power = powerRows(0.5, BIN);
  for (const r of power) assert.ok(memoryCsv.includes(powerCsv(r)), `docs/planning/memory.csv holds the binary's row\n${powerCsv(r)}`);
  assert.ok(planning.includes(powerLine(0.5, power)), `docs/planning.md holds the binary's row\n${powerLine(0.5, power)}`);
});
