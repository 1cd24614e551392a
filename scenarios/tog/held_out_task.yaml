# Task-oriented grasping (FoundationGrasp, single-view wrist RGB-D). The `tog:` section is
# fg_drake.trials.tog_config.TogConfig; every other key is the ordinary scenario's (docs/scenario.md).
# Held-out task: tasks the checkpoint never saw in training, so it needs a task-setting checkpoint.
random_seed: 103
trials:
  count: 100
  output_dir: runs/tog/held_out_task
tog:
  setting: held_out_task
  checkpoint: foundationgrasp_fast_task_fold0.pt
  classes_from: seen
  tasks_from: held_out
