// `salsa <command> [options]`: dispatches to the commands; no model logic here.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
  bool on_ranks;  // runs under mpirun -np R > 1 (docs/scale-out.md); the others refuse it
};

const Command kCommands[] = {
    {"simulate", "pedestrian-pedestrian scenarios of the CEI model (MODEL 4)", salsa::cli::run_simulate,
     true},
    {"evaluate", "a robot meets the CEI pedestrian: the evaluation protocol (MODEL 7)",
     salsa::cli::run_evaluate, true},
    {"train", "trains a robot policy on the MODEL 7 curriculum: REINFORCE or gradient-free search",
     salsa::cli::run_train, true},
    {"sweep", "grid or random search over train options: train + evaluate per point, ranked",
     salsa::cli::run_sweep, true},
    {"ablate", "reward ablations: each term off or rescaled, against the unablated baseline",
     salsa::cli::run_ablate, true},
    {"stats", "statistics across evaluations: Kruskal-Wallis and Dunn per metric (MODEL 7)",
     salsa::cli::run_stats, false},
    {"fidelity", "replan backends against IPOPT: salsa and collision rates, intervals, tests",
     salsa::cli::run_fidelity, false},
    {"reproduce", "the paper's result: train, evaluate, statistics, figures, report",
     salsa::cli::run_reproduce, false},
    {"replay", "one self-contained HTML page that animates --trace-detail episodes", salsa::cli::run_replay,
     false},
};

void print_usage(std::FILE* to) {
  std::fprintf(to,
               "salsa %s: teach a robot to pass a CEI pedestrian without the sidewalk salsa\n\n"
               "usage: salsa <command> [options]   (salsa <command> --help for its options)\n\n"
               "commands:\n",
               SALSA_VERSION);
  for (const auto& c : kCommands) std::fprintf(to, "  %-10s %s\n", c.name, c.summary);
}

// Runs the command named by argv[1]; its exit code.
int run_command(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("salsa %s\n", SALSA_VERSION);
    return 0;
  }
  const std::string name = argv[1];
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    if (!c.on_ranks && salsa::mpi::size() > 1) {
      if (salsa::mpi::is_root())
        std::fprintf(
            stderr,
            "salsa %s: error: this command runs in one process, not on %d MPI ranks; start it without "
            "mpirun (docs/scale-out.md)\n",
            c.name, salsa::mpi::size());
      return 2;
    }
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const salsa::cli::UsageError& e) {  // the same on every rank: rank 0 says it
      if (salsa::mpi::is_root()) std::fprintf(stderr, "salsa %s: error: %s\n", c.name, e.what());
      return 2;
    } catch (const std::exception& e) {  // under MPI each rank says it, with its rank
      std::fprintf(salsa::mpi::error_stream(), "salsa%s %s: failed: %s\n", salsa::mpi::rank_tag().c_str(),
                   c.name, e.what());
      return 1;
    }
  }
  std::string valid;
  for (const auto& c : kCommands) valid += std::string(valid.empty() ? "" : ", ") + c.name;
  std::fprintf(stderr, "salsa: error: unknown command '%s'; valid: %s (see 'salsa --help')\n", name.c_str(),
               valid.c_str());
  return 2;
}

}  // namespace

// MPI starts here when the build has it and mpirun (or srun) started the process.
int main(int argc, char** argv) {
  const salsa::mpi::Session mpi_session(&argc, &argv);
  return salsa::mpi::finish(run_command(argc, argv));
}
