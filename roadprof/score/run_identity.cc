#include "roadprof/score/run_identity.h"

#include <bit>
#include <cstdio>
#include <sstream>

namespace roadprof::score {
namespace {
constexpr const char* kPrefix = "run identity: fnv1a64 ";
}

std::uint64_t HashColumns(const Mat& columns) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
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

std::string RunIdentityComment(const RunIdentity& id) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(id.hash));
  std::string names;
  for (size_t i = 0; i < id.channels.size(); ++i) names += (i ? "," : "") + id.channels[i];
  return std::string(kPrefix) + hex + " of " + names + " over " + std::to_string(id.rows) + " rows";
}

std::optional<RunIdentity> FindRunIdentity(const std::vector<std::string>& comments,
                                           bool* malformed) {
  if (malformed != nullptr) *malformed = false;
  for (std::string c : comments) {
    while (!c.empty() && c.front() == ' ') c.erase(c.begin());
    if (c.rfind(kPrefix, 0) != 0) continue;
    std::istringstream in(c.substr(std::string(kPrefix).size()));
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

}  // namespace roadprof::score
