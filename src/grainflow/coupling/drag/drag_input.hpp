// gf::coupling drag-law inputs shared by every *_kernel.hpp: one particle's
// diameter and slip, the local void fraction and the fluid properties.
// Convention (docs/theory/drag.md §5.1): each law returns the Model-A per-particle
// coefficient K^A_p [kg/s] with F_D = K^A_p (u − v_p); Model B divides by α_f.
// Docs: docs/models/drag/README.md.
#pragma once

#include <algorithm>
#include <cmath>

#include "grainflow/core/vec3.hpp"

namespace gf::coupling::drag {

inline constexpr double kPi = 3.14159265358979323846;

struct DragInput {
  double d_p = 0.0;      // particle diameter [m]
  double w = 0.0;        // slip magnitude |u − v_p| [m/s]
  double alpha_f = 1.0;  // void fraction at the particle, before the law's clamp [-]
  double rho_f = 0.0;    // fluid density [kg/m^3]
  double mu_f = 0.0;     // dynamic viscosity [Pa s]
};

// Clamp of the interpolated void fraction to [lo, 1] (docs/theory/drag.md §5.9).
GF_HD inline double clamp_alpha(double alpha_f, double lo) { return alpha_f < lo ? lo : (alpha_f > 1.0 ? 1.0 : alpha_f); }

// Stokes drag coefficient 3π μ_f d_p [kg/s], the Re → 0 limit of every law (docs/theory/drag.md §5.1).
GF_HD inline double stokes_K(double d_p, double mu_f) { return 3.0 * kPi * mu_f * d_p; }

}  // namespace gf::coupling::drag
