// Piece output on one rank: a ParticleStore's owned particles (ghosts left
// out), and cell fields over many blocks, whose pieces together must hold
// exactly the values of the same field written as one whole-grid file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <limits>

#include "grainflow/io/vtk_parallel.hpp"
#include "io_test_dir.hpp"
#include "vtk_test_reader.hpp"

using namespace gf;
using io::testing::same_bits;
using io::testing::ScratchDir;
using io::testing::tags;
using io::testing::VtkFile;

TEST(VtkParallel, ParticleStoreOwnedOnly) {
  ScratchDir dir;
  dem::ParticleStore s;
  for (int i = 0; i < 4; ++i)
    s.add(100 + i, i % 2, 1e-3 * (i + 1), 2e-6 * (i + 1), {0.1 * i, 0.2, 1.0 / 3.0}, {1.0 * i, -1.0, 0.0},
          {0.0, 0.0, 5.0 * i}, 0, 7 * i - 3);
  s.add_ghost_from(0, {1.0, 0.0, 0.0});  // a periodic image: not output
  ASSERT_EQ(s.size(), 5);
  const parallel::Comm self(MPI_COMM_SELF);
  const auto master = io::write_particles_parallel(self, dir / "out", "particles_000001", s);
  EXPECT_TRUE(std::filesystem::exists(master));
  const VtkFile p(dir / ("out/" + io::particle_piece_name("particles_000001", 0)));
  EXPECT_EQ(tags(p.xml, "Piece")[0].attr.at("NumberOfPoints"), "4");
  EXPECT_EQ(p.values<std::int64_t>("id"), (std::vector<std::int64_t>{100, 101, 102, 103}));
  EXPECT_EQ(p.values<std::int32_t>("type"), (std::vector<std::int32_t>{0, 1, 0, 1}));
  EXPECT_EQ(p.values<std::int32_t>("tag"), (std::vector<std::int32_t>{-3, 4, 11, 18}));
  EXPECT_TRUE(same_bits(p.values<double>("radius"), std::vector<double>(s.radius.begin(), s.radius.begin() + 4)));
  const auto x = p.values<double>("Points");
  ASSERT_EQ(x.size(), 12u);
  EXPECT_EQ(x[3], 0.1);
  EXPECT_EQ(x[11], 1.0 / 3.0);
  EXPECT_EQ(p.values<double>("omega")[11], 15.0);
  const VtkFile m(master);
  EXPECT_EQ(tags(m.xml, "Piece").size(), 1u);
  EXPECT_EQ(tags(m.xml, "PDataArray").size(), 9u);  // 8 arrays + Points
  EXPECT_EQ(dir.tmp_files(), 0);
}

TEST(VtkParallel, ManyBlocksEqualOneWholeGrid) {
  ScratchDir dir;
  const grid::Grid g = grid::Grid::uniform({0, 0, 0}, {1.0, 0.5, 0.25}, {8, 4, 2});
  const parallel::Comm self(MPI_COMM_SELF);
  const auto one = parallel::Decomposition::uniform(g, {true, false, false}, {1, 1, 1}, 1);
  const auto many = parallel::Decomposition::uniform(g, {true, false, false}, {4, 2, 1}, 1);
  auto fill = [&](const parallel::Decomposition& d) {
    grid::BlockField<double> f(d.local_boxes(0), 2, 3, std::numeric_limits<double>::quiet_NaN());
    for (int b = 0; b < f.num_blocks(); ++b) {
      auto v = f.view(b);
      const auto& bx = f.box(b);
      for (int k = bx.lo[2]; k < bx.hi[2]; ++k)
        for (int j = bx.lo[1]; j < bx.hi[1]; ++j)
          for (int i = bx.lo[0]; i < bx.hi[0]; ++i)
            for (int c = 0; c < 3; ++c) v(i, j, k, c) = (i + 8 * (j + 4 * k)) / 3.0 + c;
    }
    return f;
  };
  const auto f1 = fill(one), f8 = fill(many);
  io::write_fields_parallel(self, one, dir.path().string(), "whole", {{"u", &f1}});
  const auto master = io::write_fields_parallel(self, many, dir.path().string(), "split", {{"u", &f8}});
  const VtkFile whole(dir / io::block_piece_name("whole", 0));
  const auto all = whole.values<double>("u");
  ASSERT_EQ(all.size(), 8u * 4 * 2 * 3);
  const VtkFile m(master);
  EXPECT_EQ(tags(m.xml, "PRectilinearGrid")[0].attr.at("WholeExtent"), "0 8 0 4 0 2");
  const auto pieces = tags(m.xml, "Piece");
  ASSERT_EQ(pieces.size(), 8u);
  std::vector<int> covered(8 * 4 * 2, 0);
  for (const auto& pc : pieces) {
    const VtkFile f(dir / pc.attr.at("Source"));
    int e[6];
    std::sscanf(pc.attr.at("Extent").c_str(), "%d %d %d %d %d %d", &e[0], &e[1], &e[2], &e[3], &e[4], &e[5]);
    EXPECT_EQ(tags(f.xml, "Piece")[0].attr.at("Extent"), pc.attr.at("Extent"));
    const auto u = f.values<double>("u");
    std::size_t c = 0;
    for (int k = e[4]; k < e[5]; ++k)
      for (int j = e[2]; j < e[3]; ++j)
        for (int i = e[0]; i < e[1]; ++i, ++c) {
          const int gcell = i + 8 * (j + 4 * k);
          ++covered[gcell];
          for (int q = 0; q < 3; ++q) EXPECT_EQ(u[3 * c + q], all[3 * gcell + q]);
        }
    EXPECT_EQ(c * 3, u.size());
    // Piece coordinates are the grid faces of its extent.
    const auto x = f.values<double>("x");
    for (int i = e[0]; i <= e[1]; ++i) EXPECT_EQ(x[i - e[0]], g.face(0, i));
  }
  for (int n : covered) EXPECT_EQ(n, 1);  // the pieces tile the grid exactly once
}
