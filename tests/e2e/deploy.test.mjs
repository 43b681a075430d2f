// The deployment guide's files (scripts/deploy/, docs/deploy.md), run as far as this machine
// can: the systemd units pass `systemd-analyze verify` with no warning; the Caddyfile passes
// `caddy validate` as shipped, and Caddy running it in front of `trustaware serve` on loopback
// proxies the site and the API, adds HSTS, and sets X-Forwarded-For itself, so a client cannot
// dodge the per-address rate by sending its own; the backup script, run while sessions are being
// written, makes copies that pass PRAGMA integrity_check and hold every session acknowledged
// before it started; the Dockerfile passes hadolint. Docker cannot run here: the image is not
// built.
//
// Needs target/release/trustaware (scripts/build), Debian's systemd, caddy and sqlite3, and
// hadolint in scripts/.venv (scripts/setup --test).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFile, execFileSync, spawn, spawnSync } from 'node:child_process';
import { promisify } from 'node:util';
import { copyFileSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, ROOT, startCollector, tempDir } from './harness.mjs';
import { freePort, until } from './study-helpers.mjs';

const DEPLOY = join(ROOT, 'scripts', 'deploy');
const BACKUP = join(DEPLOY, 'trustaware-backup');
const run = promisify(execFile);

/** Caddy with the shipped Caddyfile (imported after `admin off`, so no admin port is opened). */
async function startCaddy(site, upstream) {
  const dir = tempDir('trustaware-caddy-');
  const config = join(dir, 'Caddyfile');
  writeFileSync(config, `{\n\tadmin off\n}\nimport ${join(DEPLOY, 'Caddyfile')}\n`);
  const child = spawn('caddy', ['run', '--config', config, '--adapter', 'caddyfile'], {
    env: { ...process.env, HOME: dir, XDG_DATA_HOME: dir, XDG_CONFIG_HOME: dir, TRUSTAWARE_SITE: site, TRUSTAWARE_UPSTREAM: upstream },
    stdio: ['ignore', 'ignore', 'pipe'],
  });
  let log = '';
  child.stderr.on('data', (c) => { log += c; });
  await until(async () => (await fetch(`${site}/healthz`).catch(() => null))?.ok, { ms: 15000, what: `Caddy at ${site}: ${log}` });
  return { stop: () => new Promise((done) => { child.once('exit', done); child.kill('SIGTERM'); }) };
}

const newSession = (url, headers = {}) => fetch(`${url}/api/v1/sessions`, {
  method: 'POST',
  headers: { 'content-type': 'application/json', ...headers },
  body: JSON.stringify({ study_id: 'deploy-test', participant: { platform: 'prolific', id: `p-${Math.random().toString(16).slice(2)}` } }),
});

test('the systemd units pass systemd-analyze verify without a warning', () => {
  const dir = tempDir('trustaware-units-');
  const units = readdirSync(DEPLOY).filter((f) => /\.(service|timer)$/.test(f));
  assert.deepEqual(units.sort(), ['trustaware-backup.service', 'trustaware-backup.timer', 'trustaware.service']);
  for (const unit of units) {
    // The installed paths (/usr/local/bin/...) point at this checkout's programs: verify checks
    // that ExecStart is executable.
    const text = readFileSync(join(DEPLOY, unit), 'utf8')
      .replaceAll('/usr/local/bin/trustaware-backup', BACKUP)
      .replaceAll('/usr/local/bin/trustaware ', `${BIN} `);
    writeFileSync(join(dir, unit), text);
  }
  const r = spawnSync('systemd-analyze', ['verify', ...units.map((u) => join(dir, u))], { encoding: 'utf8' });
  assert.equal(r.stderr, '', 'no warnings');
  assert.equal(r.status, 0);
  const unit = readFileSync(join(DEPLOY, 'trustaware.service'), 'utf8');
  for (const line of ['Restart=on-failure', 'ProtectSystem=strict', 'ReadWritePaths=/var/lib/trustaware', 'User=trustaware', 'NoNewPrivileges=yes']) {
    assert.ok(unit.split('\n').includes(line), line);
  }
});

test('the Caddyfile is valid as shipped', () => {
  const dir = tempDir('trustaware-caddy-');
  const out = execFileSync('caddy', ['validate', '--config', join(DEPLOY, 'Caddyfile'), '--adapter', 'caddyfile'], {
    encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, HOME: dir, XDG_DATA_HOME: dir, XDG_CONFIG_HOME: dir },
  });
  assert.match(out, /Valid configuration/);
});

test('the Dockerfile passes hadolint, every rule at every level', () => {
  const r = spawnSync(join(ROOT, 'scripts', '.venv', 'bin', 'hadolint'), ['--no-color', join(DEPLOY, 'Dockerfile')], { encoding: 'utf8' });
  assert.equal(r.error, undefined, 'hadolint runs (scripts/setup --test installs it)');
  assert.equal(`${r.stdout}${r.stderr}`, '');
  assert.equal(r.status, 0);
});

test('Caddy in front of the collector: the site and the API pass, HSTS is added, a spoofed X-Forwarded-For does not dodge the rate', async () => {
  const collector = await startCollector({ args: ['--db', join(tempDir(), 'db.sqlite'), '--client-ip-header', 'X-Forwarded-For', '--session-rate', '2'] });
  const site = `http://127.0.0.1:${await freePort()}`;
  const caddy = await startCaddy(site, new URL(collector.url).host);
  try {
    const page = await fetch(`${site}/`);
    assert.equal(page.status, 200);
    assert.match(await page.text(), /<main id="app"/);
    assert.match(page.headers.get('content-security-policy') ?? '', /frame-ancestors/, "the collector's headers pass through");
    assert.equal(page.headers.get('strict-transport-security'), 'max-age=31536000');
    // Two creations a minute per address: the third is refused whatever address the client claims.
    const statuses = [];
    for (const ip of ['203.0.113.1', '203.0.113.2', '203.0.113.3']) statuses.push((await newSession(site, { 'x-forwarded-for': ip })).status);
    assert.deepEqual(statuses, [201, 201, 429]);
    const big = await fetch(`${site}/api/v1/sessions/${'0'.repeat(32)}/records`, { method: 'POST', headers: { 'content-type': 'application/json' }, body: 'x'.repeat(3 * 1024 * 1024) });
    assert.equal(big.status, 413, "a body over 2 MiB: the collector's answer, not a proxy error");
    assert.match((await big.json()).error, /./);
  } finally {
    await caddy.stop();
    await collector.stop();
  }
});

test('the backup script, while sessions are being written, makes checked copies holding every acknowledged session', async () => {
  const dir = tempDir('trustaware-backup-');
  const db = join(dir, 'db.sqlite');
  const collector = await startCollector({ args: ['--db', db, '--session-rate', '0', '--upload-rate', '0', '--record-rate', '0'] });
  let acknowledged = 0; let writing = true;
  const WRITERS = 4;
  const writers = Array.from({ length: WRITERS }, async () => {
    while (writing) if ((await newSession(collector.url)).status === 201) acknowledged += 1;
  });
  try {
    await until(() => acknowledged >= 50, { what: 'a first 50 sessions' });
    const copies = [];
    for (let i = 0; i < 3; i += 1) {
      const before = acknowledged;
      // Asynchronously, so the writers keep writing (and counting) while the backup runs.
      const copy = (await run('sh', [BACKUP, db, join(dir, 'backups'), '2'])).stdout.trim();
      const after = acknowledged;
      const count = Number(execFileSync('sqlite3', [copy, 'SELECT count(*) FROM sessions'], { encoding: 'utf8' }));
      assert.equal(execFileSync('sqlite3', [copy, 'PRAGMA integrity_check'], { encoding: 'utf8' }).trim(), 'ok');
      // Every session acknowledged before is in it; at most those acknowledged by the end and
      // the writers' requests still in flight (committed, not yet answered) are.
      assert.ok(count >= before && count <= after + WRITERS, `${count} sessions in the copy, ${before} acknowledged before it, ${after} after`);
      copies.push(copy);
      await new Promise((r) => setTimeout(r, 1100)); // the next copy gets the next second's name
    }
    assert.ok(acknowledged > 100, `the load went on during the backups (${acknowledged} sessions)`);
    assert.deepEqual(readdirSync(join(dir, 'backups')).sort(), copies.slice(1).map((c) => c.split('/').at(-1)), 'the newest 2 kept');
  } finally {
    writing = false;
    await Promise.all(writers);
    await collector.stop();
  }
  // Bad arguments are refused with status 2, naming what is wrong.
  const bad = spawnSync('sh', [BACKUP, join(dir, 'missing.sqlite'), dir], { encoding: 'utf8' });
  assert.equal(bad.status, 2);
  assert.match(bad.stderr, /no database at .*missing\.sqlite/);
  copyFileSync(db, join(dir, 'db2.sqlite'));
  const keep = spawnSync('sh', [BACKUP, join(dir, 'db2.sqlite'), dir, 'x'], { encoding: 'utf8' });
  assert.equal(keep.status, 2);
  assert.match(keep.stderr, /KEEP must be a whole number/);
});
