// Picks the instantiation of a particle-surface kernel (walls, tools) for the
// scenario's sub-models, once per step. Surfaces see cohesion as adhesion in
// the shear cap ("contact"), never as bonds, so 16 combinations exist.
// Kernel<D, T, C, R>::run is the instantiated function; Fn its pointer type.
#pragma once
#include "contact/contact_model.hpp"

namespace terron {

template <class Fn, template <DampingModel, TangentialModel, CohesionModel, RollingModel> class K>
Fn pick_surface_kernel(const ContactModel& m) {
  constexpr auto N = CohesionModel::none, A = CohesionModel::contact;
  constexpr auto DN = DampingModel::none, DV = DampingModel::viscous;
  constexpr auto TN = TangentialModel::none, TH = TangentialModel::history;
  constexpr auto RN = RollingModel::none, RC = RollingModel::constant;
  static const Fn table[16] = {
      K<DN, TN, N, RN>::run, K<DN, TN, N, RC>::run, K<DN, TN, A, RN>::run, K<DN, TN, A, RC>::run,
      K<DN, TH, N, RN>::run, K<DN, TH, N, RC>::run, K<DN, TH, A, RN>::run, K<DN, TH, A, RC>::run,
      K<DV, TN, N, RN>::run, K<DV, TN, N, RC>::run, K<DV, TN, A, RN>::run, K<DV, TN, A, RC>::run,
      K<DV, TH, N, RN>::run, K<DV, TH, N, RC>::run, K<DV, TH, A, RN>::run, K<DV, TH, A, RC>::run};
  const int code = (int(m.damping == DampingModel::viscous) << 3) |
                   (int(m.tangential == TangentialModel::history) << 2) |
                   (int(m.cohesion != CohesionModel::none) << 1) |
                   int(m.rolling == RollingModel::constant);
  return table[code];
}

}  // namespace terron
