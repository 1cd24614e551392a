# A custom object: an 80 mm cup with a handle (class mug), meshes in millimetres (see docs/objects.md).
class: mug
instance: example_cup
units: mm
mass: 0.3
parts:
  body: body.obj
  handle: handle.obj
colors:
  body: [0.85, 0.85, 0.80]
  handle: [0.20, 0.45, 0.75]
