// bench-nn: microseconds per sample of the policy's forward pass and of its
// gradient (policy_gradient: forward + backward) at batch 1 and a large batch,
// for float and double; median over repeats of wall time and of the thread's
// CPU time (robust when other work shares the cores). `--out FILE` writes the
// table as CSV. backward_us times policy_backward on its own (each call after
// an untimed forward pass), so it is never a difference of two medians.

// GCC 12 reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512
// packet code (GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/core/atomic_file.hpp"
#include "salsa/nn/policy.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// One row of the table.
struct Row {
  std::string scalar;
  long batch = 0;
  double forward_us = 0.0;       // [us] wall time per sample, median
  double gradient_us = 0.0;      // [us] wall time per sample, median (forward + backward)
  double backward_us = 0.0;      // [us] wall time per sample of the backward pass alone, median
  double forward_cpu_us = 0.0;   // [us] thread CPU time per sample, median
  double gradient_cpu_us = 0.0;  // [us] thread CPU time per sample, median
};

// Wall and thread-CPU medians of one measurement.
struct Timing {
  double wall_us = 0.0;  // [us] per sample
  double cpu_us = 0.0;   // [us] per sample: excludes time the thread waited for a core
};

// CPU time consumed by the calling thread [us].
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Median of the samples (copied: sorts its own vector).
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median over `repeats` of the per-sample time of `calls` runs of f on `batch` samples.
template <typename F>
Timing time_per_sample_us(F&& f, long batch, int calls, int repeats) {
  f();  // warm-up: caches, workspace growth
  std::vector<double> wall, cpu;
  const double samples = static_cast<double>(calls) * static_cast<double>(batch);
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_us();
    for (int c = 0; c < calls; ++c) f();
    cpu.push_back((thread_cpu_us() - c0) / samples);
    wall.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / samples);
  }
  return {median(wall), median(cpu)};
}

// Median over `repeats` of the per-sample time of `calls` runs of timed(), each
// after an untimed setup() (the backward pass after its forward pass).
template <typename Setup, typename F>
Timing time_after_setup_us(Setup&& setup, F&& timed, long batch, int calls, int repeats) {
  setup();
  timed();  // warm-up
  std::vector<double> wall, cpu;
  const double samples = static_cast<double>(calls) * static_cast<double>(batch);
  for (int r = 0; r < repeats; ++r) {
    double wall_us = 0.0, cpu_us = 0.0;
    for (int c = 0; c < calls; ++c) {
      setup();
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_us();
      timed();
      cpu_us += thread_cpu_us() - c0;
      wall_us += std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    }
    wall.push_back(wall_us / samples);
    cpu.push_back(cpu_us / samples);
  }
  return {median(wall), median(cpu)};
}

// Forward and gradient timings of the default (3 x 256) policy for scalar S.
template <typename S>
Row measure(const salsa::Policy& policy, long batch, int repeats, const char* name) {
  using Mat = Eigen::MatrixX<S>;
  using Vec = Eigen::VectorX<S>;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto draw = [&](Eigen::Index r, Eigen::Index c) {
    Mat m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<S>(u(rng));
    return m;
  };
  const Vec params = salsa::init_params<S>(policy, 1);
  const Mat obs = draw(policy.obs_size(), batch), actions = draw(policy.action_size(), batch);
  const Vec weights = draw(batch, 1).col(0);
  Vec grad(policy.num_params());
  salsa::PolicyWorkspace<S> ws(policy, batch);
  // About 0.2 s per repeat set at batch 1, a few calls at the large batch.
  const int calls = batch == 1 ? 2000 : 3;
  Row row;
  row.scalar = name;
  row.batch = batch;
  const Vec o = obs.col(0);
  const Timing forward =
      batch == 1
          ? time_per_sample_us([&] { salsa::forward_policy(policy, params, o, ws); }, batch, calls, repeats)
          : time_per_sample_us([&] { salsa::forward_policy_batch(policy, params, obs, ws); }, batch, calls,
                               repeats);
  const Timing gradient = time_per_sample_us(
      [&] { salsa::policy_gradient(policy, params, obs, actions, weights, S(0.01), ws, grad); }, batch, calls,
      repeats);
  const Timing backward = time_after_setup_us(
      [&] { salsa::forward_policy_batch(policy, params, obs, ws); },
      [&] { salsa::policy_backward(policy, params, obs, actions, weights, S(0.01), ws, grad); }, batch, calls,
      repeats);
  row.forward_us = forward.wall_us;
  row.gradient_us = gradient.wall_us;
  row.backward_us = backward.wall_us;
  row.forward_cpu_us = forward.cpu_us;
  row.gradient_cpu_us = gradient.cpu_us;
  return row;
}

// The table on stdout.
void print_table(const std::vector<Row>& rows, const salsa::Policy& policy) {
  std::printf("policy %s, %ld parameters; us per sample, median\n", policy.shape().c_str(),
              static_cast<long>(policy.num_params()));
  std::printf("%-7s %6s %11s %12s %12s %15s %16s\n", "scalar", "batch", "forward_us", "backward_us",
              "gradient_us", "forward_cpu_us", "gradient_cpu_us");
  for (const Row& r : rows)
    std::printf("%-7s %6ld %11.3f %12.3f %12.3f %15.3f %16.3f\n", r.scalar.c_str(), r.batch, r.forward_us,
                r.backward_us, r.gradient_us, r.forward_cpu_us, r.gradient_cpu_us);
}

// The same rows as CSV, written to path.tmp and renamed.
void write_csv(const std::vector<Row>& rows, const std::string& path) {
  salsa::write_file_atomically(path, [&](std::ostream& out) {
    out << "scalar,batch,forward_us,backward_us,gradient_us,forward_cpu_us,gradient_cpu_us\n";
    for (const Row& r : rows)
      out << r.scalar << ',' << r.batch << ',' << r.forward_us << ',' << r.backward_us << ',' << r.gradient_us
          << ',' << r.forward_cpu_us << ',' << r.gradient_cpu_us << '\n';
  });
}

}  // namespace

int main(int argc, char** argv) {
  cxxopts::Options cli("bench-nn", "Policy forward/backward microseconds per sample");
  // clang-format off
  cli.add_options()("out", "also write the table as CSV to FILE", cxxopts::value<std::string>())(
      "repeats", "timed repeats per figure (median)", cxxopts::value<int>()->default_value("15"))(
      "batch", "the large batch", cxxopts::value<long>()->default_value("6000"))(
      "eigen-threads", "threads Eigen may use inside one product (1: per-core cost)",
      cxxopts::value<int>()->default_value("1"))(
      "only", "run only this batch size (0: both)", cxxopts::value<long>()->default_value("0"))(
      "h,help", "this help");
  // clang-format on
  try {
    const auto args = cli.parse(argc, argv);
    if (args.count("help")) {
      std::cout << cli.help() << '\n';
      return 0;
    }
    const int repeats = std::max(1, args["repeats"].as<int>());
    const long large = std::max(2L, args["batch"].as<long>());
    // The salsa_core target builds with OpenMP, so Eigen would split large
    // products across threads; the rollout engine runs one policy per thread.
    Eigen::setNbThreads(std::max(1, args["eigen-threads"].as<int>()));
    const salsa::Policy policy{salsa::PolicyOptions{}};
    std::vector<Row> rows;
    const long only = args["only"].as<long>();
    for (const long batch : {1L, large}) {
      if (only != 0 && batch != only) continue;
      rows.push_back(measure<float>(policy, batch, repeats, "float"));
      rows.push_back(measure<double>(policy, batch, repeats, "double"));
    }
    std::printf("Eigen threads per product: %d\n", Eigen::nbThreads());
    print_table(rows, policy);
    if (args.count("out")) write_csv(rows, args["out"].as<std::string>());
  } catch (const std::exception& e) {
    std::cerr << "bench-nn: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
