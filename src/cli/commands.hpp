// The commands of the `salsa` binary; each returns the process exit code and
// throws UsageError for bad input.
#pragma once

#include "salsa/cli/train_command.hpp"

namespace salsa::cli {

int run_simulate(int argc, char** argv);
int run_evaluate(int argc, char** argv);
int run_train(int argc, char** argv);  // with builtin_trainers()
int run_sweep(int argc, char** argv);
int run_ablate(int argc, char** argv);
int run_stats(int argc, char** argv);
int run_fidelity(int argc, char** argv);
int run_reproduce(int argc, char** argv);
int run_replay(int argc, char** argv);

}  // namespace salsa::cli
