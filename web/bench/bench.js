// Browser benchmark of the wasm recommend step (docs/benchmarks.md). Results land in
// `window.benchResults` (read by scripts/bench-wasm.mjs) and in the table.
import init, { Agent } from '../pkg/trustaware.js';

const CONFIG = { strategy: 'adaptive', num_sites: 40, robot_health_weight: 0.5, threat_prior: 0.575 };

/** An agent that has rated once and played site 0: the state at site 1 of 40. */
function agentAtSite1() {
  const agent = new Agent(CONFIG);
  agent.rate(0.62);
  agent.recommend(0.91);
  agent.observe({ action: 1, threat: true }, 0.68);
  return agent;
}

function quantile(sorted, q) {
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1));
  return sorted[i];
}

export async function run({ steps = 2000 } = {}) {
  const t0 = performance.now();
  await init();
  const initMs = performance.now() - t0;
  const times = [];
  for (let i = 0; i < steps; i += 1) {
    const agent = agentAtSite1();
    const reading = 0.05 + 0.9 * ((i * 0.618034) % 1);
    const start = performance.now();
    const rec = agent.recommend(reading);
    agent.observe({ action: rec.recommendation, threat: reading > 0.5 }, 0.7);
    times.push(performance.now() - start);
    agent.free();
  }
  times.sort((a, b) => a - b);
  const results = {
    steps,
    median_ms: quantile(times, 0.5),
    p99_ms: quantile(times, 0.99),
    max_ms: times[times.length - 1],
    init_ms: initMs,
    cross_origin_isolated: self.crossOriginIsolated === true,
    user_agent: navigator.userAgent,
  };
  window.benchResults = results;
  return results;
}

const button = document.getElementById('run');
const status = document.getElementById('status');
button.addEventListener('click', async () => {
  button.disabled = true;
  status.textContent = 'running…';
  const r = await run();
  const body = document.querySelector('#results tbody');
  body.replaceChildren();
  for (const [k, v] of Object.entries(r)) {
    const tr = document.createElement('tr');
    for (const text of [k, typeof v === 'number' ? v.toFixed(4) : String(v)]) {
      const td = document.createElement('td');
      td.textContent = text;
      tr.append(td);
    }
    body.append(tr);
  }
  document.getElementById('results').hidden = false;
  status.textContent = 'done';
  button.disabled = false;
});
if (new URLSearchParams(location.search).has('autorun')) button.click();
