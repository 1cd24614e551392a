# Task-oriented manipulation: Nail Pounding. The `manipulation:` section is fg_drake.manipulation.config.ManipulationConfig
# (see docs/manipulation.md); the other keys are the ordinary scenario's.
random_seed: 11
trials:
  count: 10
  output_dir: runs/manipulation/nail_pounding
manipulation:
- task: nail_pounding
  tool: hammer
  receptacle: nail block
