// gf::io parallel VTK output (see vtk_parallel.hpp).
#include "grainflow/io/vtk_parallel.hpp"

#include <cstdio>
#include <filesystem>

#include "grainflow/core/error.hpp"
#include "grainflow/io/atomic_file.hpp"

namespace gf::io {

namespace {

std::string join_path(const std::string& dir, const std::string& name) {
  return dir.empty() ? name : (std::filesystem::path(dir) / name).string();
}

}  // namespace

std::string particle_piece_name(const std::string& stem, int rank) {
  char b[32];
  std::snprintf(b, sizeof b, "_r%05d.vtu", rank);
  return stem + b;
}

std::string block_piece_name(const std::string& stem, int block) {
  char b[32];
  std::snprintf(b, sizeof b, "_b%05d.vtr", block);
  return stem + b;
}

std::string write_particles_parallel(const parallel::Comm& comm, const std::string& dir, const std::string& stem,
                                     std::size_t n, const double* xyz, const std::vector<DataArray>& point_data) {
  const std::string master = join_path(dir, stem + ".pvtu");
  parallel::collectively(comm, "particle output '" + master + "'", [&] {
    make_directories(dir);
    write_particles_vtu(join_path(dir, particle_piece_name(stem, comm.rank())), n, xyz, point_data);
  });
  parallel::collectively(comm, "particle output '" + master + "'", [&] {
    if (comm.rank() != 0) return;
    std::vector<std::string> sources;
    for (int r = 0; r < comm.size(); ++r) sources.push_back(particle_piece_name(stem, r));
    write_pvtu(master, infos(point_data), {}, sources);
  });
  return master;
}

std::vector<DataArray> particle_arrays(const dem::ParticleStore& s) {
  const auto n = static_cast<std::size_t>(s.n_local);
  static_assert(sizeof(int) == sizeof(std::int32_t));
  return {DataArray::i64("id", s.id.data(), n),
          DataArray::i32("type", reinterpret_cast<const std::int32_t*>(s.type.data()), n),
          DataArray::i32("tag", s.tag.data(), n),
          DataArray::f64("radius", s.radius.data(), n),
          DataArray::f64("mass", s.mass.data(), n),
          DataArray::f64("v", reinterpret_cast<const double*>(s.v.data()), n, 3),
          DataArray::f64("omega", reinterpret_cast<const double*>(s.omega.data()), n, 3),
          DataArray::f64("f", reinterpret_cast<const double*>(s.f.data()), n, 3)};
}

std::string write_particles_parallel(const parallel::Comm& comm, const std::string& dir, const std::string& stem,
                                     const dem::ParticleStore& store) {
  return write_particles_parallel(comm, dir, stem, static_cast<std::size_t>(store.n_local),
                                  reinterpret_cast<const double*>(store.x.data()), particle_arrays(store));
}

std::vector<double> interior_values(const grid::BlockField<double>& field, int b) {
  const auto v = field.view(b);
  const grid::IndexBox& box = v.box;
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(box.volume()) * v.ncomp);
  for (int k = box.lo[2]; k < box.hi[2]; ++k)
    for (int j = box.lo[1]; j < box.hi[1]; ++j)
      for (int i = box.lo[0]; i < box.hi[0]; ++i)
        for (int c = 0; c < v.ncomp; ++c) out.push_back(v(i, j, k, c));
  return out;
}

std::string write_fields_parallel(const parallel::Comm& comm, const parallel::Decomposition& decomposition,
                                  const std::string& dir, const std::string& stem,
                                  const std::vector<NamedField>& fields) {
  const std::string master = join_path(dir, stem + ".pvtr");
  const auto local = decomposition.local_blocks(comm.rank());
  parallel::collectively(comm, "field output '" + master + "'", [&] {
    make_directories(dir);
    for (const auto& [name, f] : fields)
      if (f == nullptr || f->num_blocks() != static_cast<int>(local.size()))
        throw core::Error("field output '" + master + "': field '" + name + "' does not hold this rank's " +
                          std::to_string(local.size()) + " blocks");
    for (std::size_t lb = 0; lb < local.size(); ++lb) {
      const auto& block = decomposition.blocks()[local[lb]];
      std::vector<std::vector<double>> values;
      std::vector<DataArray> arrays;
      values.reserve(fields.size());
      for (const auto& [name, f] : fields) {
        if (!(f->box(static_cast<int>(lb)) == block.box))
          throw core::Error("field output '" + master + "': field '" + name + "' block " + std::to_string(lb) +
                            " is not block " + std::to_string(block.id) + " of the decomposition");
        values.push_back(interior_values(*f, static_cast<int>(lb)));
        arrays.push_back(DataArray::f64(name, values.back().data(), block.box.volume(), f->ncomp()));
      }
      write_grid_vtr(join_path(dir, block_piece_name(stem, block.id)), decomposition.grid(), block.box, arrays);
    }
  });
  parallel::collectively(comm, "field output '" + master + "'", [&] {
    if (comm.rank() != 0) return;
    std::vector<ArrayInfo> info;
    for (const auto& [name, f] : fields) info.push_back({name, VtkType::float64, f->ncomp()});
    std::vector<GridPiece> pieces;
    for (const auto& b : decomposition.blocks()) pieces.push_back({b.box, block_piece_name(stem, b.id)});
    write_pvtr(master, decomposition.grid().box(), info, pieces);
  });
  return master;
}

}  // namespace gf::io
