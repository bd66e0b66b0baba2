# hrc-mocap: motion-capture service (replay adapter).
mocap:
  take: ""          # CSV take (t,head_x..right_z); empty: a generated GhostAR-protocol take
  rate_hz: 90       # publication rate 1..500; the take is resampled to it
  loop: true        # start again at the end
  frame_id: cell    # coordinate frame of the positions
  seed: 1           # seed of the generated take
