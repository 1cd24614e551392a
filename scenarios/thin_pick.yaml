# Task-agnostic picks of thin catalog utensils lying flat on the table (knife, spoon, spatula, fork, scissors):
# the fingers must pinch a 1-3 cm tall object without touching the table (docs/results.md has the tallies).
# The edge pinch leaves the pads a few millimetres of the object's side walls, so the grasp-frame IK is held to
# 0.5 mm: at the default 3 mm the solver stops on the tolerance box's corner, up to 3 mm high.
random_seed: 23
objects:
  - {name: knife, source: catalog, class_name: knife}
  - {name: spoon, source: catalog, class_name: tablespoon}
  - {name: wooden_spoon, source: catalog, class_name: wooden spoon}
  - {name: spatula, source: catalog, class_name: spatula}
  - {name: fork, source: catalog, class_name: fork}
  - {name: scissors, source: catalog, class_name: scissors}
planning:
  position_tolerance: 0.0005
trials:
  count: 12
  output_dir: runs/thin_pick
