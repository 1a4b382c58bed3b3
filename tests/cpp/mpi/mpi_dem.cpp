// DEM on 2 ranks against the same run on 1 rank (each rank repeats the
// serial run on MPI_COMM_SELF): a dense, lively packing with friction,
// EPSD2, gravity, walls, a periodic axis and a block cut through it, so that
// pairs cross both the cut and the periodic boundary through ghosts. The
// only difference between the runs is the order of floating-point sums
// (particle order after sorting, ghost images), so they agree to round-off
// amplified over 1000 steps; the target is 1e-12 (relative to the
// packing's length and speed scales).
#include <gtest/gtest.h>

#include <cstdio>

#include "../dem/dem_test_util.hpp"

namespace gf::dem::test {
namespace {

constexpr double kL = 0.0165;  // packing footprint [m]

DemConfig mpi_config() {
  DemConfig c = make_config(1e-6, 0.84, 0.48, 0.05, RollingModel::epsd2);
  c.materials = make_materials(0.84, 0.48, 0.05, 2);
  c.gravity = {0.3, 0.0, -9.81};
  return c;
}

void add_walls_and_particles(DemSolver& s, const parallel::Decomposition& d, int rank) {
  s.add_plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  s.add_plane_wall({0, 0, 0}, {0, 1, 0}, 1);
  s.add_plane_wall({0, kL, 0}, {0, -1, 0}, 1);
  // Same lattice everywhere; each rank keeps the particles it owns.
  DemSolver all(mpi_config(), d, parallel::Comm(MPI_COMM_SELF));
  add_lattice(all, 5, 0.0033, {0, 0, 0}, 1.0, 5);
  const auto& p = all.particles();
  for (int i = 0; i < p.n_local; ++i)
    if (d.rank_of_point(p.x[i]) == rank)
      s.particles().add(p.id[i], p.type[i], p.radius[i], p.mass[i], p.x[i], p.v[i], p.omega[i], 0,
                        static_cast<std::int32_t>(3 * p.id[i] + 1));  // a tag that follows the particle
}

TEST(MpiDem, TwoRanksAgreeWithOneRank) {
  parallel::Comm world;
  ASSERT_EQ(world.size(), 2);
  const parallel::Comm self(MPI_COMM_SELF);
  const parallel::Decomposition d1 = make_decomp({0, 0, 0}, {kL, kL, 0.025}, {true, false, false}, {1, 1, 1}, 1, 10);
  const parallel::Decomposition d2 = make_decomp({0, 0, 0}, {kL, kL, 0.025}, {true, false, false}, {2, 1, 1}, 2, 10);
  DemSolver serial(mpi_config(), d1, self);
  add_walls_and_particles(serial, d1, 0);
  DemSolver dist(mpi_config(), d2, world);
  add_walls_and_particles(dist, d2, world.rank());
  serial.setup();
  dist.setup();
  std::int64_t contact_steps = 0;
  for (int k = 0; k < 1000; ++k) {
    serial.step();
    dist.step();
    const std::int64_t c1 = serial.contact_count(), c2 = dist.contact_count();
    EXPECT_EQ(c1, c2) << "step " << k;
    contact_steps += c2;
  }
  const KineticEnergy k1 = serial.kinetic_energy(), k2 = dist.kinetic_energy();
  const Snapshot ref = snapshot(serial.particles());
  const Snapshot mine = snapshot(dist.particles());
  double dx = 0.0, dv = 0.0, dw = 0.0;
  std::size_t r = 0;
  for (std::size_t i = 0; i < mine.id.size(); ++i) {
    while (r < ref.id.size() && ref.id[r] < mine.id[i]) ++r;
    ASSERT_LT(r, ref.id.size());
    ASSERT_EQ(ref.id[r], mine.id[i]);
    dx = std::max(dx, norm(mine.x[i] - ref.x[r]));
    dv = std::max(dv, norm(mine.v[i] - ref.v[r]));
    dw = std::max(dw, norm(mine.w[i] - ref.w[r]));
  }
  // Tags travel with their particles through migration across the cut and the periodic side.
  const ParticleStore& pd = dist.particles();
  for (int i = 0; i < pd.n_local; ++i) EXPECT_EQ(pd.tag[i], 3 * pd.id[i] + 1) << "particle " << pd.id[i];
  dx = world.max(dx);
  dv = world.max(dv);
  dw = world.max(dw);
  const std::int64_t n_total = world.sum(static_cast<std::int64_t>(mine.id.size()));
  if (world.rank() == 0)
    std::printf("[ mpi dem ] %lld particles, contact-steps %lld, max |dx| %.2e m, |dv| %.2e m/s, |dw| %.2e 1/s, "
                "KE %.12e vs %.12e J\n",
                static_cast<long long>(n_total), static_cast<long long>(contact_steps), dx, dv, dw, k1.total(),
                k2.total());
  EXPECT_EQ(n_total, 125);
  EXPECT_GT(contact_steps, 2000);
  EXPECT_LT(dx, 1e-12 * kL);   // positions relative to the packing size
  EXPECT_LT(dv, 1e-12 * 1.0);  // velocities relative to the initial speed scale 1 m/s
  EXPECT_LT(dw, 1e-12 * 1e3);  // angular velocities relative to v / r ≈ 700 1/s
  EXPECT_NEAR(k2.total(), k1.total(), 1e-12 * k1.total());
}

}  // namespace
}  // namespace gf::dem::test
