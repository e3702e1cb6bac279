// The pointing model of a mount aligned by hand (north by compass, a level bubble), as the
// calibration's acceptance injects it: IA 1.3, IE -0.4, AN 0.2, AW -0.15, CA 0.05, NPAE 0.03,
// TF 0.02 deg (az-el names; the same terms serve the other mount types).
#pragma once

#include "lazo/mount/pointing.hpp"

namespace lazo::test {

inline PointingModel hand_aligned_model() {
  PointingModel m;
  m.set(PointingTerm::kIndex0, 1.3);
  m.set(PointingTerm::kIndex1, -0.4);
  m.set(PointingTerm::kTilt0, 0.2);
  m.set(PointingTerm::kTilt1, -0.15);
  m.set(PointingTerm::kCollimation, 0.05);
  m.set(PointingTerm::kNonPerp, 0.03);
  m.set(PointingTerm::kFlexure, 0.02);
  return m;
}

}  // namespace lazo::test
