#include "salsa/nn/checkpoint.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>

#include "salsa/core/binary_io.hpp"

using namespace salsa;
using Eigen::VectorXd;
using Eigen::VectorXf;

namespace {

// A fresh folder under the build tree for this test's files.
std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(SALSA_TEST_TMP) / "nn" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Non-default options in every field, so that the round trip proves each is stored.
PolicyOptions unusual_options() {
  PolicyOptions o;
  o.obs_size = 6;
  o.hidden_sizes = {9, 5, 3};
  o.action_size = 3;
  o.leaky_slope = 0.2;
  o.layer_norm_eps = 1e-4;
  o.mean_squash = MeanSquash::linear;
  o.std_squash = StdSquash::exp_clamped;
  o.min_std = 0.03;
  o.log_std_min = -4.0;
  o.log_std_max = 0.5;
  o.init_std = 0.6;
  o.hidden_init_gain = 1.2;
  o.head_init_gain = 0.05;
  return o;
}

// The whole file as bytes.
std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes bytes to path.
void write_all(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

TEST_CASE("save then load gives back every option and the exact parameters (float and double)") {
  const std::string dir = temp_dir("roundtrip");
  const Policy policy(unusual_options());
  const VectorXd pd = init_params<double>(policy, 3);
  const VectorXf pf = init_params<float>(policy, 4);
  save_policy(dir + "/d.bin", policy, pd);
  save_policy(dir + "/f.bin", policy, pf);
  CHECK_FALSE(std::filesystem::exists(dir + "/d.bin.tmp"));
  const PolicyCheckpoint<double> d = load_policy<double>(dir + "/d.bin");
  const PolicyCheckpoint<float> f = load_policy<float>(dir + "/f.bin");
  CHECK(d.params == pd);
  CHECK(f.params == pf);
  CHECK(d.file_scalar_bytes == 8);
  CHECK(f.file_scalar_bytes == 4);
  const PolicyOptions& o = d.options;
  const PolicyOptions e = unusual_options();
  CHECK(o.obs_size == e.obs_size);
  CHECK(o.hidden_sizes == e.hidden_sizes);
  CHECK(o.action_size == e.action_size);
  CHECK(o.leaky_slope == e.leaky_slope);
  CHECK(o.layer_norm_eps == e.layer_norm_eps);
  CHECK(o.mean_squash == e.mean_squash);
  CHECK(o.std_squash == e.std_squash);
  CHECK(o.min_std == e.min_std);
  CHECK(o.log_std_min == e.log_std_min);
  CHECK(o.log_std_max == e.log_std_max);
  CHECK(o.init_std == e.init_std);
  CHECK(o.hidden_init_gain == e.hidden_init_gain);
  CHECK(o.head_init_gain == e.head_init_gain);
  // Across scalar types: float -> double is exact, double -> float rounds.
  CHECK(load_policy_params<double>(dir + "/f.bin", policy) == pf.cast<double>());
  CHECK(load_policy_params<float>(dir + "/d.bin", policy) == pd.cast<float>());
  // The file size is the documented layout: 8 + 4 + 4 + 5 * 4 + 8 * 8 + 3 * 4 + 8 + P * 8 + 8.
  CHECK(std::filesystem::file_size(dir + "/d.bin") ==
        static_cast<std::uintmax_t>(8 + 4 + 4 + 20 + 64 + 12 + 8 + policy.num_params() * 8 + 8));
}

TEST_CASE("loading into a different shape names both shapes") {
  const std::string dir = temp_dir("shape");
  PolicyOptions small;
  small.hidden_sizes = {64, 64};
  const Policy saved(small), wanted(PolicyOptions{});
  save_policy(dir + "/p.bin", saved, VectorXf(init_params<float>(saved, 1)));
  CHECK_THROWS_WITH_AS(
      load_policy_params<float>(dir + "/p.bin", wanted),
      ("cannot load '" + dir +
       "/p.bin': the file holds a 13-[64,64]-2 (tanh mean, softplus std) network but the network "
       "is 13-[256,256,256]-2 (tanh mean, softplus std) (build the network from the file's "
       "options, or pick a file of this shape)")
          .c_str(),
      std::runtime_error);
  PolicyOptions squash = small;
  squash.std_squash = StdSquash::exp_clamped;
  CHECK_THROWS_WITH_AS(load_policy_params<float>(dir + "/p.bin", Policy(squash)),
                       doctest::Contains("(tanh mean, exp_clamped std)"), std::runtime_error);
  PolicyOptions slope = small;
  slope.leaky_slope = 0.02;
  CHECK_THROWS_WITH_AS(load_policy_params<float>(dir + "/p.bin", Policy(slope)),
                       doctest::Contains("computes differently; leaky_slope saved 0.01, network 0.02"),
                       std::runtime_error);
  PolicyOptions init_only = small;  // initialisation options do not change the network
  init_only.init_std = 0.3;
  init_only.head_init_gain = 1.0;
  CHECK(load_policy_params<float>(dir + "/p.bin", Policy(init_only)).size() == saved.num_params());
}

TEST_CASE("truncated, damaged and foreign files fail with a clear message") {
  const std::string dir = temp_dir("corrupt");
  PolicyOptions o;
  o.hidden_sizes = {8};
  const Policy policy(o);
  const std::string good = dir + "/good.bin", bad = dir + "/bad.bin";
  save_policy(good, policy, VectorXd(init_params<double>(policy, 2)));
  const std::string bytes = read_all(good);
  const auto expect_error = [&](const std::string& data, const std::string& message) {
    write_all(bad, data);
    CHECK_THROWS_WITH_AS(load_policy<double>(bad), doctest::Contains(message.c_str()), std::runtime_error);
  };
  const std::string q = "'" + bad + "' ";
  expect_error("", q + "is truncated: it ends inside the header (read 0 of 8 bytes)");
  expect_error(bytes.substr(0, 30), q + "is truncated: it ends inside the header");
  expect_error(bytes.substr(0, 200), q + "is truncated: it ends inside the parameters");
  expect_error(bytes.substr(0, bytes.size() - 3), q + "is truncated: it ends inside the checksum");
  expect_error("NOTAPOLICYFILE" + bytes, q + "is not a salsa policy file (no SALSAPOL magic)");
  std::string version = bytes;
  version[8] = 9;
  expect_error(version, q + "has policy format version 9; this build reads version 1");
  std::string scalar = bytes;
  scalar[12] = 2;
  expect_error(scalar, q + "is corrupt: scalar size 2 is neither 4 nor 8");
  std::string hidden = bytes;
  hidden[24] = 100;  // hidden layer count
  expect_error(hidden, q + "is corrupt: header field hidden layer count = 100 exceeds 64");
  std::string count = bytes;
  const std::size_t count_at = 8 + 4 + 4 + 20 + 64 + 4;
  count[count_at] ^= 1;
  expect_error(count, q + "is corrupt: header says");
  std::string slope = bytes;
  const double negative = -1.0;
  std::memcpy(&slope[8 + 4 + 4 + 20], &negative, sizeof negative);  // leaky_slope
  expect_error(slope, q + "is corrupt: invalid options in the header: PolicyOptions::leaky_slope = -1");
  std::string flipped = bytes;
  flipped[bytes.size() - 20] ^= 0x01;  // inside the parameters
  expect_error(flipped, q + "is corrupt: checksum mismatch");
  expect_error(bytes + "x", q + "is corrupt: 1 unexpected bytes after the checksum");
  CHECK_THROWS_WITH_AS(load_policy<double>(dir + "/none.bin"),
                       doctest::Contains(("cannot open '" + dir + "/none.bin': No such file").c_str()),
                       std::runtime_error);
}

TEST_CASE("saving refuses bad parameters before any file exists") {
  const std::string dir = temp_dir("refuse");
  const Policy policy(PolicyOptions{});
  VectorXf p = init_params<float>(policy, 1);
  p(7) = NAN;
  CHECK_THROWS_WITH_AS(save_policy(dir + "/p.bin", policy, p),
                       doctest::Contains("parameter 7 is nan: refusing to save"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(save_policy(dir + "/p.bin", policy, VectorXf(p.head(5))),
                       doctest::Contains("parameter vector has size 5"), std::invalid_argument);
  CHECK_FALSE(std::filesystem::exists(dir + "/p.bin"));
  CHECK_FALSE(std::filesystem::exists(dir + "/p.bin.tmp"));
  CHECK_THROWS_WITH_AS(
      save_policy(dir + "/no/such/dir/p.bin", policy, VectorXf(init_params<float>(policy, 1))),
      doctest::Contains(("cannot write '" + dir + "/no/such/dir/p.bin.tmp'").c_str()), std::runtime_error);
}

TEST_CASE("a failed overwrite leaves the previous file intact") {
  const std::string dir = temp_dir("overwrite");
  const Policy policy(PolicyOptions{});
  const VectorXf first = init_params<float>(policy, 1);
  save_policy(dir + "/p.bin", policy, first);
  CHECK_THROWS(write_file_atomically(dir + "/p.bin", [](std::ostream& out) {
    out << "partial";
    throw std::runtime_error("simulated failure while writing");
  }));
  CHECK(load_policy_params<float>(dir + "/p.bin", policy) == first);
  CHECK_FALSE(std::filesystem::exists(dir + "/p.bin.tmp"));
}

TEST_CASE("policy records compose with other records in one stream") {
  const Policy a(PolicyOptions{}), b(unusual_options());
  const VectorXf pa = init_params<float>(a, 1);
  const VectorXd pb = init_params<double>(b, 2);
  std::stringstream stream;
  write_policy(stream, a, pa);
  write_policy(stream, b, pb);
  stream << "tail";
  CHECK(read_policy<float>(stream, "stream").params == pa);
  CHECK(read_policy<double>(stream, "stream").params == pb);
  std::string tail;
  stream >> tail;
  CHECK(tail == "tail");
}
