#include "hoi/grasp_dataset.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "hoi/hand_preprocess.hpp"

namespace hrc::vision {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

GraspSet load_grasp_dir(const std::filesystem::path& dir, const std::vector<std::string>& classes,
                        const std::vector<std::string>& negatives, const std::vector<int>& sessions) {
  if (!std::filesystem::is_directory(dir)) throw std::runtime_error("data directory '" + dir.string() + "' does not exist");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  GraspSet set;
  for (const auto& f : files) {
    const auto parts = split_list([&] { auto s = f.stem().string(); std::replace(s.begin(), s.end(), '_', ','); return s; }());
    if (parts.size() != 3) continue;
    const int session = std::atoi(parts[2].c_str());
    if (!sessions.empty() && std::find(sessions.begin(), sessions.end(), session) == sessions.end()) continue;
    int label = -2;
    if (auto it = std::find(classes.begin(), classes.end(), parts[0]); it != classes.end()) {
      label = static_cast<int>(it - classes.begin());
    } else if (std::find(negatives.begin(), negatives.end(), parts[0]) != negatives.end()) {
      label = -1;
    }
    if (label == -2) continue;
    for (const auto& h : load_preprocessed(f)) {
      set.x.push_back(h);
      set.label.push_back(label);
      set.object.push_back(parts[0]);
      set.group.push_back(parts[1] + "_" + parts[2]);
    }
  }
  if (set.x.empty()) throw std::runtime_error("no matching grasp files in '" + dir.string() + "'");
  return set;
}

}  // namespace hrc::vision
