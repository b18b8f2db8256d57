#!/usr/bin/env node
// Renders the Fig. 4 panels of the nudge study report to SVG files, headless (no browser).
// Usage: node render_svg.cjs JOB.json
//   JOB = {"assets": DIR, "out_dir": DIR, "figures": [{"file": "fig4a_time.svg", "spec": <Vega-Lite>}]}
// It loads the same UMD bundles that index.html inlines (vega.min.js, vega-lite.min.js from DIR),
// compiles each Vega-Lite spec to Vega and calls View.toSVG(), which needs no DOM or canvas.
'use strict';
const fs = require('fs');
const path = require('path');
const vm = require('vm');

async function main() {
  const jobFile = process.argv[2];
  if (!jobFile) throw new Error('usage: node render_svg.cjs JOB.json');
  const job = JSON.parse(fs.readFileSync(jobFile, 'utf8'));
  const assets = job.assets || __dirname;
  // The UMD bundles define globalThis.vega / globalThis.vegaLite when run as plain scripts.
  for (const f of ['vega.min.js', 'vega-lite.min.js']) {
    vm.runInThisContext(fs.readFileSync(path.join(assets, f), 'utf8'), { filename: f });
  }
  const vega = globalThis.vega, vegaLite = globalThis.vegaLite;
  if (!vega || !vegaLite) throw new Error('vega bundles did not load from ' + assets);
  for (const fig of job.figures) {
    const compiled = vegaLite.compile(fig.spec);
    const view = new vega.View(vega.parse(compiled.spec), { renderer: 'none', logLevel: vega.Warn });
    const svg = await view.toSVG();
    view.finalize();
    fs.writeFileSync(path.join(job.out_dir, fig.file), svg);
  }
}

main().catch((e) => {
  process.stderr.write('render_svg: ' + (e && e.stack ? e.stack : String(e)) + '\n');
  process.exit(1);
});
