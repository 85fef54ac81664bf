// Which sub-model is active for each mode of the contact law. Chosen once per
// run from the scenario; the force loop is instantiated for the combination,
// so a scene pays only for what it asks for (see contact/law.hpp).
#pragma once
#include <string>

#include "contact/material.hpp"

namespace terron {

enum class DampingModel { none, viscous };
enum class TangentialModel { none, history };
enum class CohesionModel { none, contact, bond };
enum class RollingModel { none, constant };

struct ContactModel {
  NormalModel normal = NormalModel::hentz;
  DampingModel damping = DampingModel::viscous;
  TangentialModel tangential = TangentialModel::history;
  CohesionModel cohesion = CohesionModel::none;
  RollingModel rolling = RollingModel::none;
  HentzConstants hentz;
  // Bond choices the paper leaves open (docs/model.md); each result names them.
  double bond_distance_factor = 1.01;  // pairs with d < factor (r_a + r_b) are bonded
  bool bond_starts_unloaded = true;    // the bond's rest length is the distance at bonding
  bool bond_reform = false;            // a new contact forms a new bond
};

}  // namespace terron
