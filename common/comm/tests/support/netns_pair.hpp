#pragma once
// Test support: two "machines", simulated: two network namespaces joined by a veth pair, each with
// only lo and its veth end up, addresses 10.77.N.1 and 10.77.N.2 inside them only. Nothing reaches
// the host's interfaces. Needs root and iproute2; removed with the object.
#include <memory>
#include <string>

namespace hrc::testing {

class NetnsPair {
 public:
  /// Creates the pair; nullptr with the reason in `why` (not root, no `ip netns`, ...).
  static std::unique_ptr<NetnsPair> create(std::string& why);
  ~NetnsPair();
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& ip_a() const { return ip_a_; }
  const std::string& ip_b() const { return ip_b_; }
  /// Takes host a's end of the link down or up again: a partition as host b sees it (its end keeps
  /// its address and route, so what it sends is lost, not refused).
  bool set_link(bool up) const;

 private:
  NetnsPair() = default;
  std::string a_, b_, ip_a_, ip_b_, veth_a_, veth_b_;
};

}  // namespace hrc::testing
