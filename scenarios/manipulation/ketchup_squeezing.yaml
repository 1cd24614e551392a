# Task-oriented manipulation: Ketchup Squeezing. The `manipulation:` section is fg_drake.manipulation.config.ManipulationConfig
# (see docs/manipulation.md); the other keys are the ordinary scenario's.
random_seed: 11
robot:
  grip_force: 100.0  # N: a tool held far from its centre of mass (a hammer by the handle end) must not turn in the hand
trials:
  count: 10
  output_dir: runs/manipulation/ketchup_squeezing
manipulation:
- task: ketchup_squeezing
  tool: squeeze bottle
  receptacle: plate
  tool_roll_deg: 90.0  # lying on its side: a grasp from above turns the nozzle down with the hand level
