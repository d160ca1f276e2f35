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

// Parses and validates `salsa train ARGS` (args without the program name) as
// run_train would with builtin_trainers(), trainer construction included, and
// writes nothing; throws UsageError with run_train's message when it would be refused.
void check_train_args(const std::vector<std::string>& args);

}  // namespace salsa::cli
