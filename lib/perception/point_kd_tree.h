// Private to kpam2_registration: a 3-D k-d tree (nanoflann) over a fixed point array, answering
// "nearest point within a radius" queries. Not installed, not included by public headers.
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

  // Index of the point nearest to `p` with squared distance < d2_max, or kNone; its squared
  // distance in *d2. `hint` (a point index or kNone), if within range, seeds the search bound:
  // the answer is the same nearest point, found faster when the hint is close (the previous match).
  std::uint32_t Nearest(const Vector3& p, double d2_max, std::uint32_t hint, double* d2) const {
    Best best{d2_max, kNone};
    if (hint != kNone) {
      const double h2 = (p - (*adaptor_.points)[hint]).squaredNorm();
      if (h2 < d2_max) best = Best{h2, hint};
    }
    index_.findNeighbors(best, p.data(), nanoflann::SearchParams());
    *d2 = best.d2;
    return best.index;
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

  // nanoflann result set keeping the single nearest point below the current bound.
  struct Best {
    using DistanceType = double;
    using IndexType = std::uint32_t;
    double d2;
    std::uint32_t index;
    bool full() const { return true; }
    double worstDist() const { return d2; }
    bool addPoint(double dist2, std::uint32_t i) {
      if (dist2 < d2) {  // nanoflann checks against the bound at leaf entry only
        d2 = dist2;
        index = i;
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
