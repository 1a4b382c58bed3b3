#include "grainflow/dem/stl_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "grainflow/core/error.hpp"

namespace gf::dem {

bool triangle_normal(const Triangle& t, Vec3& n) {
  const Vec3 a = t.v[1] - t.v[0], b = t.v[2] - t.v[0], c = t.v[2] - t.v[1];
  const Vec3 cr = cross(a, b);
  const double area2 = core::norm(cr);  // 2 × area
  const double l2 = std::max({core::norm2(a), core::norm2(b), core::norm2(c)});
  if (!(area2 > 2e-12 * l2) || !std::isfinite(area2)) return false;
  n = cr / area2;
  return true;
}

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what) {
  throw core::Error("STL file '" + path + "', " + where + ": " + what);
}

// A word of the file quoted in a message: a binary or damaged file holds bytes
// that are not text (the message must stay valid UTF-8 for Python), and may
// hold one "word" of megabytes; keep printable ASCII, escape the rest as \xNN
// and cut after 40 characters.
std::string quoted(const std::string& w) {
  std::string out;
  for (std::size_t k = 0; k < w.size() && out.size() < 40; ++k) {
    const unsigned char c = static_cast<unsigned char>(w[k]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  if (out.size() >= 40) out += "...";
  return "'" + out + "'";
}

Triangle place(const Triangle& t, const StlOptions& o) {
  Triangle r;
  for (int k = 0; k < 3; ++k) r.v[k] = t.v[k] * o.scale + o.translate;
  return r;
}

void check_tri(const std::string& path, const std::string& where, const Triangle& t) {
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d)
      if (!std::isfinite(t.v[k][d])) fail(path, where, "vertex coordinate is not finite");
  Vec3 n;
  if (!triangle_normal(t, n)) fail(path, where, "degenerate (zero-area) triangle");
}

std::vector<Triangle> read_binary(const std::string& path, const std::string& data, std::uint32_t count,
                                  const StlOptions& o) {
  std::vector<Triangle> tris;
  tris.reserve(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    const char* rec = data.data() + 84 + std::size_t(50) * k;
    float f[12];
    std::memcpy(f, rec, sizeof f);  // little-endian hosts (x86-64, aarch64)
    Triangle t;
    for (int v = 0; v < 3; ++v) t.v[v] = {double(f[3 + 3 * v]), double(f[4 + 3 * v]), double(f[5 + 3 * v])};
    t = place(t, o);
    check_tri(path, "record " + std::to_string(k), t);
    tris.push_back(t);
  }
  return tris;
}

std::vector<Triangle> read_ascii(const std::string& path, const std::string& data, const StlOptions& o) {
  std::istringstream in(data);
  std::string line;
  int ln = 0;
  enum class St { start, solid, facet, loop, endloop, done } st = St::start;
  Triangle t;
  int nv = 0;
  std::vector<Triangle> tris;
  auto where = [&] { return "line " + std::to_string(ln); };
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ls(line);
    std::string w;
    if (!(ls >> w)) continue;  // blank line
    std::string rest;
    switch (st) {
      case St::start:
        if (w != "solid") fail(path, where(), "expected 'solid', found " + quoted(w));
        st = St::solid;
        break;
      case St::solid:
        if (w == "endsolid") { st = St::done; break; }
        if (w != "facet") fail(path, where(), "expected 'facet' or 'endsolid', found " + quoted(w));
        ls >> rest;
        if (rest != "normal") fail(path, where(), "expected 'facet normal nx ny nz'");
        {
          double a, b, c;
          if (!(ls >> a >> b >> c)) fail(path, where(), "facet normal needs three numbers");
        }
        st = St::facet;
        break;
      case St::facet:
        ls >> rest;
        if (w != "outer" || rest != "loop") fail(path, where(), "expected 'outer loop', found " + quoted(w));
        nv = 0;
        st = St::loop;
        break;
      case St::loop: {
        if (w != "vertex") fail(path, where(), "expected 'vertex x y z', found " + quoted(w));
        double a, b, c;
        if (!(ls >> a >> b >> c)) fail(path, where(), "vertex needs three numbers");
        if (ls >> rest) fail(path, where(), "unexpected " + quoted(rest) + " after the vertex coordinates");
        t.v[nv++] = {a, b, c};
        if (nv == 3) st = St::endloop;
        break;
      }
      case St::endloop:
        if (w == "vertex") fail(path, where(), "more than three vertices in a facet");
        if (w != "endloop") fail(path, where(), "expected 'endloop', found " + quoted(w));
        {
          // endfacet on a following non-blank line
          std::string l2, w2;
          while (std::getline(in, l2)) {
            ++ln;
            std::istringstream s2(l2);
            if (s2 >> w2) break;
          }
          if (w2 != "endfacet") fail(path, where(), "expected 'endfacet'");
        }
        t = place(t, o);
        check_tri(path, "facet ending on " + where(), t);
        tris.push_back(t);
        st = St::solid;
        break;
      case St::done:
        if (w == "solid") { st = St::solid; break; }  // several solids in one file
        fail(path, where(), "text after 'endsolid'");
    }
  }
  if (st == St::start) fail(path, "line 1", "empty file");
  if (st != St::done) fail(path, where(), "unexpected end of file (missing 'endsolid' or an unfinished facet)");
  return tris;
}

}  // namespace

std::vector<Triangle> read_stl(const std::string& path, const StlOptions& opt) {
  if (!(opt.scale > 0.0) || !std::isfinite(opt.scale))
    throw core::InputError("walls.scale", core::to_str(opt.scale), "finite and > 0", "m per file unit");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw core::Error("STL file '" + path + "': cannot open");
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<Triangle> tris;
  bool binary = false;
  std::uint32_t count = 0;
  if (data.size() >= 84) {
    std::memcpy(&count, data.data() + 80, 4);
    binary = data.size() == 84 + std::uint64_t(50) * count;
  }
  if (binary) {
    tris = read_binary(path, data, count, opt);
  } else {
    const auto p = data.find_first_not_of(" \t\r\n");
    if (p == std::string::npos || data.compare(p, 5, "solid") != 0) {
      if (data.size() >= 84)
        fail(path, "header", "neither ASCII (no leading 'solid') nor binary (size " + std::to_string(data.size()) +
                                 " B, expected 84 + 50 × " + std::to_string(count) + " for the record count)");
      fail(path, "header", "too short for binary STL and not ASCII STL");
    }
    tris = read_ascii(path, data, opt);
  }
  if (tris.empty()) fail(path, "whole file", "no triangles");
  return tris;
}

void write_stl_ascii(const std::string& path, const std::vector<Triangle>& tris, const std::string& name) {
  std::ofstream f(path);
  if (!f) throw core::Error("STL file '" + path + "': cannot write");
  f.precision(17);
  f << "solid " << name << "\n";
  for (const Triangle& t : tris) {
    Vec3 n;
    if (!triangle_normal(t, n)) n = {};
    f << "  facet normal " << n.x << " " << n.y << " " << n.z << "\n    outer loop\n";
    for (int k = 0; k < 3; ++k) f << "      vertex " << t.v[k].x << " " << t.v[k].y << " " << t.v[k].z << "\n";
    f << "    endloop\n  endfacet\n";
  }
  f << "endsolid " << name << "\n";
}

void write_stl_binary(const std::string& path, const std::vector<Triangle>& tris) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw core::Error("STL file '" + path + "': cannot write");
  char header[80] = {};
  std::snprintf(header, sizeof header, "grainflow binary STL");
  f.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  f.write(reinterpret_cast<const char*>(&n), 4);
  for (const Triangle& t : tris) {
    Vec3 nn;
    if (!triangle_normal(t, nn)) nn = {};
    float r[12] = {float(nn.x), float(nn.y), float(nn.z)};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) r[3 + 3 * k + d] = float(t.v[k][d]);
    f.write(reinterpret_cast<const char*>(r), sizeof r);
    const std::uint16_t attr = 0;
    f.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

}  // namespace gf::dem
