# Task-agnostic picks of containers around and above the 85 mm stroke (cups, mugs, beer mugs, a pitcher;
# instances 8-15, which no dataset holds), with the sampler's opt-in rim pinches (docs/results.md,
# "Rim pinches"). To compare without them, run a copy with `rim_pinch: false`.
random_seed: 5
# IK to 0.5 mm, as in the TOG scenarios: a rim pinch's pads straddle a 3-7 mm wall.
planning:
  position_tolerance: 0.0005
sampler:
  rim_pinch: true
objects:
  - {name: cup13, source: catalog, class_name: cup, instance: 13}
  - {name: cup9, source: catalog, class_name: cup, instance: 9}
  - {name: cup11, source: catalog, class_name: cup, instance: 11}
  - {name: beermug15, source: catalog, class_name: beer mug, instance: 15}
  - {name: beermug10, source: catalog, class_name: beer mug, instance: 10}
  - {name: pitcher13, source: catalog, class_name: pitcher, instance: 13}
  - {name: mug12, source: catalog, class_name: mug, instance: 12}
  - {name: coffeemug9, source: catalog, class_name: coffee mug, instance: 9}
trials:
  count: 16
  output_dir: runs/container_pick
