// The shipped study config must make the conditions differ: its agents recommend the RARV at
// some sites and not at others, and for a person whose values differ from the robot's (a
// health-minded person against the default robot, which weighs health 0.5, the break-even of the
// study's one cost scale, and so rarely protects) the adaptive learner adopts the person's
// weight and is followed far more often than the non-adaptive one (docs/planning.md, "How the
// default design was chosen"). Runs the real wasm study (the Mission engine the page plays) and the
// page's simulated participants (one per seed, trustaware::sim::person) in node, seeded.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import init, { Study, SimulatedHuman, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';

const DEFAULT = JSON.parse(readFileSync(new URL('../../web/studies/default.json', import.meta.url)));
const SEEDS = [...Array(30).keys()].map((i) => i + 1);
const ready = init({ module_or_path: readFileSync(new URL('../../web/pkg/trustaware_bg.wasm', import.meta.url)) });

/** The first mission of the default study by the simulated participant of `seed`, driven
 *  through the engine the page drives: the agent's recommendations and whether the person
 *  followed them, site by site, and the person's true health weight. */
function play(study, strategy, seed) {
  const human = new SimulatedHuman(study, seed, 0);
  const engine = study.mission(0, strategy, seed);
  engine.begin(SimulatedHuman.reportedPreference(seed, 0) / 100, human.rate());
  const recs = [];
  let agreements = 0;
  while (engine.view().phase !== 'ended') {
    let v = engine.decide();
    if (v.phase === 'ended') break;
    recs.push(v.recommendation);
    const ms = human.responseTimeMs();
    const action = human.choose(v.reading, v.recommendation);
    v = engine.choose(action, ms, ms);
    if (v.phase === 'ended') break;
    human.experience(v.recommendation, v.outcome.threat, v.reading);
    const trial = engine.rate(human.rate());
    assert.equal(trial.action, action);
    agreements += trial.followed ? 1 : 0;
  }
  const w = human.healthWeight;
  engine.free();
  human.free();
  return { recs, agreements, w };
}

const count = (xs, v) => xs.filter((x) => x === v).length;

test('the default study config is valid and its agents recommend both actions', async () => {
  await ready;
  assert.deepEqual(validateConfig(DEFAULT, { Study, design: studyDesign() }), []);
  const study = new Study({ mission: DEFAULT.mission, practice: DEFAULT.practice, agent: DEFAULT.agent });
  const everyone = [];
  for (const strategy of DEFAULT.conditions.strategies) {
    const all = [];
    for (const seed of SEEDS) all.push(...play(study, strategy, seed).recs);
    everyone.push(...all);
    // The adaptive learner moves to each person's weight: the RARV for some, not for others.
    if (strategy === 'adaptive') assert.ok(count(all, 1) > 0 && count(all, 0) > 0, `${strategy}: only one action over all people`);
  }
  assert.ok(count(everyone, 1) > 0 && count(everyone, 0) > 0, 'only one action in the whole study');
  study.free();
});

test('for a health-minded person the adaptive learner is followed far more often than the non-adaptive one', async () => {
  await ready;
  const study = new Study({ mission: DEFAULT.mission, practice: DEFAULT.practice, agent: DEFAULT.agent });
  // The health-minded among the simulated participants: true health weight at least 0.75.
  const minded = SEEDS.filter((s) => play(study, 'adaptive', s).w >= 0.75);
  assert.ok(minded.length >= 3, `${minded.length} health-minded people in ${SEEDS.length} seeds`);
  const sum = (strategy) => minded.map((s) => play(study, strategy, s).agreements).reduce((a, b) => a + b, 0);
  const adaptive = sum('adaptive');
  const fixed = sum('non-adaptive');
  study.free();
  // Seeded: a margin of 3 agreements per person leaves room for model changes.
  assert.ok(adaptive > fixed + 3 * minded.length, `agreements: adaptive ${adaptive} vs non-adaptive ${fixed} of ${minded.length * 40}`);
});
