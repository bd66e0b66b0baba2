#pragma once
/// @file request_reply.hpp
/// Request/reply over two topics, `<service>/request` and `<service>/reply`, for IDL types that carry the
/// envelopes of idl/system.idl: a request has `request` (RequestHeader: request_id, client_id) and a reply
/// has `reply` (ReplyHeader: the same ids, a CallStatus and a message).
///
///   auto server = Server<PlanRequest, PlanResult>::create(part, "planner/plan", [](const PlanRequest& r) {...});
///   auto client = Client<PlanRequest, PlanResult>::create(part, "planner/plan");
///   client->wait_for_service(2s);
///   Result<PlanResult> rep = client->call(req, 1s);
///
/// Delivery: a client resends an unanswered request every `resend` period until its timeout (a volatile
/// request written before the server's reader matched is otherwise lost: mixed-vendor matching is
/// one-sided for up to ~1 s). The server executes each (client_id, request_id) once and answers a
/// resent request from its cache of recent replies: at-most-once execution, at-least-once delivery.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "hrc/comm/wait.hpp"

#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"

namespace hrc::comm {

template <class Req>
concept RequestType = DdsType<Req> && requires(Req r) {
  r.request.request_id;
  r.request.client_id;
};
template <class Rep>
concept ReplyType = DdsType<Rep> && requires(Rep r) {
  r.reply.request_id;
  r.reply.client_id;
  r.reply.status;
  r.reply.message;
};

/// QoS of both topics: reliable, volatile, keep last 100, the default liveliness lease.
inline Qos request_reply_qos() { return qos::event(); }

template <RequestType Req, ReplyType Rep>
class Server {
 public:
  using Handler = std::function<Rep(const Req&)>;
  static constexpr std::size_t kReplyCache = 256;  ///< recent replies kept to answer resent requests

  /// The handler runs on the DDS listener thread; an exception becomes a CALL_FAILED reply with its what().
  static Result<std::unique_ptr<Server>> create(Participant& p, std::string_view service, Handler handler) {
    auto s = std::unique_ptr<Server>(new Server(std::move(handler)));
    auto rep = p.create_publisher<Rep>(std::string(service) + "/reply", request_reply_qos());
    if (!rep) return rep.error();
    s->replies_ = std::make_unique<Publisher<Rep>>(std::move(*rep));
    Server* self = s.get();
    auto req = p.create_subscriber<Req>(std::string(service) + "/request", request_reply_qos(),
                                        [self](const Req& r, const SampleInfo&) { self->on_request(r); });
    if (!req) return req.error();
    s->requests_ = std::make_unique<Subscriber<Req>>(std::move(*req));
    return s;
  }

  /// Requests executed so far (a resent request that was answered from the cache does not count).
  std::uint64_t executed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return executed_;
  }

 private:
  using Key = std::pair<Guid, std::uint64_t>;
  explicit Server(Handler h) : handler_(std::move(h)) {}

  void on_request(const Req& r) {
    const Key key{r.request.client_id, r.request.request_id};
    Rep rep{};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = cache_.find(key); it != cache_.end()) {
        rep = it->second;
      } else {
        try {
          rep = handler_(r);
          rep.reply.status = decltype(rep.reply.status)::CALL_EXECUTED;
        } catch (const std::exception& e) {
          rep = Rep{};
          rep.reply.status = decltype(rep.reply.status)::CALL_FAILED;
          rep.reply.message = std::string(e.what()).substr(0, 256);
        }
        rep.reply.request_id = r.request.request_id;
        rep.reply.client_id = r.request.client_id;
        ++executed_;
        cache_.emplace(key, rep);
        order_.push_back(key);
        if (order_.size() > kReplyCache) {
          cache_.erase(order_.front());
          order_.pop_front();
        }
      }
    }
    (void)replies_->publish(rep);
  }

  Handler handler_;
  std::unique_ptr<Publisher<Rep>> replies_;
  std::unique_ptr<Subscriber<Req>> requests_;
  mutable std::mutex mutex_;
  std::map<Key, Rep> cache_;
  std::deque<Key> order_;
  std::uint64_t executed_{0};
};

template <RequestType Req, ReplyType Rep>
class Client {
 public:
  static Result<std::unique_ptr<Client>> create(Participant& p, std::string_view service) {
    auto c = std::unique_ptr<Client>(new Client(p.guid()));
    auto req = p.create_publisher<Req>(std::string(service) + "/request", request_reply_qos());
    if (!req) return req.error();
    c->requests_ = std::make_unique<Publisher<Req>>(std::move(*req));
    Client* self = c.get();
    auto rep = p.create_subscriber<Rep>(std::string(service) + "/reply", request_reply_qos(),
                                        [self](const Rep& r, const SampleInfo&) { self->on_reply(r); });
    if (!rep) return rep.error();
    c->replies_ = std::make_unique<Subscriber<Rep>>(std::move(*rep));
    c->service_ = std::string(service);
    return c;
  }

  /// True once a server's request reader and reply writer are both matched.
  bool wait_for_service(std::chrono::nanoseconds timeout) const {
    return wait_until([&] { return requests_->matched_count() > 0 && replies_->matched_count() > 0; }, timeout);
  }

  /// Sends `req` (its request header is filled in here) and waits for the matching reply; one call at a
  /// time per client (concurrent callers queue). Errors: Timeout (no reply in time, naming the service),
  /// Unavailable (a CALL_FAILED reply, with its message).
  Result<Rep> call(Req req, std::chrono::nanoseconds timeout,
                   std::chrono::nanoseconds resend = std::chrono::milliseconds(200)) {
    std::lock_guard<std::mutex> one_call(call_mutex_);
    std::unique_lock<std::mutex> lock(mutex_);
    req.request.client_id = id_;
    req.request.request_id = ++last_id_;
    const std::uint64_t id = req.request.request_id;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      lock.unlock();
      if (auto st = requests_->publish(req); !st) return st.error();
      lock.lock();
      const auto next = std::min(deadline, std::chrono::steady_clock::now() + resend);
      if (cv_.wait_until(lock, next, [&] { return replies_by_id_.count(id) > 0; })) break;
      if (std::chrono::steady_clock::now() >= deadline) {
        return make_error(ErrorCode::Timeout, "service " + service_ + ": no reply to request " + std::to_string(id) +
                                                  " within " + std::to_string(timeout.count() / 1'000'000) + " ms");
      }
    }
    Rep rep = std::move(replies_by_id_[id]);
    replies_by_id_.erase(id);
    if (rep.reply.status != decltype(rep.reply.status)::CALL_EXECUTED) {
      return make_error(ErrorCode::Unavailable, "service " + service_ + " failed request " + std::to_string(id) +
                                                    ": " + rep.reply.message);
    }
    return rep;
  }

 private:
  explicit Client(Guid id) : id_(id) {}

  void on_reply(const Rep& r) {
    if (r.reply.client_id != id_) return;  // another client's reply
    std::lock_guard<std::mutex> lock(mutex_);
    if (r.reply.request_id != last_id_) return;  // a late duplicate of an earlier call
    replies_by_id_[r.reply.request_id] = r;
    cv_.notify_all();
  }

  Guid id_;
  std::string service_;
  std::unique_ptr<Publisher<Req>> requests_;
  std::unique_ptr<Subscriber<Rep>> replies_;
  std::mutex call_mutex_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t last_id_{0};
  std::map<std::uint64_t, Rep> replies_by_id_;
};

}  // namespace hrc::comm
