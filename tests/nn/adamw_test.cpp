#include "salsa/nn/adamw.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

using namespace salsa;
using Eigen::VectorXd;

namespace {

// A fresh folder under the build tree for this test's files.
std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(SALSA_TEST_TMP) / "nn" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The is_valid message of `o`, which must be invalid.
std::string error_of(const AdamWOptions& o) {
  std::string error;
  CHECK_FALSE(o.is_valid(&error));
  return error;
}

// The options of the hand-computed example.
AdamWOptions example_options() {
  AdamWOptions o;
  o.lr = 0.1;
  o.beta1 = 0.9;
  o.beta2 = 0.99;
  o.eps = 1e-8;
  o.weight_decay = 0.1;
  return o;
}

}  // namespace

TEST_CASE("AdamW defaults: lr 1e-3 (MODEL 7), PyTorch betas, eps and weight decay") {
  const AdamWOptions o;
  CHECK(o.is_valid(nullptr));
  CHECK(o.lr == 1e-3);
  CHECK(o.beta1 == 0.9);
  CHECK(o.beta2 == 0.999);
  CHECK(o.eps == 1e-8);
  CHECK(o.weight_decay == 0.01);
  CHECK_FALSE(o.maximize);
}

TEST_CASE("AdamWOptions rules name the field") {
  AdamWOptions o;
  SUBCASE("lr") {
    o.lr = 0.0;
    CHECK(error_of(o).find("AdamWOptions::lr = 0") == 0);
  }
  SUBCASE("beta1 negative") {
    o.beta1 = -0.1;
    CHECK(error_of(o).find("AdamWOptions::beta1") == 0);
  }
  SUBCASE("beta1 one") {
    o.beta1 = 1.0;
    CHECK(error_of(o) == "AdamWOptions::beta1 = 1: must be < 1");
  }
  SUBCASE("beta2 negative") {
    o.beta2 = -1.0;
    CHECK(error_of(o).find("AdamWOptions::beta2") == 0);
  }
  SUBCASE("beta2 one") {
    o.beta2 = 1.0;
    CHECK(error_of(o) == "AdamWOptions::beta2 = 1: must be < 1");
  }
  SUBCASE("eps") {
    o.eps = 0.0;
    CHECK(error_of(o).find("AdamWOptions::eps") == 0);
  }
  SUBCASE("weight_decay negative") {
    o.weight_decay = -0.01;
    CHECK(error_of(o).find("AdamWOptions::weight_decay") == 0);
  }
  SUBCASE("weight_decay times lr at least 1") {
    o.lr = 0.5;
    o.weight_decay = 2.0;
    CHECK(error_of(o).find("AdamWOptions::weight_decay = 2: must be < 1 / lr") == 0);
  }
  SUBCASE("an lr above 1 that breaks lr times weight_decay < 1 is the one named") {
    o.lr = 1e300;
    o.weight_decay = 0.01;
    CHECK(error_of(o).find("AdamWOptions::lr = 1e+300: must be < 1 / weight_decay") == 0);
  }
  CHECK_THROWS_AS(AdamW<double>(o, 3), std::invalid_argument);
}

TEST_CASE("two AdamW steps equal the hand-computed update") {
  AdamW<double> adam(example_options(), 3);
  VectorXd p(3), g1(3), g2(3);
  p << 1.0, -2.0, 0.5;
  g1 << 0.5, -0.1, 0.0;
  g2 << -0.2, 0.3, 1.0;
  // Step 1: decay 1 - 0.1 * 0.1 = 0.99; m = 0.1 g1, v = 0.01 g1^2; bias corrections
  // 1 - 0.9 = 0.1 and 1 - 0.99 = 0.01: step size 0.1 / 0.1 = 1, denominator |g1| + eps.
  adam.step(p, g1);
  VectorXd p1(3);
  p1 << 0.99 * 1.0 - 0.05 / (0.5 + 1e-8), 0.99 * -2.0 + 0.01 / (0.1 + 1e-8), 0.99 * 0.5;
  CHECK((p - p1).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(adam.state().steps == 1);
  // Step 2: m = 0.9 m + 0.1 g2 = (0.025, 0.021, 0.1); v = 0.99 v + 0.01 g2^2 =
  // (0.002875, 0.000999, 0.01); corrections 1 - 0.81 = 0.19 and 1 - 0.9801 = 0.0199.
  adam.step(p, g2);
  const double s = 0.1 / 0.19, c = std::sqrt(0.0199);
  VectorXd p2(3);
  p2 << 0.99 * p1(0) - s * 0.025 / (std::sqrt(0.002875) / c + 1e-8),
      0.99 * p1(1) - s * 0.021 / (std::sqrt(0.000999) / c + 1e-8),
      0.99 * p1(2) - s * 0.1 / (std::sqrt(0.01) / c + 1e-8);
  CHECK((p - p2).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(adam.state().m(0) == doctest::Approx(0.025).epsilon(1e-14));
  CHECK(adam.state().v(1) == doctest::Approx(0.000999).epsilon(1e-14));
}

TEST_CASE("maximize ascends: the same as minimising the negated gradient") {
  AdamWOptions up = example_options();
  up.maximize = true;
  AdamW<double> a(up, 3), b(example_options(), 3);
  VectorXd pa = VectorXd::LinSpaced(3, -1, 1), pb = pa, g(3);
  g << 0.3, -0.7, 0.1;
  for (int i = 0; i < 4; ++i) {
    a.step(pa, g);
    b.step(pb, -g);
  }
  CHECK((pa - pb).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a non-finite gradient or a size mismatch stops the step before any change") {
  AdamW<float> adam(AdamWOptions{}, 4);
  Eigen::VectorXf p = Eigen::VectorXf::Ones(4), g = Eigen::VectorXf::Zero(4);
  g(2) = NAN;
  CHECK_THROWS_WITH_AS(adam.step(p, g), doctest::Contains("gradient entry 2 is nan"), std::runtime_error);
  CHECK(p == Eigen::VectorXf::Ones(4));
  CHECK(adam.state().steps == 0);
  Eigen::VectorXf short_grad = Eigen::VectorXf::Zero(3);
  CHECK_THROWS_WITH_AS(adam.step(p, short_grad),
                       "AdamW::step: params has 4 entries and grad 3, the optimiser was made for 4",
                       std::invalid_argument);
}

TEST_CASE("save and load resume a run bit for bit") {
  const std::string dir = temp_dir("adamw_resume");
  AdamWOptions o;
  o.lr = 0.05;
  o.maximize = true;
  AdamW<float> straight(o, 6), first(o, 6);
  Eigen::VectorXf ps = Eigen::VectorXf::LinSpaced(6, -1, 1), pr = ps;
  auto grad_at = [](int k) {
    return Eigen::VectorXf(Eigen::VectorXf::LinSpaced(6, 0.1f * k, -0.3f + 0.05f * k).array().sin());
  };
  for (int k = 0; k < 10; ++k) straight.step(ps, grad_at(k));
  for (int k = 0; k < 5; ++k) first.step(pr, grad_at(k));
  save_adamw(dir + "/adamw.bin", first);
  CHECK_FALSE(std::filesystem::exists(dir + "/adamw.bin.tmp"));
  AdamW<float> resumed = load_adamw<float>(dir + "/adamw.bin");
  CHECK(resumed.state().steps == 5);
  CHECK(resumed.options().maximize);
  CHECK(resumed.options().lr == 0.05);
  for (int k = 5; k < 10; ++k) resumed.step(pr, grad_at(k));
  CHECK(pr == ps);
  CHECK(resumed.state().m == straight.state().m);
  CHECK(resumed.state().v == straight.state().v);
}

TEST_CASE("AdamW state files: wrong kind, scalar type, truncation and damage fail clearly") {
  const std::string dir = temp_dir("adamw_errors");
  AdamW<double> adam(AdamWOptions{}, 5);
  VectorXd p = VectorXd::Ones(5);
  adam.step(p, VectorXd::Constant(5, 0.5));
  std::ostringstream buffer;
  write_adamw(buffer, adam);
  const std::string bytes = buffer.str();
  const auto read = [](const std::string& data) {
    std::istringstream in(data);
    return read_adamw<double>(in, "state.bin");
  };
  CHECK(read(bytes).state().m == adam.state().m);
  CHECK_THROWS_WITH_AS(read("SALSAPOL" + bytes.substr(8)),
                       "'state.bin' is not a salsa AdamW state file (no SALSAADW magic)", std::runtime_error);
  std::string v2 = bytes;
  v2[8] = 2;
  CHECK_THROWS_WITH_AS(read(v2), "'state.bin' has AdamW format version 2; this build reads version 1",
                       std::runtime_error);
  std::istringstream as_float(bytes);
  CHECK_THROWS_WITH_AS(read_adamw<float>(as_float, "state.bin"),
                       doctest::Contains("holds 8-byte moments but this optimiser uses 4-byte"),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(read(bytes.substr(0, bytes.size() - 20)),
                       doctest::Contains("'state.bin' is truncated: it ends inside the second moments"),
                       std::runtime_error);
  std::string damaged = bytes;
  damaged[bytes.size() - 30] ^= 0x10;
  CHECK_THROWS_WITH_AS(read(damaged), doctest::Contains("'state.bin' is corrupt: checksum mismatch"),
                       std::runtime_error);
  std::ofstream(dir + "/extra.bin", std::ios::binary) << bytes << "xyz";
  CHECK_THROWS_WITH_AS(load_adamw<double>(dir + "/extra.bin"),
                       doctest::Contains("3 unexpected bytes after the checksum"), std::runtime_error);
  CHECK_THROWS_WITH_AS(load_adamw<double>(dir + "/missing.bin"),
                       doctest::Contains(("cannot open '" + dir + "/missing.bin'").c_str()),
                       std::runtime_error);
}
