// The subcommands of facelab_batch. Each parses its own arguments, prints its own --help, and returns the
// process exit code; errors propagate as facelab::Error to main, which reports them.
#pragma once

#include <string>
#include <vector>

namespace facelab::cli {

// Options that apply to every subcommand (taken out of argv by main before dispatch).
struct GlobalOptions {
  std::string device;  // --device: index, UUID or name substring; empty = $FACELAB_DEVICE / default
};

int run_info(const std::vector<std::string>& args, const GlobalOptions& global);
int run_devices(const std::vector<std::string>& args, const GlobalOptions& global);
int run_rig(const std::vector<std::string>& args, const GlobalOptions& global);
int run_landmarks(const std::vector<std::string>& args, const GlobalOptions& global);
int run_plugins(const std::vector<std::string>& args, const GlobalOptions& global);
int run_synth(const std::vector<std::string>& args, const GlobalOptions& global);
int run_render(const std::vector<std::string>& args, const GlobalOptions& global);
int run_solve(const std::vector<std::string>& args, const GlobalOptions& global);

// Exit codes, documented in --help: farm wrappers branch on them.
constexpr int kExitOk = 0;
constexpr int kExitError = 1;    // the job failed (bad input, device failure): see the log
constexpr int kExitUsage = 2;    // the command line is wrong

}  // namespace facelab::cli
