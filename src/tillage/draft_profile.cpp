#include "tillage/draft_profile.hpp"

namespace terron {

DraftProfileShares draft_profile_shares(const std::vector<std::array<double, 3>>& profile,
                                        double bin, double cutting_edge_depth) {
  DraftProfileShares s;
  double at_edge = 0, above_surface = 0;
  for (std::size_t k = 0; k < profile.size(); ++k) {
    s.total += profile[k][0];
    if (k < 2) at_edge += profile[k][0];
    if (double(k) * bin >= cutting_edge_depth) above_surface += profile[k][0];
  }
  if (s.total != 0) {
    s.at_edge = at_edge / s.total;
    s.above_surface = above_surface / s.total;
  }
  return s;
}

}  // namespace terron
