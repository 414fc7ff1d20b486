// Private to kpam2_registration: a 3-D k-d tree (nanoflann) over a fixed point array, answering
// "two nearest points within a radius" queries. Not included by public headers.
#pragma once

#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <vector>

#include "common/notation.h"

namespace kpam2 {

class PointKdTree {
 public:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  // `points` must outlive the tree and not change.
  explicit PointKdTree(const std::vector<Vector3>& points, int leaf_max_size = kLeafMaxSize)
      : adaptor_{&points}, index_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_max_size)) {}

  // The two points nearest to `p` with squared distance < d2_max (index kNone where there are
  // fewer), nearest first. `hint` (indices or kNone, e.g. the previous answer) only seeds the
  // search bound: the answer is the same, found faster when the hints are close.
  struct Two {
    std::uint32_t index[2];
    double d2[2];
  };
  Two NearestTwo(const Vector3& p, double d2_max, const std::uint32_t hint[2]) const {
    BestTwo best(d2_max);
    for (int k = 0; k < 2; ++k)
      if (hint[k] != kNone) best.addPoint((p - (*adaptor_.points)[hint[k]]).squaredNorm(), hint[k]);
    index_.findNeighbors(best, p.data(), nanoflann::SearchParams());
    return best.two;
  }

 private:
  static constexpr int kLeafMaxSize = 10;

  struct Adaptor {
    const std::vector<Vector3>* points;
    size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(std::uint32_t i, size_t dim) const { return (*points)[i][dim]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };

  // nanoflann result set keeping the two nearest points below the bound; nanoflann compares
  // against worstDist() only at a leaf's entry, and may offer a seeded point again.
  struct BestTwo {
    using DistanceType = double;
    using IndexType = std::uint32_t;
    explicit BestTwo(double d2_max) : two{{kNone, kNone}, {d2_max, d2_max}} {}
    Two two;
    bool full() const { return true; }
    double worstDist() const { return two.d2[1]; }
    bool addPoint(double dist2, std::uint32_t i) {
      if (i == two.index[0] || i == two.index[1] || !(dist2 < two.d2[1])) return true;
      if (dist2 < two.d2[0]) {
        two.index[1] = two.index[0];
        two.d2[1] = two.d2[0];
        two.index[0] = i;
        two.d2[0] = dist2;
      } else {
        two.index[1] = i;
        two.d2[1] = dist2;
      }
      return true;
    }
  };

  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor, double, std::uint32_t>,
                                                    Adaptor, 3, std::uint32_t>;
  Adaptor adaptor_;
  Index index_;
};

}  // namespace kpam2
