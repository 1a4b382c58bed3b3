// gf::io::CsvWriter — a CSV time series: one header line of column names,
// then one row per output, every value so that a double reads back exactly
// (17 significant digits, %.17g, or the shortest such string as Python's
// repr() writes it) and the file flushed after each row, so a killed run keeps
// every completed row. gf::io::ProbeWriter records named points and appends
// the values sampled there. One process (rank 0) writes.
#pragma once

#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "grainflow/core/vec3.hpp"

namespace gf::io {

enum class CsvNumber {
  g17,       // %.17g: 0.10000000000000001, 2
  shortest,  // the shortest string that reads back exactly, in Python's repr(float) form: 0.1, 2.0, 1e-05
};
// How rows are written and matched on append. The defaults are the plain form above.
struct CsvStyle {
  CsvNumber number = CsvNumber::g17;
  std::vector<bool> integer;     // per column (or empty): written as a whole number (values must be < 2^53)
  std::string line_end = "\n";   // "\r\n": the form of Python's csv module
  int resume_column = 0;         // the column compared with resume_after in append mode (rows in its order)
};

class CsvWriter {
 public:
  enum class Mode {
    truncate,  // start a new file (an existing one is replaced)
    append,    // continue an existing file after a restart (or start one)
  };

  using Number = CsvNumber;
  using Style = CsvStyle;

  CsvWriter() = default;
  // In append mode an existing file must have the same header, or the
  // constructor throws; rows whose resume column (the first: the time) is
  // greater than resume_after are dropped first (they were written after the
  // checkpoint the run restarts from), by an atomic rewrite of the file. The
  // default keeps every row. A partial last line (the run died mid-row) is
  // dropped. Kept rows are rewritten with style.line_end.
  CsvWriter(std::string path, std::vector<std::string> columns, Mode mode = Mode::truncate,
            double resume_after = std::numeric_limits<double>::infinity(), Style style = {});
  ~CsvWriter();
  CsvWriter(CsvWriter&& o) noexcept;
  CsvWriter& operator=(CsvWriter&& o) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // One row of exactly columns().size() values.
  void row(const std::vector<double>& values);
  void close();

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::string path_;
  std::vector<std::string> columns_;
  Style style_;
  std::FILE* f_ = nullptr;
};

// The shortest decimal string that reads back as v, formatted as Python's
// repr(float): fixed notation with at least one digit after the point for
// decimal exponents -4 < e < 16 ("0.0001", "2.0", "-0.0"), otherwise
// scientific with a signed two-digit exponent ("1e-05", "1.5e+16"); "nan",
// "inf", "-inf".
std::string shortest_repr(double v);

// Named sampling points and a CSV of the values found there: columns
// `time`, then `<probe>.<quantity>` for every probe and quantity. The points
// are recorded in a side file `<stem>_points.csv` (name,x,y,z [m]).
class ProbeWriter {
 public:
  ProbeWriter() = default;
  ProbeWriter(const std::string& path, std::vector<std::string> names, std::vector<core::Vec3> points,
              std::vector<std::string> quantities, CsvWriter::Mode mode = CsvWriter::Mode::truncate,
              double resume_after = std::numeric_limits<double>::infinity());

  // values[p * quantities.size() + q]: quantity q at probe p.
  void append(double time, const std::vector<double>& values);

  const std::vector<std::string>& names() const { return names_; }
  const std::vector<core::Vec3>& points() const { return points_; }
  const std::vector<std::string>& quantities() const { return quantities_; }
  const std::string& points_path() const { return points_path_; }

 private:
  std::vector<std::string> names_;
  std::vector<core::Vec3> points_;
  std::vector<std::string> quantities_;
  std::string points_path_;
  CsvWriter csv_;
  std::vector<double> row_;
};

// Split one CSV line at commas (no quoting: grainflow never writes commas
// inside a field).
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace gf::io
