#include "salsa/core/mpi.hpp"

#include <atomic>
#include <climits>
#include <cstdio>
#include <chrono>
#include <cstdlib>
#include <thread>

#include <unistd.h>

#ifdef SALSA_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: Open MPI's C++ bindings warn under -Wextra
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

// Every call below goes to the PMPI_ entry points: the sequential MUMPS that
// IPOPT links (libdmumps_seq, libmumps_common_seq) defines its own dummy
// MPI_Init, MPI_Comm_rank and MPI_Finalize, which the dynamic linker would
// otherwise pick before libmpi's (every rank would be rank 0, and MPI_Finalize
// a no-op). Nothing defines PMPI_ but libmpi.

namespace salsa::mpi {

namespace {

// The traffic counters: process-wide like MPI_COMM_WORLD itself, the one
// state this layer keeps (collectives run on the main thread only).
struct Counters {
  std::atomic<std::uint64_t> sent{0}, received{0}, collectives{0}, loops{0};
  std::FILE* error = nullptr;  // this rank's own stderr once Session silenced it
  std::atomic<int> solo{0};    // SoloScope depth: > 0 acts as one rank of one
};
Counters& counters() {
  static Counters c;  // NOLINT: the process's MPI traffic, as global as MPI is
  return c;
}

#ifdef SALSA_HAVE_MPI
// True when an MPI launcher started this process (Open MPI, MPICH/Hydra, Slurm PMI/PMIx).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

// True once MPI_Init ran and MPI_Finalize did not.
bool active() {
  int init = 0, fin = 0;
  PMPI_Initialized(&init);
  PMPI_Finalized(&fin);
  return init != 0 && fin == 0;
}

// Throws when an MPI call failed (the communicator returns errors, see Session).
void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  PMPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string("MPI: ") + what + " failed on rank " + std::to_string(rank()) + ": " +
                           std::string(text, static_cast<std::size_t>(len)));
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef SALSA_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Session::Session(int* argc, char*** argv) {
#ifdef SALSA_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  // SERIALIZED: for_each_dynamic's thread on rank 0 calls MPI while the main thread does not.
  PMPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
  initialised_ = true;
  if (rank() == 0) return;
  const int own_stderr = dup(2);
  if (own_stderr >= 0) counters().error = fdopen(own_stderr, "w");
  if (std::freopen("/dev/null", "w", stdout) == nullptr || std::freopen("/dev/null", "w", stderr) == nullptr)
    fail_job("salsa" + rank_tag() + ": cannot silence the output of this rank (/dev/null)", 1);
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef SALSA_HAVE_MPI
  if (initialised_ && active()) PMPI_Finalize();
#endif
}

int rank() {
#ifdef SALSA_HAVE_MPI
  if (counters().solo.load() > 0 || !active()) return 0;
  int r = 0;
  PMPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
#else
  return 0;
#endif
}

int size() {
#ifdef SALSA_HAVE_MPI
  if (counters().solo.load() > 0 || !active()) return 1;
  int n = 1;
  PMPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
#else
  return 1;
#endif
}

std::vector<std::vector<char>> all_gather(std::span<const char> mine) {
  const int n = size();
  if (n == 1) return {std::vector<char>(mine.begin(), mine.end())};
#ifdef SALSA_HAVE_MPI
  if (mine.size() > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error("MPI: rank " + std::to_string(rank()) + " has " + std::to_string(mine.size()) +
                             " bytes to gather, more than one message holds (2^31 - 1); use fewer episodes "
                             "per call or more ranks");
  int my_count = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(n)), offsets(static_cast<std::size_t>(n));
  check(PMPI_Allgather(&my_count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  long long total = 0;
  for (int r = 0; r < n; ++r) {
    offsets[r] = static_cast<int>(total);
    total += counts[r];
  }
  if (total > INT_MAX)
    throw std::runtime_error("MPI: " + std::to_string(total) +
                             " bytes to gather in one call, more than one message holds (2^31 - 1)");
  std::vector<char> all(static_cast<std::size_t>(total));
  check(PMPI_Allgatherv(mine.data(), my_count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE,
                        MPI_COMM_WORLD),
        "MPI_Allgatherv");
  Counters& c = counters();
  c.sent += (static_cast<std::uint64_t>(my_count) + sizeof(int)) * static_cast<std::uint64_t>(n - 1);
  c.received +=
      static_cast<std::uint64_t>(total - my_count) + sizeof(int) * static_cast<std::uint64_t>(n - 1);
  ++c.collectives;
  std::vector<std::vector<char>> out(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) out[r].assign(all.begin() + offsets[r], all.begin() + offsets[r] + counts[r]);
  return out;
#else
  return {};
#endif
}

void broadcast(std::vector<char>& bytes, int root) {
  const int n = size();
  if (n == 1) return;
#ifdef SALSA_HAVE_MPI
  unsigned long long count = bytes.size();
  check(PMPI_Bcast(&count, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD), "MPI_Bcast");
  if (count > static_cast<unsigned long long>(INT_MAX))
    throw std::runtime_error("MPI: " + std::to_string(count) +
                             " bytes to broadcast, more than one message holds");
  bytes.resize(count);
  check(PMPI_Bcast(bytes.data(), static_cast<int>(count), MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
  Counters& c = counters();
  if (rank() == root) c.sent += (count + sizeof count) * static_cast<std::uint64_t>(n - 1);
  else c.received += count + sizeof count;
  ++c.collectives;
#else
  (void)bytes;
  (void)root;
#endif
}

bool any_rank(bool flag) {
  if (size() == 1) return flag;
  const char mine = flag ? 1 : 0;
  for (const std::vector<char>& b : all_gather(std::span<const char>(&mine, 1)))
    if (!b.empty() && b[0] != 0) return true;
  return false;
}

void abort_job(int code) {
#ifdef SALSA_HAVE_MPI
  std::fflush(stdout);
  std::fflush(stderr);
  std::fflush(error_stream());
  if (active() && size() > 1) PMPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

std::FILE* error_stream() {
  std::FILE* f = counters().error;
  return f != nullptr ? f : stderr;
}

void fail_job(const std::string& message, int code) {
  std::fprintf(error_stream(), "%s\n", message.c_str());
  std::fflush(error_stream());
  abort_job(code);
}

std::string rank_tag() {
  const int n = size();
  return n == 1 ? std::string() : " [rank " + std::to_string(rank()) + " of " + std::to_string(n) + "]";
}

SoloScope::SoloScope() { ++counters().solo; }

SoloScope::~SoloScope() { --counters().solo; }

namespace {

#ifdef SALSA_HAVE_MPI
constexpr int kAskTag = 7101;   // a rank asks rank 0 for an index
constexpr int kGiveTag = 7102;  // rank 0 answers: the index, or -1 when none is left

// Rank 0's thread that answers the other ranks until each was told -1; it polls
// (MPI_Test, then 2 ms asleep) so that it leaves rank 0's core to the runs.
void serve_indices(int count, int ranks, std::atomic<int>& next) {
  int finished = 0;
  while (finished < ranks - 1) {
    int ask = 0, done = 0;
    MPI_Request request;
    MPI_Status status;
    PMPI_Irecv(&ask, 1, MPI_INT, MPI_ANY_SOURCE, kAskTag, MPI_COMM_WORLD, &request);
    while (PMPI_Test(&request, &done, &status), done == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    int give = next.fetch_add(1);
    if (give >= count) {
      give = -1;
      ++finished;
    }
    PMPI_Send(&give, 1, MPI_INT, status.MPI_SOURCE, kGiveTag, MPI_COMM_WORLD);
    Counters& c = counters();
    c.sent += sizeof give;
    c.received += sizeof ask;
    c.collectives += 1;
  }
}

// The next index for a rank other than 0 (-1: none left).
int ask_for_index() {
  int ask = 1, give = -1;
  PMPI_Send(&ask, 1, MPI_INT, 0, kAskTag, MPI_COMM_WORLD);
  PMPI_Recv(&give, 1, MPI_INT, 0, kGiveTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  Counters& c = counters();
  c.sent += sizeof ask;
  c.received += sizeof give;
  c.collectives += 1;
  return give;
}
#endif

}  // namespace

void for_each_dynamic(int count, const std::function<void(int)>& run) {
  const int ranks = size();
  if (ranks == 1) {
    for (int i = 0; i < count; ++i) run(i);
    return;
  }
#ifdef SALSA_HAVE_MPI
  if (rank() == 0) {
    std::atomic<int> next{0};
    std::thread server(serve_indices, count, ranks, std::ref(next));
    try {
      for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
        const SoloScope solo;
        run(i);
      }
    } catch (...) {
      server.detach();  // the job ends (fail_job in main): the thread goes with it
      throw;
    }
    server.join();
  } else {
    for (int i = ask_for_index(); i >= 0; i = ask_for_index()) {
      const SoloScope solo;
      run(i);
    }
  }
  check(PMPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
#endif
}

int finish(int code) {
  const char* show = std::getenv("SALSA_MPI_TRAFFIC");
  if (show != nullptr && std::string(show) == "1") {
    const Traffic t = traffic();
    std::fprintf(error_stream(), "salsa%s: MPI traffic: sent %llu B, received %llu B in %llu collectives\n",
                 rank_tag().c_str(), static_cast<unsigned long long>(t.sent_bytes),
                 static_cast<unsigned long long>(t.received_bytes),
                 static_cast<unsigned long long>(t.collectives));
    std::fflush(error_stream());
  }
  if (code != 0 && size() > 1) abort_job(code);
  return code;
}

std::uint64_t count_loop() { return ++counters().loops; }

Traffic traffic() {
  const Counters& c = counters();
  return {c.sent.load(), c.received.load(), c.collectives.load()};
}

void reset_traffic() {
  Counters& c = counters();
  c.sent = 0;
  c.received = 0;
  c.collectives = 0;
}

void ByteReader::need(std::size_t n) const {
  if (n > bytes_.size() - at_)
    throw std::runtime_error("MPI message truncated: " + std::to_string(n) + " bytes wanted at offset " +
                             std::to_string(at_) + " of " + std::to_string(bytes_.size()));
}

}  // namespace salsa::mpi
