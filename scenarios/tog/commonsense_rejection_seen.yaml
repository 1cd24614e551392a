# Task-oriented grasping (FoundationGrasp, single-view wrist RGB-D). The `tog:` section is
# fg_drake.trials.tog_config.TogConfig; every other key is the ordinary scenario's (docs/scenario.md).
# Commonsense rejection on classes the checkpoint has seen: every instruction pairs a held-out instance
# (catalog ids 8-15) of a training class with a task it is not used for; success is a rejection.
random_seed: 121
robot:
  grip_force: 235.0  # N, the 2F-85's most: a tool held by its handle's end (a rolling pin, a pan) must not
  # pivot about the fingers' axis as it rises (docs/results.md, "Grip force")
  light_grip_force: 60.0  # N where the seen object's weight twists the grasp less (robot.full_grip_torque):
  # squeezed at 235 N, a peeler's or a spoon's handle turns between the pads and slips out
planning:
  position_tolerance: 0.0005
# A container wider than the stroke (cup, bowl, pitcher) gets rim pinches when nothing else is found
# (docs/results.md, "Sampler fallback"); an object with candidates keeps exactly them.
sampler:
  fallback: true
trials:
  count: 50
  output_dir: runs/tog/commonsense_rejection_seen
tog:
  setting: commonsense_rejection_seen
  checkpoint: foundationgrasp_fast_instance_fold0.pt
  classes_from: seen
  tasks_from: seen
  instance_ids: [8, 15]
  reject_fraction: 1.0
