// hrc-force-torque: classifies contact primitives (PULL/PUSH/SHAKE/TWIST) from robot/wrench while the
// supervisor arms it, and publishes them on perception/contact_primitive. See ../README.md.
#include "force_torque_node.hpp"

int main(int argc, char** argv) {
  namespace svc = hrc::service;
  auto status = std::make_shared<hrc::force_torque::StartupStatus>();
  const int rc = svc::run(argc, argv, std::make_unique<hrc::force_torque::ForceTorqueNode>(status));
  // The base maps a failed hook to 1; an unusable model is a missing dependency (docs/launch.md).
  return rc == svc::exit_code::kRuntimeFailure && status->dependency_unavailable
             ? svc::exit_code::kDependencyUnavailable
             : rc;
}
