// gf::io::CsvWriter and ProbeWriter (see csv_writer.hpp).
#include "grainflow/io/csv_writer.hpp"

#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "grainflow/core/error.hpp"
#include "grainflow/io/atomic_file.hpp"

namespace gf::io {

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += v[i];
  }
  return s;
}

void append_number(std::string& s, double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  s += b;
}

// Keep the header and the complete rows whose column `column` is <= resume_after (lines end in "\n" or
// "\r\n"; they are written back with line_end).
std::string kept_rows(const std::string& path, const std::string& text, const std::string& header,
                      double resume_after, int column, const std::string& line_end) {
  std::istringstream in(text);
  std::string line;
  auto strip_cr = [](std::string& l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
  };
  const bool got = static_cast<bool>(std::getline(in, line));
  strip_cr(line);
  if (!got || line != header)
    throw core::Error("time series '" + path + "' has header '" + line + "', this run writes '" + header +
                      "': cannot append (move the old file away or start a new run)");
  std::string out = header + line_end;
  std::size_t consumed = 0;
  {
    const auto nl = text.find('\n');
    consumed = nl == std::string::npos ? text.size() + 1 : nl + 1;
  }
  while (std::getline(in, line)) {
    consumed += line.size() + 1;
    if (consumed > text.size() + 1 || (consumed == text.size() + 1 && text.back() != '\n')) break;  // partial
    strip_cr(line);
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv_line(line);
    double t = 0.0;
    try {
      if (column >= static_cast<int>(f.size())) throw std::out_of_range("column");
      t = std::stod(f[column]);
    } catch (const std::exception&) {
      throw core::Error("time series '" + path + "': row '" + line + "' has no number in column " +
                        std::to_string(column + 1));
    }
    if (t > resume_after) break;  // rows are in order; the rest came after the checkpoint
    out += line + line_end;
  }
  return out;
}

}  // namespace

std::string shortest_repr(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char b[64];
  // Shortest round-trip digits in scientific form: [-]d[.ddd]e±XX.
  const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::scientific);
  std::string sci(b, r.ptr);
  std::string out;
  std::size_t k = 0;
  if (sci[0] == '-') {
    out += '-';
    k = 1;
  }
  const std::size_t e = sci.find('e');
  std::string digits;
  for (std::size_t i = k; i < e; ++i)
    if (sci[i] != '.') digits += sci[i];
  const int exp10 = std::stoi(sci.substr(e + 1));
  const int decpt = exp10 + 1;  // v = 0.d1d2... × 10^decpt
  const int nd = static_cast<int>(digits.size());
  if (decpt <= -4 || decpt > 16) {  // Python's repr switches to scientific here (float_repr_style "short")
    out += digits[0];
    if (nd > 1) out += "." + digits.substr(1);
    char x[16];
    std::snprintf(x, sizeof x, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
    out += x;
  } else if (decpt <= 0) {
    out += "0." + std::string(static_cast<std::size_t>(-decpt), '0') + digits;
  } else if (decpt >= nd) {
    out += digits + std::string(static_cast<std::size_t>(decpt - nd), '0') + ".0";
  } else {
    out += digits.substr(0, decpt) + "." + digits.substr(decpt);
  }
  return out;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> r;
  std::size_t b = 0;
  while (true) {
    const auto e = line.find(',', b);
    r.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return r;
}

CsvWriter::CsvWriter(std::string path, std::vector<std::string> columns, Mode mode, double resume_after, Style style)
    : path_(std::move(path)), columns_(std::move(columns)), style_(std::move(style)) {
  if (columns_.empty()) throw core::Error("time series '" + path_ + "' has no columns");
  if (!style_.integer.empty() && style_.integer.size() != columns_.size())
    throw core::Error("time series '" + path_ + "': integer flags for " + std::to_string(style_.integer.size()) +
                      " columns, the header has " + std::to_string(columns_.size()));
  if (style_.resume_column < 0 || style_.resume_column >= static_cast<int>(columns_.size()))
    throw core::Error("time series '" + path_ + "': resume column " + std::to_string(style_.resume_column) +
                      " is not a column");
  for (const auto& c : columns_)
    if (c.empty() || c.find_first_of(",\n\r\"") != std::string::npos)
      throw core::Error("time series '" + path_ + "': column name '" + c +
                        "' is empty or holds a comma, quote or line break");
  const std::string header = join(columns_);
  if (mode == Mode::append && std::filesystem::exists(path_)) {
    const auto buf = read_file(path_);
    write_file_atomic(path_, kept_rows(path_, std::string(buf.begin(), buf.end()), header, resume_after,
                                       style_.resume_column, style_.line_end));
  } else {
    write_file_atomic(path_, header + style_.line_end);
  }
  f_ = std::fopen(path_.c_str(), "ab");
  if (!f_) throw core::Error("cannot open time series '" + path_ + "': " + std::strerror(errno));
}

CsvWriter::~CsvWriter() { close(); }

CsvWriter::CsvWriter(CsvWriter&& o) noexcept
    : path_(std::move(o.path_)), columns_(std::move(o.columns_)), style_(std::move(o.style_)), f_(o.f_) {
  o.f_ = nullptr;
}

CsvWriter& CsvWriter::operator=(CsvWriter&& o) noexcept {
  if (this != &o) {
    close();
    path_ = std::move(o.path_);
    columns_ = std::move(o.columns_);
    style_ = std::move(o.style_);
    f_ = o.f_;
    o.f_ = nullptr;
  }
  return *this;
}

void CsvWriter::row(const std::vector<double>& values) {
  if (!f_) throw core::Error("time series '" + path_ + "' is not open");
  if (values.size() != columns_.size())
    throw core::Error("time series '" + path_ + "': row has " + std::to_string(values.size()) +
                      " values, the header has " + std::to_string(columns_.size()) + " columns");
  std::string line;
  line.reserve(values.size() * 24);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    if (!style_.integer.empty() && style_.integer[i]) {
      if (!(std::abs(values[i]) < 9007199254740992.0) || values[i] != std::trunc(values[i]))
        throw core::Error("time series '" + path_ + "': column '" + columns_[i] + "' holds whole numbers, got " +
                          shortest_repr(values[i]));
      char b[32];
      std::snprintf(b, sizeof b, "%" PRId64, static_cast<std::int64_t>(values[i]));
      line += b;
    } else if (style_.number == Number::shortest) {
      line += shortest_repr(values[i]);
    } else {
      append_number(line, values[i]);
    }
  }
  line += style_.line_end;
  // One fwrite per row, then a flush: a reader never sees half a row unless
  // the process dies inside this call (the append mode drops such a line).
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0)
    throw core::Error("write to time series '" + path_ + "' failed: " + std::strerror(errno));
}

void CsvWriter::close() {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
  }
}

ProbeWriter::ProbeWriter(const std::string& path, std::vector<std::string> names, std::vector<core::Vec3> points,
                         std::vector<std::string> quantities, CsvWriter::Mode mode, double resume_after)
    : names_(std::move(names)), points_(std::move(points)), quantities_(std::move(quantities)) {
  if (names_.size() != points_.size())
    throw core::Error("probes '" + path + "': " + std::to_string(names_.size()) + " names for " +
                      std::to_string(points_.size()) + " points");
  if (names_.empty() || quantities_.empty())
    throw core::Error("probes '" + path + "': need at least one probe and one quantity");
  for (std::size_t i = 0; i < names_.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names_[i] == names_[j]) throw core::Error("probes '" + path + "': probe name '" + names_[i] + "' twice");
  std::filesystem::path p(path);
  points_path_ = (p.parent_path() / (p.stem().string() + "_points.csv")).string();
  std::string side = "name,x,y,z\n";
  for (std::size_t i = 0; i < names_.size(); ++i) {
    side += names_[i];
    for (int d = 0; d < 3; ++d) {
      side += ',';
      append_number(side, points_[i][d]);
    }
    side += '\n';
  }
  write_file_atomic(points_path_, side);
  std::vector<std::string> cols{"time"};
  for (const auto& n : names_)
    for (const auto& q : quantities_) cols.push_back(n + "." + q);
  csv_ = CsvWriter(path, std::move(cols), mode, resume_after);
  row_.resize(1 + names_.size() * quantities_.size());
}

void ProbeWriter::append(double time, const std::vector<double>& values) {
  if (values.size() + 1 != row_.size())
    throw core::Error("probes '" + csv_.path() + "': got " + std::to_string(values.size()) + " values, expected " +
                      std::to_string(row_.size() - 1) + " (probes x quantities)");
  row_[0] = time;
  std::copy(values.begin(), values.end(), row_.begin() + 1);
  csv_.row(row_);
}

}  // namespace gf::io
