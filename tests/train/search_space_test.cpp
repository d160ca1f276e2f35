// Search spaces: the --space syntax and its errors, full and layer spaces, and
// the subspace projection (stored = regenerated bit for bit, unit columns, seeded).
#include "salsa/train/search_space.hpp"

#include <doctest/doctest.h>

#include "test_util.hpp"

#include <stdexcept>
#include <string>

using namespace salsa;

namespace {

// A 13-[16,8]-2 network and its fresh parameters.
struct Net {
  Net() : policy(options()), theta0(init_params<float>(policy, 7)) {}
  static PolicyOptions options() {
    PolicyOptions o;
    o.hidden_sizes = {16, 8};
    return o;
  }
  Policy policy;
  PolicyVector theta0;
};

using salsa::test::error_of;

}  // namespace

TEST_CASE("--space syntax: full, layers (indices, ranges, head), subspace:D, round trip") {
  CHECK(parse_search_space("full").kind == SearchSpaceKind::full);
  const SearchSpaceOptions l = parse_search_space("layers:1-2,head");
  CHECK(l.kind == SearchSpaceKind::layers);
  CHECK(l.layers == std::vector<int>{kHeadLayer, 1, 2});
  CHECK(to_string(l) == "layers:head,1,2");
  CHECK(parse_search_space("layers:head").layers == std::vector<int>{kHeadLayer});
  CHECK(parse_search_space("layers:0").layers == std::vector<int>{0});
  const SearchSpaceOptions s = parse_search_space("subspace:500");
  CHECK(s.kind == SearchSpaceKind::subspace);
  CHECK(s.subspace_dim == 500);
  CHECK(to_string(s) == "subspace:500");
  CHECK(to_string(parse_search_space(to_string(l))).size() == to_string(l).size());
}

TEST_CASE("--space errors name the text and the valid syntax") {
  const std::pair<std::string, std::string> cases[] = {
      {"bogus", "--space 'bogus': unknown; valid: full, layers:LIST"},
      {"layers:", "--space 'layers:': unknown"},
      {"layers:x", "layer item 'x' is not an index, a range A-B or 'head'"},
      {"layers:2-1", "layer item '2-1'"},
      {"layers:0,0", "a layer is named twice"},
      {"layers:0,,1", "layer item ''"},
      {"subspace:0", "D must be an integer >= 1"},
      {"subspace:abc", "D must be an integer >= 1"},
      {"subspace:", "D must be an integer >= 1"},
  };
  for (const auto& c : cases) {  // no structured binding: clang 14 cannot capture one in a lambda
    const auto& text = c.first;
    const auto& expected = c.second;
    const std::string e = error_of([&] { parse_search_space(text); });
    INFO(text << " -> " << e);
    CHECK(e.find(expected) != std::string::npos);
  }
}

TEST_CASE("SearchSpaceOptions: each rule names its field") {
  SearchSpaceOptions o;
  std::string error;
  o.kind = SearchSpaceKind::layers;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("SearchSpaceOptions::layers") != std::string::npos);
  o.layers = {1, 0};
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("increasing") != std::string::npos);
  o = {};
  o.kind = SearchSpaceKind::subspace;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("SearchSpaceOptions::subspace_dim = 0") != std::string::npos);
  o.subspace_dim = 3;
  o.block_columns = 0;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("SearchSpaceOptions::block_columns") != std::string::npos);
  o.block_columns = 4;
  o.max_dense_mb = -1;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("SearchSpaceOptions::max_dense_mb") != std::string::npos);
}

TEST_CASE("full space: z = theta") {
  const Net net;
  const SearchSpace space(net.policy, net.theta0, {});
  CHECK(space.dimension() == net.policy.num_params());
  CHECK(space.initial_point() == net.theta0.cast<double>());
  CHECK(space.to_params(space.initial_point()) == net.theta0);
}

TEST_CASE("layer space: only the selected layers move, a missing layer is named") {
  const Net net;
  const SearchSpace head(net.policy, net.theta0, parse_search_space("layers:head"));
  const LayerSlices& h = net.policy.head();
  CHECK(head.dimension() == h.out * h.in + h.out);  // W and b of the head
  const SearchSpace both(net.policy, net.theta0, parse_search_space("layers:1,head"));
  const LayerSlices& l1 = net.policy.hidden()[1];
  CHECK(both.dimension() == head.dimension() + l1.out * l1.in + 3 * l1.out);
  const Eigen::VectorXd z0 = both.initial_point();
  CHECK(both.to_params(z0) == net.theta0);
  const PolicyVector moved = both.to_params(Eigen::VectorXd::Constant(both.dimension(), 0.5));
  const Eigen::Index layer0_end = net.policy.hidden()[0].shift + net.policy.hidden()[0].out;
  CHECK(moved.head(layer0_end) == net.theta0.head(layer0_end));
  CHECK((moved.tail(net.policy.num_params() - layer0_end).array() == 0.5f).all());
  const std::string e =
      error_of([&] { SearchSpace(net.policy, net.theta0, parse_search_space("layers:2")); });
  CHECK(e.find("layer 2 does not exist; the network 13-[16,8]-2") != std::string::npos);
  CHECK(e.find("hidden layers 0-1 and 'head'") != std::string::npos);
}

TEST_CASE("subspace: P regenerated on the fly gives the same bits as P stored") {
  const Net net;
  SearchSpaceOptions o = parse_search_space("subspace:37");
  o.projection_seed = 11;
  o.block_columns = 8;  // several blocks, the last one partial
  const SearchSpace dense(net.policy, net.theta0, o);
  o.max_dense_mb = 0.0;
  const SearchSpace fly(net.policy, net.theta0, o);
  CHECK(dense.dense_projection());
  CHECK_FALSE(fly.dense_projection());
  CHECK(fly.describe().find("regenerated on the fly") != std::string::npos);
  CHECK(dense.initial_point() == Eigen::VectorXd::Zero(37));
  CHECK(dense.to_params(dense.initial_point()) == net.theta0);
  const Eigen::MatrixXd z = Eigen::MatrixXd::Random(37, 5);
  Eigen::MatrixXf a(net.policy.num_params(), 5), b(net.policy.num_params(), 5);
  dense.to_params(z, a);
  fly.to_params(z, b);
  CHECK(a == b);
  CHECK(a != net.theta0.replicate(1, 5));
  // theta - theta0 = P z exactly as a dense product would give (to float rounding).
  const Eigen::MatrixXf P = dense.projection_columns(0, 37);
  const Eigen::MatrixXf expected = (P.cast<double>() * z).cast<float>();
  CHECK(((a.colwise() - net.theta0) - expected).cwiseAbs().maxCoeff() < 1e-5f);
}

TEST_CASE("subspace: columns have norm ~1, are nearly orthogonal and depend on the seed only") {
  PolicyOptions po;
  po.hidden_sizes = {64, 64};
  const Policy policy(po);
  const PolicyVector theta0 = init_params<float>(policy, 1);
  SearchSpaceOptions o = parse_search_space("subspace:20");
  o.projection_seed = 5;
  const SearchSpace s(policy, theta0, o);
  const Eigen::MatrixXf P = s.projection_columns(0, 20);
  for (int j = 0; j < 20; ++j) CHECK(P.col(j).norm() == doctest::Approx(1.0).epsilon(0.05));
  CHECK(std::abs(P.col(0).dot(P.col(1))) < 0.05f);
  CHECK(s.projection_columns(3, 2) == P.middleCols(3, 2));  // column j depends on (seed, j) only
  o.projection_seed = 6;
  const SearchSpace other(policy, theta0, o);
  CHECK(other.projection_columns(0, 1) != P.col(0));
  o.projection_seed = 5;
  CHECK(SearchSpace(policy, theta0, o).projection_columns(0, 20) == P);
}

TEST_CASE("subspace: d above the parameter count and a wrong theta0 are refused") {
  const Net net;
  SearchSpaceOptions o = parse_search_space("subspace:100000");
  CHECK(error_of([&] { SearchSpace(net.policy, net.theta0, o); }).find("use --space full") !=
        std::string::npos);
  CHECK(error_of([&] { SearchSpace(net.policy, PolicyVector::Zero(3), {}); }).find("theta0 has 3 entries") !=
        std::string::npos);
  CHECK(projection_bytes(137732, 500) == doctest::Approx(275.464e6));
}
