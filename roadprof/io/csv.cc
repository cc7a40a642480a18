#include "roadprof/io/csv.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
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

CsvStream::CsvStream(const std::string& path) : path_(path) {
  header_.source = path;
  if (path.empty()) throw InputError({"", 0, ""}, "an input path is empty: it names no file");
  // O_NONBLOCK: opening a pipe must not wait for a writer; it is refused below.
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0)
    throw InputError({path, 0, ""},
                     std::string("cannot open for reading: ") + std::strerror(errno));
  struct stat st {};
  const bool ok = ::fstat(fd_, &st) == 0;
  if (!ok || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    if (!ok) throw InputError({path, 0, ""}, "cannot read the file's size");
    if (S_ISDIR(st.st_mode)) throw InputError({path, 0, ""}, "is a directory");
    throw InputError({path, 0, ""},
                     "is not a regular file (a device, pipe or socket): roadprof reads only "
                     "regular files, whose size it can check first; save the data to a file");
  }
  buf_.resize(std::size_t{4} << 20);
  // The comments and the header, with ReadTextFile's text checks on them.
  std::string head;
  std::string_view raw;
  try {
    while (NextLine(&raw)) {
      head.append(raw);
      head += '\n';
      // A UTF-8 byte-order mark (spreadsheet exports) is not part of the header.
      if (line_no_ == 1 && raw.substr(0, 3) == "\xEF\xBB\xBF") raw.remove_prefix(3);
      const std::string_view line = Trim(raw);
      if (line.empty()) continue;
      if (line.front() == '#') {
        header_.comments.emplace_back(Trim(line.substr(1)));
        continue;
      }
      RequireUtf8Text(head, path);
      ParseCsvHeader(line, line_no_, path, header_);
      break;
    }
    if (header_.names.empty()) {
      RequireUtf8Text(head, path);
      throw InputError({path, 0, ""}, "empty file (no header row)");
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

CsvStream::~CsvStream() {
  if (fd_ >= 0) ::close(fd_);
}

void CsvStream::Fill() {
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  while (end_ < buf_.size()) {
    const ssize_t n = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw InputError({path_, 0, ""}, std::string("read failed: ") + std::strerror(errno));
    if (n == 0) {
      eof_ = true;
      return;
    }
    end_ += static_cast<size_t>(n);
  }
}

bool CsvStream::NextLine(std::string_view* line) {
  while (true) {
    const char* b = buf_.data() + begin_;
    const void* nl = std::memchr(b, '\n', end_ - begin_);
    if (nl) {
      const size_t len = static_cast<size_t>(static_cast<const char*>(nl) - b);
      if (len > kMaxCsvLineBytes)
        throw InputError({path_, line_no_ + 1, ""}, "line longer than " +
                                                        std::to_string(kMaxCsvLineBytes >> 20) +
                                                        " MiB: not a table of numbers");
      *line = std::string_view(b, len);
      begin_ += len + 1;
      ++line_no_;
      return true;
    }
    if (end_ - begin_ > kMaxCsvLineBytes)
      throw InputError({path_, line_no_ + 1, ""}, "line longer than " +
                                                      std::to_string(kMaxCsvLineBytes >> 20) +
                                                      " MiB: not a table of numbers");
    if (eof_) {
      // A last line without its line break: RequireFinalLineBreak's refusal.
      if (!Trim(std::string_view(b, end_ - begin_)).empty())
        throw InputError({path_, line_no_ + 1, ""},
                         "the last line has no line break after it: truncated? (a file cut short "
                         "inside its last number still reads as numbers; if the file is whole, "
                         "end it with a line break)");
      begin_ = end_;
      return false;
    }
    Fill();
  }
}

namespace {
// ParseCsvRow, with a line that is not text reported as ReadTextFile would.
void ParseStreamRow(std::string_view line, int line_no, const std::string& source,
                    const std::vector<std::string>& names, std::vector<double>& values) {
  try {
    ParseCsvRow(line, line_no, source, names, values);
  } catch (const InputError&) {
    try {
      RequireUtf8Text(line, source);
    } catch (const InputError& e) {
      throw InputError({source, line_no, ""}, e.bare_message());
    }
    throw;
  }
}
}  // namespace

long CsvStream::Read(long max_rows, CsvTable* block) {
  ROADPROF_CHECK(max_rows >= 1, "a block holds at least one row");
  values_.clear();
  block->source = header_.source;
  block->names = header_.names;
  block->comments = header_.comments;
  block->header_line = header_.header_line;
  block->line_of_row.clear();
  long got = 0;
  std::string_view raw;
  while (got < max_rows && NextLine(&raw)) {
    const std::string_view line = Trim(raw);
    if (line.empty()) continue;
    if (line.front() == '#')
      throw InputError({path_, line_no_, ""}, "comment lines are allowed only at the top");
    ParseStreamRow(line, line_no_, path_, header_.names, values_);
    block->line_of_row.push_back(line_no_);
    ++got;
  }
  rows_ += got;
  if (rows_ == 0) throw InputError({path_, header_.header_line, ""}, "no data rows");
  const auto cols = static_cast<Eigen::Index>(header_.names.size());
  block->data =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values_.data(), got, cols);
  return got;
}

long CsvStream::CountToEnd(std::vector<double>* last_row, int* last_line) {
  long count = 0;
  std::string last;
  int last_no = 0;
  std::string_view raw;
  while (NextLine(&raw)) {
    // A data line starts with a character that is neither blank nor '#'.
    size_t i = 0;
    while (i < raw.size() && (raw[i] == ' ' || raw[i] == '\t' || raw[i] == '\r')) ++i;
    if (i == raw.size() || raw[i] == '#') continue;
    ++count;
    last.assign(raw);
    last_no = line_no_;
  }
  last_row->clear();
  *last_line = last_no;
  if (count > 0) ParseStreamRow(Trim(last), last_no, path_, header_.names, *last_row);
  return count;
}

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
[[noreturn]] void RefuseNonFinite(double v, const std::string& name, long row,
                                  const std::string& source) {
  throw ComputationError("refusing to write " + std::string(std::isnan(v) ? "NaN" : "an infinity") +
                         " in column '" + name + "', data row " + std::to_string(row + 1) +
                         (source.empty() ? "" : " of " + source) +
                         ": a computation overflowed (are the input's values in a plausible "
                         "range?)");
}
}  // namespace

void AppendCsvHeader(const std::vector<std::string>& names,
                     const std::vector<std::string>& comments, std::string* out) {
  std::string& s = *out;
  // Comments are one line each: a line break in a name must not end the
  // comment and start a data line.
  for (const auto& c : comments) s += "# " + SanitizeForMessage(c) + "\n";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  s += '\n';
}

void AppendCsvRow(const double* values, const std::vector<std::string>& names, long row,
                  const std::string& source, std::string* out) {
  char buf[32];
  for (size_t c = 0; c < names.size(); ++c)
    if (!std::isfinite(values[c])) RefuseNonFinite(values[c], names[c], row, source);
  for (size_t c = 0; c < names.size(); ++c) {
    if (c) *out += ',';
    // Shortest representation that reads back to the same double.
    const auto res = std::to_chars(buf, buf + sizeof buf, values[c]);
    out->append(buf, res.ptr);
  }
  *out += '\n';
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
        RefuseNonFinite(columns(r, c), names[static_cast<size_t>(c)], r, source);
  std::string s;
  constexpr size_t kChunk = 1 << 20;
  s.reserve(kChunk + 4096);
  AppendCsvHeader(names, comments, &s);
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
