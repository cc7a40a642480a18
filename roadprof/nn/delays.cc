#include "roadprof/nn/delays.h"

#include <algorithm>
#include <charconv>

#include "roadprof/common/error.h"

namespace roadprof::nn {
namespace {

int ParseInt(std::string_view s, std::string_view whole, std::string_view field) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  long long v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (!s.empty() && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, v);
  if (s.empty() || ec != std::errc() || p != e)
    throw InputError({"", 0, std::string(field)}, "bad delay list \"" + std::string(whole) +
                                                      "\": expected integers like 0:2 or 1,3,5");
  // Refused here, before any range arithmetic, so that first:last can neither
  // overflow nor ask for billions of delays.
  if (v < -kMaxDelay || v > kMaxDelay)
    throw InputError({"", 0, std::string(field)}, "delay " + std::string(s) + " in \"" +
                                                      std::string(whole) + "\" is outside +-" +
                                                      std::to_string(kMaxDelay) + " samples");
  return static_cast<int>(v);
}

}  // namespace

std::vector<int> ParseDelays(std::string_view text, std::string_view field) {
  std::vector<int> out;
  const std::string_view whole = text;
  if (text.find_first_not_of(' ') == std::string_view::npos)
    throw InputError({"", 0, std::string(field)}, "empty delay list (write \"none\" for none)");
  if (text == "none") return out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string_view::npos) comma = text.size();
    const std::string_view part = text.substr(start, comma - start);
    std::vector<int> nums;
    size_t s = 0;
    while (true) {
      size_t colon = part.find(':', s);
      nums.push_back(ParseInt(
          part.substr(s, colon == std::string_view::npos ? std::string_view::npos : colon - s),
          whole, field));
      if (colon == std::string_view::npos) break;
      s = colon + 1;
    }
    if (nums.size() == 1) {
      out.push_back(nums[0]);
    } else {
      const int first = nums[0];
      const int step = nums.size() == 3 ? nums[1] : 1;
      const int last = nums.back();
      if (nums.size() > 3 || step <= 0 || last < first)
        throw InputError({"", 0, std::string(field)},
                         "bad delay range in \"" + std::string(whole) +
                             "\": expected first:last or first:step:last with step > 0 and "
                             "last >= first");
      for (int d = first; d <= last; d += step) out.push_back(d);
    }
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  if (std::adjacent_find(out.begin(), out.end()) != out.end())
    throw InputError({"", 0, std::string(field)},
                     "delay list \"" + std::string(whole) + "\" repeats a delay");
  return out;
}

void RequireDelaysInRange(const std::vector<int>& delays, std::string_view field) {
  for (int d : delays)
    Require(d >= -kMaxDelay && d <= kMaxDelay, field,
            "delays must be within +-" + std::to_string(kMaxDelay) + " samples");
}

DelayLayout::DelayLayout(int nu, int ny, std::vector<int> input_delays,
                         std::vector<int> feedback_delays)
    : nu_(nu),
      ny_(ny),
      input_delays_(std::move(input_delays)),
      feedback_delays_(std::move(feedback_delays)) {}

// Column segments: one regressor column over consecutive samples is a
// contiguous segment of a sequence column.
void DelayLayout::FillRows(const Mat& u, const Mat& y, long t0, long len, Mat* z, long row) const {
  for (size_t a = 0; a < input_delays_.size(); ++a)
    for (int ch = 0; ch < nu_; ++ch)
      z->col(input_position(a) + ch).segment(row, len) =
          u.col(ch).segment(t0 - input_delays_[a], len);
  for (size_t b = 0; b < feedback_delays_.size(); ++b)
    for (int o = 0; o < ny_; ++o)
      z->col(feedback_position(b) + o).segment(row, len) =
          y.col(o).segment(t0 - feedback_delays_[b], len);
}

std::string FormatDelays(const std::vector<int>& d) {
  if (d.empty()) return "";
  bool contiguous = d.size() > 1;
  for (size_t i = 1; i < d.size(); ++i) contiguous = contiguous && d[i] == d[i - 1] + 1;
  if (contiguous) return std::to_string(d.front()) + ":" + std::to_string(d.back());
  std::string s;
  for (size_t i = 0; i < d.size(); ++i) s += (i ? "," : "") + std::to_string(d[i]);
  return s;
}

std::string DelaysText(const std::vector<int>& d) {
  if (d.empty()) return "none";
  const int step = d.size() >= 3 ? d[1] - d[0] : 0;
  bool even = step > 1;
  for (size_t i = 1; i < d.size(); ++i) even = even && d[i] - d[i - 1] == step;
  if (even)
    return std::to_string(d.front()) + ":" + std::to_string(step) + ":" + std::to_string(d.back());
  return FormatDelays(d);
}

}  // namespace roadprof::nn
