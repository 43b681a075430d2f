// The shipped study config must make the conditions differ: its agent recommends the RARV at
// some sites and not at others, and for a person whose values differ from the robot's (a
// risk-taker against the default robot, which weighs health 0.7) the adaptive learner adopts
// the person's weight and is followed far more often than the non-adaptive one
// (docs/reproduction.md). Runs the real wasm study (the Mission engine the page plays) and the
// page's simulated participants (one per seed, trustaware::sim::person) in node, seeded.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import init, { Study, SimulatedHuman, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';

const DEFAULT = JSON.parse(readFileSync(new URL('../../web/studies/default.json', import.meta.url)));
const SEEDS = [...Array(18).keys()].map((i) => i + 1);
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

test('the default study config is valid and its agent recommends both actions', async () => {
  await ready;
  assert.deepEqual(validateConfig(DEFAULT, { Study, design: studyDesign() }), []);
  const study = new Study({ mission: DEFAULT.mission, practice: DEFAULT.practice, agent: DEFAULT.agent });
  for (const strategy of DEFAULT.conditions.strategies) {
    const all = [];
    for (const seed of SEEDS) {
      const { recs, w } = play(study, strategy, seed);
      all.push(...recs);
      if (strategy !== 'adaptive') {
        // A robot with its own fixed weight recommends by the drone's reading, whoever it meets.
        assert.ok(count(recs, 1) > 0 && count(recs, 0) > 0, `${strategy}, w_h ${w}: only one action`);
      }
    }
    assert.ok(count(all, 1) > 0 && count(all, 0) > 0, `${strategy}: only one action over all people`);
  }
  study.free();
});

test('for a risk-taker the adaptive learner is followed far more often than the non-adaptive one', async () => {
  await ready;
  const study = new Study({ mission: DEFAULT.mission, practice: DEFAULT.practice, agent: DEFAULT.agent });
  // The risk-takers among the simulated participants: true health weight at most 0.25.
  const takers = SEEDS.filter((s) => play(study, 'adaptive', s).w <= 0.25);
  assert.ok(takers.length >= 3, `${takers.length} risk-takers in ${SEEDS.length} seeds`);
  const sum = (strategy) => takers.map((s) => play(study, strategy, s).agreements).reduce((a, b) => a + b, 0);
  const adaptive = sum('adaptive');
  const fixed = sum('non-adaptive');
  study.free();
  // Seeded: a margin of 5 agreements per person leaves room for model changes.
  assert.ok(adaptive > fixed + 5 * takers.length, `agreements: adaptive ${adaptive} vs non-adaptive ${fixed} of ${takers.length * 40}`);
});
