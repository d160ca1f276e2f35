// The space a gradient-free trainer searches, mapped onto the policy's flat
// parameter vector theta (num_params):
//   full        z = theta: every weight (n = num_params)
//   layers:...  z = the parameters of some layers (the rest stays at theta0)
//   subspace:d  theta = theta0 + P z, P a seeded random Gaussian n x d matrix
//               (Li et al. 2018, "Measuring the intrinsic dimension of objective
//               landscapes"), z0 = 0.
// P's entries are N(0, 1/n), so every column has norm ~1 and ||P z|| ~ ||z||
// (columns nearly orthogonal). Column j is drawn from its own stream seeded by
// (seed, j), so P is the same whether it is stored (n d 4 bytes <= max_dense_mb)
// or regenerated block by block at every use; both paths compute the same
// products in the same order and give the same bits. docs/search.md.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/policy.hpp"

namespace salsa {

// Which kind of space.
enum class SearchSpaceKind { full, layers, subspace };

// "full", "layers", "subspace".
std::string_view to_string(SearchSpaceKind k);

inline constexpr int kHeadLayer = -1;  // [-] the head in SearchSpaceOptions::layers

// A search space, as `--space` spells it.
struct SearchSpaceOptions {
  SearchSpaceKind kind = SearchSpaceKind::full;  // [-] full, layers or subspace
  std::vector<int>
      layers;  // [-] layers: hidden layer indices (0 = input side) and kHeadLayer, increasing, no duplicates
  int subspace_dim = 0;               // [-] subspace: d, the dimension of z (>= 1, <= num_params)
  std::uint64_t projection_seed = 0;  // [-] subspace: seed of P (column j from its own stream of (seed, j));
                                      // SearchRun turns 0 into one derived from the run seed
  double max_dense_mb = 1024.0;       // [MB] subspace: store P when n d 4 bytes fit this; else regenerate its
                                      // columns at each use (~2 s per use at n d = 7e7)
  int block_columns =
      64;  // [-] subspace: columns of P generated and multiplied per block (on the fly or stored)

  // Ceres-style validation of what does not depend on the network.
  bool is_valid(std::string* error) const;
};

// Parses "full", "layers:head", "layers:0,2,head", "layers:1-2", "subspace:500";
// throws std::invalid_argument naming the text and the valid syntax.
SearchSpaceOptions parse_search_space(std::string_view text);
// The text parse_search_space reads back ("layers:0,head", "subspace:500").
std::string to_string(const SearchSpaceOptions& options);

// The map z -> theta for one network and starting point theta0. Immutable.
class SearchSpace {
 public:
  // Throws std::invalid_argument when the options are invalid or do not fit the
  // network (a layer it lacks, d > num_params, theta0 of the wrong size).
  SearchSpace(const Policy& policy, const PolicyVector& theta0, const SearchSpaceOptions& options);

  // Dimension of z.
  int dimension() const { return dimension_; }
  // The starting point z0: theta0 (full), theta0's selected entries (layers), 0 (subspace).
  Eigen::VectorXd initial_point() const;
  // theta of every column of z (dimension x m) into theta (num_params x m).
  void to_params(const Eigen::Ref<const Eigen::MatrixXd>& z, Eigen::Ref<Eigen::MatrixXf> theta) const;
  // theta of one point z.
  PolicyVector to_params(const Eigen::VectorXd& z) const;
  // True when P is stored (subspace only).
  bool dense_projection() const { return dense_.size() > 0; }
  // Columns first .. first + count - 1 of P (n x count), generated as the on-the-fly path does.
  Eigen::MatrixXf projection_columns(int first, int count) const;
  // The options it was made with.
  const SearchSpaceOptions& options() const { return options_; }
  // "subspace:500 (P regenerated on the fly, 275 MB dense)" for logs.
  std::string describe() const;

 private:
  SearchSpaceOptions options_;
  PolicyVector theta0_;                                          // (num_params) the starting point
  std::vector<std::pair<Eigen::Index, Eigen::Index>> segments_;  // layers: (offset, length) in theta
  Eigen::MatrixXf dense_;  // subspace: P (n x d) when stored; else empty
  int dimension_ = 0;
};

// Bytes P would take when stored: 4 n d.
double projection_bytes(Eigen::Index num_params, int d);

}  // namespace salsa
