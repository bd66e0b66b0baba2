#pragma once
/// @file commands.hpp
/// hrc-collab subcommands. Each returns the process exit code.

namespace hrc::collaboration::cli {

int cmd_eval(int argc, char** argv);
int cmd_eval_msrc12(int argc, char** argv);
int cmd_generate(int argc, char** argv);
int cmd_eval_generated(int argc, char** argv);
int cmd_tasks(int argc, char** argv);
int cmd_eval_background(int argc, char** argv);

}  // namespace hrc::collaboration::cli
