#pragma once
/// @file seam.hpp
/// The small virtual interface between the typed facade and a vendor backend (eCAL's CDataWriterBase,
/// cyclonedds-cxx's delegates). One implementation per vendor lives in common/comm/backends/.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "hrc/comm/detail/type_ops.hpp"
#include "hrc/comm/qos.hpp"
#include "hrc/comm/result.hpp"
#include "hrc/comm/status.hpp"

namespace hrc::comm::detail {

/// Untyped writer: the sample pointer is an object of the topic's type (see TypeOps).
class Writer {
 public:
  virtual ~Writer() = default;
  virtual Status write(const void* sample) = 0;
  virtual Status dispose(const void* sample) = 0;
  virtual std::int32_t matched_count() const = 0;
  /// Blocks until every matched reliable reader acknowledged all samples, or the timeout passes.
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;
};

/// Called with each valid sample, on a vendor thread, with an object of the topic's type.
using DataCallback = std::function<void(const void* sample, const SampleInfo& info)>;

/// Untyped reader. Data is delivered through the callback when one was given, otherwise by take().
class Reader {
 public:
  virtual ~Reader() = default;
  /// Takes the next valid sample into `sample`; false when there is none.
  virtual bool take(void* sample, SampleInfo& info) = 0;
  virtual std::int32_t matched_count() const = 0;
};

/// One participant of one vendor.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual Result<std::unique_ptr<Writer>> create_writer(const std::string& topic, const TypeOps& type,
                                                        const Qos& qos, PublisherListener listener) = 0;
  virtual Result<std::unique_ptr<Reader>> create_reader(const std::string& topic, const TypeOps& type,
                                                        const Qos& qos, DataCallback on_data,
                                                        SubscriberListener listener) = 0;
  virtual Guid guid() const = 0;
  /// The vendor's participant handle where another part of common/ must act on the same participant
  /// (Cyclone DDS: its dds_entity_t; 0 for a vendor without one).
  virtual std::int64_t native_participant() const { return 0; }
};

}  // namespace hrc::comm::detail
