// The table of the page's interface strings in docs/study.md ("Translating a study"), written
// from the catalogue itself (web/app/strings.js), so the docs list every key with its English
// text and placeholders. `node scripts/strings-table.mjs --write` updates the docs; without
// --write it prints the table. tests/e2e/study-i18n.test.mjs checks the docs hold the current one.
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { STRINGS } from '../web/app/strings.js';

const DOC = new URL('../docs/study.md', import.meta.url);
const BEGIN = '<!-- strings table: written by scripts/strings-table.mjs -->';
const END = '<!-- end of strings table -->';

/** The markdown table: key, English text, placeholders; `|` escaped. */
export function stringsTable() {
  const cell = (s) => s.replaceAll('|', '\\|');
  const rows = Object.entries(STRINGS).map(([key, en]) => {
    const names = [...new Set([...en.matchAll(/\{(\w+)\}/g)].map((m) => `\`{${m[1]}}\``))].join(' ');
    return `| \`${key}\` | ${cell(en)} | ${names} |`;
  });
  return [BEGIN, '', '| Key | English text | Placeholders |', '|---|---|---|', ...rows, '', END].join('\n');
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  if (process.argv.includes('--write')) {
    const doc = readFileSync(DOC, 'utf8');
    const from = doc.indexOf(BEGIN); const to = doc.indexOf(END);
    if (from < 0 || to < 0) throw new Error(`docs/study.md has no "${BEGIN}" ... "${END}" section`);
    writeFileSync(DOC, doc.slice(0, from) + stringsTable() + doc.slice(to + END.length));
  } else {
    console.log(stringsTable());
  }
}
