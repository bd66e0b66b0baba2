#include "netns_pair.hpp"

#include <unistd.h>

#include <cstdlib>

namespace hrc::testing {

namespace {
int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }
}  // namespace

std::unique_ptr<NetnsPair> NetnsPair::create(std::string& why) {
  if (geteuid() != 0 || sh("ip netns list") != 0) {
    why = "needs root and iproute2 (ip netns)";
    return nullptr;
  }
  std::unique_ptr<NetnsPair> p(new NetnsPair());
  const int id = static_cast<int>(getpid() % 200) + 20;
  const std::string suffix = std::to_string(getpid());
  p->a_ = "hrc_h1_" + suffix;
  p->b_ = "hrc_h2_" + suffix;
  p->ip_a_ = "10.77." + std::to_string(id) + ".1";
  p->ip_b_ = "10.77." + std::to_string(id) + ".2";
  p->veth_a_ = "hv1_" + suffix;
  p->veth_b_ = "hv2_" + suffix;
  const std::string script =
      "set -e; ip netns add " + p->a_ + "; ip netns add " + p->b_ + ";" + "ip link add " + p->veth_a_ +
      " type veth peer name " + p->veth_b_ + ";" + "ip link set " + p->veth_a_ + " netns " + p->a_ + "; ip link set " +
      p->veth_b_ + " netns " + p->b_ + ";" + "ip -n " + p->a_ + " addr add " + p->ip_a_ + "/24 dev " + p->veth_a_ +
      "; ip -n " + p->b_ + " addr add " + p->ip_b_ + "/24 dev " + p->veth_b_ + ";" + "ip -n " + p->a_ +
      " link set lo up; ip -n " + p->b_ + " link set lo up;" + "ip -n " + p->a_ + " link set " + p->veth_a_ +
      " up; ip -n " + p->b_ + " link set " + p->veth_b_ + " up";
  if (sh("bash -c '" + script + "'") != 0) {
    why = "could not create the test namespaces";
    return nullptr;  // the destructor removes what was made
  }
  return p;
}

NetnsPair::~NetnsPair() {
  if (!a_.empty()) sh("ip netns del " + a_);
  if (!b_.empty()) sh("ip netns del " + b_);
}

bool NetnsPair::set_link(bool up) const {
  return sh("ip -n " + a_ + " link set " + veth_a_ + (up ? " up" : " down")) == 0;
}

}  // namespace hrc::testing
