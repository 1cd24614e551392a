# Task-oriented manipulation: Knife Handover. The `manipulation:` section is fg_drake.manipulation.config.ManipulationConfig
# (see docs/manipulation.md); the other keys are the ordinary scenario's.
random_seed: 11
robot:
  grip_force: 100.0  # N: a tool held far from its centre of mass (a hammer by the handle end) must not turn in the hand
trials:
  count: 10
  output_dir: runs/manipulation/knife_handover
manipulation:
- task: knife_handover
  tool: knife
  receptacle: receiver
  stand_height: 0.05  # the knife rests on two blocks under its ends, the blade free between them
