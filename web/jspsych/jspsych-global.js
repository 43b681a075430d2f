// `import { ParameterType } from 'jspsych'` for a page without a bundler (docs/jspsych.md): the
// page loads jsPsych's browser build with a <script> (it defines the global `jsPsychModule`) and
// maps the bare name `jspsych` to this file in its import map. With a bundler, `jspsych` is the
// npm package itself and this file is not used.
// @ts-check

/** @type {any} */
const jsPsychModule = /** @type {any} */ (globalThis).jsPsychModule;
if (!jsPsychModule) throw new Error('jsPsych is not loaded: load its browser build (a <script> of jspsych/dist/index.browser.js) before the trustaware plugin');

/** jsPsych's parameter types. */
export const ParameterType = jsPsychModule.ParameterType;
