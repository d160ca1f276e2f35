// The MPI shim (DESIGN core/): the few collectives salsa needs, over
// MPI_COMM_WORLD, and a single-rank no-op when the build has no MPI
// (-DSALSA_MPI=OFF) or the process was not started by mpirun/srun.
//
// Every rank runs the same command (SPMD); work loops split their items over
// the ranks and gather the results in item order (rl/distributed.hpp), so each
// rank holds what one process would have computed and the output bytes do not
// depend on the rank count. Rank 0 alone writes files and prints.
//
// The traffic counters hold what this rank handed to and got from the
// collectives (payload bytes, as a point-to-point exchange would move them);
// `SALSA_MPI_TRAFFIC=1` makes main() print them per rank at exit.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace salsa::mpi {

// True when this binary was built with MPI (-DSALSA_MPI=ON).
bool built_with_mpi();

// Initialises MPI for the life of the object when the build has MPI and the
// process was started by an MPI launcher (mpirun, mpiexec, srun); otherwise
// nothing happens and the process is rank 0 of 1. One per program, in main().
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

 private:
  bool initialised_ = false;
};

// This process's rank in [0, size()); 0 without MPI.
int rank();
// Number of ranks; 1 without MPI.
int size();
// True on rank 0 (the rank that writes files and prints).
inline bool is_root() { return rank() == 0; }

// Every rank's bytes, in rank order, on every rank (MPI_Allgatherv). With one
// rank: {mine}.
std::vector<std::vector<char>> all_gather(std::span<const char> mine);

// Rank `root`'s bytes on every rank (MPI_Bcast); `bytes` is read on the root
// and replaced on the others.
void broadcast(std::vector<char>& bytes, int root = 0);

// True on every rank when `flag` is true on any rank (one all_gather of a
// byte); `flag` itself with one rank.
bool any_rank(bool flag);

// Ends every rank of the job with `code` (MPI_Abort); std::exit(code) without MPI.
[[noreturn]] void abort_job(int code);

// This rank's own stderr. Session silences stdout and stderr of the ranks
// other than 0 (rank 0 alone prints); their errors still reach the user here.
std::FILE* error_stream();

// Prints `message` (one line) on error_stream() and ends the job with `code`.
[[noreturn]] void fail_job(const std::string& message, int code);

// "" with one rank, otherwise " [rank K of R]": the tag of a rank's messages.
std::string rank_tag();

// While alive, this process acts as one rank of one (rank() 0, size() 1): a
// whole run handed to this rank (for_each_dynamic) runs, writes and prints as
// one process would. Nests.
class SoloScope {
 public:
  SoloScope();
  ~SoloScope();
  SoloScope(const SoloScope&) = delete;
  SoloScope& operator=(const SoloScope&) = delete;
};

// Hands the indices [0, count) to the ranks, each index to one rank, first
// come first served: rank 0 keeps the counter (a thread of it answers the
// others' requests) and takes indices from it too. Calls run(i) for the
// indices this rank gets, inside a SoloScope, then waits for every rank
// (MPI_Barrier). Collective: every rank calls it with the same count. With one
// rank: run(0), ..., run(count - 1) in order.
void for_each_dynamic(int count, const std::function<void(int)>& run);

// The end of main() under MPI: prints this rank's traffic on error_stream()
// when SALSA_MPI_TRAFFIC=1, and when R > 1 and `code` is not 0 ends the whole
// job with `code` (a rank that stops early would leave the others waiting).
// Returns `code`.
int finish(int code);

// Counts the distributed loops (rl/distributed.hpp) of this process: returns
// the count including this one (the test switch SALSA_MPI_FAIL_AT names one).
std::uint64_t count_loop();

// What this rank handed to and got from the collectives so far.
struct Traffic {
  std::uint64_t sent_bytes = 0;      // [B] payload this rank sent (its bytes times the ranks that got them)
  std::uint64_t received_bytes = 0;  // [B] payload this rank received from other ranks
  std::uint64_t collectives = 0;     // [-] collective calls with more than one rank
};
// The counters of this rank.
Traffic traffic();
// Sets the counters to zero.
void reset_traffic();

// Appends plain values, strings and vectors of plain values to a byte buffer
// (native layout: every rank runs the same binary).
class ByteWriter {
 public:
  // One trivially copyable value.
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  // `count` trivially copyable values, preceded by nothing (the reader knows the count).
  template <typename T>
  void put_array(const T* data, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(data);
    bytes_.insert(bytes_.end(), p, p + count * sizeof(T));
  }
  // A vector of trivially copyable values, size first.
  template <typename T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    put_array(v.data(), v.size());
  }
  // A string, size first.
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    put_array(s.data(), s.size());
  }
  // The bytes so far.
  const std::vector<char>& bytes() const { return bytes_; }
  std::vector<char>& bytes() { return bytes_; }

 private:
  std::vector<char> bytes_;
};

// Reads what a ByteWriter wrote, in the same order; throws std::runtime_error
// "MPI message truncated: ..." when the bytes end early.
class ByteReader {
 public:
  explicit ByteReader(std::span<const char> bytes) : bytes_(bytes) {}
  // One trivially copyable value.
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    get_array(&v, 1);
    return v;
  }
  // `count` values into `data`.
  template <typename T>
  void get_array(T* data, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(count * sizeof(T));
    if (count > 0) std::memcpy(static_cast<void*>(data), bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
  }
  // A vector written by put_vector.
  template <typename T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    need(n * sizeof(T));
    std::vector<T> v(n);
    get_array(v.data(), n);
    return v;
  }
  // A string written by put_string.
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(n, '\0');
    get_array(s.data(), n);
    return s;
  }
  // True when every byte was read.
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  // Throws unless `n` more bytes remain.
  void need(std::size_t n) const;
  std::span<const char> bytes_;
  std::size_t at_ = 0;
};

}  // namespace salsa::mpi
