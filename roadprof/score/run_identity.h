#pragma once
// The identity of a run file: a hash of its accelerations, written into an
// estimate file as a comment line so that `evaluate` can refuse to score an
// estimate against the truth of another run (issue 9.7; t_s and x_m alone
// match for any two runs of one length, speed and rate).
//
// The hash is FNV-1a 64 over the IEEE-754 bit patterns of the values (8
// bytes each, least significant first), row by row, the named channels in
// the given order. roadprof writes numbers with round-trip precision, so a
// run hashed in memory and the same run read back from its file agree.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "roadprof/common/types.h"

namespace roadprof::score {

// FNV-1a 64 of the values of `columns` ([n x k]), row-major.
std::uint64_t HashColumns(const Mat& columns);

struct RunIdentity {
  std::vector<std::string> channels;  // the hashed columns, in order
  long rows = 0;
  std::uint64_t hash = 0;
};

// The comment line (without '#') that records `identity`, e.g.
// "run identity: fnv1a64 0123456789abcdef of acc_fl,...,acc_roll over 6000 rows".
std::string RunIdentityComment(const RunIdentity& identity);
// The identity recorded in a file's comment lines, if any. A line that
// starts like one but does not parse is reported as absent (`malformed`
// is set) rather than trusted.
std::optional<RunIdentity> FindRunIdentity(const std::vector<std::string>& comments,
                                           bool* malformed = nullptr);

}  // namespace roadprof::score
