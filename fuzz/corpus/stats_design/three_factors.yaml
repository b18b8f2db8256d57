name: view x cue x delay
factors:
  - {name: view, levels: [mono, stereo]}
  - {name: cue, levels: ["off", "on"]}
  - {name: delay, levels: [0ms, 200ms]}
