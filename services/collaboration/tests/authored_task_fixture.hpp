#pragma once
// An authored task for persistence tests: a generated take's clip with two robots ("arm" with a
// robot action on its first group, "cam"), acting at groups 3 and 0.
#include <gtest/gtest.h>

#include "core/authored_task.hpp"
#include "core/take_generator.hpp"

namespace hrc::collaboration::testing {

inline AuthoredTask make_task() {
  GeneratorConfig g;
  g.users = 1;
  g.takes_per_user = 2;
  auto take = generate_takes(g).value()[0][0];
  AuthoredTask t;
  t.name = "assembly";
  t.clip = take.clip;
  t.robots.push_back(sequence_from_labels(t.clip, take.labels, "arm").value());
  t.robots.push_back(sequence_from_labels(t.clip, take.labels, "cam").value());
  RobotClip rc;
  rc.command = "pick_red";
  rc.t = {0.0, 0.5, 1.0};
  rc.q = {Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), Eigen::VectorXd::Constant(3, 2.0)};
  EXPECT_TRUE(t.robots[0].assign_action(0, rc, t.clip.rate_hz));
  t.current_group = {3, 0};
  return t;
}

}  // namespace hrc::collaboration::testing
