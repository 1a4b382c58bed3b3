// The coupling layer on 2 ranks: void fraction and mean particle velocity of
// particles on block edges and periodic corners are bitwise equal to a
// 1-rank, 1-block reference that each rank computes alone (MPI_COMM_SELF),
// for every void-fraction model (docs/theory/void_fraction.md §4.1: identical α_f on 1, 2, 8 ranks).
#include <gtest/gtest.h>

#include "../coupling/coupling_test_util.hpp"
#include "grainflow/coupling/void_fraction.hpp"

namespace gf::coupling {
namespace {
using namespace gf::coupling::test;

TEST(MpiCoupling, VoidFractionBitwiseEqualToOneRank) {
  parallel::Comm world;
  ASSERT_EQ(world.size(), 2);
  parallel::Comm self(MPI_COMM_SELF);
  const auto g = grid::Grid::uniform({0.0, 0.0, 0.0}, {0.012, 0.010, 0.016}, {12, 10, 16});
  const double r = 0.7e-3;
  for (std::array<bool, 3> per : {std::array<bool, 3>{true, true, true}, std::array<bool, 3>{true, true, false}}) {
    for (auto cuts : {std::array<std::vector<int>, 3>{{{}, {}, {8}}},            // stacked in z, one block each
                      std::array<std::vector<int>, 3>{{{5}, {3, 7}, {4, 11}}}}) {  // 12 blocks over 2 ranks
      const parallel::Decomposition dc(g, per, cuts, 2);
      const parallel::Decomposition one(g, per, {}, 1);
      auto ps = tricky_particles(one, r, 80, 3);
      // Particles exactly on the z cut plane and on periodic images of it.
      ps.push_back({{3e-3, 4e-3, g.face(2, 8)}, {0.1, 0.2, 0.3}, r});
      ps.push_back({{g.face(0, 5), g.face(1, 7), g.face(2, 11)}, {-0.1, 0.0, 0.3}, r});
      for (VoidFractionModel m : {VoidFractionModel::centre, VoidFractionModel::divided, VoidFractionModel::trilinear,
                                  VoidFractionModel::diffusion}) {
        DepositionSettings s{m, 2.0e-3, r};
        VoidFraction vf(dc, world, s, 0.01);
        grid::BlockField<double> a(dc.local_boxes(world.rank()), 1, 1, -1.0), u(dc.local_boxes(world.rank()), 1, 3, -1.0);
        const auto mine = store_for_rank(dc, world.rank(), ps);
        vf.compute(mine, a);
        vf.mean_particle_velocity(mine, u);
        VoidFraction ref(one, self, s, 0.01);
        grid::BlockField<double> ar(one.local_boxes(0), 1, 1, -2.0), ur(one.local_boxes(0), 1, 3, -2.0);
        const auto all = store_for_rank(one, 0, ps);
        ref.compute(all, ar);
        ref.mean_particle_velocity(all, ur);
        int diff = 0, seen = 0;
        for (int b = 0; b < a.num_blocks(); ++b) {
          const auto& bx = a.box(b);
          for (int k = bx.lo[2]; k < bx.hi[2]; ++k)
            for (int j = bx.lo[1]; j < bx.hi[1]; ++j)
              for (int i = bx.lo[0]; i < bx.hi[0]; ++i) {
                ++seen;
                diff += a.view(b)(i, j, k) != ar.view(0)(i, j, k);
                for (int c = 0; c < 3; ++c) diff += u.view(b)(i, j, k, c) != ur.view(0)(i, j, k, c);
              }
        }
        EXPECT_EQ(diff, 0) << "model " << void_fraction_model_names()[int(m)] << " rank " << world.rank();
        EXPECT_EQ(world.sum(static_cast<std::int64_t>(seen)), g.box().volume());
      }
    }
  }
}

}  // namespace
}  // namespace gf::coupling
