#include "hoi/grasp_stream.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include "hrc/ml/metrics.hpp"
#include "hrc/ml/thresholds.hpp"

namespace hrc::vision {

std::vector<Recording> split_recordings(const std::vector<std::string>& recording_of_frame) {
  std::vector<Recording> recs;
  for (std::size_t i = 0; i < recording_of_frame.size(); ++i) {
    if (i == 0 || recording_of_frame[i] != recording_of_frame[i - 1]) recs.push_back({i, i});
    recs.back().end = i + 1;
  }
  return recs;
}

std::vector<GraspWindow> parse_windows(const std::string& text, const std::string& option, std::size_t max_frames) {
  std::vector<GraspWindow> out;
  std::set<std::string> seen;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = std::min(text.find(',', start), text.size());
    const auto item = text.substr(start, comma - start);
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument(option + " '" + text + "': '" + item + "' " + why + "; expected window lengths 1.." +
                                   std::to_string(max_frames) + " (frames) or e<alpha> with 0 < alpha <= 1 "
                                   "(exponential), comma-separated (e.g. 1,5,10,e0.1)");
    };
    GraspWindow w;
    try {
      w = parse_window(item, option, max_frames);
    } catch (const std::invalid_argument&) {
      throw bad("is not a window");
    }
    if (!seen.insert(w.name()).second) throw bad("is given twice");
    out.push_back(w);
    start = comma + 1;
  }
  return out;
}

std::vector<std::size_t> shuffled_order(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  return order;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

void StreamStats::add(const StreamStats& o) {
  frames += o.frames;
  argmax_correct += o.argmax_correct;
  thresholded_correct += o.thresholded_correct;
  switches += o.switches;
  argmax_latency.insert(argmax_latency.end(), o.argmax_latency.begin(), o.argmax_latency.end());
  thresholded_latency.insert(thresholded_latency.end(), o.thresholded_latency.begin(), o.thresholded_latency.end());
  argmax_never += o.argmax_never;
  thresholded_never += o.thresholded_never;
}

StreamStats play_stream(const std::vector<std::vector<float>>& logits, const std::vector<int>& label,
                        const std::vector<Recording>& recs, const std::vector<std::size_t>& order,
                        const GraspWindow& window, const std::vector<float>& thresholds, bool reset_each_recording,
                        GraspWindowMean mean_of) {
  StreamStats s;
  GraspSmoother smoother(window, mean_of);
  int previous = -1;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Recording& r = recs.at(order[k]);
    if (r.begin >= r.end) continue;
    if (reset_each_recording) smoother.reset();
    const int truth = label.at(r.begin);
    if (truth < 0) throw std::invalid_argument("play_stream: a played recording has an unknown-object frame");
    const bool is_switch = k > 0 && truth != previous;
    std::optional<std::size_t> hit_argmax, hit_thresh;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (label.at(i) != truth) throw std::invalid_argument("play_stream: labels change within a recording");
      const auto mean = smoother.push(logits.at(i));
      const auto want = static_cast<std::size_t>(truth);
      const bool ok_argmax = hrc::ml::argmax(mean) == want;
      const auto answer = hrc::ml::apply_thresholds(mean, thresholds);
      const bool ok_thresh = answer && *answer == want;
      ++s.frames;
      s.argmax_correct += ok_argmax ? 1 : 0;
      s.thresholded_correct += ok_thresh ? 1 : 0;
      if (ok_argmax && !hit_argmax) hit_argmax = i - r.begin;
      if (ok_thresh && !hit_thresh) hit_thresh = i - r.begin;
    }
    if (is_switch) {
      ++s.switches;
      if (hit_argmax) {
        s.argmax_latency.push_back(double(*hit_argmax));
      } else {
        ++s.argmax_never;
      }
      if (hit_thresh) {
        s.thresholded_latency.push_back(double(*hit_thresh));
      } else {
        ++s.thresholded_never;
      }
    }
    previous = truth;
  }
  return s;
}

}  // namespace hrc::vision
