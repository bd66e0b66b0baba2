#include "contact/contact_classifier.hpp"

#include <cmath>

#include "contact/contact_model.hpp"
#include "hrc/ml/metrics.hpp"

namespace hrc::force_torque {

ContactClassifier::ContactClassifier(TriggerConfig cfg, std::size_t window, WindowClassifier classify)
    : cfg_(cfg), window_(window), classify_(std::move(classify)), offset_sum_(12, 0.0) {}

ContactClassifier::ContactClassifier(TriggerConfig cfg, const ContactModel& model)
    : ContactClassifier(cfg, model.spec().window,
                        [&model](const std::vector<float>& w) { return model.predict({w}).front(); }) {}

void ContactClassifier::armed(bool on) {
  state_ = on ? State::AcquiringOffset : State::Disarmed;
  std::fill(offset_sum_.begin(), offset_sum_.end(), 0.0);
  count_ = 0;
  pending_.clear();
}

SensorSample ContactClassifier::relative(const SensorSample& s) const {
  SensorSample d{};
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = s[i] - offset_[i];
  return d;
}

bool ContactClassifier::above(const SensorSample& d, double ratio) const {
  const double f = std::sqrt(d[6] * d[6] + d[7] * d[7] + d[8] * d[8]);
  const double m = std::sqrt(d[9] * d[9] + d[10] * d[10] + d[11] * d[11]);
  return f > ratio * cfg_.force_threshold || m > ratio * cfg_.torque_threshold;
}

ContactPrimitive ContactClassifier::classify_window() {
  std::vector<float> w;
  w.reserve(window_ * kChannels);
  const double t0 = pending_.front().first;
  for (std::size_t i = 0; i < window_; ++i) {
    w.push_back(static_cast<float>(pending_[i].first - t0));
    w.insert(w.end(), pending_[i].second.begin(), pending_[i].second.end());
  }
  ContactPrimitive p;
  p.probs = classify_(w);
  const std::size_t k = ml::argmax(p.probs);
  p.type = static_cast<ContactType>(k);
  p.confidence = p.probs.empty() ? 0.0 : p.probs[k];
  p.onset_time = t0;
  return p;
}

std::optional<ContactPrimitive> ContactClassifier::push(double t, const SensorSample& sample) {
  switch (state_) {
    case State::Disarmed:
      return std::nullopt;
    case State::AcquiringOffset:
      for (std::size_t i = 0; i < sample.size(); ++i) offset_sum_[i] += sample[i];
      if (++count_ >= cfg_.offset_samples) {
        for (std::size_t i = 0; i < sample.size(); ++i) {
          offset_[i] = static_cast<float>(offset_sum_[i] / static_cast<double>(count_));
        }
        state_ = State::Idle;
      }
      return std::nullopt;
    case State::Idle: {
      const SensorSample d = relative(sample);
      if (!above(d, 1.0)) {
        pending_.clear();
        const auto a = static_cast<float>(cfg_.drift_alpha);
        for (std::size_t i = 0; i < sample.size(); ++i) offset_[i] = (1 - a) * offset_[i] + a * sample[i];
        return std::nullopt;
      }
      pending_.emplace_back(t, d);
      if (pending_.size() >= cfg_.sustain_samples) state_ = State::Collecting;
      break;
    }
    case State::Collecting:
      pending_.emplace_back(t, relative(sample));
      break;
    case State::Refractory:
      if (++count_ >= cfg_.refractory_samples && !above(relative(sample), cfg_.release_ratio)) {
        state_ = State::Idle;
      }
      return std::nullopt;
  }
  if (state_ == State::Collecting && pending_.size() >= window_) {
    ContactPrimitive p = classify_window();
    pending_.clear();
    count_ = 0;
    state_ = State::Refractory;
    return p;
  }
  return std::nullopt;
}

}  // namespace hrc::force_torque
