#pragma once
// Tapped-delay lists as the CLI and the model file spell them:
//   "0:2"   -> 0, 1, 2      (MATLAB's 0:2)
//   "1:2"   -> 1, 2
//   "1,3,5" -> 1, 3, 5
//   "-2:0"  -> -2, -1, 0    (negative = look-ahead, offline estimation only)
//   "0:2:6" -> 0, 2, 4, 6   (first:step:last)
//   "none"  -> no delays     (a network without feedback)
// Parts separated by commas may mix both forms ("0,2:4"). The result is
// sorted ascending with no duplicates (duplicates are refused).
//
// Every delay is within +-kMaxDelay samples (50 s at 200 Hz; the history
// buffers are that long), which also keeps every sum and difference of
// delays far from int overflow.
#include <string>
#include <string_view>
#include <vector>

namespace roadprof::nn {

inline constexpr int kMaxDelay = 10000;
// Throws InputError naming `field` unless every delay is in [-kMaxDelay, kMaxDelay].
void RequireDelaysInRange(const std::vector<int>& delays, std::string_view field);

// Throws InputError naming `field` on a malformed list.
std::vector<int> ParseDelays(std::string_view text, std::string_view field);
// Formats a list the shortest way ParseDelays reads back ("0:2", "1,3,5").
std::string FormatDelays(const std::vector<int>& delays);

}  // namespace roadprof::nn
