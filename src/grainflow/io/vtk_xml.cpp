// gf::io VTK XML writers (see vtk_xml.hpp).
#include "grainflow/io/vtk_xml.hpp"

#include <bit>
#include <cstdio>
#include <sstream>

#include "grainflow/core/error.hpp"
#include "grainflow/io/atomic_file.hpp"

namespace gf::io {

// The appended block is raw host memory, declared LittleEndian in the header.
static_assert(std::endian::native == std::endian::little, "VTK writer assumes a little-endian host");
static_assert(sizeof(core::Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

const char* vtk_type_name(VtkType t) {
  switch (t) {
    case VtkType::float64: return "Float64";
    case VtkType::int64: return "Int64";
    case VtkType::int32: return "Int32";
    case VtkType::uint8: return "UInt8";
  }
  return "?";
}

std::size_t vtk_type_size(VtkType t) {
  switch (t) {
    case VtkType::float64: return 8;
    case VtkType::int64: return 8;
    case VtkType::int32: return 4;
    case VtkType::uint8: return 1;
  }
  return 0;
}

namespace {

DataArray make(std::string name, VtkType t, const void* p, std::size_t n, int ncomp) {
  DataArray a;
  a.info = {std::move(name), t, ncomp};
  a.data = p;
  a.n_tuples = n;
  return a;
}

// The appended-data block under construction: the XML refers to each array by
// its offset; the bytes follow after the closing XML of the dataset.
//
// The blocks are stored in the reverse of their order in the XML (the last
// array's bytes first). Any order is valid VTK; this one is also read right by
// meshio (5.3), which re-encodes raw appended data block by block in byte
// order and finds each block's array by its offset attribute after having
// rewritten the attributes of the earlier blocks to base64 offsets: with the
// blocks in document order, a rewritten offset can equal the raw offset of a
// later array (e.g. 120 particles: id, type, tag give 1944 both ways) and the
// wrong array receives the data. In reverse order every rewritten array lies
// after the one looked up, so the lookup finds the right one.
class Appended {
 public:
  // Registers `bytes` bytes at p; returns the array's placeholder in the XML
  // (resolve() replaces it with the offset once all blocks are known).
  std::string add(const void* p, std::size_t bytes) {
    blocks_.push_back({p, bytes});
    return std::string(1, kMark) + std::to_string(blocks_.size() - 1) + kMark;
  }
  // The XML with every placeholder replaced by its block's offset.
  std::string resolve(const std::string& xml) const {
    std::vector<std::uint64_t> off(blocks_.size());
    std::uint64_t pos = 0;
    for (std::size_t k = blocks_.size(); k-- > 0;) {
      off[k] = pos;
      pos += sizeof(std::uint64_t) + blocks_[k].bytes;
    }
    std::string out;
    out.reserve(xml.size());
    for (std::size_t i = 0; i < xml.size(); ++i) {
      if (xml[i] != kMark) {
        out += xml[i];
        continue;
      }
      const std::size_t end = xml.find(kMark, i + 1);
      out += std::to_string(off[std::stoull(xml.substr(i + 1, end - i - 1))]);
      i = end;
    }
    return out;
  }
  void write(AtomicFile& f) const {
    f.write("  <AppendedData encoding=\"raw\">\n   _");
    for (std::size_t k = blocks_.size(); k-- > 0;) {
      const Block& b = blocks_[k];
      const std::uint64_t n = b.bytes;
      f.write(&n, sizeof n);
      f.write(b.p, b.bytes);
    }
    f.write("\n  </AppendedData>\n");
  }

 private:
  static constexpr char kMark = '\x01';  // never in our XML otherwise: xml_escape replaces control characters
  struct Block {
    const void* p;
    std::size_t bytes;
  };
  std::vector<Block> blocks_;
};

void check_array(const DataArray& a, std::size_t n_expected, const std::string& path, const char* where) {
  if (a.info.name.empty()) throw core::Error("VTK output '" + path + "': a " + where + " array has no name");
  if (a.info.ncomp < 1)
    throw core::Error("VTK output '" + path + "': array '" + a.info.name + "' has " +
                      std::to_string(a.info.ncomp) + " components (need >= 1)");
  if (a.n_tuples != n_expected)
    throw core::Error("VTK output '" + path + "': " + where + " array '" + a.info.name + "' has " +
                      std::to_string(a.n_tuples) + " tuples, expected " + std::to_string(n_expected));
  if (a.n_tuples > 0 && a.data == nullptr)
    throw core::Error("VTK output '" + path + "': array '" + a.info.name + "' has no data");
}

void data_array_tag(std::ostringstream& x, const ArrayInfo& a, const std::string& offset, const char* indent) {
  x << indent << "<DataArray type=\"" << vtk_type_name(a.type) << "\"";
  if (!a.name.empty()) x << " Name=\"" << xml_escape(a.name) << "\"";
  // Scalars omit NumberOfComponents (VTK's default of 1), as VTK's own writer
  // does; readers such as meshio then return shape (n,) rather than (n, 1).
  if (a.ncomp != 1) x << " NumberOfComponents=\"" << a.ncomp << "\"";
  x << " format=\"appended\" offset=\"" << offset << "\"/>\n";
}

void data_section(std::ostringstream& x, Appended& app, const char* tag, const std::vector<DataArray>& arrays,
                  std::size_t n, const std::string& path) {
  if (arrays.empty()) return;
  x << "      <" << tag << ">\n";
  for (const auto& a : arrays) {
    check_array(a, n, path, tag);
    data_array_tag(x, a.info, app.add(a.data, a.bytes()), "        ");
  }
  x << "      </" << tag << ">\n";
}

std::string file_header(const char* type) {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type +
         "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
}

void finish(const std::string& path, const std::string& xml, const Appended& app) {
  AtomicFile f(path);
  f.write(app.resolve(xml));
  app.write(f);
  f.write("</VTKFile>\n");
  f.commit();
}

// Cells of an unstructured grid with one cell type and a fixed number of
// points per cell: connectivity, offsets (end of each cell) and types.
struct CellArrays {
  std::vector<std::int64_t> connectivity, offsets;
  std::vector<std::uint8_t> types;
};

void cells_section(std::ostringstream& x, Appended& app, const CellArrays& c) {
  x << "      <Cells>\n";
  data_array_tag(x, {"connectivity", VtkType::int64, 1},
                 app.add(c.connectivity.data(), c.connectivity.size() * 8), "        ");
  data_array_tag(x, {"offsets", VtkType::int64, 1}, app.add(c.offsets.data(), c.offsets.size() * 8), "        ");
  data_array_tag(x, {"types", VtkType::uint8, 1}, app.add(c.types.data(), c.types.size()), "        ");
  x << "      </Cells>\n";
}

void points_section(std::ostringstream& x, Appended& app, const double* xyz, std::size_t n) {
  x << "      <Points>\n";
  data_array_tag(x, {"Points", VtkType::float64, 3}, app.add(xyz, n * 3 * sizeof(double)), "        ");
  x << "      </Points>\n";
}

void check_triangles(const std::string& path, std::size_t n_points, std::size_t n_tri, const std::int64_t* tri) {
  for (std::size_t t = 0; t < 3 * n_tri; ++t)
    if (tri[t] < 0 || static_cast<std::size_t>(tri[t]) >= n_points)
      throw core::Error("mesh output '" + path + "': triangle " + std::to_string(t / 3) + " refers to point " +
                        std::to_string(tri[t]) + ", allowed [0, " + std::to_string(n_points) + ")");
}

}  // namespace

DataArray DataArray::f64(std::string name, const double* p, std::size_t n, int ncomp) {
  return make(std::move(name), VtkType::float64, p, n, ncomp);
}
DataArray DataArray::vec3(std::string name, const std::vector<core::Vec3>& v) {
  return make(std::move(name), VtkType::float64, v.data(), v.size(), 3);
}
DataArray DataArray::i64(std::string name, const std::int64_t* p, std::size_t n, int ncomp) {
  return make(std::move(name), VtkType::int64, p, n, ncomp);
}
DataArray DataArray::i32(std::string name, const std::int32_t* p, std::size_t n, int ncomp) {
  return make(std::move(name), VtkType::int32, p, n, ncomp);
}
DataArray DataArray::u8(std::string name, const std::uint8_t* p, std::size_t n, int ncomp) {
  return make(std::move(name), VtkType::uint8, p, n, ncomp);
}

std::vector<ArrayInfo> infos(const std::vector<DataArray>& arrays) {
  std::vector<ArrayInfo> r;
  r.reserve(arrays.size());
  for (const auto& a : arrays) r.push_back(a.info);
  return r;
}

std::string xml_escape(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': r += "&amp;"; break;
      case '<': r += "&lt;"; break;
      case '>': r += "&gt;"; break;
      case '"': r += "&quot;"; break;
      case '\'': r += "&apos;"; break;
      default:  // control characters are not allowed in XML 1.0 (and 0x01 marks offsets while writing)
        r += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') ? '?' : c;
    }
  }
  return r;
}

std::string vtk_extent(const grid::IndexBox& b) {
  std::ostringstream s;
  s << b.lo[0] << ' ' << b.hi[0] << ' ' << b.lo[1] << ' ' << b.hi[1] << ' ' << b.lo[2] << ' ' << b.hi[2];
  return s.str();
}

void write_particles_vtu(const std::string& path, std::size_t n, const double* xyz,
                         const std::vector<DataArray>& point_data) {
  if (n > 0 && xyz == nullptr) throw core::Error("particle output '" + path + "': no positions");
  CellArrays c;
  c.connectivity.resize(n);
  c.offsets.resize(n);
  c.types.assign(n, 1);  // VTK_VERTEX
  for (std::size_t i = 0; i < n; ++i) {
    c.connectivity[i] = static_cast<std::int64_t>(i);
    c.offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  Appended app;
  std::ostringstream x;
  x << file_header("UnstructuredGrid") << "  <UnstructuredGrid>\n"
    << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
  data_section(x, app, "PointData", point_data, n, path);
  points_section(x, app, xyz, n);
  cells_section(x, app, c);
  x << "    </Piece>\n  </UnstructuredGrid>\n";
  finish(path, x.str(), app);
}

void write_particles_vtu(const std::string& path, const std::vector<core::Vec3>& x,
                         const std::vector<DataArray>& point_data) {
  write_particles_vtu(path, x.size(), reinterpret_cast<const double*>(x.data()), point_data);
}

void write_grid_vtr(const std::string& path, const std::array<std::vector<double>, 3>& coords,
                    const grid::IndexBox& box, const std::vector<DataArray>& cell_data) {
  for (int d = 0; d < 3; ++d) {
    if (box.size(d) < 1)
      throw core::Error("grid output '" + path + "': box " + vtk_extent(box) + " has no cells along axis " +
                        std::to_string(d));
    if (coords[d].size() != static_cast<std::size_t>(box.size(d) + 1))
      throw core::Error("grid output '" + path + "': axis " + std::to_string(d) + " has " +
                        std::to_string(coords[d].size()) + " coordinates, expected " +
                        std::to_string(box.size(d) + 1));
  }
  const auto n_cells = static_cast<std::size_t>(box.volume());
  Appended app;
  std::ostringstream x;
  const std::string ext = vtk_extent(box);
  // A piece file read on its own is a whole dataset: WholeExtent = Extent.
  x << file_header("RectilinearGrid") << "  <RectilinearGrid WholeExtent=\"" << ext << "\">\n"
    << "    <Piece Extent=\"" << ext << "\">\n";
  data_section(x, app, "CellData", cell_data, n_cells, path);
  x << "      <Coordinates>\n";
  static const char* axis_names[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d)
    data_array_tag(x, {axis_names[d], VtkType::float64, 1},
                   app.add(coords[d].data(), coords[d].size() * sizeof(double)), "        ");
  x << "      </Coordinates>\n    </Piece>\n  </RectilinearGrid>\n";
  finish(path, x.str(), app);
}

void write_grid_vtr(const std::string& path, const grid::Grid& grid, const grid::IndexBox& box,
                    const std::vector<DataArray>& cell_data) {
  std::array<std::vector<double>, 3> coords;
  for (int d = 0; d < 3; ++d) {
    if (box.lo[d] < 0 || box.hi[d] > grid.n(d) || box.size(d) < 1)
      throw core::Error("grid output '" + path + "': box " + vtk_extent(box) + " is not inside the grid");
    const auto& f = grid.faces(d);
    coords[d].assign(f.begin() + box.lo[d], f.begin() + box.hi[d] + 1);
  }
  write_grid_vtr(path, coords, box, cell_data);
}

void write_mesh_vtu(const std::string& path, std::size_t n_points, const double* xyz, std::size_t n_tri,
                    const std::int64_t* tri, const std::vector<DataArray>& point_data,
                    const std::vector<DataArray>& cell_data) {
  check_triangles(path, n_points, n_tri, tri);
  CellArrays c;
  c.connectivity.assign(tri, tri + 3 * n_tri);
  c.offsets.resize(n_tri);
  c.types.assign(n_tri, 5);  // VTK_TRIANGLE
  for (std::size_t t = 0; t < n_tri; ++t) c.offsets[t] = static_cast<std::int64_t>(3 * (t + 1));
  Appended app;
  std::ostringstream x;
  x << file_header("UnstructuredGrid") << "  <UnstructuredGrid>\n"
    << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\"" << n_tri << "\">\n";
  data_section(x, app, "PointData", point_data, n_points, path);
  data_section(x, app, "CellData", cell_data, n_tri, path);
  points_section(x, app, xyz, n_points);
  cells_section(x, app, c);
  x << "    </Piece>\n  </UnstructuredGrid>\n";
  finish(path, x.str(), app);
}

void write_mesh_vtp(const std::string& path, std::size_t n_points, const double* xyz, std::size_t n_tri,
                    const std::int64_t* tri, const std::vector<DataArray>& point_data,
                    const std::vector<DataArray>& cell_data) {
  check_triangles(path, n_points, n_tri, tri);
  std::vector<std::int64_t> offsets(n_tri);
  for (std::size_t t = 0; t < n_tri; ++t) offsets[t] = static_cast<std::int64_t>(3 * (t + 1));
  Appended app;
  std::ostringstream x;
  x << file_header("PolyData") << "  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << n_points
    << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << n_tri << "\">\n";
  data_section(x, app, "PointData", point_data, n_points, path);
  data_section(x, app, "CellData", cell_data, n_tri, path);
  points_section(x, app, xyz, n_points);
  x << "      <Polys>\n";
  data_array_tag(x, {"connectivity", VtkType::int64, 1}, app.add(tri, 3 * n_tri * 8), "        ");
  data_array_tag(x, {"offsets", VtkType::int64, 1}, app.add(offsets.data(), n_tri * 8), "        ");
  x << "      </Polys>\n    </Piece>\n  </PolyData>\n";
  finish(path, x.str(), app);
}

namespace {

void p_section(std::ostringstream& x, const char* tag, const std::vector<ArrayInfo>& arrays) {
  if (arrays.empty()) return;
  x << "    <" << tag << ">\n";
  for (const auto& a : arrays) {
    x << "      <PDataArray type=\"" << vtk_type_name(a.type) << "\" Name=\"" << xml_escape(a.name) << "\"";
    if (a.ncomp != 1) x << " NumberOfComponents=\"" << a.ncomp << "\"";
    x << "/>\n";
  }
  x << "    </" << tag << ">\n";
}

}  // namespace

void write_pvtu(const std::string& path, const std::vector<ArrayInfo>& point_data,
                const std::vector<ArrayInfo>& cell_data, const std::vector<std::string>& sources) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
       "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    << "  <PUnstructuredGrid GhostLevel=\"0\">\n";
  p_section(x, "PPointData", point_data);
  p_section(x, "PCellData", cell_data);
  x << "    <PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n"
    << "    </PPoints>\n";
  for (const auto& s : sources) x << "    <Piece Source=\"" << xml_escape(s) << "\"/>\n";
  x << "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomic(path, x.str());
}

void write_pvtr(const std::string& path, const grid::IndexBox& whole, const std::vector<ArrayInfo>& cell_data,
                const std::vector<GridPiece>& pieces) {
  for (const auto& p : pieces)
    if (p.box.intersect(whole) != p.box || p.box.empty())
      throw core::Error("grid master '" + path + "': piece " + p.source + " extent " + vtk_extent(p.box) +
                        " is empty or outside the whole extent " + vtk_extent(whole));
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PRectilinearGrid\" version=\"1.0\" "
       "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    << "  <PRectilinearGrid WholeExtent=\"" << vtk_extent(whole) << "\" GhostLevel=\"0\">\n";
  p_section(x, "PCellData", cell_data);
  x << "    <PCoordinates>\n";
  for (const char* a : {"x", "y", "z"})
    x << "      <PDataArray type=\"Float64\" Name=\"" << a << "\"/>\n";
  x << "    </PCoordinates>\n";
  for (const auto& p : pieces)
    x << "    <Piece Extent=\"" << vtk_extent(p.box) << "\" Source=\"" << xml_escape(p.source) << "\"/>\n";
  x << "  </PRectilinearGrid>\n</VTKFile>\n";
  write_file_atomic(path, x.str());
}

}  // namespace gf::io
