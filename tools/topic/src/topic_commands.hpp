#pragma once
/// @file topic_commands.hpp
/// The subcommands of hrc-topic; each returns the process exit code (cli::ExitCode).
#include "cli_support.hpp"

namespace hrc::cli {

int topic_list(const Args& args);
int topic_echo(const Args& args);
int topic_hz(const Args& args);
int topic_pub(const Args& args);

/// "--qos sensor|state|event|command"; absent: best effort, volatile, keep last 100, which matches any writer.
Result<comm::Qos> qos_option(const Args& args, const comm::Qos& fallback);

}  // namespace hrc::cli
