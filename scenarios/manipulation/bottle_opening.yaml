# Task-oriented manipulation: Bottle Opening. The `manipulation:` section is fg_drake.manipulation.config.ManipulationConfig
# (see docs/manipulation.md); the other keys are the ordinary scenario's.
random_seed: 11
trials:
  count: 10
  output_dir: runs/manipulation/bottle_opening
manipulation:
- task: bottle_opening
  tool: capped bottle
  receptacle: ''
