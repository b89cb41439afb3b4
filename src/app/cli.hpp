#pragma once
namespace flockbox {
/// Entry point of the `flockbox` command (run, render, reproduce, sweep). Returns the exit code.
int run_cli(int argc, char** argv);
}  // namespace flockbox
