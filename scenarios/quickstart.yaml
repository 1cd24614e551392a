# Quickstart: task-agnostic picks of simple objects with the Gen3 + 2F-85 and the wrist RGB-D camera.
# Every key not written here takes the default listed in docs/scenario.md.
random_seed: 7
objects:
  - name: box
    source: primitive
    shape: box
    size: [0.05, 0.05, 0.10]
    mass: 0.15
    color: [0.85, 0.35, 0.20, 1.0]
  - name: can
    source: primitive
    shape: cylinder
    size: [0.033, 0.12]
    mass: 0.25
    color: [0.20, 0.45, 0.80, 1.0]
  - name: block
    source: primitive
    shape: box
    size: [0.06, 0.04, 0.05]
    mass: 0.10
    color: [0.25, 0.70, 0.30, 1.0]
  - name: bottle
    source: primitive
    shape: cylinder
    size: [0.025, 0.18]
    mass: 0.20
    color: [0.80, 0.75, 0.20, 1.0]
trials:
  count: 10
  output_dir: runs/quickstart
