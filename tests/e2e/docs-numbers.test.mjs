// The numbers the docs quote from a simulation are the binary's: the design table in
// docs/planning.md ("How the default design was chosen") and docs/planning/design-candidates.csv
// are re-made for the shipped default study's rows by running `trustaware check` again, with the
// settings scripts/design-table.mjs uses, and compared cell for cell; and the shipped default is
// the candidate the docs say it is; and the tables of docs/reproduction.md are made again from
// their sections' commands (scripts/reproduction-tables.mjs) and compared.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, ROOT, tempDir } from './harness.mjs';
import {
  CANDIDATES, CHOSEN, CSV_HEADER, POPULATIONS, candidateConfig, csvRows, runCheck, tableRow,
} from '../../scripts/design-table.mjs';
import { DOC as REPRODUCTION, block, tables } from '../../scripts/reproduction-tables.mjs';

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
    for (const h of check.hypotheses) assert.ok(h.in_direction, `${pop}: ${h.measure} in the paper's direction`);
  }
});

test('docs/planning/default-n24.csv is what `trustaware power` gives for the default study today', () => {
  const dir = join(ROOT, 'docs', 'planning');
  const out = execFileSync(BIN, ['power', '--study', '../../web/studies/default.json', '--participants', '6:6:24',
    '--replications', '400', '--seed', '1', '--format', 'csv', '--quiet'], { cwd: dir, encoding: 'utf8', maxBuffer: 1 << 26 });
  assert.equal(out, readFileSync(join(dir, 'default-n24.csv'), 'utf8'));
});

test('docs/reproduction.md\'s tables of sections 1, 2, 3a and 3b are what `trustaware simulate` gives today', () => {
  const doc = readFileSync(REPRODUCTION, 'utf8');
  for (const [name, lines] of Object.entries(tables(BIN))) {
    assert.ok(doc.includes(block(name, lines)), `docs/reproduction.md holds the binary's table ${name}:\n${lines.join('\n')}`);
  }
});

test('docs/reproduction.md\'s sensitivity tables, docs/sensitivity/cells.csv and its figure are what the binary gives today', { timeout: 600000 }, () => {
  const r = spawnSync(process.execPath, [join(ROOT, 'scripts', 'sensitivity.mjs'), '--check'],
    { encoding: 'utf8', env: { ...process.env, TRUSTAWARE_BIN: BIN }, maxBuffer: 1 << 26 });
  assert.equal(r.status, 0, r.stderr);
});
