/// hrc-collab-record (`hrc collab record`): the operator's motion, as the tracker publishes it, into
/// a take CSV that the evaluation, `tasks author` and the mocap replay read. Rows are written as
/// frames arrive and flushed twice a second, so a recorder that is killed keeps nearly all of it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "cli_support.hpp"
#include "core/take_recorder.hpp"
#include "core/tracked_frame.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/perception.hpp"

namespace {

namespace hc = hrc::collaboration;
using namespace std::chrono_literals;
constexpr const char* kTool = "hrc-collab-record";
constexpr const char* kTopic = "perception/motion_frame";

constexpr const char* kUsage =
    "usage: hrc collab record --out FILE [--duration S] [--frames N] [--wait S] [--source NAME]\n"
    "                         [--min-confidence C] [--force]\n"
    "Records the operator's motion as the tracker publishes it (perception/motion_frame) into a take\n"
    "CSV, the format that 'hrc collab eval', 'hrc collab tasks author' and the mocap service's replay\n"
    "(mocap.take) read: t,head_x,head_y,head_z,left_x,...,right_z in seconds and metres. t is a frame's\n"
    "stamp, from the first frame recorded. A frame with a point below the confidence, all zero or not\n"
    "finite is written untracked (nine empty cells), as the collaboration service treats it. Rows are\n"
    "written as frames come and flushed every 0.5 s: a recorder that is killed keeps all but the last\n"
    "half second; Ctrl-C ends the take cleanly. Progress goes to stderr every 5 s.\n"
    "To evaluate with the take or author a task from it, label its groups (JSON {\"groups\": [...]}, as\n"
    "'hrc collab eval --help' shows).\n"
    "options:\n"
    "  --out FILE            the take CSV (required); an existing file is kept unless --force\n"
    "  --duration S          stop after S seconds of frames, (0, 86400]; default: until Ctrl-C\n"
    "  --frames N            stop after N frames, [1, 100000000]\n"
    "  --wait S              give up when no frame has come after S seconds, [1, 3600] (default 10)\n"
    "  --source NAME         only the frames of this tracker (header.source, e.g. mocap), as the\n"
    "                        service's collaboration.source; default: every tracker's\n"
    "  --min-confidence C    a point below C is untracked, [0, 1] (default 0, the service's default)\n"
    "  --force               overwrite FILE\n"
    "environment: HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE, HRC_DDS_PROFILE, as for every hrc tool\n"
    "exit codes: 0 done, 1 no frame came or FILE cannot be written, 2 bad usage, 3 DDS unavailable\n";

double seconds(const hrc_common::msg::Time& t) { return t.sec + t.nanosec * 1e-9; }

std::string summary(const std::string& file, const hc::RecordingCounts& c) {
  char line[256];
  const double rate = c.duration_s > 0 ? (c.frames - 1) / c.duration_s : 0.0;
  std::snprintf(line, sizeof line, "%s: %zu frames, %.2f s (%.1f Hz), %zu untracked, %zu lost, %zu out of order",
                file.c_str(), c.frames, c.duration_s, rate, c.untracked, c.lost, c.out_of_order);
  return line;
}

/// The recording, fed from the DDS thread and flushed from the main thread.
class Recording {
 public:
  Recording(std::ofstream& out, std::string source, double min_confidence, double duration_s, long long max_frames)
      : out_(out), recorder_(out), source_(std::move(source)), min_confidence_(min_confidence),
        duration_s_(duration_s), max_frames_(max_frames) {}

  void on_frame(const hrc_perception::msg::MotionFrame& m) {
    if (!source_.empty() && m.header.source != source_) return;
    const auto point = [](const hrc_perception::msg::TrackedPoint& p) {
      return hc::TrackedPosition{p.position.x, p.position.y, p.position.z, p.confidence};
    };
    const hc::Vec9 v = hc::frame_from_points({point(m.head), point(m.left_hand), point(m.right_hand)}, min_confidence_);
    std::lock_guard<std::mutex> lock(m_);
    if (done_locked()) return;
    const double stamp = seconds(m.header.stamp);
    if (recorder_.counts().frames > 0 && duration_s_ > 0 && stamp - first_stamp_ > duration_s_ + 1e-9) {
      full_ = true;
      return;
    }
    if (recorder_.add(stamp, v, m.frame_seq) && recorder_.counts().frames == 1) first_stamp_ = stamp;
    if (max_frames_ > 0 && static_cast<long long>(recorder_.counts().frames) >= max_frames_) full_ = true;
  }

  void stop() {
    std::lock_guard<std::mutex> lock(m_);
    full_ = true;
  }
  bool done() {
    std::lock_guard<std::mutex> lock(m_);
    return done_locked();
  }
  /// Writes what is buffered to the file; false once a write failed.
  bool flush() {
    std::lock_guard<std::mutex> lock(m_);
    out_.flush();
    return static_cast<bool>(out_);
  }
  hc::RecordingCounts counts() {
    std::lock_guard<std::mutex> lock(m_);
    return recorder_.counts();
  }

 private:
  bool done_locked() const { return full_ || !recorder_.good(); }

  std::ofstream& out_;
  std::mutex m_;
  hc::TakeRecorder recorder_;
  std::string source_;
  double min_confidence_, duration_s_;
  long long max_frames_;
  double first_stamp_{0.0};
  bool full_{false};
};

}  // namespace

int main(int argc, char** argv) {
  namespace cli = hrc::cli;
  auto a = cli::parse_args(argc, argv, 1,
                           {{"out", true}, {"duration", true}, {"frames", true}, {"wait", true}, {"source", true},
                            {"min-confidence", true}, {"force", false}});
  if (!a) return cli::usage_error(kTool, a.error().message);
  if (a->has("help")) {
    std::cout << kUsage;
    return cli::kOk;
  }
  if (!a->positional.empty()) return cli::usage_error(kTool, "unexpected argument '" + a->positional[0] + "'");
  const auto out_file = a->get("out");
  if (!out_file || out_file->empty()) return cli::usage_error(kTool, "--out FILE is required: where the take goes");
  const auto duration = a->get_double("duration", 0.0, 0.0, 86400.0);
  if (!duration) return cli::usage_error(kTool, duration.error().message);
  if (a->has("duration") && *duration <= 0) return cli::usage_error(kTool, "--duration must be in (0, 86400] seconds");
  const auto frames = a->get_int("frames", 0, 1, 100'000'000);
  if (!frames) return cli::usage_error(kTool, frames.error().message);
  const auto wait = a->get_double("wait", 10.0, 1.0, 3600.0);
  if (!wait) return cli::usage_error(kTool, wait.error().message);
  const auto min_conf = a->get_double("min-confidence", 0.0, 0.0, 1.0);
  if (!min_conf) return cli::usage_error(kTool, min_conf.error().message);
  std::error_code ec;
  if (std::filesystem::exists(*out_file, ec) && !a->has("force"))
    return cli::usage_error(kTool, *out_file + " exists; it is kept (--force overwrites it)");

  int code = cli::kOk;
  auto part = cli::make_participant(kTool, code);
  if (!part) return code;
  std::ofstream out(*out_file, std::ios::trunc);
  if (!out) {
    std::cerr << kTool << ": cannot write " << *out_file << "\n";
    return cli::kFailure;
  }
  cli::install_stop_signals();
  Recording rec(out, a->get("source").value_or(""), *min_conf, *duration, *frames);
  auto sub = part->create_subscriber<hrc_perception::msg::MotionFrame>(
      kTopic, hrc::comm::qos::sensor_stream(),
      [&](const hrc_perception::msg::MotionFrame& m, const hrc::comm::SampleInfo&) { rec.on_frame(m); });
  if (!sub) {
    std::cerr << kTool << ": cannot subscribe to " << kTopic << ": " << sub.error().message << "\n";
    return cli::kUnavailable;
  }
  std::cerr << kTool << ": recording " << cli::dds_topic_name(kTopic, part->config().ns) << " on domain "
            << part->config().domain_id << " into " << *out_file << " (Ctrl-C to stop)" << std::endl;

  const auto start = std::chrono::steady_clock::now();
  auto next_flush = start + 500ms, next_report = start + 5s;
  bool ok = true;
  while (!cli::stop_requested() && !rec.done()) {
    std::this_thread::sleep_for(20ms);
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_flush) {
      ok = rec.flush();
      if (!ok) break;
      next_flush = now + 500ms;
    }
    if (now >= next_report) {
      std::cerr << kTool << ": " << summary(*out_file, rec.counts()) << std::endl;
      next_report = now + 5s;
    }
    if (rec.counts().frames == 0 && now - start >= std::chrono::duration<double>(*wait)) break;
  }
  rec.stop();  // frames that still arrive are not written while the file is closed
  ok = rec.flush() && ok;
  const auto c = rec.counts();
  out.close();
  if (!ok || !out) {
    std::cerr << kTool << ": writing " << *out_file << " failed after " << c.frames << " frames (disk full?)\n";
    return cli::kFailure;
  }
  if (c.frames == 0) {
    std::cerr << kTool << ": no frame on " << cli::dds_topic_name(kTopic, part->config().ns)
              << (a->get("source") ? " from source '" + *a->get("source") + "'" : std::string())
              << " within " << *wait << " s: is the tracker (e.g. hrc-mocap) running on domain "
              << part->config().domain_id << "? Nothing recorded; " << *out_file << " removed\n";
    std::filesystem::remove(*out_file, ec);
    return cli::kFailure;
  }
  std::cerr << kTool << ": recorded " << summary(*out_file, c) << std::endl;
  return cli::kOk;
}
