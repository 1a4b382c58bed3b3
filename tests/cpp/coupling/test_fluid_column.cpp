// A laterally periodic column of 1 × 1 × n cells (coupling-notes request 4): uniform inflow through it is an
// exact steady state, the momentum system is solved by the first iterate (residual 0) and must count as
// converged (hypre flags the PCG breakdown on a zero residual). Check: 20 steps run, the velocity stays the inlet
// velocity to round-off (1e-12 relative: mass conservation through a uniform column).
#include <gtest/gtest.h>

#include "coupling_test_util.hpp"
#include "grainflow/cfd/vans_solver.hpp"
#include "grainflow/parallel/decomposition.hpp"

using namespace gf;
using namespace gf::coupling::test;

TEST(FluidColumn, OneByOneLateralGridConverges) {
  parallel::Comm comm;
  const double U = 0.01, h = 2e-3;
  const auto g = grid::Grid::uniform({0, 0, 0}, {h, h, 8 * h}, {1, 1, 8});
  const auto dc = parallel::Decomposition::uniform(g, {true, true, false}, {1, 1, 1}, 1);
  cfd::VansConfig fc = inflow_column_config(cfd::VansModel::B, U);
  fc.dt = 1e-3;
  cfd::VansSolver fluid(dc, comm, fc);
  for (int n = 0; n < 20; ++n) ASSERT_NO_THROW(fluid.step()) << "step " << n;
  grid::BlockField<double> Uc(dc.local_boxes(comm.rank()), 1, 3, 0.0);
  fluid.cell_velocity(Uc);
  const auto v = Uc.view(0);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(v(0, 0, k, 2), U, 1e-12 * U) << k;
    EXPECT_NEAR(v(0, 0, k, 0), 0.0, 1e-12 * U);
  }
}
