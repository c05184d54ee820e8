#include "aerostack/geometry/pixel_convention.h"

namespace aerostack {

Affine2 OpenCvMapFromBoxConvention(const Affine2& A) {
  // x_cv = A * (u_cv + 1/2, v_cv + 1/2) - 1/2
  Affine2 M = A;
  M(0, 2) += 0.5 * (A(0, 0) + A(0, 1)) - 0.5;
  M(1, 2) += 0.5 * (A(1, 0) + A(1, 1)) - 0.5;
  return M;
}

}  // namespace aerostack
