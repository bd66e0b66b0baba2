# hrc-vision: grasped-object anticipation and hand gestures (every key is optional; built-in defaults in
# src/vision_node.hpp are the same except hoi.window 1 and hoi.window_alpha 0 there = single frames, the upstream behaviour).
hoi:
  enabled: true            # publish perception/grasped_object
  model: ""                # model directory (hrc-hoi train); "": $HRC_MODEL_DIR/hoi, else models/hoi
  select: pose             # hand to classify: pose (nearer the pose's right hand, upstream), handedness (RIGHT), any
  min_confidence: 0.0      # softmax 0..1 below which "none" is reported too (the model's logit thresholds apply first)
  window: 15               # frames 1..100: mean logits of the last N frames of each hand side before the thresholds (1 = single frames);
                           # used when window_alpha is 0 (15 = the best box on the training sessions, README 'Choosing the grasp window')
  window_alpha: 0.1        # 0..1: > 0 = exponential window instead (every past frame weighted alpha (1 - alpha)^age); 0.1 = chosen on
                           # the training sessions over boxes and exponentials alike (README, 'Exponential grasp window');
                           # train its model with hrc-hoi train --calib-window e0.1 (meta.json thresholds_window_alpha = this alpha,
                           # else the service warns): thresholds calibrated on this decision (README, '--calib-window')
  reset_after_s: 0.5       # 0..60 s: a hand side unseen this long (header stamps) starts a new window; 0 = never
gesture:
  enabled: true            # publish perception/gesture
  model: ""                # model directory (hrc-gesture train); "": $HRC_MODEL_DIR/gesture, else models/gesture
  filter_n: 10             # Algorithm 1 buffer length N 1..200
  w_min: 0.3               # Algorithm 1 weight of the oldest classification 0..1
  require_pose: true       # §3.1 gate needs a pose; without a fresh one frames count as NONE
  box_ratio: 0.5           # hand box side / shoulder width 0.05..5
  chest_ratio: 0.5         # chest line between shoulders (0) and hips (1)
vision:
  pose_max_age_s: 0.5      # a pose is used for a hand frame whose stamp is at most this far from it 0.001..10
  threads: 1               # libtorch intra-op threads 1..16
