#!/usr/bin/env node
// Renders the Fig. 4 panels of the nudge study report to SVG files, headless (no browser).
// Usage: node render_svg.cjs JOB.json
//        node render_svg.cjs --wait ASSETS   (loads the bundles, then reads job-file paths from
//                                             stdin, one a line; empty stdin: exit 0)
//   JOB = {"assets": DIR, "out_dir": DIR, "figures": [{"file": "fig4a_time.svg", "spec": <Vega-Lite>}],
//          "result_file": PATH (optional: {"figures": N, "from_templates": K} is written there)}
//   A job with "prepare": true has figures without "file": templates, specs whose data sit in
//   top-level "datasets" (stand-in values). Each is compiled to Vega and rendered once, so that
//   a later figure with the same spec but other datasets skips the Vega-Lite compilation and
//   runs on warm code. The figures are the same bytes either way (tests/report).
// It loads the same UMD bundles that index.html inlines (vega.min.js, vega-lite.min.js from DIR),
// compiles each Vega-Lite spec to Vega and calls View.toSVG(), which needs no DOM or canvas.
// --wait lets nudge start node while a study still runs (report::SvgRenderer).
'use strict';
const fs = require('fs');
const path = require('path');
const vm = require('vm');
const util = require('util');

// No TurboFan: a report renders a handful of small charts, too little work for optimized code
// to repay its compilation (measured: the 10-subject study 0.92 -> 0.82 s, docs/performance.md).
// Set here rather than on node's command line, where a flag unknown to some V8 is fatal.
require('v8').setFlagsFromString('--no-opt');

// NUDGE_RENDER_TIMING=FILE: node's CPU time (all its threads, ms) and uptime at each stage,
// written as JSON at the end (docs/performance.md uses it). Off: no cost.
const timingFile = process.env.NUDGE_RENDER_TIMING;
const timing = [];
function mark(stage) {
  if (!timingFile) return;
  const u = process.cpuUsage();
  timing.push({ stage, cpu_ms: (u.user + u.system) / 1000, uptime_ms: process.uptime() * 1000 });
}

function loadBundles(assets) {
  // The UMD bundles define globalThis.vega / globalThis.vegaLite when run as plain scripts.
  for (const f of ['vega.min.js', 'vega-lite.min.js']) {
    vm.runInThisContext(fs.readFileSync(path.join(assets, f), 'utf8'), { filename: f });
  }
  if (!globalThis.vega || !globalThis.vegaLite) throw new Error('vega bundles did not load from ' + assets);
}

async function vegaToSvg(vegaSpec) {
  const vega = globalThis.vega;
  const view = new vega.View(vega.parse(vegaSpec), { renderer: 'none', logLevel: vega.Warn });
  const svg = await view.toSVG();
  view.finalize();
  return svg;
}

// A template's key: its Vega-Lite spec without the data.
function templateKey(spec) {
  const { datasets, ...rest } = spec;
  return JSON.stringify(rest);
}

// Compiled templates by key. Only kept when Vega-Lite copied every dataset verbatim into a
// Vega data entry of the same name, so that substituting the values is exactly what a fresh
// compilation of the real spec gives.
const templates = new Map();

// A template that fails (it should not) only costs its speed-up: the real figure compiles.
async function prepare(figures) {
  mark('prepare');
  for (const fig of figures) {
    try {
      await prepareOne(fig.spec);
    } catch (e) {
      process.stderr.write('render_svg: template skipped: ' + (e && e.message ? e.message : String(e)) + '\n');
    }
  }
}

async function prepareOne(spec) {
  const compiled = globalThis.vegaLite.compile(spec).spec;
  const names = Object.keys(spec.datasets || {});
  const verbatim = names.length > 0 && names.every((n) => {
    const d = (compiled.data || []).find((e) => e.name === n);
    return d && Array.isArray(d.values) && util.isDeepStrictEqual(d.values, spec.datasets[n]);
  });
  await vegaToSvg(compiled);  // warms V8 on this figure's code paths
  if (verbatim) templates.set(templateKey(spec), compiled);
}

// The Vega spec of `spec`: a prepared template with this spec's datasets, or a compilation.
function compileFigure(spec) {
  const t = spec.datasets ? templates.get(templateKey(spec)) : undefined;
  if (!t) return { compiled: globalThis.vegaLite.compile(spec).spec, fromTemplate: false };
  const data = t.data.map((d) => (Object.prototype.hasOwnProperty.call(spec.datasets, d.name)
    ? { ...d, values: spec.datasets[d.name] } : d));
  return { compiled: { ...t, data }, fromTemplate: true };
}

async function renderJob(job) {
  mark('render');
  let fromTemplates = 0;
  for (const fig of job.figures) {
    const { compiled, fromTemplate } = compileFigure(fig.spec);
    if (fromTemplate) ++fromTemplates;
    fs.writeFileSync(path.join(job.out_dir, fig.file), await vegaToSvg(compiled));
  }
  if (job.result_file) {
    fs.writeFileSync(job.result_file, JSON.stringify({ figures: job.figures.length, from_templates: fromTemplates }));
  }
}

const readJob = (file) => JSON.parse(fs.readFileSync(file, 'utf8'));

// Job-file paths from stdin, one a line, handled in order; resolves at the end of stdin.
function serveStdin() {
  return new Promise((resolve, reject) => {
    let buffered = '';
    let chain = Promise.resolve();
    let rendered = false;
    const handle = (line) => {
      const file = line.trim();
      if (!file || rendered) return;
      chain = chain.then(async () => {
        const job = readJob(file);
        if (job.prepare) {
          await prepare(job.figures);
        } else {
          await renderJob(job);
          rendered = true;  // one render per process; nudge then closes the pipe
        }
      }).catch(reject);
    };
    process.stdin.setEncoding('utf8');
    process.stdin.on('data', (d) => {
      buffered += d;
      for (let nl = buffered.indexOf('\n'); nl >= 0; nl = buffered.indexOf('\n')) {
        handle(buffered.slice(0, nl));
        buffered = buffered.slice(nl + 1);
      }
    });
    process.stdin.on('end', () => {
      handle(buffered);
      chain.then(resolve, reject);
    });
    process.stdin.on('error', reject);
  });
}

async function main() {
  mark('boot');
  if (process.argv[2] === '--wait') {
    loadBundles(process.argv[3] || __dirname);
    mark('bundles');
    await serveStdin();
    return;
  }
  const jobFile = process.argv[2];
  if (!jobFile) throw new Error('usage: node render_svg.cjs JOB.json | --wait ASSETS');
  const job = readJob(jobFile);
  loadBundles(job.assets || __dirname);
  await renderJob(job);
}

// process.exit: the files are written (synchronously); tearing down vega's heap and the event
// loop would only add tens of ms to every report.
function writeTiming() {
  if (!timingFile) return;
  mark('end');
  fs.writeFileSync(timingFile, JSON.stringify(timing));
}

main().then(() => { writeTiming(); process.exit(0); }, (e) => {
  process.stderr.write('render_svg: ' + (e && e.stack ? e.stack : String(e)) + '\n');
  process.exit(1);
});
