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
  # The knife stands on its edge, spine up, in a rack of two slotted blocks: lying flat, every pinch on the
  # blade closes across its width and touches the edge, which a handover must leave free.
  tool_roll_deg: 90.0
  stand_height: 0.02  # the edge 2 cm above the table: the fingers reach below the spine without meeting it
  stand_slot: 0.012  # each block holds the blade in a 12 mm slot
  sampler:  # this task's grasp sampler (fg_drake.grasping.sampler.SamplerConfig)
    rim_pinch: true  # pinch the blade's top as the top edge of a thin wall
    rim_min_width: 0.001  # a 2 mm blade's top is one voxel of the segment wide
    rim_lifts: [0.02, 0.024, 0.028]  # pads raised so that they hold the spine band only
