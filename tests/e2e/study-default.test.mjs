// The shipped study config must make the conditions differ: its agent recommends the RARV at
// some sites and not at others, and for a person whose values differ from the robot's (a
// risk-taker against the default robot, which weighs health 0.7) the adaptive learner adopts
// the person's weight and is followed far more often than the non-adaptive one
// (docs/reproduction.md). Runs the real wasm study (the Mission engine the page plays) and simulated
// human in node, seeded.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import init, { Study, SimulatedHuman, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';

const DEFAULT = JSON.parse(readFileSync(new URL('../../web/studies/default.json', import.meta.url)));
const SEEDS = [1, 2, 3, 4, 5, 6];
const ready = init({ module_or_path: readFileSync(new URL('../../web/pkg/trustaware_bg.wasm', import.meta.url)) });

/** One seeded mission of the default study, driven through the engine the page drives: the
 *  agent's recommendations and whether the person followed them, site by site. */
function play(study, strategy, healthWeight, seed) {
  const human = new SimulatedHuman(healthWeight, undefined, 'all', study.humanCosts(), seed + 1000);
  const engine = study.mission(0, strategy, seed);
  engine.begin(healthWeight, human.rate());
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
  engine.free();
  human.free();
  return { recs, agreements };
}

const count = (xs, v) => xs.filter((x) => x === v).length;

test('the default study config is valid and its agent recommends both actions', async () => {
  await ready;
  assert.deepEqual(validateConfig(DEFAULT, { Study, design: studyDesign() }), []);
  const study = new Study({ mission: DEFAULT.mission, practice: DEFAULT.practice, agent: DEFAULT.agent });
  for (const strategy of DEFAULT.conditions.strategies) {
    const all = [];
    for (const w of [0.2, 0.5, 0.9]) {
      const recs = SEEDS.flatMap((s) => play(study, strategy, w, s).recs);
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
  const sum = (strategy) => SEEDS.map((s) => play(study, strategy, 0.2, s).agreements).reduce((a, b) => a + b, 0);
  const adaptive = sum('adaptive');
  const fixed = sum('non-adaptive');
  study.free();
  // Seeded: a margin of 30 of 240 leaves room for model changes.
  assert.ok(adaptive > fixed + 30, `agreements: adaptive ${adaptive} vs non-adaptive ${fixed} of ${SEEDS.length * 40}`);
});
