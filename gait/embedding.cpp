#include "gait/embedding.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include <nanoflann.hpp>

#include "datasets/input_error.h"

namespace ankletune::gait {

using datasets::InputError;

Embedding DelayEmbed(const std::vector<double>& x, size_t dim, size_t delay) {
  if (dim == 0 || delay == 0) {
    throw InputError("delay embedding: dimension " + std::to_string(dim) + " and delay " +
                     std::to_string(delay) + " must both be ≥ 1");
  }
  const size_t span = (dim - 1) * delay;
  if (x.size() <= span) {
    throw InputError("delay embedding: series of " + std::to_string(x.size()) +
                     " samples is too short for d = " + std::to_string(dim) +
                     ", τ = " + std::to_string(delay));
  }
  Embedding e;
  e.dim = dim;
  e.delay = delay;
  e.n_points = x.size() - span;
  e.coords.resize(e.n_points * dim);
  for (size_t n = 0; n < e.n_points; ++n) {
    for (size_t m = 0; m < dim; ++m) e.coords[n * dim + m] = x[n + m * delay];
  }
  return e;
}

namespace {

// nanoflann's dataset interface over the first `count` rows of an Embedding.
struct EmbeddingAdaptor {
  const Embedding* embedding;
  size_t count;
  size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(size_t idx, size_t m) const {
    return embedding->coords[idx * embedding->dim + m];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

// The tree's dimension as a template argument where it is small: nanoflann
// then keeps per-query distance vectors in std::array (no heap allocation
// per query) and unrolls the metric; -1 (run-time dimension) above.
template <int kDim>
using Tree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, EmbeddingAdaptor>, EmbeddingAdaptor, kDim, size_t>;
constexpr size_t kMaxStaticDim = 10;
constexpr size_t kLeafSize = 32;

// The next double above a finite v ≥ 0 (std::nextafter(v, +inf) without the
// libm call and its checks, which showed in profiles: it runs on every
// improvement of every query).
inline double NextAbove(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  ++bits;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// Keeps the single nearest point outside the exclusion window. worstDist()
// reports a hair above the best distance so that later candidates at exactly
// the same distance still reach addPoint and the smaller index wins, as in a
// brute-force scan.
class ExcludingNearest {
 public:
  using DistanceType = double;
  ExcludingNearest(size_t query_index, size_t exclusion, size_t lo = 0,
                   size_t hi = std::numeric_limits<size_t>::max())
      : query_(query_index), exclusion_(exclusion), lo_(lo), hi_(hi) {}

  // Starts from a known candidate (outside the window, indexed).
  void Seed(double dist2, size_t index) {
    best_ = dist2;
    best_index_ = index;
    worst_ = NextAbove(best_);
  }

  bool addPoint(double dist2, size_t index) {
    const size_t gap = index > query_ ? index - query_ : query_ - index;
    if (gap <= exclusion_ || index < lo_ || index >= hi_) return true;
    if (dist2 < best_ || (dist2 == best_ && index < best_index_)) {
      best_ = dist2;
      best_index_ = index;
      worst_ = NextAbove(best_);
    }
    return true;
  }
  double worstDist() const { return worst_; }
  bool full() const { return best_index_ != kNoNeighbour; }
  size_t index() const { return best_index_; }
  double dist2() const { return best_; }

 private:
  size_t query_, exclusion_, lo_, hi_;
  double best_ = std::numeric_limits<double>::infinity();
  double worst_ = std::numeric_limits<double>::infinity();
  size_t best_index_ = kNoNeighbour;
};

// Seeds `result` with the closer of the usable hints (inside [lo, hi),
// outside the exclusion window).
void SeedHints(const Embedding& e, ExcludingNearest* result, const double* query,
               size_t query_index, size_t exclusion, size_t lo, size_t hi, size_t hint,
               size_t second_hint) {
  double best2 = std::numeric_limits<double>::infinity();
  size_t best = kNoNeighbour;
  for (const size_t h : {hint, second_hint}) {
    if (h < lo || h >= hi) continue;
    const size_t gap = h > query_index ? h - query_index : query_index - h;
    if (gap <= exclusion) continue;
    // Same arithmetic (and order) as nanoflann's L2_Simple_Adaptor, so an
    // equal-distance point found by the tree compares exactly.
    const double* p = e.point(h);
    double d2 = 0.0;
    for (size_t m = 0; m < e.dim; ++m) {
      const double diff = query[m] - p[m];
      d2 += diff * diff;
    }
    if (d2 < best2 || (d2 == best2 && h < best)) {
      best2 = d2;
      best = h;
    }
  }
  if (best != kNoNeighbour) result->Seed(best2, best);
}

// Two ExcludingNearest searches fed by one walk: the walk is bounded by the
// looser of the two, each keeps its own answer.
class TwoNearest {
 public:
  using DistanceType = double;
  TwoNearest(ExcludingNearest* a, ExcludingNearest* b) : a_(a), b_(b) {}
  bool addPoint(double dist2, size_t index) {
    if (dist2 < a_->worstDist()) a_->addPoint(dist2, index);
    if (dist2 < b_->worstDist()) b_->addPoint(dist2, index);
    return true;
  }
  double worstDist() const { return std::max(a_->worstDist(), b_->worstDist()); }
  bool full() const { return a_->full() || b_->full(); }

 private:
  ExcludingNearest* a_;
  ExcludingNearest* b_;
};

}  // namespace

struct NeighbourIndex::Impl {
  virtual ~Impl() = default;
  virtual void Search(ExcludingNearest* result, const double* query) const = 0;
  virtual void Search(TwoNearest* result, const double* query) const = 0;
};

namespace {

template <int kDim>
struct TreeImpl final : NeighbourIndex::Impl {
  EmbeddingAdaptor adaptor;
  Tree<kDim> tree;
  TreeImpl(const Embedding& e, size_t count)
      : adaptor{&e, count},
        tree(static_cast<int>(e.dim), adaptor,
             nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}
  void Search(ExcludingNearest* result, const double* query) const override {
    tree.findNeighbors(*result, query, nanoflann::SearchParams());
  }
  void Search(TwoNearest* result, const double* query) const override {
    tree.findNeighbors(*result, query, nanoflann::SearchParams());
  }
};

// d = 1: the points sorted by value (ties by index); a query scans outwards
// from its place in the order and stops on each side at the first point
// farther than the best so far. (q − a)² is monotone in a along a sorted
// line in floating point too, so this is the exact brute-force answer with
// the same arithmetic as the tree, in O(log N) plus the scan instead of a
// tree walk.
struct SortedLineImpl final : NeighbourIndex::Impl {
  std::vector<double> value;  // sorted
  std::vector<size_t> index;  // point index of value[p]
  SortedLineImpl(const Embedding& e, size_t count) : value(count), index(count) {
    // (value, index) pairs sort by value, then index, without indirection.
    std::vector<std::pair<double, size_t>> sorted(count);
    for (size_t i = 0; i < count; ++i) sorted[i] = {e.coords[i], i};
    std::sort(sorted.begin(), sorted.end());
    for (size_t p = 0; p < count; ++p) {
      value[p] = sorted[p].first;
      index[p] = sorted[p].second;
    }
  }
  void Search(ExcludingNearest* result, const double* query) const override {
    Scan(result, query);
  }
  void Search(TwoNearest* result, const double* query) const override { Scan(result, query); }
  template <class Result>
  void Scan(Result* result, const double* query) const {
    const double q = query[0];
    const size_t start = static_cast<size_t>(
        std::lower_bound(value.begin(), value.end(), q) - value.begin());
    for (size_t p = start; p < value.size(); ++p) {
      const double diff = q - value[p];
      const double d2 = diff * diff;
      if (!(d2 < result->worstDist())) break;
      result->addPoint(d2, index[p]);
    }
    for (size_t p = start; p-- > 0;) {
      const double diff = q - value[p];
      const double d2 = diff * diff;
      if (!(d2 < result->worstDist())) break;
      result->addPoint(d2, index[p]);
    }
  }
};

template <int kDim>
std::unique_ptr<NeighbourIndex::Impl> MakeTree(const Embedding& e, size_t count) {
  if constexpr (kDim == 1) {
    if (e.dim == 1) return std::make_unique<SortedLineImpl>(e, count);
    return MakeTree<2>(e, count);
  } else if constexpr (kDim > static_cast<int>(kMaxStaticDim)) {
    return std::make_unique<TreeImpl<-1>>(e, count);
  } else {
    if (e.dim == static_cast<size_t>(kDim)) return std::make_unique<TreeImpl<kDim>>(e, count);
    return MakeTree<kDim + 1>(e, count);
  }
}

}  // namespace

NeighbourIndex::NeighbourIndex(const Embedding& embedding, size_t n_indexed) {
  n_indexed_ = n_indexed == 0 ? embedding.n_points : n_indexed;
  if (n_indexed_ > embedding.n_points) {
    throw InputError("neighbour index: " + std::to_string(n_indexed_) +
                     " points requested but the embedding has " +
                     std::to_string(embedding.n_points));
  }
  embedding_ = &embedding;
  impl_ = MakeTree<1>(embedding, n_indexed_);
}

NeighbourIndex::~NeighbourIndex() = default;

size_t NeighbourIndex::Nearest(const double* query, size_t query_index, size_t exclusion,
                               double* dist2, size_t hint, size_t second_hint) const {
  return Search(query, query_index, exclusion, 0, n_indexed_, dist2, hint, second_hint);
}

size_t NeighbourIndex::NearestInRange(const double* query, size_t query_index, size_t exclusion,
                                      size_t lo, size_t hi, double* dist2, size_t hint) const {
  return Search(query, query_index, exclusion, lo, std::min(hi, n_indexed_), dist2, hint,
                kNoNeighbour);
}

size_t NeighbourIndex::Search(const double* query, size_t query_index, size_t exclusion, size_t lo,
                              size_t hi, double* dist2, size_t hint, size_t second_hint) const {
  ExcludingNearest result(query_index, exclusion, lo, hi);
  SeedHints(*embedding_, &result, query, query_index, exclusion, lo, hi, hint, second_hint);
  impl_->Search(&result, query);
  if (dist2 != nullptr) *dist2 = result.dist2();
  return result.index();
}

NeighbourIndex::Pair NeighbourIndex::NearestTwo(const double* query, size_t query_index,
                                                size_t exclusion_a, size_t hint_a,
                                                size_t second_hint_a, size_t exclusion_b,
                                                size_t limit_b, size_t hint_b) const {
  limit_b = std::min(limit_b, n_indexed_);
  ExcludingNearest a(query_index, exclusion_a, 0, n_indexed_);
  ExcludingNearest b(query_index, exclusion_b, 0, limit_b);
  SeedHints(*embedding_, &a, query, query_index, exclusion_a, 0, n_indexed_, hint_a, second_hint_a);
  SeedHints(*embedding_, &b, query, query_index, exclusion_b, 0, limit_b, hint_b, kNoNeighbour);
  TwoNearest both(&a, &b);
  impl_->Search(&both, query);
  Pair out;
  out.a = a.index();
  out.a_dist2 = a.dist2();
  out.b = b.index();
  out.b_dist2 = b.dist2();
  return out;
}

}  // namespace ankletune::gait
