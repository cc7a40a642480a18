#pragma once
// CSV tables as roadprof reads and writes them (DESIGN.md, "Files"):
// optional '#' comment lines at the top, one header row of column names,
// then rows of numbers, comma separated, SI units. Every cell must parse as
// a finite number. Errors name the file, the line and the column.
//
// ReadNumericText reads headerless numeric text (whitespace or comma
// separated), such as a profilometer's two-column "x z" export.
//
// Every line of text must end in a line break (RequireFinalLineBreak), so
// that a file cut short inside its last number is refused ("truncated?")
// rather than read as data.
//
// Limits: files go through io::ReadTextFile (regular files of at most
// kMaxInputFileBytes, UTF-8 text), and a table holds at most kMaxCsvCells
// numbers. Cells echoed in messages are cut to 40 characters.
//
// Streaming (CsvStream): the same format and messages read a block of rows
// at a time, for files of any size (memory follows the block; lines of at
// most kMaxCsvLineBytes). The UTF-8 checks of ReadTextFile run on the
// comments and header; a data line that does not parse is checked the same
// way first, so binary or UTF-16 content is reported as the whole reader
// reports it.
//
// Writing: every number is checked to be finite first; a NaN or an infinity
// is refused (ComputationError, exit 4, naming the column and row), so that no
// command can write a file the readers would refuse. Comment lines have their
// control characters escaped (a line break in a name stays in its comment).
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::io {

// At most 32 Mi numbers per table (256 MB of doubles).
inline constexpr size_t kMaxCsvCells = size_t{32} << 20;

struct CsvTable {
  std::string source;                 // file path (or a name for in-memory text)
  std::vector<std::string> comments;  // '#' lines at the top, without the '#'
  std::vector<std::string> names;     // column names, in file order
  Mat data;                           // rows x names.size(), one column per name
  std::vector<int> line_of_row;       // 1-based file line of each data row

  int rows() const { return static_cast<int>(data.rows()); }
  bool Has(std::string_view name) const;
  // Index of a column; throws InputError naming the file and column if absent.
  int Index(std::string_view name) const;
  Vec Column(std::string_view name) const { return data.col(Index(name)); }
  // Line number of data row `row` (for messages); header line if row < 0.
  int LineOf(int row) const;
  int header_line = 0;
};

// Refuses text whose last line holds anything but blanks and has no line
// break after it: a copy or download cut short still parses when it is cut
// inside a number ("1.000E-03" read as "1.000"). Every file roadprof writes
// ends in a line break. The error names the last line and says "truncated?".
void RequireFinalLineBreak(std::string_view text, const std::string& source);

// Parses CSV text. `source` is used in error messages.
CsvTable ParseCsv(std::string_view text, const std::string& source);
// Reads and parses a CSV file. Refuses an empty file or one with no data rows.
CsvTable ReadCsv(const std::string& path);

// Headerless numeric text: every non-empty, non-'#' line has exactly
// `columns` numbers separated by whitespace or commas. Returns rows x columns.
Mat ReadNumericText(const std::string& path, int columns);
// The same on text in memory; `source` names it in messages.
Mat ParseNumericText(std::string_view text, const std::string& source, int columns);

// Checks that column `name` strictly increases; the error names the first
// offending line.
void RequireIncreasing(const CsvTable& table, std::string_view name);
void RequireIncreasing(const Vec& values, const std::string& source, std::string_view name,
                       const std::vector<int>& line_of_row = {});
// Checks that column `name` is evenly spaced within rel_tol of its mean
// spacing (and increasing) and returns that spacing.
double RequireUniformSpacing(const CsvTable& table, std::string_view name, double rel_tol = 1e-6);
double RequireUniformSpacing(const Vec& values, const std::string& source, std::string_view name,
                             double rel_tol = 1e-6, const std::vector<int>& line_of_row = {});

// The longest line a CsvStream accepts (a run file's row is about 300 bytes).
inline constexpr size_t kMaxCsvLineBytes = size_t{1} << 20;

// A CSV file read in blocks of rows: the comments and header on opening,
// then Read() until it returns 0. Errors name the file, line and column as
// ParseCsv's. Only regular files are read; no size limit.
class CsvStream {
 public:
  explicit CsvStream(const std::string& path);
  ~CsvStream();
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  // The comments, names, header line and source of a CsvTable (no data).
  const CsvTable& header() const { return header_; }
  // Reads up to max_rows (>= 1) data rows into block->data and
  // block->line_of_row (block's names, comments and source are the
  // header's); returns the rows read, 0 at the end of the file (refusing a
  // file without data rows, or with a last line cut short, as ParseCsv).
  long Read(long max_rows, CsvTable* block);
  // Counts the data rows from here to the end without parsing them, and
  // returns the last one's cells (parsed; empty if there is none). The
  // stream is left at the end.
  long CountToEnd(std::vector<double>* last_row, int* last_line);

 private:
  bool NextLine(std::string_view* line);  // false at the end of the file
  void Fill();
  std::string path_;
  CsvTable header_;
  int fd_ = -1;
  std::string buf_;
  size_t begin_ = 0, end_ = 0;  // unread bytes buf_[begin_, end_)
  bool eof_ = false;
  int line_no_ = 0;
  long rows_ = 0;
  std::string pending_;  // a data line met while reading the header
  bool has_pending_ = false;
  std::vector<double> values_;
};

// Writes a CSV atomically: comments (each prefixed "# "), the header, then
// the rows of `columns` (one column per name) with round-trip precision.
void WriteCsv(const std::string& path, const std::vector<std::string>& names, const Mat& columns,
              const std::vector<std::string>& comments = {});
// WriteCsv's pieces, for writers that produce a table row by row: the
// comment lines and the header line; one row (every value checked finite as
// WriteCsv does: `row` is the 0-based data row and `source` the file, for
// the message), each appended to *out.
void AppendCsvHeader(const std::vector<std::string>& names,
                     const std::vector<std::string>& comments, std::string* out);
void AppendCsvRow(const double* values, const std::vector<std::string>& names, long row,
                  const std::string& source, std::string* out);
// The same into a string (used by WriteCsv and tests).
std::string FormatCsv(const std::vector<std::string>& names, const Mat& columns,
                      const std::vector<std::string>& comments = {});

}  // namespace roadprof::io
