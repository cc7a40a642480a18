#include "roadprof/score/run_identity.h"

#include <bit>
#include <cstdio>
#include <sstream>

#include "roadprof/io/text.h"

namespace roadprof::score {
namespace {

constexpr std::string_view kRunPrefix = "run identity: fnv1a64 ";
constexpr std::string_view kRoadPrefix = "road identity: fnv1a64 ";
constexpr std::string_view kRoadTrackNames = "left_m,right_m";

std::string Comment(std::string_view prefix, std::uint64_t hash, const std::string& names,
                    long rows) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return std::string(prefix) + hex + " of " + names + " over " + std::to_string(rows) + " rows";
}

// The identity line that starts with `prefix` among the comments, parsed:
// nullopt when there is none, or (setting *malformed) when it does not parse.
std::optional<RunIdentity> Find(std::string_view prefix, const std::vector<std::string>& comments,
                                bool* malformed) {
  if (malformed != nullptr) *malformed = false;
  for (const std::string& comment : comments) {
    const std::string_view c = io::Trim(comment);
    if (c.substr(0, prefix.size()) != prefix) continue;
    std::istringstream in(std::string(c.substr(prefix.size())));
    std::string hex, of, names, over, rows_word;
    long rows = -1;
    RunIdentity id;
    if (in >> hex >> of >> names >> over >> rows >> rows_word && hex.size() == 16 && of == "of" &&
        over == "over" && rows_word == "rows" && rows >= 0 &&
        hex.find_first_not_of("0123456789abcdef") == std::string::npos) {
      id.hash = std::stoull(hex, nullptr, 16);
      id.rows = rows;
      std::stringstream ns(names);
      for (std::string n; std::getline(ns, n, ',');) id.channels.push_back(n);
      if (!id.channels.empty()) return id;
    }
    if (malformed != nullptr) *malformed = true;
    return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

std::uint64_t HashColumns(const Mat& columns) { return HashColumns(columns, kHashBasis); }

std::uint64_t HashColumns(const Mat& columns, std::uint64_t h) {
  for (Eigen::Index r = 0; r < columns.rows(); ++r)
    for (Eigen::Index c = 0; c < columns.cols(); ++c) {
      const auto bits = std::bit_cast<std::uint64_t>(columns(r, c));
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 1099511628211ull;  // FNV-1a 64 prime
      }
    }
  return h;
}

RunIdentity RunIdentityOf(const std::vector<std::string>& channels, const Mat& columns) {
  return {channels, static_cast<long>(columns.rows()), HashColumns(columns)};
}

std::string RunIdentityComment(const RunIdentity& id) {
  std::string names;
  for (size_t i = 0; i < id.channels.size(); ++i) names += (i ? "," : "") + id.channels[i];
  return Comment(kRunPrefix, id.hash, names, id.rows);
}

std::optional<RunIdentity> FindRunIdentity(const std::vector<std::string>& comments,
                                           bool* malformed) {
  return Find(kRunPrefix, comments, malformed);
}

RoadIdentity RoadIdentityOf(const road::RoadProfile& road) {
  Mat heights(road.size(), 2);
  heights.col(0) = road.left_m;
  heights.col(1) = road.right_m;
  return {static_cast<long>(road.size()), HashColumns(heights)};
}

std::string RoadIdentityComment(const RoadIdentity& id) {
  return Comment(kRoadPrefix, id.hash, std::string(kRoadTrackNames), id.rows);
}

std::optional<RoadIdentity> FindRoadIdentity(const std::vector<std::string>& comments,
                                             bool* malformed) {
  const std::optional<RunIdentity> id = Find(kRoadPrefix, comments, malformed);
  if (!id) return std::nullopt;
  std::string names;
  for (size_t i = 0; i < id->channels.size(); ++i) names += (i ? "," : "") + id->channels[i];
  if (names != kRoadTrackNames) {
    if (malformed != nullptr) *malformed = true;
    return std::nullopt;
  }
  return RoadIdentity{id->rows, id->hash};
}

}  // namespace roadprof::score
