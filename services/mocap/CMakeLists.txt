# Motion capture: head + two hands (9-D) at 90 Hz. The core replays recorded takes (pure); the node
# publishes perception/motion_frame. The take format is the collaboration model's (services/collaboration).
hrc_add_core(mocap SOURCES src/core/replay.cpp LINK hrc::collaboration_core)
hrc_add_test(test_mocap_replay SOURCES tests/test_mocap_replay.cpp LINK hrc::mocap_core)
if(TARGET hrc::comm)
  hrc_add_tool(hrc-mocap SOURCES src/main.cpp src/mocap_node.cpp LINK hrc::mocap_core hrc::service)
endif()
