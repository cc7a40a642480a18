#include "roadprof/io/fields.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "roadprof/common/format.h"

namespace roadprof::io {

std::string TomlQuote(std::string_view text) {
  std::string q = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
      q += buf;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

std::string ShortestNumber(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<int> TomlFieldReader::IntList(const FieldInfo& f, const std::vector<int>& fallback) {
  const std::vector<double> numbers =
      section_.NumberArray(f.key, std::vector<double>(fallback.begin(), fallback.end()));
  std::vector<int> out;
  for (double v : numbers) {
    // (Compared before the cast: casting 1e300 to int is undefined.)
    if (!(v >= static_cast<double>(f.min) && v <= static_cast<double>(f.max)) || v != std::floor(v))
      section_.Fail(f.key, "must be integers in [" + std::to_string(f.min) + ", " +
                               std::to_string(f.max) + "]");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

void TomlFieldReader::CheckRange(const FieldInfo& f, double v) {
  if (!f.range.Contains(v))
    section_.Fail(f.key, "must be in " + f.range.Text() + ", got " + FormatNumber(v));
}

void TomlFieldWriter::Line(const FieldInfo& f, const std::string& value) {
  if ((f.scope & scope_) == 0) return;
  if (std::find(skip_.begin(), skip_.end(), f.key) != skip_.end()) return;
  ++fields_;  // a field written: the next omitted one is not the first
  text_ += std::string(f.key) + " = " + value + "\n";
}

std::string_view TrimSpaces(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

double ParseNumberText(std::string_view text, std::string_view field) {
  std::string_view s = TrimSpaces(text);
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  double v = 0;
  // from_chars in the general format reads no "0x" prefix, inf or nan are
  // refused below: a flag reads as a decimal number or not at all.
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && !std::isfinite(v)))
    throw InputError({"", 0, std::string(field)}, "not a finite number: " + QuoteForMessage(text));
  if (s.empty() || ec != std::errc() || p != s.data() + s.size())
    throw InputError({"", 0, std::string(field)}, "not a number: " + QuoteForMessage(text));
  return v;
}

long long ParseIntegerText(std::string_view text, long long min, long long max,
                           std::string_view field) {
  std::string_view s = TrimSpaces(text);
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  long long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || v < min || v > max)
    throw InputError({"", 0, std::string(field)},
                     (min == std::numeric_limits<long long>::min() &&
                              max == std::numeric_limits<long long>::max()
                          ? std::string("must be a whole number written in digits")
                          : "must be a whole number in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]") +
                         ", got " + QuoteForMessage(text));
  return v;
}

std::uint64_t ParseSeedText(std::string_view text, std::string_view field) {
  const std::string_view s = TrimSpaces(text);
  std::uint64_t v = 0;
  const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string_view::npos;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (!digits || ec != std::errc() || p != s.data() + s.size())
    throw InputError({"", 0, std::string(field)},
                     "must be a whole number in [0, 18446744073709551615] written in digits, got " +
                         QuoteForMessage(text));
  return v;
}

JsonFieldReader::JsonFieldReader(const nlohmann::json& object, std::string source, unsigned scope,
                                 std::string prefix)
    : object_(object), source_(std::move(source)), scope_(scope), prefix_(std::move(prefix)) {
  if (!object_.is_object()) throw InputError({source_, 0, prefix_}, "expected an object");
}

std::string JsonFieldReader::Name(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

void JsonFieldReader::Fail(const FieldInfo& f, std::string_view message) const {
  throw InputError({source_, 0, Name(f.JsonKey())}, message);
}

const nlohmann::json* JsonFieldReader::Get(const FieldInfo& f) {
  const std::string key(f.JsonKey());
  used_.push_back(key);
  const auto it = object_.find(key);
  if (it == object_.end()) {
    if (f.required) throw InputError({source_, 0, prefix_}, "missing required key '" + key + "'");
    return nullptr;
  }
  return &*it;
}

double JsonFieldReader::Number(const FieldInfo& f, const nlohmann::json& j) const {
  if (!j.is_number()) Fail(f, "expected a number");
  const double v = j.get<double>();
  if (!f.range.Contains(v)) Fail(f, "must be in " + f.range.Text() + ", got " + FormatNumber(v));
  return v;
}

long long JsonFieldReader::Integer(const FieldInfo& f, const nlohmann::json& j, long long min,
                                   long long max) const {
  if (!j.is_number_integer()) Fail(f, "expected a whole number");
  const std::string bounds =
      "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (max < 0 || u > static_cast<std::uint64_t>(max)) Fail(f, bounds);
    const long long v = static_cast<long long>(u);
    if (v < min) Fail(f, bounds);
    return v;
  }
  const long long v = j.get<long long>();
  if (v < min || v > max) Fail(f, bounds);
  return v;
}

const nlohmann::json& JsonFieldReader::Array(const FieldInfo& f, const nlohmann::json& j) const {
  if (!j.is_array()) Fail(f, "expected an array");
  return j;
}

void JsonFieldReader::RejectUnknown() const {
  for (auto it = object_.begin(); it != object_.end(); ++it)
    if (std::find(used_.begin(), used_.end(), it.key()) == used_.end())
      throw InputError({source_, 0, Name(it.key())}, "unknown key");
}

}  // namespace roadprof::io
