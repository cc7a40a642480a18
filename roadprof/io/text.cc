#include "roadprof/io/text.h"

namespace roadprof::io {
namespace {
constexpr std::string_view kBlank = " \t\r";
}

std::string_view Trim(std::string_view s) {
  const size_t first = s.find_first_not_of(kBlank);
  if (first == std::string_view::npos) return s.substr(s.size());
  return s.substr(first, s.find_last_not_of(kBlank) - first + 1);
}

bool IsDataLine(std::string_view line) {
  const std::string_view t = Trim(line);
  return !t.empty() && t.front() != '#';
}

std::vector<int> DataLines(std::string_view text) {
  std::vector<int> lines;
  ForEachLine(text, [&](int no, std::string_view line) {
    if (IsDataLine(line)) lines.push_back(no);
    return true;
  });
  return lines;
}

std::string_view FirstDataLine(std::string_view text, int* line_no) {
  std::string_view found;
  int found_no = 0;
  ForEachLine(text, [&](int no, std::string_view line) {
    if (!IsDataLine(line)) return true;
    found = line.substr(line.find_first_not_of(kBlank));
    found_no = no;
    return false;
  });
  if (line_no != nullptr) *line_no = found_no;
  return found;
}

}  // namespace roadprof::io
