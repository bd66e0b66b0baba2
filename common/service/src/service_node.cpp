#include "hrc/service/service_node.hpp"

#include <cstdio>
#include <fstream>

namespace hrc::service {

const char* to_string(State s) {
  switch (s) {
    case State::Unconfigured: return "unconfigured";
    case State::Inactive: return "inactive";
    case State::Active: return "active";
    case State::Degraded: return "degraded";
    case State::Finalized: return "finalized";
    case State::Error: return "error";
    case State::Standby: return "standby";
  }
  return "?";
}

ServiceNode::ServiceNode(std::string name) : name_(std::move(name)), log_(name_) {}
ServiceNode::~ServiceNode() = default;

comm::Participant& ServiceNode::participant() {
  if (!participant_) throw LogicError("ServiceNode::participant() called before configuration");
  return *participant_;
}

void ServiceNode::report_error(const std::string& message) {
  ++errors_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_error_ = message.substr(0, 255);
  }
  HRC_LOG_ERROR(log_, "{}", message);
}

void ServiceNode::fail(const std::string& reason, Failure kind) {
  report_error(reason);
  if (!failed_.load()) failure_ = kind;
  failed_ = true;
}

int ServiceNode::failure_exit_code() const {
  if (!failed_.load()) return exit_code::kOk;
  return failure_.load() == Failure::Conflict ? exit_code::kConflict : exit_code::kRuntimeFailure;
}

void ServiceNode::set_degraded(bool degraded, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (degraded == degraded_) return;
  degraded_ = degraded;
  if (degraded) HRC_LOG_WARN(log_, "degraded: {}", reason);
  else HRC_LOG_INFO(log_, "recovered{}{}", reason.empty() ? "" : ": ", reason);
}

void ServiceNode::require(std::string what, std::function<bool()> ready) {
  std::lock_guard<std::mutex> lock(mutex_);
  requirements_.emplace_back(std::move(what), std::move(ready));
}

ServiceNode::Counters ServiceNode::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {samples_in_.load(), samples_out_.load(), samples_dropped_.load(), errors_.load(), last_error_};
}

std::array<std::uint8_t, 16> service_id(const std::string& name) {
  // Two FNV-1a 64-bit hashes with different offsets: stable, well spread, no dependency.
  auto fnv = [&](std::uint64_t h) {
    for (unsigned char c : name) {
      h ^= c;
      h *= 0x100000001b3ULL;
    }
    return h;
  };
  const std::uint64_t a = fnv(0xcbf29ce484222325ULL), b = fnv(0x84222325cbf29ce4ULL);
  std::array<std::uint8_t, 16> id{};
  for (int i = 0; i < 8; ++i) {
    id[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(a >> (8 * i));
    id[static_cast<std::size_t>(8 + i)] = static_cast<std::uint8_t>(b >> (8 * i));
  }
  return id;
}

}  // namespace hrc::service
