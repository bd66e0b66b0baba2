#include "hoi/grasp_classifier.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hrc/ml/metrics.hpp"
#include "hrc/ml/thresholds.hpp"

namespace hrc::vision {

GraspWindowMean parse_window_mean(const std::string& text, const std::string& option) {
  if (text == "logits") return GraspWindowMean::logits;
  if (text == "probs") return GraspWindowMean::probs;
  throw std::invalid_argument(option + " '" + text + "': expected logits or probs");
}

GraspWindow GraspWindow::exponential(double alpha) {
  if (!(alpha > 0.0 && alpha <= 1.0)) throw std::invalid_argument("exponential window alpha " + std::to_string(alpha) + ": expected 0 < alpha <= 1");
  GraspWindow w;
  w.alpha = alpha;
  return w;
}

std::string GraspWindow::name() const {
  if (!is_exponential()) return std::to_string(frames);
  std::ostringstream out;
  out << 'e' << alpha;
  return out.str();
}

GraspWindow parse_window(const std::string& text, const std::string& option, std::size_t max_frames) {
  const auto bad = [&] {
    return std::invalid_argument(option + " '" + text + "': expected a window length 1.." + std::to_string(max_frames) +
                                 " (frames) or e<alpha> with 0 < alpha <= 1 (exponential, e.g. e0.1)");
  };
  const bool exp = !text.empty() && text.front() == 'e';
  const std::string number = exp ? text.substr(1) : text;
  if (number.empty() || number.find_first_not_of(exp ? "0123456789.eE-+" : "0123456789") != std::string::npos) throw bad();
  std::size_t used = 0;
  try {
    if (exp) {
      const double a = std::stod(number, &used);
      if (used != number.size() || !(a > 0.0 && a <= 1.0)) throw bad();
      return GraspWindow::exponential(a);
    }
    const unsigned long long n = std::stoull(number, &used);
    if (used != number.size() || n < 1 || n > max_frames) throw bad();
    return GraspWindow(static_cast<std::size_t>(n));
  } catch (const std::invalid_argument&) {
    throw bad();
  } catch (const std::out_of_range&) {
    throw bad();
  }
}

GraspSmoother::GraspSmoother(GraspWindow window, GraspWindowMean mean) : window_(window), mean_(mean) {}

std::vector<float> GraspSmoother::push(const std::vector<float>& logits) {
  if (window_.is_exponential()) return push_exponential(logits);
  if (!rows_.empty() && rows_.front().size() != logits.size()) rows_.clear();
  rows_.push_back(logits);
  while (rows_.size() > window_.frames) rows_.pop_front();
  if (mean_ == GraspWindowMean::probs) return ensemble_logits({rows_.begin(), rows_.end()});
  std::vector<float> mean(logits.size(), 0.f);
  for (const auto& r : rows_)
    for (std::size_t c = 0; c < mean.size(); ++c) mean[c] += r[c];
  for (auto& v : mean) v /= static_cast<float>(rows_.size());
  return mean;
}

std::vector<float> GraspSmoother::push_exponential(const std::vector<float>& logits) {
  const bool probs = mean_ == GraspWindowMean::probs;
  std::vector<double> x(logits.begin(), logits.end());
  if (probs) {
    const auto p = softmax(logits);
    x.assign(p.begin(), p.end());
  }
  if (ema_.size() != x.size()) {
    ema_ = x;  // the first frame (or a new class count) starts the mean
  } else {
    for (std::size_t c = 0; c < x.size(); ++c) ema_[c] += window_.alpha * (x[c] - ema_[c]);
  }
  std::vector<float> out(ema_.size());
  for (std::size_t c = 0; c < out.size(); ++c) out[c] = static_cast<float>(probs ? std::log(ema_[c]) : ema_[c]);
  return out;
}

GraspWindow thresholds_window(const LandmarkNetSpec& spec) {
  return spec.thresholds_window_alpha > 0.0 ? GraspWindow::exponential(spec.thresholds_window_alpha)
                                            : GraspWindow(spec.thresholds_window);
}

std::optional<std::string> thresholds_window_mismatch(const LandmarkNetSpec& spec, const GraspWindow& window) {
  const GraspWindow calibrated = thresholds_window(spec);
  if (spec.thresholds.empty() || calibrated == window) return std::nullopt;
  const auto text = [](const GraspWindow& w, const char* box, const char* exp) {
    std::ostringstream out;
    if (w.is_exponential()) out << exp << " = " << w.alpha; else out << box << " = " << w.frames;
    return out.str();
  };
  return text(window, "hoi.window", "hoi.window_alpha") + " but the model's thresholds were calibrated on another window (meta.json " +
         text(calibrated, "thresholds_window", "thresholds_window_alpha") + "): its \"none\" answers are not calibrated for this "
         "window; set " + text(calibrated, "hoi.window", "hoi.window_alpha") + " or retrain with hrc-hoi train --calib-window " +
         window.name();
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

GraspTracker::GraspTracker(const GraspClassifier& classifier, GraspWindow window, GraspWindowMean mean)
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
