#include "hoi/grasp_classifier.hpp"

#include <stdexcept>

#include "hrc/ml/metrics.hpp"
#include "hrc/ml/thresholds.hpp"

namespace hrc::vision {

GraspWindowMean parse_window_mean(const std::string& text, const std::string& option) {
  if (text == "logits") return GraspWindowMean::logits;
  if (text == "probs") return GraspWindowMean::probs;
  throw std::invalid_argument(option + " '" + text + "': expected logits or probs");
}

GraspSmoother::GraspSmoother(std::size_t frames, GraspWindowMean mean)
    : frames_(frames == 0 ? 1 : frames), mean_(mean) {}

std::vector<float> GraspSmoother::push(const std::vector<float>& logits) {
  if (!rows_.empty() && rows_.front().size() != logits.size()) rows_.clear();
  rows_.push_back(logits);
  while (rows_.size() > frames_) rows_.pop_front();
  if (mean_ == GraspWindowMean::probs) return ensemble_logits({rows_.begin(), rows_.end()});
  std::vector<float> mean(logits.size(), 0.f);
  for (const auto& r : rows_)
    for (std::size_t c = 0; c < mean.size(); ++c) mean[c] += r[c];
  for (auto& v : mean) v /= static_cast<float>(rows_.size());
  return mean;
}

std::optional<std::string> thresholds_window_mismatch(const LandmarkNetSpec& spec, std::size_t window) {
  if (spec.thresholds.empty() || spec.thresholds_window == window) return std::nullopt;
  const auto n = std::to_string(spec.thresholds_window), w = std::to_string(window);
  return "hoi.window = " + w + " but the model's thresholds were calibrated on the mean logits of " + n +
         " frame(s) (meta.json thresholds_window = " + n + "): its \"none\" answers are not calibrated for this "
         "window; set hoi.window = " + n + " or retrain with hrc-hoi train --calib-window " + w;
}

GraspClassifier GraspClassifier::load(const std::filesystem::path& dir) {
  return GraspClassifier(LandmarkNet::load(dir, kGraspModelFormat));
}

GraspResult GraspClassifier::decide(const std::vector<float>& logits) const {
  GraspResult r;
  const std::size_t k = hrc::ml::argmax(logits);
  r.logit = logits.empty() ? 0.0f : logits[k];
  r.confidence = logits.empty() ? 0.0 : softmax(logits)[k];
  r.object = hrc::ml::apply_thresholds(logits, net_.spec().thresholds);
  if (r.object) r.name = net_.spec().classes[*r.object];
  return r;
}

GraspTracker::GraspTracker(const GraspClassifier& classifier, std::size_t window, GraspWindowMean mean)
    : classifier_(&classifier), smoother_(window, mean), norm_(classifier.net().norm_state()) {}

GraspResult GraspTracker::push(const HandLandmarks& normalised) {
  const auto& net = classifier_->net();
  const auto logits = net.normalises() ? net.logits({normalised}, norm_).front() : net.logits({normalised}).front();
  return classifier_->decide(smoother_.push(logits));  // a 1-frame logits window passes the row through
}

GraspResult GraspClassifier::classify(const HandLandmarks& normalised) const {
  return decide(net_.logits({normalised}).front());
}

std::optional<GraspResult> GraspClassifier::classify(const RawFrame& frame) const {
  const auto h = select_right_hand(frame);
  if (!h) return std::nullopt;
  return classify(normalise_hand(frame.hands[*h].image));
}

}  // namespace hrc::vision
