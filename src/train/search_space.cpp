// Search spaces: 1. options and the --space syntax, 2. the layer segments,
// 3. the random projection (stored or on the fly), 4. z -> theta.
#include "salsa/train/search_space.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "salsa/core/normal.hpp"
#include "salsa/core/validate.hpp"
#include "salsa/rl/rollout.hpp"
#include "salsa/rl/seeding.hpp"

namespace salsa {

// ---- 1. Options and syntax ---------------------------------------------------

std::string_view to_string(SearchSpaceKind k) {
  switch (k) {
    case SearchSpaceKind::full: return "full";
    case SearchSpaceKind::layers: return "layers";
    case SearchSpaceKind::subspace: return "subspace";
  }
  return "unknown";
}

bool SearchSpaceOptions::is_valid(std::string* error) const {
  if (kind == SearchSpaceKind::layers) {
    if (layers.empty())
      return detail::option_fails(error, "SearchSpaceOptions::layers", "{}", "at least one layer");
    for (std::size_t i = 0; i < layers.size(); ++i) {
      if (layers[i] < kHeadLayer)
        return detail::option_fails(error, "SearchSpaceOptions::layers", layers[i],
                                    ">= 0 (a hidden layer) or -1 (the head)");
      if (i > 0 && layers[i] <= layers[i - 1])
        return detail::option_fails(error, "SearchSpaceOptions::layers", layers[i],
                                    "increasing without duplicates (head = -1 first)");
    }
  }
  if (kind == SearchSpaceKind::subspace) {
    SALSA_OPTION_GE(SearchSpaceOptions, subspace_dim, 1);
    SALSA_OPTION_GE(SearchSpaceOptions, max_dense_mb, 0.0);
    SALSA_OPTION_GE(SearchSpaceOptions, block_columns, 1);
  }
  return true;
}

namespace {

const char* const kSpaceSyntax =
    "valid: full, layers:LIST (LIST of hidden-layer indices from 0 at the input, ranges A-B and "
    "'head', e.g. layers:head or layers:1-2,head), subspace:D (D >= 1, e.g. subspace:500)";

// A non-negative integer filling all of `text`, or -1.
int parse_count(std::string_view text) {
  int v = -1;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 0) return -1;
  return v;
}

// "0,2-3,head" -> {-1, 0, 2, 3}; throws on a malformed item.
std::vector<int> parse_layer_list(std::string_view list, std::string_view text) {
  std::vector<int> layers;
  const auto fail = [&](std::string_view item) {
    throw std::invalid_argument("--space '" + std::string(text) + "': layer item '" + std::string(item) +
                                "' is not an index, a range A-B or 'head'; " + kSpaceSyntax);
  };
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view item = list.substr(start, comma - start);
    if (item == "head") {
      layers.push_back(kHeadLayer);
    } else if (const std::size_t dash = item.find('-'); dash != std::string_view::npos) {
      const int a = parse_count(item.substr(0, dash)), b = parse_count(item.substr(dash + 1));
      if (a < 0 || b < a) fail(item);
      for (int l = a; l <= b; ++l) layers.push_back(l);
    } else {
      const int l = parse_count(item);
      if (l < 0) fail(item);
      layers.push_back(l);
    }
    start = comma + 1;
  }
  std::sort(layers.begin(), layers.end());
  if (std::adjacent_find(layers.begin(), layers.end()) != layers.end())
    throw std::invalid_argument("--space '" + std::string(text) + "': a layer is named twice");
  return layers;
}

}  // namespace

SearchSpaceOptions parse_search_space(std::string_view text) {
  SearchSpaceOptions o;
  if (text == "full") return o;
  if (text.substr(0, 7) == "layers:" && text.size() > 7) {
    o.kind = SearchSpaceKind::layers;
    o.layers = parse_layer_list(text.substr(7), text);
    return o;
  }
  if (text.substr(0, 9) == "subspace:") {
    o.kind = SearchSpaceKind::subspace;
    o.subspace_dim = parse_count(text.substr(9));
    if (o.subspace_dim >= 1) return o;
    throw std::invalid_argument("--space '" + std::string(text) + "': D must be an integer >= 1; " +
                                kSpaceSyntax);
  }
  throw std::invalid_argument("--space '" + std::string(text) + "': unknown; " + kSpaceSyntax);
}

std::string to_string(const SearchSpaceOptions& o) {
  if (o.kind == SearchSpaceKind::full) return "full";
  if (o.kind == SearchSpaceKind::subspace) return "subspace:" + std::to_string(o.subspace_dim);
  std::string s = "layers:";
  for (std::size_t i = 0; i < o.layers.size(); ++i) {
    if (i > 0) s += ',';
    s += o.layers[i] == kHeadLayer ? std::string("head") : std::to_string(o.layers[i]);
  }
  return s;
}

double projection_bytes(Eigen::Index num_params, int d) {
  return 4.0 * static_cast<double>(num_params) * static_cast<double>(d);
}

// ---- 2. Layer segments ---------------------------------------------------------

namespace {

// (offset, length) of each selected layer's W, b (and LayerNorm gain, shift):
// contiguous in the flat layout (policy.hpp). Throws for a layer the network lacks.
std::vector<std::pair<Eigen::Index, Eigen::Index>> layer_segments(const Policy& policy,
                                                                  const SearchSpaceOptions& o) {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> segments;
  const int hidden = static_cast<int>(policy.hidden().size());
  for (const int l : o.layers) {
    if (l >= hidden)
      throw std::invalid_argument("--space '" + to_string(o) + "': layer " + std::to_string(l) +
                                  " does not exist; the network " + policy.shape() + " has hidden layers 0-" +
                                  std::to_string(hidden - 1) + " and 'head'");
    const LayerSlices& s = l == kHeadLayer ? policy.head() : policy.hidden()[static_cast<std::size_t>(l)];
    const Eigen::Index end = l == kHeadLayer ? s.bias + s.out : s.shift + s.out;
    segments.emplace_back(s.weight, end - s.weight);
  }
  std::sort(segments.begin(), segments.end());
  return segments;
}

// ---- 3. The projection -------------------------------------------------------

// Column j of P: n standard normals from the stream of (seed, j), times 1/sqrt(n).
void fill_projection_column(std::uint64_t seed, int j, Eigen::Ref<Eigen::VectorXf> column) {
  std::mt19937_64 rng(mix_seed(mix_seed(seed) + static_cast<std::uint64_t>(j)));
  draw_standard_normals(column.data(), column.size(), rng);
  column *= static_cast<float>(1.0 / std::sqrt(static_cast<double>(column.size())));
}

// Runs Eigen on one thread in scope, so the products never depend on its split.
struct OneEigenThread {
  OneEigenThread() : saved(Eigen::nbThreads()) { Eigen::setNbThreads(1); }
  ~OneEigenThread() { Eigen::setNbThreads(saved); }
  int saved;
};

}  // namespace

SearchSpace::SearchSpace(const Policy& policy, const PolicyVector& theta0, const SearchSpaceOptions& options)
    : options_(options), theta0_(theta0) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("invalid SearchSpaceOptions: " + error);
  const Eigen::Index n = policy.num_params();
  if (theta0.size() != n)
    throw std::invalid_argument("SearchSpace: theta0 has " + std::to_string(theta0.size()) +
                                " entries but the network " + policy.shape() + " has " + std::to_string(n));
  if (options.kind == SearchSpaceKind::full) {
    dimension_ = static_cast<int>(n);
  } else if (options.kind == SearchSpaceKind::layers) {
    segments_ = layer_segments(policy, options);
    for (const auto& [offset, length] : segments_) dimension_ += static_cast<int>(length);
  } else {
    if (options.subspace_dim > n)
      throw std::invalid_argument("--space subspace:" + std::to_string(options.subspace_dim) +
                                  ": d is above the " + std::to_string(n) + " parameters of " +
                                  policy.shape() + "; use --space full");
    dimension_ = options.subspace_dim;
    if (projection_bytes(n, dimension_) <= options.max_dense_mb * 1e6)
      dense_ = projection_columns(0, dimension_);
  }
}

Eigen::MatrixXf SearchSpace::projection_columns(int first, int count) const {
  Eigen::MatrixXf block(theta0_.size(), count);
  for (int k = 0; k < count; ++k) fill_projection_column(options_.projection_seed, first + k, block.col(k));
  return block;
}

// ---- 4. z -> theta -----------------------------------------------------------

Eigen::VectorXd SearchSpace::initial_point() const {
  if (options_.kind == SearchSpaceKind::full) return theta0_.cast<double>();
  if (options_.kind == SearchSpaceKind::subspace) return Eigen::VectorXd::Zero(dimension_);
  Eigen::VectorXd z(dimension_);
  Eigen::Index k = 0;
  for (const auto& [offset, length] : segments_) {
    z.segment(k, length) = theta0_.segment(offset, length).cast<double>();
    k += length;
  }
  return z;
}

void SearchSpace::to_params(const Eigen::Ref<const Eigen::MatrixXd>& z,
                            Eigen::Ref<Eigen::MatrixXf> theta) const {
  if (z.rows() != dimension_ || theta.rows() != theta0_.size() || theta.cols() != z.cols())
    throw std::invalid_argument("SearchSpace::to_params: z is " + std::to_string(z.rows()) + " x " +
                                std::to_string(z.cols()) + " for a space of dimension " +
                                std::to_string(dimension_));
  if (options_.kind == SearchSpaceKind::full) {
    theta = z.cast<float>();
    return;
  }
  theta.colwise() = theta0_;
  if (options_.kind == SearchSpaceKind::layers) {
    Eigen::Index k = 0;
    for (const auto& [offset, length] : segments_) {
      theta.middleRows(offset, length) = z.middleRows(k, length).cast<float>();
      k += length;
    }
    return;
  }
  // Subspace: theta += P_block z_block, block by block in column order, on one
  // Eigen thread, so the stored and the regenerated P give the same bits.
  OneEigenThread one;
  const Eigen::MatrixXf zf = z.cast<float>();
  const int block = options_.block_columns;
  Eigen::MatrixXf scratch;
  for (int j0 = 0; j0 < dimension_; j0 += block) {
    const int count = std::min(block, dimension_ - j0);
    if (dense_projection()) {
      scratch = dense_.middleCols(j0, count);
    } else {
      scratch = projection_columns(j0, count);
    }
    theta.noalias() += scratch * zf.middleRows(j0, count);
  }
}

PolicyVector SearchSpace::to_params(const Eigen::VectorXd& z) const {
  Eigen::MatrixXf theta(theta0_.size(), 1);
  to_params(z, theta);
  return theta.col(0);
}

std::string SearchSpace::describe() const {
  std::string s = to_string(options_) + " (d = " + std::to_string(dimension_) + " of " +
                  std::to_string(theta0_.size()) + " parameters";
  if (options_.kind == SearchSpaceKind::subspace) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "; P %s, %.0f MB dense",
                  dense_projection() ? "stored" : "regenerated on the fly",
                  projection_bytes(theta0_.size(), dimension_) / 1e6);
    s += buf;
  }
  return s + ")";
}

}  // namespace salsa
