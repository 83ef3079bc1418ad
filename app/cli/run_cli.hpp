#pragma once
// The robot computer's commands (run, ctl, version and the bench tools), shared by the full
// `strider` command line and `strider-robot`.
#include <cstdio>
#include <string_view>

#include "strider/app/cli.hpp"

namespace strider::app {

bool is_help(std::string_view a);
int usage_error(std::FILE* err, const char* cmd, const std::string& what);
bool parse_double(const char* s, double& out);
bool parse_u64(const char* s, std::uint64_t& out);

int cmd_run(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
            const CliSignals& signals);
int cmd_version(int argc, const char* const* argv, std::FILE* out, std::FILE* err);
// One of the robot's commands; `handled` false when `cmd` is none of them.
int robot_command(std::string_view cmd, int argc, const char* const* argv, std::FILE* out,
                  std::FILE* err, const CliSignals& signals, bool& handled);

}  // namespace strider::app
