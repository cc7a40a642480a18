#pragma once
// ASAM OpenCRG 1.x road surface files (.crg): a regular grid of heights
// z(u, v) over a reference line, u along the road and v across it (v > 0 to
// the left, so the columns run from the right edge to the left one).
//
// Layout (read from the OpenCRG 1.2 example files and the OpenCRG C and
// MATLAB readers, ASAM e.V., Apache-2.0; no code taken):
//   $CT               free comment text, up to the next line starting with '$'
//   $ROAD_CRG         KEY = value lines: REFERENCE_LINE_START_U, _END_U,
//                     REFERENCE_LINE_INCREMENT (u spacing, m), LONG_SECTION_V_RIGHT,
//                     _V_LEFT, _V_INCREMENT, and the reference line's
//                     START/END_X, _Y, _Z, _PHI, _S (slope), _B (banking), ...
//   $KD_DEFINITION    '#:FMT' (data format), 'U:...' (virtual u channel, not in
//                     the data), 'D:name,unit' (one data channel per column):
//                     'long section N,m' (v = V_RIGHT + (N-1) V_INCREMENT;
//                     without V_RIGHT the grid is centred on v = 0) or
//                     'long section at v = X,m'
//   $$$$$$$$...       separator line; the data follow.
// '*' in column 1 marks a comment line, '!' an inline comment; a line that
// starts with '$' alone ends a block. Data formats:
//   LRFI / LDFI  text, each row on new lines, 8 fields of 10 characters /
//                4 of 20 per line; a field starting with '*' is missing (NaN)
//   KRBI / KDBI  IEEE big-endian float32 / float64, rows one after the other,
//                padded with NaN to a multiple of 80 bytes; the row count is
//                (END_U - START_U) / INCREMENT + 1. No '#:' line means KRBI.
// Heights are the data plus REFERENCE_LINE_START_Z (+ _OFFSET_Z).
//
// roadprof reads straight, flat reference lines only. Refused, naming the
// field: a curved line (a phi, x or y channel, or END_PHI != START_PHI), a
// sloped one (a slope channel, START_S/END_S != 0, END_Z != START_Z), a
// banked one (a banking channel, START_B/END_B != 0), modifiers
// ($ROAD_CRG_MODS entries), file references ($ROAD_CRG_FILE), unknown keys
// and channels. $ROAD_CRG_OPTS (evaluation options) and $ROAD_CRG_MPRO (map
// projection) are ignored. KDBI and LDFI heights are kept in double precision
// (OpenCRG's C library stores float32).
//
// A track at lateral offset v is linear in v between the two long sections
// around it, and the road reader then interpolates it linearly along u: that
// is OpenCRG's bilinear evaluation. Missing (NaN) heights that a track uses
// are refused (OpenCRG would fill them by its GRID_NAN_MODE modifier).
#include <string>
#include <string_view>
#include <vector>

#include "roadprof/common/types.h"
#include "roadprof/road/profile.h"

namespace roadprof::road {

enum class CrgFormat { kLrfi, kLdfi, kKrbi, kKdbi };
std::string CrgFormatName(CrgFormat format);  // "LRFI", ...
// Parses LRFI, LDFI, KRBI or KDBI (any case); InputError naming `field` otherwise.
CrgFormat ParseCrgFormat(std::string_view text, const std::string& field);

struct CrgGrid {
  std::string source;
  CrgFormat format = CrgFormat::kKrbi;
  Vec u_m;                          // [rows] u of each row, increasing
  Vec v_m;                          // [columns] lateral position of each long section, increasing
  Mat z_m;                          // rows x columns, heights in m (NaN: missing)
  std::vector<std::string> names;   // [columns] channel definitions, for messages
  std::vector<int> line_of_row;     // text formats: file line of each row
  std::vector<size_t> byte_of_row;  // binary formats: byte offset of each row
};

// True if the file name ends in .crg (any case) or the text starts with '$'.
bool LooksLikeCrg(const std::string& path, std::string_view text);

// Reads a .crg file (see above). Errors name the file, the line (or the byte
// offset, in the message) and the key or channel.
CrgGrid ReadCrg(const std::string& path);
CrgGrid ParseCrg(std::string_view bytes, const std::string& source);

// The heights along u at lateral offset v_m (linear between the long
// sections around it). Refuses an offset outside [v.front(), v.back()] and
// missing heights it would use; `field` names the option in messages.
Vec CrgTrack(const CrgGrid& grid, double v_m, const std::string& field);

struct CrgWriteOptions {
  CrgFormat format = CrgFormat::kKdbi;
  double left_offset_m = 0.725;       // v of the left track (OpenCRG: v > 0 is left)
  double right_offset_m = -0.725;     // v of the right track
  std::vector<std::string> comments;  // written into $CT
  void Validate() const;
};

// A road as a two-long-section CRG grid: u = x, the left and right tracks at
// their offsets. KRBI and LRFI (single precision) store heights relative to
// REFERENCE_LINE_START_Z (the mid-range,
// rounded to 1 mm) so that float32 keeps them to well under 1 um.
std::string FormatCrg(const RoadProfile& road, const CrgWriteOptions& options);
void WriteCrg(const std::string& path, const RoadProfile& road, const CrgWriteOptions& options);

}  // namespace roadprof::road
