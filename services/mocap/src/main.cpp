// hrc-mocap: publishes perception/motion_frame (head + two hands, 9-D) at 90 Hz.
#include "hrc/service/service_node.hpp"
#include "mocap_node.hpp"

int main(int argc, char** argv) { return hrc::service::run(argc, argv, std::make_unique<hrc::mocap::MocapNode>()); }
