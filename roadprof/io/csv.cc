#include "roadprof/io/csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "roadprof/common/error.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/text.h"

namespace roadprof::io {
namespace {

// Parses one cell as a finite double, or throws naming the place.
double ParseCell(std::string_view cell, const std::string& source, int line,
                 const std::string& field) {
  cell = Trim(cell);
  if (cell.empty()) throw InputError({source, line, field}, "empty cell");
  if (cell.front() == '+') cell.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec == std::errc::result_out_of_range)
    throw InputError({source, line, field}, "number out of range: " + QuoteForMessage(cell));
  if (ec != std::errc() || ptr != cell.data() + cell.size())
    throw InputError({source, line, field}, "not a number: " + QuoteForMessage(cell));
  if (!std::isfinite(v))
    throw InputError({source, line, field}, "not a finite number: " + QuoteForMessage(cell));
  return v;
}

// Bounds the numbers a file may hold (their doubles live in memory twice:
// while parsing and in the table).
void CheckCellCount(size_t cells, const std::string& source, int line) {
  if (cells > kMaxCsvCells)
    throw InputError({source, line, ""}, "more than " + std::to_string(kMaxCsvCells) +
                                             " numbers: above roadprof's input limit");
}

}  // namespace

void RequireFinalLineBreak(std::string_view text, const std::string& source) {
  const size_t last_break = text.rfind('\n');
  const std::string_view last =
      last_break == std::string_view::npos ? text : text.substr(last_break + 1);
  if (Trim(last).empty()) return;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  throw InputError({source, line, ""},
                   "the last line has no line break after it: truncated? (a file cut short "
                   "inside its last number still reads as numbers; if the file is whole, end it "
                   "with a line break)");
}

bool CsvTable::Has(std::string_view name) const {
  for (const auto& n : names)
    if (n == name) return true;
  return false;
}

int CsvTable::Index(std::string_view name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string have;
  for (const auto& n : names) have += (have.empty() ? "" : ",") + n;
  throw InputError({source, header_line, std::string(name)},
                   "missing column (the header has: " + SanitizeForMessage(have, 200) + ")");
}

int CsvTable::LineOf(int row) const {
  if (row < 0 || row >= static_cast<int>(line_of_row.size())) return header_line;
  return line_of_row[row];
}

namespace {

// The column names of the header line into t.names; a header of numbers
// means the file has none.
void ParseCsvHeader(std::string_view line, int line_no, const std::string& source, CsvTable& t) {
  t.header_line = line_no;
  size_t pos = 0;
  while (true) {
    size_t comma = line.find(',', pos);
    std::string_view name =
        Trim(line.substr(pos, comma == std::string_view::npos ? line.npos : comma - pos));
    if (name.empty()) throw InputError({source, line_no, ""}, "empty column name in header");
    for (const auto& n : t.names)
      if (n == name) throw InputError({source, line_no, std::string(name)}, "duplicate column");
    t.names.emplace_back(name);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  double dummy;
  const auto first = t.names.front();
  if (std::from_chars(first.data(), first.data() + first.size(), dummy).ec == std::errc())
    throw InputError({source, line_no, ""}, "expected a header row of column names, found numbers");
}

// One cell per column of a data line, appended to values.
void ParseCsvRow(std::string_view line, int line_no, const std::string& source,
                 const std::vector<std::string>& names, std::vector<double>& values) {
  const size_t ncol = names.size();
  size_t pos = 0;
  for (size_t c = 0; c < ncol; ++c) {
    const size_t comma = line.find(',', pos);
    if (comma == std::string_view::npos && c + 1 < ncol)
      throw InputError(
          {source, line_no, names[c + 1]},
          "row has " + std::to_string(c + 1) + " cells, header has " + std::to_string(ncol));
    if (comma != std::string_view::npos && c + 1 == ncol)
      throw InputError({source, line_no, ""},
                       "row has more cells than the header's " + std::to_string(ncol));
    const std::string_view cell =
        line.substr(pos, comma == std::string_view::npos ? line.npos : comma - pos);
    values.push_back(ParseCell(cell, source, line_no, names[c]));
    pos = comma + 1;
  }
}

}  // namespace

CsvTable ParseCsv(std::string_view text, const std::string& source) {
  // A UTF-8 byte-order mark (spreadsheet exports) is not part of the header.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  RequireFinalLineBreak(text, source);
  CsvTable t;
  t.source = source;
  std::vector<double> values;
  ForEachLine(text, [&](int line_no, std::string_view raw) {
    const std::string_view line = Trim(raw);
    if (line.empty()) return true;
    if (t.names.empty()) {
      if (line.front() == '#')
        t.comments.emplace_back(Trim(line.substr(1)));
      else
        ParseCsvHeader(line, line_no, source, t);
      return true;
    }
    if (line.front() == '#')
      throw InputError({source, line_no, ""}, "comment lines are allowed only at the top");
    ParseCsvRow(line, line_no, source, t.names, values);
    CheckCellCount(values.size(), source, line_no);
    t.line_of_row.push_back(line_no);
    return true;
  });
  if (t.names.empty()) throw InputError({source, 0, ""}, "empty file (no header row)");
  if (t.line_of_row.empty()) throw InputError({source, t.header_line, ""}, "no data rows");
  const Eigen::Index rows = static_cast<Eigen::Index>(t.line_of_row.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(t.names.size());
  t.data = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, cols);
  return t;
}

CsvTable ReadCsv(const std::string& path) { return ParseCsv(ReadTextFile(path), path); }

Mat ReadNumericText(const std::string& path, int columns) {
  return ParseNumericText(ReadTextFile(path), path, columns);
}

Mat ParseNumericText(std::string_view text, const std::string& path, int columns) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  RequireFinalLineBreak(text, path);
  std::vector<double> values;
  int rows = 0;
  ForEachLine(text, [&](int line_no, std::string_view raw) {
    std::string_view line = Trim(raw);
    if (line.empty() || line.front() == '#') return true;
    int c = 0;
    size_t pos = 0;
    while (pos < line.size()) {
      while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == ','))
        ++pos;
      if (pos >= line.size()) break;
      size_t end = pos;
      while (end < line.size() && line[end] != ' ' && line[end] != '\t' && line[end] != ',') ++end;
      const std::string field = "column " + std::to_string(c + 1);
      if (c >= columns)
        throw InputError({path, line_no, ""},
                         "more than " + std::to_string(columns) + " numbers on the line");
      values.push_back(ParseCell(line.substr(pos, end - pos), path, line_no, field));
      ++c;
      pos = end;
    }
    CheckCellCount(values.size(), path, line_no);
    if (c != columns)
      throw InputError(
          {path, line_no, "column " + std::to_string(c + 1)},
          "expected " + std::to_string(columns) + " numbers, found " + std::to_string(c));
    ++rows;
    return true;
  });
  if (rows == 0) throw InputError({path, 0, ""}, "empty file (no data rows)");
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, columns);
}

void RequireIncreasing(const Vec& v, const std::string& source, std::string_view name,
                       const std::vector<int>& line_of_row) {
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1])) {
      const int line = i < static_cast<Eigen::Index>(line_of_row.size()) ? line_of_row[i] : 0;
      char buf[128];
      std::snprintf(buf, sizeof buf, "not increasing: %.9g after %.9g", v[i], v[i - 1]);
      throw InputError({source, line, std::string(name)}, buf);
    }
  }
}

void RequireIncreasing(const CsvTable& t, std::string_view name) {
  RequireIncreasing(t.data.col(t.Index(name)), t.source, name, t.line_of_row);
}

double RequireUniformSpacing(const Vec& v, const std::string& source, std::string_view name,
                             double rel_tol, const std::vector<int>& line_of_row) {
  RequireIncreasing(v, source, name, line_of_row);
  if (v.size() < 2) throw InputError({source, 0, std::string(name)}, "need at least two samples");
  // The mean step over the whole record: exact for evenly spaced data.
  const double mean = (v[v.size() - 1] - v[0]) / static_cast<double>(v.size() - 1);
  // Fast acceptance without the sort below: when every step is within a
  // third of the tolerance of the mean, so is the median (one of them), and
  // every step is within 2/3 of it of the median, which the test below
  // accepts; it skips the sort and its buffer for evenly spaced data.
  bool near_mean = mean > 0;
  for (Eigen::Index i = 1; near_mean && i < v.size(); ++i)
    near_mean = std::abs((v[i] - v[i - 1]) - mean) <= rel_tol * mean / 3;
  if (near_mean) return mean;
  // The reference step is the median one, so that the error names the row
  // where the spacing actually breaks (a mean would be pulled by it).
  // One buffer, partly sorted; the steps are recomputed below (the same
  // doubles), so a long profile's check allocates once.
  std::vector<double> sorted(static_cast<size_t>(v.size() - 1));
  for (Eigen::Index i = 1; i < v.size(); ++i) sorted[static_cast<size_t>(i - 1)] = v[i] - v[i - 1];
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    const double d = v[i] - v[i - 1];
    if (std::abs(d - median) > rel_tol * median + 1e-12 * std::abs(v[i])) {
      const int line = i < static_cast<Eigen::Index>(line_of_row.size()) ? line_of_row[i] : 0;
      char buf[160];
      std::snprintf(buf, sizeof buf, "uneven spacing: step %.9g where the usual step is %.9g", d,
                    median);
      throw InputError({source, line, std::string(name)}, buf);
    }
  }
  return mean;
}

double RequireUniformSpacing(const CsvTable& t, std::string_view name, double rel_tol) {
  return RequireUniformSpacing(t.data.col(t.Index(name)), t.source, name, rel_tol, t.line_of_row);
}

namespace {
// Formats the table into `out` in chunks of about 1 MB, so that a large table
// is never held twice in memory. Refuses any non-finite number: every
// roadprof writer goes through here, so no command can write one.
void WriteCsvTo(std::ostream& out, const std::string& source, const std::vector<std::string>& names,
                const Mat& columns, const std::vector<std::string>& comments) {
  if (static_cast<Eigen::Index>(names.size()) != columns.cols())
    FailCheck("names.size() == columns.cols()", "one column name per column", __FILE__, __LINE__);
  for (Eigen::Index c = 0; c < columns.cols(); ++c)
    for (Eigen::Index r = 0; r < columns.rows(); ++r)
      if (!std::isfinite(columns(r, c)))
        throw ComputationError(
            "refusing to write " + std::string(std::isnan(columns(r, c)) ? "NaN" : "an infinity") +
            " in column '" + names[static_cast<size_t>(c)] + "', data row " +
            std::to_string(r + 1) + (source.empty() ? "" : " of " + source) +
            ": a computation overflowed (are the input's values in a plausible range?)");
  std::string s;
  constexpr size_t kChunk = 1 << 20;
  s.reserve(kChunk + 4096);
  // Comments are one line each: a line break in a name must not end the
  // comment and start a data line.
  for (const auto& c : comments) s += "# " + SanitizeForMessage(c) + "\n";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  s += '\n';
  char buf[32];
  for (Eigen::Index r = 0; r < columns.rows(); ++r) {
    for (Eigen::Index c = 0; c < columns.cols(); ++c) {
      if (c) s += ',';
      // Shortest representation that reads back to the same double.
      const auto res = std::to_chars(buf, buf + sizeof buf, columns(r, c));
      s.append(buf, res.ptr);
    }
    s += '\n';
    if (s.size() >= kChunk) {
      out.write(s.data(), static_cast<std::streamsize>(s.size()));
      s.clear();
    }
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}
}  // namespace

std::string FormatCsv(const std::vector<std::string>& names, const Mat& columns,
                      const std::vector<std::string>& comments) {
  std::ostringstream out;
  WriteCsvTo(out, "", names, columns, comments);
  return out.str();
}

void WriteCsv(const std::string& path, const std::vector<std::string>& names, const Mat& columns,
              const std::vector<std::string>& comments) {
  AtomicFile f(path);
  WriteCsvTo(f.stream(), path, names, columns, comments);
  f.Commit();
}

}  // namespace roadprof::io
