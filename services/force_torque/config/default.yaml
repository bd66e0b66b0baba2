# hrc-force-torque: contact-primitive classification (defaults; every key is optional).
contact:
  model: ""                  # model directory (meta.json + weights.pt); "": $HRC_MODEL_DIR/contact, else models/contact
  always_armed: false        # classify without the supervisor's arming (tests, bring-up)
  arm_state: handover_ready  # supervisor/state FsmState.state in which contacts are classified
  threads: 1                 # libtorch intra-op threads 1..16
  trigger:
    rate_hz: 100             # expected robot/wrench rate 10..2000 (the model's windows are 100 Hz)
    offset_samples: 50       # samples averaged for the static gripper + object offset after arming 1..10000
    force_threshold: 6.0     # |F - F0| in N that counts as interaction 0.1..200
    torque_threshold: 0.8    # |M - M0| in N m that counts as interaction 0.01..50
    sustain_samples: 5       # consecutive samples above a threshold to trigger 1..1000
    refractory_samples: 50   # samples after a classification before re-arming 0..100000
    release_ratio: 0.5       # re-arm once below release_ratio x threshold 0.01..1
    drift_alpha: 0.002       # offset tracking rate while idle 0..0.5 (0: fixed offset)
