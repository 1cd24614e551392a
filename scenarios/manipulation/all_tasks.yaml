# Task-oriented manipulation: all nine household tasks of the paper's Table. The `manipulation:` section is fg_drake.manipulation.config.ManipulationConfig
# (see docs/manipulation.md); the other keys are the ordinary scenario's.
random_seed: 11
trials:
  count: 10  # per task
  output_dir: runs/manipulation/all
manipulation:
- task: dish_washing
  tool: scrub brush
  receptacle: plate
  min_sweep_length: 0.1
- task: bean_scooping
  tool: tablespoon
  receptacle: pot
- task: nail_pounding
  tool: hammer
  receptacle: nail block
- task: knife_handover
  tool: knife
  receptacle: receiver
- task: bean_pouring
  tool: mug
  receptacle: bowl
- task: bottle_opening
  tool: capped bottle
  receptacle: ''
- task: ingredients_mixing
  tool: wooden spoon
  receptacle: pot
- task: mug_cleaning
  tool: sponge
  receptacle: mug
  min_sweep_length: 0.06
- task: ketchup_squeezing
  tool: squeeze bottle
  receptacle: plate
