// Delay embedding of a scalar series and exact nearest-neighbour search in it.
//
// Takens' reconstruction as the paper writes it (Methods, "Maximum Lyapunov
// Exponents", eq. 3): s(n) = [x(n), x(n + τ), …, x(n + (d − 1)τ)],
// n = 0 … N − (d − 1)τ − 1.
//
// NeighbourIndex answers "the nearest indexed point to s(q) whose time index j
// satisfies |j − q| > exclusion" through a nanoflann k-d tree (1.4.2 API). The
// temporal exclusion (a Theiler window) is applied inside the tree search by
// a result set that refuses excluded indices, so the answer is exactly the
// brute-force one; ties in distance resolve to the smaller index. For d = 1
// the index is the points sorted by value instead (an outward scan from the
// query's place, same answer, no tree walk).
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

namespace ankletune::gait {

struct Embedding {
  size_t dim = 0;
  size_t delay = 0;
  size_t n_points = 0;
  std::vector<double> coords;  // row-major, n_points × dim
  const double* point(size_t i) const { return coords.data() + i * dim; }
};

// Throws datasets::InputError if dim or delay is 0 or the series is too short
// for one point.
Embedding DelayEmbed(const std::vector<double>& x, size_t dim, size_t delay);

inline constexpr size_t kNoNeighbour = std::numeric_limits<size_t>::max();

class NeighbourIndex {
 public:
  // Indexes points 0 … n_indexed − 1 of `embedding` (all if n_indexed == 0).
  // `embedding` must outlive the index.
  explicit NeighbourIndex(const Embedding& embedding, size_t n_indexed = 0);
  ~NeighbourIndex();
  NeighbourIndex(const NeighbourIndex&) = delete;
  NeighbourIndex& operator=(const NeighbourIndex&) = delete;

  // Nearest indexed point to `query` among indices j with |j − query_index| >
  // exclusion; kNoNeighbour if none. *dist2 receives the squared distance.
  // `hint` (an index, or kNoNeighbour) is a likely answer, e.g. the previous
  // query's neighbour + 1 when walking along a trajectory: its distance
  // bounds the search from the start, which prunes most of the tree. The
  // result does not depend on the hints (the closer of the two is used).
  size_t Nearest(const double* query, size_t query_index, size_t exclusion, double* dist2,
                 size_t hint = kNoNeighbour, size_t second_hint = kNoNeighbour) const;

  // The same restricted to candidates j ∈ [lo, hi) (the reference range of
  // one of several overlapping windows indexed together): the exact nearest
  // of that subset, ties → smaller index; the returned index is the point's
  // own (not relative to lo).
  size_t NearestInRange(const double* query, size_t query_index, size_t exclusion, size_t lo,
                        size_t hi, double* dist2, size_t hint = kNoNeighbour) const;

  // Two searches in one tree walk, for callers that need both answers for
  // the same query (FNN's neighbour and Rosenstein's at one dimension):
  // search a is Nearest(query, query_index, exclusion_a, …, hint_a), search
  // b the same with exclusion_b among indices < limit_b. Each answer is
  // exactly its own search's; the walk visits what the looser of the two
  // bounds requires.
  struct Pair {
    size_t a = kNoNeighbour, b = kNoNeighbour;
    double a_dist2 = 0.0, b_dist2 = 0.0;
  };
  Pair NearestTwo(const double* query, size_t query_index, size_t exclusion_a, size_t hint_a,
                  size_t second_hint_a, size_t exclusion_b, size_t limit_b, size_t hint_b) const;

  size_t size() const { return n_indexed_; }

  struct Impl;  // the k-d tree, defined in embedding.cpp

 private:
  size_t Search(const double* query, size_t query_index, size_t exclusion, size_t lo, size_t hi,
                double* dist2, size_t hint, size_t second_hint) const;

  const Embedding* embedding_ = nullptr;
  std::unique_ptr<Impl> impl_;
  size_t n_indexed_ = 0;
};

}  // namespace ankletune::gait
