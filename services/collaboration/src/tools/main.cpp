/// hrc-collab: evaluation tool of the GhostAR collaboration model and its task store (no DDS).
#include <cstring>
#include <iostream>
#include <string>

#include "tools/cli_common.hpp"
#include "tools/commands.hpp"

namespace {

constexpr const char* kUsage =
    "usage: hrc-collab <command> [options]\n"
    "commands:\n"
    "  eval            author from take A, act with take B, report trigger/progress metrics\n"
    "  eval-msrc12     same metrics on the MSRC-12 head+hands data set (real Kinect)\n"
    "  generate        write generated GhostAR-protocol takes (CSV + labels JSON)\n"
    "  eval-generated  generate takes, then evaluate all author/act pairs per user\n"
    "  eval-background how often each trigger of a task fires on a recording of the cell's ordinary\n"
    "                  work (spurious robot starts per minute)\n"
    "  tasks           list, show, export, import, author, copy or remove the stored authored tasks\n"
    "over DDS (programs of their own):\n"
    "  record          the tracker's frames (perception/motion_frame) into a take CSV, to label,\n"
    "                  evaluate, author from or replay (hrc collab record, hrc-collab-record)\n"
    "  cmd             one authoring command and its answer (hrc collab cmd, hrc-collab-cmd)\n"
    "  watch           what the service does: groups, progress, trigger scores, firings\n"
    "                  (hrc collab watch, hrc-collab-watch)\n"
    "Run 'hrc-collab <command> --help' (or 'hrc collab <command> --help') for the options of a command.\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace hrc::collaboration::cli;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    (argc < 2 ? std::cerr : std::cout) << kUsage;
    return argc < 2 ? kExitUsage : kExitOk;
  }
  const std::string cmd = argv[1];
  if (cmd == "eval") return cmd_eval(argc, argv);
  if (cmd == "eval-msrc12") return cmd_eval_msrc12(argc, argv);
  if (cmd == "generate") return cmd_generate(argc, argv);
  if (cmd == "eval-generated") return cmd_eval_generated(argc, argv);
  if (cmd == "eval-background") return cmd_eval_background(argc, argv);
  if (cmd == "tasks") return cmd_tasks(argc, argv);
  if (cmd == "cmd" || cmd == "watch" || cmd == "record") {  // DDS clients: kept out of this DDS-free tool
    std::cerr << "error: '" << cmd << "' talks over DDS: run 'hrc collab " << cmd << "' (hrc-collab-" << cmd
              << ")\n";
    return kExitUsage;
  }
  std::cerr << "error: unknown command '" << cmd << "'\n" << kUsage;
  return kExitUsage;
}
