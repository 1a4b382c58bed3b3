// .pvd time series and CSV time series / probes: contents after each step,
// exact read-back of %.17g numbers, and the append-after-restart rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grainflow/core/error.hpp"
#include "grainflow/io/atomic_file.hpp"
#include "grainflow/io/csv_writer.hpp"
#include "grainflow/io/pvd_series.hpp"
#include "io_test_dir.hpp"
#include "vtk_test_reader.hpp"

using namespace gf;
using io::testing::ScratchDir;
using io::testing::slurp;
using io::testing::tags;

namespace {

std::vector<std::string> lines(const std::string& path) {
  std::istringstream in(slurp(path));
  std::vector<std::string> r;
  std::string l;
  while (std::getline(in, l)) r.push_back(l);
  return r;
}

}  // namespace

TEST(PvdSeries, ValidAfterEveryStepAndResumes) {
  ScratchDir dir;
  const std::string path = dir / "particles.pvd";
  io::PvdSeries s(path);
  const double times[] = {0.0, 0.1, 0.2, 1.0 / 3.0};
  for (int k = 0; k < 4; ++k) {
    s.add(times[k], dir / ("out/p_" + std::to_string(k) + ".pvtu"));
    // After each add the file is a complete collection with k + 1 entries.
    const std::string text = slurp(path);
    EXPECT_NE(text.find("type=\"Collection\""), std::string::npos);
    EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
    const auto ds = tags(text, "DataSet");
    ASSERT_EQ(ds.size(), static_cast<std::size_t>(k + 1));
    // Times read back exactly; files relative to the .pvd's folder.
    EXPECT_EQ(std::strtod(ds[k].attr.at("timestep").c_str(), nullptr), times[k]);
    EXPECT_EQ(ds[k].attr.at("file"), "out/p_" + std::to_string(k) + ".pvtu");
  }
  EXPECT_EQ(dir.tmp_files(), 0);
  // Restart from a checkpoint at t = 0.2: the entry at 1/3 came after it.
  auto r = io::PvdSeries::resume(path, 0.2);
  ASSERT_EQ(r.entries().size(), 3u);
  EXPECT_EQ(r.entries()[2].time, 0.2);
  EXPECT_EQ(r.entries()[2].file, "out/p_2.pvtu");
  r.add(0.3, dir / "out/p_3b.pvtu");
  const auto ds = tags(slurp(path), "DataSet");
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds[3].attr.at("file"), "out/p_3b.pvtu");
  // A missing series resumes empty; a damaged one is refused.
  EXPECT_TRUE(io::PvdSeries::resume(dir / "none.pvd", 1.0).entries().empty());
  io::write_file_atomic(dir / "bad.pvd", "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n <Collection>\n");
  EXPECT_THROW(io::PvdSeries::resume(dir / "bad.pvd", 1.0), core::Error);
}

TEST(CsvWriter, FullPrecisionRowsReadBackExactly) {
  ScratchDir dir;
  const std::string path = dir / "ts.csv";
  const std::vector<std::vector<double>> rows{{0.0, 0.1, -0.0},
                                              {1e-300, 1.0 / 3.0, 5e-324},
                                              {2.0, -1.7976931348623157e308, 123456789.123456789}};
  {
    io::CsvWriter w(path, {"time", "E_kin", "z_max"});
    for (const auto& r : rows) {
      w.row(r);
      // Flushed after each row: the file already holds it while w is open.
      EXPECT_EQ(lines(path).size(), 1 + static_cast<std::size_t>(&r - &rows[0]) + 1);
    }
    EXPECT_THROW(w.row({1.0, 2.0}), core::Error);
  }
  const auto ls = lines(path);
  ASSERT_EQ(ls.size(), 4u);
  EXPECT_EQ(ls[0], "time,E_kin,z_max");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto f = io::split_csv_line(ls[i + 1]);
    ASSERT_EQ(f.size(), 3u);
    for (int c = 0; c < 3; ++c) {
      const double back = std::strtod(f[c].c_str(), nullptr);
      EXPECT_EQ(std::memcmp(&back, &rows[i][c], 8), 0) << f[c];  // bitwise, -0.0 included
    }
  }
  EXPECT_THROW(io::CsvWriter(dir / "x.csv", {"a", "b,c"}), core::Error);
}

TEST(CsvWriter, AppendAfterRestartDropsRowsPastTheCheckpoint) {
  ScratchDir dir;
  const std::string path = dir / "ts.csv";
  {
    io::CsvWriter w(path, {"time", "value"});
    for (int k = 0; k < 5; ++k) w.row({0.5 * k, 10.0 * k});
  }
  {  // the run died in the middle of a row
    std::ofstream out(path, std::ios::app);
    out << "2.5,2";
  }
  {  // restart from the checkpoint at t = 1.0: rows 1.5, 2.0 and the partial line go
    io::CsvWriter w(path, {"time", "value"}, io::CsvWriter::Mode::append, 1.0);
    w.row({1.5, -1.0});
  }
  EXPECT_EQ(lines(path), (std::vector<std::string>{"time,value", "0,0", "0.5,10", "1,20", "1.5,-1"}));
  {  // append without a resume time keeps everything (only a partial line would go)
    io::CsvWriter w(path, {"time", "value"}, io::CsvWriter::Mode::append);
    w.row({2.0, 7.0});
  }
  EXPECT_EQ(lines(path).size(), 6u);
  // Another header: refuse to mix two different series in one file.
  EXPECT_THROW(io::CsvWriter(path, {"time", "other"}, io::CsvWriter::Mode::append), core::Error);
  // Truncate mode starts over.
  io::CsvWriter(path, {"time", "other"});
  EXPECT_EQ(lines(path), (std::vector<std::string>{"time,other"}));
  EXPECT_EQ(dir.tmp_files(), 0);
}

TEST(ProbeWriter, ColumnsPointsAndRows) {
  ScratchDir dir;
  const std::string path = dir / "probes.csv";
  {
    io::ProbeWriter p(path, {"inlet", "bed"}, {{0.0, 0.1, 0.2}, {0.5, 0.5, 1.0 / 3.0}}, {"ux", "p"});
    p.append(0.25, {1.0, 2.0, 3.0, 4.0});
    EXPECT_THROW(p.append(0.5, {1.0}), core::Error);
  }
  EXPECT_EQ(lines(path), (std::vector<std::string>{"time,inlet.ux,inlet.p,bed.ux,bed.p", "0.25,1,2,3,4"}));
  const auto pts = lines(dir / "probes_points.csv");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[0], "name,x,y,z");
  EXPECT_EQ(pts[1], "inlet,0,0.10000000000000001,0.20000000000000001");
  const auto f = io::split_csv_line(pts[2]);
  EXPECT_EQ(std::strtod(f[3].c_str(), nullptr), 1.0 / 3.0);
  EXPECT_THROW(io::ProbeWriter(dir / "q.csv", {"a", "a"}, {{0, 0, 0}, {1, 1, 1}}, {"p"}), core::Error);
  EXPECT_THROW(io::ProbeWriter(dir / "q.csv", {"a"}, {}, {"p"}), core::Error);
}

TEST(CsvWriter, ShortestReprIsPythonsRepr) {
  // Expected strings: Python 3.11 repr() of the same doubles.
  const std::vector<std::pair<double, std::string>> cases{
      {0.0, "0.0"},
      {-0.0, "-0.0"},
      {1.0, "1.0"},
      {0.1, "0.1"},
      {1e-5, "1e-05"},
      {1e-4, "0.0001"},
      {0.00012345, "0.00012345"},
      {1e16, "1e+16"},
      {1e15, "1000000000000000.0"},
      {1234567890123456.0, "1234567890123456.0"},
      {12345678901234567.0, "1.2345678901234568e+16"},
      {1.5e-7, "1.5e-07"},
      {2.5e300, "2.5e+300"},
      {5e-324, "5e-324"},
      {-1.7976931348623157e308, "-1.7976931348623157e+308"},
      {1.0 / 3.0, "0.3333333333333333"},
      {123456.789, "123456.789"},
      {std::nan(""), "nan"},
      {HUGE_VAL, "inf"},
      {-HUGE_VAL, "-inf"},
      {3.0e-3, "0.003"},
      {9.81, "9.81"},
      {100.0, "100.0"},
  };
  for (const auto& [v, want] : cases) EXPECT_EQ(io::shortest_repr(v), want);
  // Read back exactly over many magnitudes.
  double v = 1.0e-310;
  for (int k = 0; k < 2000; ++k, v *= -1.7320508075688772) {
    const std::string s = io::shortest_repr(v);
    const double back = std::strtod(s.c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, 8), 0) << s;
  }
}

TEST(CsvWriter, PythonStyleIntegersLineEndsAndResumeColumn) {
  ScratchDir dir;
  const std::string path = dir / "ts.csv";
  io::CsvWriter::Style st;
  st.number = io::CsvWriter::Number::shortest;
  st.integer = {false, true, false};
  st.line_end = "\r\n";
  st.resume_column = 1;
  {
    io::CsvWriter w(path, {"time", "step", "e"}, io::CsvWriter::Mode::truncate,
                    std::numeric_limits<double>::infinity(), st);
    for (int k = 0; k < 4; ++k) w.row({0.1 * k, 100.0 * k, k == 2 ? 1e-5 : 2.0});
    EXPECT_THROW(w.row({0.5, 0.5, 1.0}), core::Error);  // not a whole number in an integer column
  }
  EXPECT_EQ(slurp(path), "time,step,e\r\n0.0,0,2.0\r\n0.1,100,2.0\r\n0.2,200,1e-05\r\n"
                         "0.30000000000000004,300,2.0\r\n");
  {  // restart at step 100: rows after it go, by the step column
    io::CsvWriter w(path, {"time", "step", "e"}, io::CsvWriter::Mode::append, 100.0, st);
    w.row({0.2, 200.0, 3.0});
  }
  EXPECT_EQ(slurp(path), "time,step,e\r\n0.0,0,2.0\r\n0.1,100,2.0\r\n0.2,200,3.0\r\n");
  EXPECT_EQ(dir.tmp_files(), 0);
}
