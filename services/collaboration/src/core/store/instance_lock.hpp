#pragma once
/// @file instance_lock.hpp
/// One acting service per scope of a task store. Two services with the same
/// `collaboration.instance` on one database (the cell started twice, a container started again
/// while the old one still runs, two cells configured alike on a shared server) would overwrite
/// each other's position and both command the robot. The second one is refused, with who holds
/// the scope.
///
/// The lock belongs to the process, so a crash frees it at once: on SQLite an open-file-description
/// lock on one byte of `<database>-instances`; on PostgreSQL a session advisory lock, with the
/// server's TCP keepalives set so that a holder whose machine vanished loses it within about 11 s.
/// Who holds each scope is written in the table `instance_holders(scope, holder, since)`.

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/result.hpp"

namespace hrc::collaboration::store {

class InstanceLock {
 public:
  struct Options {
    double wait_s{0.0};           ///< wait this long for a holder to end before giving up
    double check_period_s{1.0};   ///< PostgreSQL: how often the lock's session is checked
    /// Called once when the scope is held by another and the lock waits for it (the holder's text).
    std::function<void(const std::string&)> on_wait;
  };

  /// Takes the scope, or fails with ErrorCode::Conflict naming the holder (pid, host, since).
  static Result<std::unique_ptr<InstanceLock>> acquire(const std::string& location, const std::string& scope,
                                                       const Options& options);
  /// Who holds `scope` now (a running service), or nullopt when no one does. Takes nothing: for
  /// tools that must not write where a running service acts.
  static Result<std::optional<std::string>> holder_of(const std::string& location, const std::string& scope);
  virtual ~InstanceLock() = default;

  /// "" while the scope is held. Else why it was lost: on PostgreSQL, the connection to the server
  /// broke and another service took the scope before this one could take it back.
  virtual std::string lost() const = 0;
  /// This process as it is written in instance_holders: "pid 123 on host cell-pc".
  static std::string this_holder();

 protected:
  InstanceLock() = default;
};

}  // namespace hrc::collaboration::store
