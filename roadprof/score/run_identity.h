#pragma once
// The identity of a run file: a hash of its accelerations, written into an
// estimate file as a comment line so that `evaluate` can refuse to score an
// estimate against the truth of another run (t_s and x_m alone match for
// any two runs of one length, speed and rate).
//
// The identity of a road: a hash of the heights of a road file (left_m and
// right_m), which `simulate` writes into the run file it drives over it and
// `estimate` copies into the estimate file, so that `evaluate` can refuse a
// road file as truth that is not the road under the run's wheels.
//
// The hash is FNV-1a 64 over the IEEE-754 bit patterns of the values (8
// bytes each, least significant first), row by row, the named channels in
// the given order. roadprof writes numbers with round-trip precision, so a
// run (or road) hashed in memory and the same one read back from its file
// agree.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/profile.h"

namespace roadprof::score {

// FNV-1a 64 of the values of `columns` ([n x k]), row-major.
std::uint64_t HashColumns(const Mat& columns);
// The same continued from `hash` (a run hashed block by block: start from
// kHashBasis; the blocks' hashes chain to the whole run's).
inline constexpr std::uint64_t kHashBasis = 14695981039346656037ull;  // FNV-1a 64 offset basis
std::uint64_t HashColumns(const Mat& columns, std::uint64_t hash);

struct RunIdentity {
  std::vector<std::string> channels;  // the hashed columns, in order
  long rows = 0;
  std::uint64_t hash = 0;
};

// The identity of the columns `channels` ([n x k], in that order) of a run:
// the one way an estimator builds it.
RunIdentity RunIdentityOf(const std::vector<std::string>& channels, const Mat& columns);

// The comment line (without '#') that records `identity`, e.g.
// "run identity: fnv1a64 0123456789abcdef of acc_fl,...,acc_roll over 6000 rows".
std::string RunIdentityComment(const RunIdentity& identity);
// The identity recorded in a file's comment lines, if any. A line that
// starts like one but does not parse is reported as absent (`malformed`
// is set) rather than trusted.
std::optional<RunIdentity> FindRunIdentity(const std::vector<std::string>& comments,
                                           bool* malformed = nullptr);

struct RoadIdentity {
  long rows = 0;           // samples of the road
  std::uint64_t hash = 0;  // of left_m,right_m, row by row
};
RoadIdentity RoadIdentityOf(const road::RoadProfile& road);
// "road identity: fnv1a64 0123456789abcdef of left_m,right_m over 20001 rows".
std::string RoadIdentityComment(const RoadIdentity& identity);
// As FindRunIdentity, for the road identity line.
std::optional<RoadIdentity> FindRoadIdentity(const std::vector<std::string>& comments,
                                             bool* malformed = nullptr);

}  // namespace roadprof::score
