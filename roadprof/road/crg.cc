#include "roadprof/road/crg.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "roadprof/common/error.h"
#include "roadprof/common/format.h"
#include "roadprof/common/units.h"
#include "roadprof/io/atomic_file.h"
#include "roadprof/io/csv.h"
#include "roadprof/io/text.h"

namespace roadprof::road {
namespace {

using io::Trim;

std::string Upper(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return r;
}

bool ParseDouble(std::string_view s, double& v) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  // Fortran writers may use D as the exponent letter.
  std::string t(s);
  for (char& c : t)
    if (c == 'd' || c == 'D') c = 'e';
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && p == t.data() + t.size() && std::isfinite(v);
}

// The keys of $ROAD_CRG that OpenCRG 1.2 defines.
const std::vector<std::string>& KnownKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"REFERENCE_LINE_INCREMENT", "LONG_SECTION_V_RIGHT",
                                  "LONG_SECTION_V_LEFT", "LONG_SECTION_V_INCREMENT",
                                  "REFERENCE_LINE_CURV_CHECK"};
    for (const char* end : {"START", "END"})
      for (const char* q : {"U", "X", "Y", "Z", "PHI", "B", "S", "LON", "LAT", "ALT"})
        k.push_back(std::string("REFERENCE_LINE_") + end + "_" + q);
    for (const char* q : {"X", "Y", "Z", "PHI"})
      k.push_back(std::string("REFERENCE_LINE_OFFSET_") + q);
    return k;
  }();
  return keys;
}

struct Channel {
  enum Kind { kLongSection, kU } kind = kLongSection;
  bool by_position = false;
  double value = 0.0;  // v (by position) or the section number
  std::string name;
  int line = 0;
};

uint32_t LoadBe32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint64_t LoadBe64(const unsigned char* p) {
  return (uint64_t{LoadBe32(p)} << 32) | uint64_t{LoadBe32(p + 4)};
}

}  // namespace

std::string CrgFormatName(CrgFormat f) {
  switch (f) {
    case CrgFormat::kLrfi:
      return "LRFI";
    case CrgFormat::kLdfi:
      return "LDFI";
    case CrgFormat::kKrbi:
      return "KRBI";
    case CrgFormat::kKdbi:
      return "KDBI";
  }
  return "?";
}

CrgFormat ParseCrgFormat(std::string_view text, const std::string& field) {
  const std::string u = Upper(Trim(text));
  for (CrgFormat f : {CrgFormat::kLrfi, CrgFormat::kLdfi, CrgFormat::kKrbi, CrgFormat::kKdbi})
    if (u == CrgFormatName(f)) return f;
  throw InputError({"", 0, field}, "unknown CRG data format " + QuoteForMessage(text) +
                                       ": OpenCRG reads LRFI, LDFI, KRBI and KDBI");
}

bool LooksLikeCrg(const std::string& path, std::string_view text) {
  if (path.size() >= 4 && Upper(path.substr(path.size() - 4)) == ".CRG") return true;
  return !text.empty() && text.front() == '$';
}

CrgGrid ReadCrg(const std::string& path) { return ParseCrg(io::ReadFile(path), path); }

namespace {

// The blocks of a CRG header ('$NAME' lines).
enum class Section { kNone, kComment, kRoad, kDef, kOpts, kMods, kFile, kOther };

Section SectionNamed(const std::string& name) {
  if (name == "CT") return Section::kComment;
  if (name == "ROAD_CRG") return Section::kRoad;
  if (name == "KD_DEFINITION") return Section::kDef;
  if (name == "ROAD_CRG_OPTS" || name == "ROAD_CRG_MPRO") return Section::kOpts;
  if (name == "ROAD_CRG_MODS") return Section::kMods;
  if (name == "ROAD_CRG_FILE") return Section::kFile;
  if (name.empty()) return Section::kNone;
  return Section::kOther;
}

// One pass over a CRG file: the header, then the data, each step refusing
// what roadprof does not read with the file, line and field.
class CrgParser {
 public:
  CrgParser(std::string_view bytes, const std::string& src) : bytes_(bytes), src_(src) {}

  CrgGrid Parse() {
    ReadHeader();
    CrgGrid g;
    g.source = src_;
    g.format = format_;
    const double z_offset = CheckReferenceLine();
    LayOutLongSections(g);
    const std::optional<long> expected_rows = CheckUAxis();
    const std::vector<double> values =
        IsText() ? ReadTextData(g, expected_rows) : ReadBinaryData(g, expected_rows);
    FillHeights(g, values, z_offset);
    FillUAxis(g, values);
    return g;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& field, const std::string& what) const {
    throw InputError({src_, line, field}, what);
  }

  // The next line (without its '\r'), or false at the end of the bytes.
  bool NextLine(std::string_view* raw) {
    if (pos_ >= bytes_.size()) return false;
    size_t end = bytes_.find('\n', pos_);
    if (end == std::string_view::npos) end = bytes_.size();
    *raw = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    if (!raw->empty() && raw->back() == '\r') raw->remove_suffix(1);
    return true;
  }

  // The header blocks up to the '$$$$' separator.
  void ReadHeader() {
    Section sec = Section::kNone;
    std::string_view raw;
    while (NextLine(&raw)) {
      if (!raw.empty() && raw.front() == '$') {
        if (raw.substr(0, 4) == "$$$$") {
          format_ = format_read_.value_or(CrgFormat::kKrbi);
          return;
        }
        sec = SectionNamed(BlockName(raw));
        continue;
      }
      if (sec == Section::kComment || sec == Section::kOpts || sec == Section::kOther) continue;
      std::string_view line = raw;
      if (const size_t bang = line.find('!'); bang != std::string_view::npos)
        line = line.substr(0, bang);
      line = Trim(line);
      if (line.empty() || line.front() == '*') continue;
      ReadHeaderLine(sec, line);
    }
    Fail(line_no_, "$$$$", "no data separator line ('$$$$...'): not a complete CRG file");
  }

  // "ROAD_CRG" of "$ROAD_CRG ! comment".
  static std::string BlockName(std::string_view raw) {
    std::string name = Upper(Trim(raw.substr(
        1, raw.find('!') == std::string_view::npos ? std::string_view::npos : raw.find('!') - 1)));
    if (const size_t sp = name.find_first_of(" \t"); sp != std::string::npos) name.resize(sp);
    return name;
  }

  void ReadHeaderLine(Section sec, std::string_view line) {
    switch (sec) {
      case Section::kMods:
        Fail(line_no_, Upper(Trim(line.substr(0, line.find('=')))),
             "CRG modifiers ($ROAD_CRG_MODS) are not applied by roadprof; remove the block "
             "(or apply the modifier with the OpenCRG tools first)");
      case Section::kFile:
        Fail(line_no_, "$ROAD_CRG_FILE",
             "CRG file references are not followed by roadprof; give the referenced file");
      case Section::kRoad:
        ReadRoadKey(line);
        break;
      case Section::kDef:
        ReadDefinition(line);
        break;
      default:
        break;
    }
  }

  // KEY = value in $ROAD_CRG.
  void ReadRoadKey(std::string_view line) {
    const size_t eq = line.find('=');
    const std::string key = Upper(Trim(line.substr(0, eq)));
    if (eq == std::string_view::npos) Fail(line_no_, key, "expected KEY = value");
    if (std::find(KnownKeys().begin(), KnownKeys().end(), key) == KnownKeys().end())
      Fail(line_no_, key,
           "unknown $ROAD_CRG key (OpenCRG 1.2 defines REFERENCE_LINE_... and "
           "LONG_SECTION_V_...)");
    double v = 0;
    if (!ParseDouble(line.substr(eq + 1), v))
      Fail(line_no_, key, "not a finite number: " + QuoteForMessage(Trim(line.substr(eq + 1))));
    head_[key] = {v, line_no_};
  }

  // '#:FMT', 'U:...' or 'D:name,unit' in $KD_DEFINITION.
  void ReadDefinition(std::string_view line) {
    if (line.substr(0, 2) == "#:") {
      try {
        format_read_ = ParseCrgFormat(Trim(line.substr(2)).substr(0, 4), "#:");
      } catch (const InputError& e) {  // the file's own key: name the file and line
        Fail(line_no_, "#:", e.bare_message());
      }
    } else if (Upper(line.substr(0, 2)) == "U:") {
      // A virtual channel: not part of the data.
    } else if (Upper(line.substr(0, 2)) == "D:") {
      channels_.push_back(ParseChannel(Trim(line.substr(2))));
    }
  }

  Channel ParseChannel(std::string_view def) const {
    Channel c;
    c.line = line_no_;
    const size_t comma = def.rfind(',');
    const std::string name = std::string(Trim(def.substr(0, comma)));
    const std::string lname = Upper(name);
    c.name = name;
    const std::string unit =
        comma == std::string_view::npos ? "" : std::string(Trim(def.substr(comma + 1)));
    const std::string field = "D:" + name;
    if (lname.rfind("LONG SECTION", 0) == 0) {
      std::string_view rest = Trim(std::string_view(name).substr(12));
      if (Upper(rest).rfind("AT V", 0) == 0) {
        const size_t eq = rest.find('=');
        c.by_position = true;
        if (eq == std::string_view::npos || !ParseDouble(rest.substr(eq + 1), c.value))
          Fail(line_no_, field, "expected 'long section at v = NUMBER,m'");
      } else if (!ParseDouble(rest, c.value) || c.value != std::floor(c.value)) {
        Fail(line_no_, field, "expected 'long section N,m' (N = 1, 2, ...)");
      }
      if (unit != "m") Fail(line_no_, field, "unit must be m, got " + QuoteForMessage(unit));
    } else if (lname == "REFERENCE LINE U") {
      c.kind = Channel::kU;
      if (unit != "m") Fail(line_no_, field, "unit must be m, got " + QuoteForMessage(unit));
    } else if (lname == "REFERENCE LINE PHI" || lname == "REFERENCE LINE X" ||
               lname == "REFERENCE LINE Y") {
      Fail(line_no_, field,
           "a curved reference line: roadprof reads straight reference lines only");
    } else if (lname == "REFERENCE LINE SLOPE") {
      Fail(line_no_, field, "a sloped reference line: roadprof reads flat reference lines only");
    } else if (lname == "REFERENCE LINE BANKING") {
      Fail(line_no_, field,
           "a banked reference line: roadprof reads unbanked reference lines only");
    } else {
      Fail(line_no_, field, "unknown CRG data channel");
    }
    return c;
  }

  bool Has(const char* k) const { return head_.count(k) > 0; }
  double Get(const char* k, double dflt) const { return Has(k) ? head_.at(k).first : dflt; }
  int LineOf(const char* k) const { return Has(k) ? head_.at(k).second : 0; }

  // Refuses a sloped, banked or curved reference line; returns the height
  // offset of the data (REFERENCE_LINE_START_Z + _OFFSET_Z).
  double CheckReferenceLine() const {
    RequireZero("REFERENCE_LINE_START_S", "REFERENCE_LINE_END_S",
                "a sloped reference line: roadprof reads flat reference lines only");
    RequireZero("REFERENCE_LINE_START_B", "REFERENCE_LINE_END_B",
                "a banked reference line: roadprof reads unbanked reference lines only");
    if (Has("REFERENCE_LINE_END_PHI")) {
      const double d = Get("REFERENCE_LINE_END_PHI", 0) - Get("REFERENCE_LINE_START_PHI", 0);
      if (std::abs(std::remainder(d, 2.0 * kPi)) > 1e-9)
        Fail(LineOf("REFERENCE_LINE_END_PHI"), "REFERENCE_LINE_END_PHI",
             "differs from REFERENCE_LINE_START_PHI: a curved reference line (roadprof reads "
             "straight ones only)");
    }
    const double z_start = Get("REFERENCE_LINE_START_Z", 0.0);
    if (Has("REFERENCE_LINE_END_Z") && std::abs(Get("REFERENCE_LINE_END_Z", 0) - z_start) > 1e-9)
      Fail(LineOf("REFERENCE_LINE_END_Z"), "REFERENCE_LINE_END_Z",
           "differs from REFERENCE_LINE_START_Z: a sloped reference line (roadprof reads flat "
           "ones only)");
    return z_start + Get("REFERENCE_LINE_OFFSET_Z", 0.0);
  }

  // Fails naming the start key if it is non-zero, else the end key, when either is.
  void RequireZero(const char* start, const char* end, const char* what) const {
    if (std::abs(Get(start, 0)) > 0 || std::abs(Get(end, 0)) > 0) {
      const char* k = Has(start) && Get(start, 0) != 0 ? start : end;
      Fail(LineOf(k), k, what);
    }
  }

  // The long sections (sections_), the u channel and the lateral axis: v
  // of each section, sorted (order_), into g.v_m and g.names.
  void LayOutLongSections(CrgGrid& g) {
    for (size_t i = 0; i < channels_.size(); ++i) {
      if (channels_[i].kind == Channel::kU) {
        if (u_channel_ >= 0)
          Fail(channels_[i].line, "D:" + channels_[i].name, "a second u channel");
        u_channel_ = static_cast<int>(i);
      } else {
        sections_.push_back(i);
      }
    }
    if (sections_.size() < 2)
      Fail(line_no_, "$KD_DEFINITION", "need at least two 'D:long section' channels");
    const bool by_pos = channels_[sections_[0]].by_position;
    for (size_t s : sections_)
      if (channels_[s].by_position != by_pos)
        Fail(channels_[s].line, "D:" + channels_[s].name,
             "mixes 'long section N' and 'long section at v = X' definitions");
    const size_t nv = sections_.size();
    std::vector<double> v(nv);
    if (by_pos) {
      for (size_t k = 0; k < nv; ++k) v[k] = channels_[sections_[k]].value;
    } else {
      v = NumberedSectionPositions();
    }
    order_.resize(nv);
    std::iota(order_.begin(), order_.end(), size_t{0});
    std::stable_sort(order_.begin(), order_.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    for (size_t k = 1; k < nv; ++k)
      if (!(v[order_[k]] - v[order_[k - 1]] >= 1e-6))
        Fail(SectionChannel(k).line, "D:" + SectionChannel(k).name,
             "two long sections at the same v (closer than 1e-6 m)");
    g.v_m.resize(static_cast<Eigen::Index>(nv));
    for (size_t k = 0; k < nv; ++k) {
      g.v_m[static_cast<Eigen::Index>(k)] = v[order_[k]];
      g.names.push_back("D:" + SectionChannel(k).name);
    }
  }

  // The k-th long section from the right.
  const Channel& SectionChannel(size_t k) const { return channels_[sections_[order_[k]]]; }

  // v of 'long section N' channels, from LONG_SECTION_V_RIGHT/_LEFT/_INCREMENT.
  std::vector<double> NumberedSectionPositions() const {
    const size_t nv = sections_.size();
    for (size_t k = 0; k < nv; ++k)
      if (channels_[sections_[k]].value != static_cast<double>(k + 1))
        Fail(channels_[sections_[k]].line, "D:" + channels_[sections_[k]].name,
             "long sections must be numbered 1, 2, ... in order");
    double inc = Get("LONG_SECTION_V_INCREMENT", NAN);
    double right = Get("LONG_SECTION_V_RIGHT", NAN);
    if (std::isnan(inc)) {
      if (std::isnan(right) || !Has("LONG_SECTION_V_LEFT"))
        Fail(line_no_, "LONG_SECTION_V_INCREMENT",
             "missing: numbered long sections need it (or LONG_SECTION_V_RIGHT and _LEFT)");
      inc = (Get("LONG_SECTION_V_LEFT", 0) - right) / static_cast<double>(nv - 1);
    }
    if (!(inc > 0))
      Fail(LineOf("LONG_SECTION_V_INCREMENT"), "LONG_SECTION_V_INCREMENT", "must be positive");
    if (std::isnan(right)) right = -0.5 * inc * static_cast<double>(nv - 1);  // centred
    if (Has("LONG_SECTION_V_LEFT")) {
      const double left = right + inc * static_cast<double>(nv - 1);
      if (std::abs(left - Get("LONG_SECTION_V_LEFT", 0)) > 1e-3 * inc)
        Fail(LineOf("LONG_SECTION_V_LEFT"), "LONG_SECTION_V_LEFT",
             "inconsistent with LONG_SECTION_V_RIGHT, _V_INCREMENT and " + std::to_string(nv) +
                 " long sections (expected " + FormatNumber(left, 10) + ")");
    }
    std::vector<double> v(nv);
    for (size_t k = 0; k < nv; ++k) v[k] = right + inc * static_cast<double>(k);
    return v;
  }

  // Checks the u axis of the header; returns the row count it implies
  // (START_U, END_U and INCREMENT), if it gives one.
  std::optional<long> CheckUAxis() const {
    const double u0 = Get("REFERENCE_LINE_START_U", 0.0);
    const bool has_inc = Has("REFERENCE_LINE_INCREMENT");
    const double du = Get("REFERENCE_LINE_INCREMENT", NAN);
    if (u_channel_ < 0 && !has_inc)
      Fail(line_no_, "REFERENCE_LINE_INCREMENT",
           "missing (roadprof does not assume OpenCRG's fallback of 0.01 m)");
    if (has_inc && !(du >= 1e-6))
      Fail(LineOf("REFERENCE_LINE_INCREMENT"), "REFERENCE_LINE_INCREMENT",
           "must be at least 1e-6 m");
    if (!Has("REFERENCE_LINE_END_U") || !has_inc) return std::nullopt;
    const double span = (Get("REFERENCE_LINE_END_U", 0) - u0) / du;
    if (!(span >= 1.0) || span > 1e9 || std::abs(span - std::round(span)) > 1e-3)
      Fail(LineOf("REFERENCE_LINE_END_U"), "REFERENCE_LINE_END_U",
           "must lie a whole number (>= 1) of REFERENCE_LINE_INCREMENTs after "
           "REFERENCE_LINE_START_U");
    return std::lround(span) + 1;
  }

  bool IsText() const { return format_ == CrgFormat::kLrfi || format_ == CrgFormat::kLdfi; }

  // LRFI / LDFI rows (fixed-width fields, 80 characters a line); fills
  // g.line_of_row. Returns the values row-major, one per channel.
  std::vector<double> ReadTextData(CrgGrid& g, std::optional<long> expected_rows) {
    // A file cut inside its last field ("1.000E-03" -> "1.000") would read
    // as a whole row of other numbers.
    io::RequireFinalLineBreak(bytes_, src_);
    const size_t nc = channels_.size();
    const size_t width = format_ == CrgFormat::kLrfi ? 10 : 20;
    const size_t per_line = 80 / width;
    std::vector<double> values;
    size_t k = 0;  // values of the current row so far
    std::string_view raw;
    while (NextLine(&raw)) {
      if (Trim(raw).empty()) continue;
      if (k == 0) g.line_of_row.push_back(line_no_);
      const size_t fields = std::min(per_line, nc - k);
      for (size_t f = 0; f < fields; ++f, ++k)
        values.push_back(ReadTextField(raw, f * width, width, k, fields));
      if (!Trim(raw.substr(std::min(raw.size(), fields * width))).empty())
        Fail(line_no_, "column " + std::to_string(k + 1),
             "more fields on the line than channels defined (" + std::to_string(nc) + ")");
      if (k == nc) k = 0;
    }
    if (k != 0)
      Fail(line_no_, "column " + std::to_string(k + 1),
           "the last row is incomplete: " + std::to_string(k) + " of " + std::to_string(nc) +
               " values");
    const long rows = static_cast<long>(values.size() / nc);
    if (expected_rows && rows != *expected_rows)
      Fail(LineOf("REFERENCE_LINE_END_U"), "REFERENCE_LINE_END_U",
           "says " + std::to_string(*expected_rows) + " rows, the data have " +
               std::to_string(rows));
    return values;
  }

  // The field at `at` of a text data line: channel k, one of `fields` on the line.
  double ReadTextField(std::string_view raw, size_t at, size_t width, size_t k,
                       size_t fields) const {
    const std::string field_name =
        "column " + std::to_string(k + 1) + " (" +
        (channels_[k].kind == Channel::kU ? "reference line u" : channels_[k].name) + ")";
    if (at >= raw.size())
      Fail(line_no_, field_name,
           "line too short: " + std::to_string(channels_.size()) + " channels need " +
               std::to_string(fields) + " fields of " + std::to_string(width) +
               " characters here (" + CrgFormatName(format_) + ")");
    std::string_view cell = Trim(raw.substr(at, width));
    double val = NAN;
    if (!cell.empty() && cell.front() == '*') {
      val = cell == "**unused**" ? 0.0 : NAN;  // OpenCRG's placeholders
    } else if (!ParseDouble(cell, val)) {
      Fail(line_no_, field_name, "not a number: " + QuoteForMessage(cell));
    }
    return val;
  }

  // KRBI / KDBI rows (big-endian float32 / float64, the row count from the
  // header); fills g.byte_of_row. Returns the values row-major.
  std::vector<double> ReadBinaryData(CrgGrid& g, std::optional<long> expected_rows) const {
    const size_t nc = channels_.size();
    const size_t size = format_ == CrgFormat::kKrbi ? 4 : 8;
    if (!expected_rows)
      Fail(line_no_, "REFERENCE_LINE_END_U",
           "missing: a binary (" + CrgFormatName(format_) +
               ") CRG needs it and REFERENCE_LINE_INCREMENT to count its rows");
    const size_t rows = static_cast<size_t>(*expected_rows);
    const size_t start = std::min(pos_, bytes_.size());
    const size_t need = rows * nc * size;
    const size_t have = bytes_.size() - start;
    if (have < need)
      Fail(0, "data",
           "the binary data section (from byte offset " + std::to_string(start) + ") holds " +
               std::to_string(have) + " bytes; " + std::to_string(rows) + " rows of " +
               std::to_string(nc) + " channels (REFERENCE_LINE_END_U) need " +
               std::to_string(need));
    if (have - need >= 80 + 2)
      Fail(0, "REFERENCE_LINE_END_U",
           "the binary data section holds " + std::to_string(have) + " bytes, more than the " +
               std::to_string(rows) + " rows REFERENCE_LINE_END_U says (" + std::to_string(need) +
               " bytes and padding)");
    if (rows * nc > io::kMaxCsvCells)
      Fail(0, "data", "more than " + std::to_string(io::kMaxCsvCells) + " heights");
    std::vector<double> values(rows * nc);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + start);
    for (size_t i = 0; i < rows * nc; ++i) {
      if (size == 4) {
        const uint32_t b = LoadBe32(p + 4 * i);
        float f;
        std::memcpy(&f, &b, 4);
        values[i] = f;
      } else {
        const uint64_t b = LoadBe64(p + 8 * i);
        std::memcpy(&values[i], &b, 8);
      }
      if (std::isinf(values[i])) values[i] = NAN;
    }
    for (size_t r = 0; r < rows; ++r) g.byte_of_row.push_back(start + r * nc * size);
    return values;
  }

  // g.z_m from the long-section columns, sorted by v, plus the offset.
  void FillHeights(CrgGrid& g, const std::vector<double>& values, double z_offset) const {
    const size_t nc = channels_.size();
    const size_t nv = sections_.size();
    const Eigen::Index rows = static_cast<Eigen::Index>(values.size() / nc);
    if (rows < 2) Fail(line_no_, "data", "need at least two rows (cross sections)");
    if (values.size() > io::kMaxCsvCells)
      Fail(line_no_, "data", "more than " + std::to_string(io::kMaxCsvCells) + " heights");
    g.z_m.resize(rows, static_cast<Eigen::Index>(nv));
    for (Eigen::Index r = 0; r < rows; ++r)
      for (size_t k = 0; k < nv; ++k)
        g.z_m(r, static_cast<Eigen::Index>(k)) =
            values[static_cast<size_t>(r) * nc + sections_[order_[k]]] + z_offset;
  }

  // g.u_m from the u channel (which must increase), else from the header.
  void FillUAxis(CrgGrid& g, const std::vector<double>& values) const {
    const size_t nc = channels_.size();
    const Eigen::Index rows = g.z_m.rows();
    g.u_m.resize(rows);
    if (u_channel_ < 0) {
      const double u0 = Get("REFERENCE_LINE_START_U", 0.0);
      const double du = Get("REFERENCE_LINE_INCREMENT", NAN);
      for (Eigen::Index r = 0; r < rows; ++r) g.u_m[r] = u0 + du * static_cast<double>(r);
      return;
    }
    for (Eigen::Index r = 0; r < rows; ++r)
      g.u_m[r] = values[static_cast<size_t>(r) * nc + static_cast<size_t>(u_channel_)];
    for (Eigen::Index r = 0; r < rows; ++r)
      if (!std::isfinite(g.u_m[r]) || (r > 0 && !(g.u_m[r] > g.u_m[r - 1]))) {
        const size_t rr = static_cast<size_t>(r);
        Fail(g.line_of_row.empty() ? 0 : g.line_of_row[rr], "D:reference line u",
             "u must be finite and increase, got " + FormatNumber(g.u_m[r], 10) +
                 (g.byte_of_row.empty() ? std::string()
                                        : " at byte offset " + std::to_string(g.byte_of_row[rr])));
      }
  }

  std::string_view bytes_;
  const std::string& src_;
  size_t pos_ = 0;                                      // next byte to read
  int line_no_ = 0;                                     // line last read
  std::map<std::string, std::pair<double, int>> head_;  // $ROAD_CRG key -> value, line
  std::vector<Channel> channels_;                       // D: channels, in data order
  std::optional<CrgFormat> format_read_;                // from '#:'
  CrgFormat format_ = CrgFormat::kKrbi;
  std::vector<size_t> sections_;  // channels that are long sections
  std::vector<size_t> order_;     // sections_ indices sorted by v
  int u_channel_ = -1;            // channel of u, -1 if none
};

}  // namespace

CrgGrid ParseCrg(std::string_view bytes, const std::string& src) {
  return CrgParser(bytes, src).Parse();
}

Vec CrgTrack(const CrgGrid& g, double v, const std::string& field) {
  const Eigen::Index nv = g.v_m.size();
  const double lo = g.v_m[0], hi = g.v_m[nv - 1];
  if (!(v >= lo - 1e-9) || !(v <= hi + 1e-9))
    throw InputError({g.source, 0, field}, "offset v = " + FormatNumber(v) +
                                               " m lies outside the CRG's width [" +
                                               FormatNumber(lo) + ", " + FormatNumber(hi) +
                                               "] m (v > 0 is left of the reference line)");
  Eigen::Index j = 0;
  while (j + 2 < nv && g.v_m[j + 1] <= v) ++j;
  const double f = std::clamp((v - g.v_m[j]) / (g.v_m[j + 1] - g.v_m[j]), 0.0, 1.0);
  Vec out(g.u_m.size());
  for (Eigen::Index r = 0; r < g.u_m.size(); ++r) {
    const double a = g.z_m(r, j), b = g.z_m(r, j + 1);
    const double z = f == 0.0 ? a : f == 1.0 ? b : (1.0 - f) * a + f * b;
    if (std::isnan(z)) {
      const Eigen::Index col = f == 1.0 || (f > 0.0 && std::isnan(b) && !std::isnan(a)) ? j + 1 : j;
      const size_t rr = static_cast<size_t>(r);
      throw InputError(
          {g.source, g.line_of_row.empty() ? 0 : g.line_of_row[rr],
           g.names[static_cast<size_t>(col)]},
          "missing (NaN) height at u = " + FormatNumber(g.u_m[r], 10) + " m" +
              (g.byte_of_row.empty() ? std::string()
                                     : " (byte offset " + std::to_string(g.byte_of_row[rr]) + ")") +
              ", used by the track at " + field + " v = " + FormatNumber(v) +
              " m (roadprof does not fill CRG gaps)");
    }
    out[r] = z;
  }
  return out;
}

void CrgWriteOptions::Validate() const {
  Require(std::isfinite(left_offset_m) && std::isfinite(right_offset_m), "offsets",
          "must be finite");
  Require(std::abs(left_offset_m - right_offset_m) >= 1e-6, "offsets",
          "the left and right offsets must differ");
}

namespace {

// The lateral positions of a two-track CRG, right (lower v) first.
struct TrackOrder {
  bool left_first = false;  // the left track has the lower v
  double v_lo = 0.0, v_hi = 0.0;
};

TrackOrder OrderTracks(const CrgWriteOptions& o) {
  TrackOrder t;
  t.left_first = o.left_offset_m < o.right_offset_m;
  t.v_lo = t.left_first ? o.left_offset_m : o.right_offset_m;
  t.v_hi = t.left_first ? o.right_offset_m : o.left_offset_m;
  return t;
}

// $CT, $ROAD_CRG and $KD_DEFINITION, and the separator line.
void AppendCrgHeader(const RoadProfile& road, const CrgWriteOptions& o, const TrackOrder& t,
                     double zref, std::string& s) {
  char buf[160];
  auto line = [&](const std::string& l) { s += l + "\n"; };
  auto key = [&](const char* k, double v) {
    std::snprintf(buf, sizeof buf, "%-24s = %24.16e", k, v);
    line(buf);
  };
  line("$CT");
  for (const std::string& c : o.comments) {
    std::string text = SanitizeForMessage(c);
    for (size_t i = 0; i < text.size(); i += 70) {
      std::string piece = text.substr(i, 70);
      if (!piece.empty() && piece.front() == '$') piece = " " + piece;
      line(piece);
    }
  }
  line("$");
  line("$ROAD_CRG");
  key("REFERENCE_LINE_START_U", road.x0_m);
  key("REFERENCE_LINE_END_U", road.end_m());
  key("REFERENCE_LINE_INCREMENT", road.spacing_m);
  key("LONG_SECTION_V_RIGHT", t.v_lo);
  key("LONG_SECTION_V_LEFT", t.v_hi);
  if (zref != 0.0) {
    key("REFERENCE_LINE_START_Z", zref);
    key("REFERENCE_LINE_END_Z", zref);
  }
  line("$");
  line("$KD_DEFINITION");
  line("#:" + CrgFormatName(o.format));
  std::snprintf(buf, sizeof buf, "U:reference line u,m,%.15g,%.15g", road.x0_m, road.spacing_m);
  line(buf);
  std::snprintf(buf, sizeof buf, "D:long section at v = %.15g,m", t.v_lo);
  line(buf);
  std::snprintf(buf, sizeof buf, "D:long section at v = %.15g,m", t.v_hi);
  line(buf);
  line("$");
  line(std::string(72, '$'));
}

// LRFI / LDFI rows: fields of `width` characters, each with the most
// significant digits that fit (right-aligned, as OpenCRG's examples: a
// full-width negative number has no space before it; the reader takes
// fixed-width fields).
void AppendTextRows(const Vec& a, const Vec& b, double zref, int width, std::string& s) {
  char buf[160];
  auto field = [&](double v) {
    int len = 0;
    for (int p = width - 1; p >= 1; --p) {
      len = std::snprintf(buf, sizeof buf, "%.*g", p, v);
      if (len <= width) break;
    }
    s.append(static_cast<size_t>(std::max(0, width - len)), ' ');
    s.append(buf, static_cast<size_t>(len));
  };
  const Eigen::Index n = a.size();
  s.reserve(s.size() + static_cast<size_t>(n) * static_cast<size_t>(2 * width + 3));
  for (Eigen::Index i = 0; i < n; ++i) {
    field(a[i] - zref);
    field(b[i] - zref);
    s += '\n';
  }
}

// KRBI / KDBI rows: big-endian float32 (single) or float64, padded with NaN
// to a multiple of 80 bytes.
void AppendBinaryRows(const Vec& a, const Vec& b, double zref, bool single, std::string& s) {
  const size_t size = single ? 4 : 8;
  const size_t count = static_cast<size_t>(2 * a.size());
  const size_t padded = (count * size + 79) / 80 * 80 / size;
  const size_t at = s.size();
  s.resize(at + padded * size);
  auto* p = reinterpret_cast<unsigned char*>(s.data() + at);
  for (size_t i = 0; i < padded; ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i / 2);
    const double v =
        i >= count ? std::numeric_limits<double>::quiet_NaN() : (i % 2 == 0 ? a[r] : b[r]) - zref;
    if (single) {
      const float f = static_cast<float>(v);
      uint32_t u;
      std::memcpy(&u, &f, 4);
      for (int k = 0; k < 4; ++k)
        p[4 * i + static_cast<size_t>(k)] = static_cast<unsigned char>(u >> (24 - 8 * k));
    } else {
      uint64_t u;
      std::memcpy(&u, &v, 8);
      for (int k = 0; k < 8; ++k)
        p[8 * i + static_cast<size_t>(k)] = static_cast<unsigned char>(u >> (56 - 8 * k));
    }
  }
}

}  // namespace

std::string FormatCrg(const RoadProfile& road, const CrgWriteOptions& o) {
  o.Validate();
  const double zmin = std::min(road.left_m.minCoeff(), road.right_m.minCoeff());
  const double zmax = std::max(road.left_m.maxCoeff(), road.right_m.maxCoeff());
  // Single precision (KRBI, LRFI) keeps about 7 digits: heights relative
  // to a reference height lose nothing at an altitude. Double precision
  // writes them as they are, so the round trip is exact.
  const bool single = o.format == CrgFormat::kKrbi || o.format == CrgFormat::kLrfi;
  const double zref = single ? std::round(0.5 * (zmin + zmax) * 1000.0) / 1000.0 : 0.0;
  const TrackOrder t = OrderTracks(o);
  std::string s;
  AppendCrgHeader(road, o, t, zref, s);
  const Vec& a = t.left_first ? road.left_m : road.right_m;
  const Vec& b = t.left_first ? road.right_m : road.left_m;
  if (o.format == CrgFormat::kLrfi || o.format == CrgFormat::kLdfi)
    AppendTextRows(a, b, zref, o.format == CrgFormat::kLrfi ? 10 : 20, s);
  else
    AppendBinaryRows(a, b, zref, single, s);
  return s;
}

void WriteCrg(const std::string& path, const RoadProfile& road, const CrgWriteOptions& o) {
  io::WriteFileAtomic(path, FormatCrg(road, o));
}

}  // namespace roadprof::road
