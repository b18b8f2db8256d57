#!/usr/bin/env node
// Renders the Fig. 4 panels of the nudge study report to SVG files, headless (no browser).
// Usage: node render_svg.cjs JOB.json
//        node render_svg.cjs --wait ASSETS   (loads the bundles and warms up first, then reads
//                                             the JOB.json path from stdin; empty stdin: exit 0)
//   JOB = {"assets": DIR, "out_dir": DIR, "figures": [{"file": "fig4a_time.svg", "spec": <Vega-Lite>}]}
// It loads the same UMD bundles that index.html inlines (vega.min.js, vega-lite.min.js from DIR),
// compiles each Vega-Lite spec to Vega and calls View.toSVG(), which needs no DOM or canvas.
// --wait lets nudge start node while a study still runs (report::SvgRenderer).
'use strict';
const fs = require('fs');
const path = require('path');
const vm = require('vm');

function loadBundles(assets) {
  // The UMD bundles define globalThis.vega / globalThis.vegaLite when run as plain scripts.
  for (const f of ['vega.min.js', 'vega-lite.min.js']) {
    vm.runInThisContext(fs.readFileSync(path.join(assets, f), 'utf8'), { filename: f });
  }
  if (!globalThis.vega || !globalThis.vegaLite) throw new Error('vega bundles did not load from ' + assets);
}

async function toSvg(spec) {
  const vega = globalThis.vega;
  const compiled = globalThis.vegaLite.compile(spec);
  const view = new vega.View(vega.parse(compiled.spec), { renderer: 'none', logLevel: vega.Warn });
  const svg = await view.toSVG();
  view.finalize();
  return svg;
}

// A chart like a panel (points, error bars, a nominal axis), so V8 has compiled the paths the
// real figures take before the job arrives.
const kWarmUp = {
  width: 60, height: 60,
  data: { values: [{ c: 'a', m: 1, lo: 0.5, hi: 1.5 }, { c: 'b', m: 2, lo: 1.5, hi: 2.5 }] },
  encoding: { x: { field: 'c', type: 'nominal' } },
  layer: [
    { mark: 'point', encoding: { y: { field: 'm', type: 'quantitative' } } },
    { mark: 'rule', encoding: { y: { field: 'lo', type: 'quantitative' }, y2: { field: 'hi' } } },
  ],
};

function readStdin() {
  return new Promise((resolve, reject) => {
    let text = '';
    process.stdin.setEncoding('utf8');
    process.stdin.on('data', (d) => { text += d; });
    process.stdin.on('end', () => resolve(text));
    process.stdin.on('error', reject);
  });
}

async function renderJob(jobFile) {
  const job = JSON.parse(fs.readFileSync(jobFile, 'utf8'));
  for (const fig of job.figures) fs.writeFileSync(path.join(job.out_dir, fig.file), await toSvg(fig.spec));
}

async function main() {
  if (process.argv[2] === '--wait') {
    loadBundles(process.argv[3] || __dirname);
    await toSvg(kWarmUp);
    const jobFile = (await readStdin()).trim();
    if (!jobFile) return;  // cancelled: nudge did not need the figures
    await renderJob(jobFile);
    return;
  }
  const jobFile = process.argv[2];
  if (!jobFile) throw new Error('usage: node render_svg.cjs JOB.json | --wait ASSETS');
  const job = JSON.parse(fs.readFileSync(jobFile, 'utf8'));
  loadBundles(job.assets || __dirname);
  await renderJob(jobFile);
}

main().catch((e) => {
  process.stderr.write('render_svg: ' + (e && e.stack ? e.stack : String(e)) + '\n');
  process.exit(1);
});
