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

// Writes a CSV atomically: comments (each prefixed "# "), the header, then
// the rows of `columns` (one column per name) with round-trip precision.
void WriteCsv(const std::string& path, const std::vector<std::string>& names, const Mat& columns,
              const std::vector<std::string>& comments = {});
// The same into a string (used by WriteCsv and tests).
std::string FormatCsv(const std::vector<std::string>& names, const Mat& columns,
                      const std::vector<std::string>& comments = {});

}  // namespace roadprof::io
