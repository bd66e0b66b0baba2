/// hrc-collab-tasks: `hrc-collab tasks` on its own, without the evaluation tool's learned
/// representation (libtorch) and plotting libraries, so that it starts in milliseconds instead of
/// half a second (scripts and `hrc collab tasks` call it often).
#include <string>
#include <vector>

#include "tools/commands.hpp"

int main(int argc, char** argv) {
  std::vector<char*> args{argv[0], const_cast<char*>("tasks")};
  args.insert(args.end(), argv + 1, argv + argc);
  args.push_back(nullptr);
  return hrc::collaboration::cli::cmd_tasks(static_cast<int>(args.size() - 1), args.data());
}
