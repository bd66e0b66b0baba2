// hrc-collaboration: the collaboration service (GhostAR authoring + Action mode over DDS).
//
//   hrc-collaboration [--config services/collaboration/config/default.yaml] [--set collaboration.task=assembly]
//
// Topics, QoS, configuration and persistence: services/collaboration/README.md, "The service".
#include <memory>

#include "collaboration_node.hpp"

int main(int argc, char** argv) {
  return hrc::service::run(argc, argv, std::make_unique<hrc::collaboration::CollaborationNode>());
}
