# Task-agnostic picks of part-annotated catalog objects (instances drawn from the seed): the TAG baseline in physics.
random_seed: 11
objects:
  - {name: mug, source: catalog, class_name: mug}
  - {name: bottle, source: catalog, class_name: bottle}
  - {name: hammer, source: catalog, class_name: hammer}
  - {name: spatula, source: catalog, class_name: spatula}
  - {name: knife, source: catalog, class_name: knife}
  - {name: saucepan, source: catalog, class_name: saucepan}
  - {name: scrub_brush, source: catalog, class_name: scrub brush}
  - {name: cup, source: catalog, class_name: cup}
trials:
  count: 16
  output_dir: runs/catalog_pick
