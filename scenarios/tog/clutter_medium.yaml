# Task-oriented grasping (FoundationGrasp, single-view wrist RGB-D). The `tog:` section is
# fg_drake.trials.tog_config.TogConfig; every other key is the ordinary scenario's (docs/scenario.md).
# Medium clutter: 4-7 objects whose footprints overlap a little: they touch and partly occlude each other.
random_seed: 112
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
  settle_seconds: 1.5
  output_dir: runs/tog/clutter_medium
tog:
  setting: clutter_medium
  classes_from: test
  tasks_from: seen
  clutter: medium
  colour_split: true  # touching objects are one cluster: cut the named one out by its colours
  distractors: [3, 6]
  distractor_classes: [cup, cereal bowl, bottle, saltshaker, sponge, book, charger, mortar, funnel, pepper mill,
                       measuring cup, hair spray, flashlight, scrub brush, dustcloth]
