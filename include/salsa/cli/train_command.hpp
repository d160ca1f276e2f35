// `salsa train` as a function of its trainer registry: the command line,
// config.json, the progress line, checkpoints, --resume and SIGINT for any
// trainer of `registry` (trainer_registry.hpp). The `salsa` binary passes
// builtin_trainers(); a program that adds a trainer passes its own registry
// and gets the same command (examples/custom_trainer).
#pragma once

#include <string>
#include <vector>

#include "salsa/train/trainer_registry.hpp"

namespace salsa::cli {

// Runs `salsa train ARGS` (argv[0] is the command's name) with the trainers of
// `registry`; returns the exit code (0, or 130 / 143 when interrupted by SIGINT /
// SIGTERM, after a checkpoint). Throws
// std::runtime_error for bad input (a UsageError: exit code 2) or a failed run.
int run_train(int argc, char** argv, const TrainerRegistry& registry);

// Every long option name `salsa train` accepts with `registry` (the command's,
// every trainer's and the common ones): the option table the sweep and ablate
// configs and salsa-bench check their train options against.
std::vector<std::string> train_option_names(const TrainerRegistry& registry);

}  // namespace salsa::cli
