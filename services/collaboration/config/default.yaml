# hrc-collaboration defaults (every key is optional; values outside the stated range are rejected at start).
collaboration:
  # Task store: an SQLite file, "" = $XDG_STATE_HOME/hrc/collaboration.db if XDG_STATE_HOME is set, else
  # ~/.local/state/hrc/collaboration.db; or a PostgreSQL URI shared by several services, e.g.
  # postgresql:///hrc?host=/run/postgresql (Unix socket) or postgresql://hrc:PASSWORD@db-host:5432/hrc
  database: ""
  # This service's own part of a shared store: where it is acting and what it was doing, so that
  # several services (stations, cells) can share one database and even act the same task.
  # "" = "<namespace>/<service name>", e.g. "hrc/collaboration".
  instance: ""
  # Only one service acts in an instance: a second one with the same instance on the same store is
  # refused at start. It waits this long for the first to end (a restart right after a crash), s, [0, 600].
  instance_wait_s: 15
  # PostgreSQL: how often the lock of the instance is checked, s, [0.1, 60]. If the connection broke and
  # another service took the instance meanwhile, this one stops acting and exits 4 at the next check.
  instance_check_s: 1
  # Task to load at start. "" = the task that was active when the service last stopped (if any).
  task: ""
  # If that task was in Action mode, re-enter Action mode at the saved group of each robot.
  resume: true
  # Robot collaborators of a new recording (an authoring "record" command may name others).
  robots: [robot]
  # Rate the recorded clip is resampled to, Hz, [10, 1000].
  clip_rate_hz: 90
  # A MotionFrame point below this confidence, or with all three coordinates 0 (Kinect's "not tracked"),
  # makes the frame untracked (README "Beyond the paper" 17), [0, 1]. 0 = only zero or non-finite points.
  min_confidence: 0.0
  # TriggerScore samples (collaboration/trigger_score: how near the awaited gesture is) per second
  # and robot while a Trigger group is awaited, [0, 100]; 0 = none.
  score_rate_hz: 10
  # Use only MotionFrames whose header.source is this (e.g. "mocap"), if several trackers publish; "" = any.
  source: ""
  # Parameters of the core (README "Parameters and why"; the template length n of DTW is the group's length).
  model:
    a: 0.8                    # threshold coefficient: eps = a * n * spread, (0, 100]
    threshold: relative       # relative (eps = a*n*spread) | absolute (eps = a*n, the paper's)
    confirm: local_min        # local_min | spring
    confirm_s: 0.05           # seconds without improvement before a trigger fires, [0, 2]
    confirm_score_ref: 0      # a candidate with score s < R waits only confirm_s x s / R; 0 = off, else (0, 1]
    min_duration_ratio: 0.4   # reject matches shorter than this x group duration, [0, 1]
    max_duration_ratio: 3.0   # reject matches longer than this x group duration, [1, 100]
    max_speedup: 0            # slope constraint: a match at most R x faster than the group; 0 = off, else [1, 10]
    tail_fraction: 0.2        # end gate over the last fraction of the group, [0, 1] (0 = off)
    tail_factor: 1.0          # end gate limit in units of a*spread, (0, 10]
    spatial_check: 0          # a group with examples fires only on a match within F x its performances' own spread of the nearest, in all 9 coordinates; 0 = off, else (0, 10]
    plane_max_out: 0          # out-of-plane gate: reject a match whose 9-D motion lies this share further outside the group's plane than its authored performances'; 0 = off, else (0, 1]
    expect_max_score: 0       # expected-time acceptance: accept score < S near the authored end time; 0 = off, else (1, 10]
    expect_tolerance: 0.15    # its window, +- this fraction of the authored delay, (0, 0.5]
    expect_cycles: 2          # windows at 1..C authored delays after arming or the last firing, [1, 10]
    monotonic_progress: true  # never report a lower progress than before
    sqrt_exponent: 0.5        # progress normalisation d_i / i^e, [0, 1]
    sync_complete: 0.95       # progress at which a Synchronize/Empty group completes, [0.01, 1]
    lookahead_trigger: true   # watch the next Trigger group during Synchronize/Empty groups
    resample_stream: true     # resample live frames to the clip rate
    max_gap_s: 0.5            # tracking loss: gaps are bridged; one longer than this pauses the task's phase, [0.001, 10]
    gap_policy: bridge        # bridge (interpolate across the gap) | hold (repeat the last tracked frame)
    max_bridge_s: 5.0         # bridge: a longer gap is not interpolated (the stream continues after it), [max_gap_s, 60]
