# The default cell on one machine: every service a process, DDS on loopback only.
# Start it with:  tools/hrc launch deploy/cells/default.yaml   (or tools/hrc demo)
name: default-cell
dds: cyclonedds          # default vendor; any service may choose the other one
domain_id: 0
namespace: hrc
profile: localhost
services:
  - name: mocap          # head + two hands at 90 Hz (replays a generated take)
    executable: hrc-mocap
    config: services/mocap/config/default.yaml
    dds: fastdds         # a mixed-vendor cell: mocap on Fast DDS, the rest on Cyclone DDS
    restart: on-failure
    max_restarts: 5
    period_s: 60
  - name: collaboration  # GhostAR DTW model: triggers and synchronize progress
    executable: hrc-collaboration
    restart: on-failure
    max_restarts: 5
    period_s: 60
  - name: force_torque   # contact primitives PULL/PUSH/SHAKE/TWIST (armed by the supervisor)
    executable: hrc-force-torque
    restart: on-failure
    max_restarts: 5
    period_s: 60
  - name: vision         # grasped object and hand gestures from landmarks
    executable: hrc-vision
    restart: on-failure
    max_restarts: 5
    period_s: 60
