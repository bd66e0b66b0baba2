#pragma once
/// @file dataset.hpp
/// Loading of the LARCC contact-primitive data: labelled windows (CSV) and continuous recordings (JSON).

#include <filesystem>
#include <string>
#include <vector>

#include "contact/contact_types.hpp"

namespace hrc::force_torque {

/// One labelled window: steps x kChannels values, row-major (time, channel).
struct LabelledWindow {
  std::string user;          ///< file stem, e.g. "Mar"
  std::size_t label{0};      ///< index into contact_class_names()
  std::size_t steps{0};
  std::vector<float> data;   ///< steps * kChannels
};

/// Reads one CSV (window,step,t,j0..j5,fx,fy,fz,mx,my,mz,label). Throws std::runtime_error naming
/// the file and line on malformed input.
[[nodiscard]] std::vector<LabelledWindow> load_windows_csv(const std::filesystem::path& file);

/// Reads and concatenates several CSV files.
[[nodiscard]] std::vector<LabelledWindow> load_windows(const std::vector<std::filesystem::path>& files);

/// A continuous recording: time stamps (s) and sensor samples.
struct Recording {
  std::string name;
  std::vector<double> t;
  std::vector<SensorSample> samples;
};

/// Reads a continuous recording JSON (dict of lists: timestamp, j0..j5, fx..mz).
[[nodiscard]] Recording load_recording_json(const std::filesystem::path& file);

/// Linear interpolation of a recording onto a uniform grid at rate_hz.
[[nodiscard]] Recording resample(const Recording& rec, double rate_hz);

}  // namespace hrc::force_torque
