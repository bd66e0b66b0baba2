#pragma once
/// @file grasp_dataset.hpp
/// The grasping-patterns data set: preprocessed `<object>_<person>_<session>.json` files.

#include <filesystem>
#include <string>
#include <vector>

#include "landmark_net.hpp"

namespace hrc::vision {

/// Frames of the selected files, with their labels and origin.
struct GraspSet {
  std::vector<HandLandmarks> x;
  std::vector<int> label;            ///< index into the requested classes, -1 for a negative object
  std::vector<std::string> object;   ///< object name of each frame
  std::vector<std::string> group;    ///< "<person>_<session>" of each frame
};

/// Loads every `<object>_<person>_<session>.json` in dir whose session is in sessions (empty = all)
/// and whose object is in classes (label = index) or in negatives (label = -1).
[[nodiscard]] GraspSet load_grasp_dir(const std::filesystem::path& dir, const std::vector<std::string>& classes,
                                      const std::vector<std::string>& negatives, const std::vector<int>& sessions);

/// Splits "a,b,c" into {"a","b","c"}.
[[nodiscard]] std::vector<std::string> split_list(const std::string& s);

}  // namespace hrc::vision
