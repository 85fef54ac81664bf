// Where a pass's steady draft acts along the tool's height (TillageResult::profile: the
// window's mean force in bins of one grain radius from the cutting edge up, the first bin
// also holding what acts below the edge). Why it is reported: in a bonded soil most of the
// draft can act at the cutting edge, the force of the bonds breaking there (it follows their
// tensile strength and cohesion, and it stays at grains 0.6x as large), which the wedge model
// does not have (BENCHMARKS.md, "A softening bond, and the cutting edge's force"); the ratio
// to the wedge then compares unlike things.
#pragma once
#include <array>
#include <vector>

namespace terron {

struct DraftProfileShares {
  double total = 0;          // N: the bins' sum, the steady draft
  double at_edge = 0;        // share within one grain diameter (two bins) of the cutting edge
  double above_surface = 0;  // share on bins starting at or above the soil's surface
};

// profile: per bin draft, vertical, side [N]; bin [m]; cutting_edge_depth: the edge's depth
// below the surface [m]. Shares are 0 when the bins sum to 0.
DraftProfileShares draft_profile_shares(const std::vector<std::array<double, 3>>& profile,
                                        double bin, double cutting_edge_depth);

// Above this share of the draft at the edge, a run warns that its wedge ratio is not like for
// like.
constexpr double kEdgeDominatedShare = 0.5;

}  // namespace terron
