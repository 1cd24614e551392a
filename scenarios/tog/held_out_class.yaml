# Task-oriented grasping (FoundationGrasp, single-view wrist RGB-D). The `tog:` section is
# fg_drake.trials.tog_config.TogConfig; every other key is the ordinary scenario's (docs/scenario.md).
# Held-out class: the test part of the classes the checkpoint held out (its class-setting test fold: never
# trained on, and not the validation classes that chose its epoch and threshold).
random_seed: 102
robot:
  grip_force: 235.0  # N, the 2F-85's most: a tool held by its handle's end (a rolling pin, a pan) must not
  # pivot about the fingers' axis as it rises (docs/results.md, "Grip force")
  light_grip_force: 60.0  # N where the seen object's weight twists the grasp less (robot.full_grip_torque):
  # squeezed at 235 N, a peeler's or a spoon's handle turns between the pads and slips out
# IK to 0.5 mm: at the default 3 mm, edge pinches of thin objects (knife, spoon) press the rounded half
# of the handle and it squirts out (scenarios/thin_pick.yaml, docs/results.md).
planning:
  position_tolerance: 0.0005
# A container wider than the stroke (cup, bowl, pitcher) gets rim pinches when nothing else is found
# (docs/results.md, "Sampler fallback"); an object with candidates keeps exactly them.
sampler:
  fallback: true
trials:
  count: 100
  output_dir: runs/tog/held_out_class
tog:
  setting: held_out_class
  classes_from: test
  tasks_from: seen
