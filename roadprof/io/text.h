#pragma once
// Lines and blanks of the text formats (CSV, headerless number columns,
// OpenCRG): the one definition of a line (terminated by '\n', a trailing
// '\r' being blank), of blank (space, tab, '\r') and of a data line (not
// blank, not a '#' comment), shared by every reader so that they count
// lines alike in their messages.
#include <string_view>
#include <vector>

namespace roadprof::io {

// s without blanks (space, tab, '\r') at either end.
std::string_view Trim(std::string_view s);

// Calls f(line_no, line) for each line of text (1-based, without its '\n';
// a last line without '\n' counts), until f returns false.
template <typename F>
void ForEachLine(std::string_view text, F&& f) {
  int line_no = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    if (!f(line_no, text.substr(pos, end - pos))) return;
    pos = end + 1;
  }
}

// True for a line that is neither blank nor a '#' comment.
bool IsDataLine(std::string_view line);

// The 1-based numbers of the data lines of text.
std::vector<int> DataLines(std::string_view text);

// The first data line of text, trimmed at its start (empty if none); its
// 1-based number into *line_no when given (0 if none).
std::string_view FirstDataLine(std::string_view text, int* line_no = nullptr);

}  // namespace roadprof::io
