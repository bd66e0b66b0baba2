// hrc-vision: grasped-object anticipation and hand gestures from MediaPipe landmarks; publishes
// perception/grasped_object and perception/gesture. See ../README.md.
#include "vision_node.hpp"

int main(int argc, char** argv) {
  namespace svc = hrc::service;
  auto status = std::make_shared<hrc::vision::StartupStatus>();
  const int rc = svc::run(argc, argv, std::make_unique<hrc::vision::VisionNode>(status));
  // The base maps a failed hook to 1; an unusable model is a missing dependency (docs/launch.md).
  return rc == svc::exit_code::kRuntimeFailure && status->dependency_unavailable
             ? svc::exit_code::kDependencyUnavailable
             : rc;
}
