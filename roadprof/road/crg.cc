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

namespace roadprof::road {
namespace {

std::string Upper(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return r;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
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

CrgGrid ParseCrg(std::string_view bytes, const std::string& src) {
  CrgGrid g;
  g.source = src;
  std::map<std::string, std::pair<double, int>> head;  // key -> value, line
  std::vector<Channel> channels;
  std::optional<CrgFormat> format;
  int format_line = 0;
  enum class Section {
    kNone,
    kComment,
    kRoad,
    kDef,
    kOpts,
    kMods,
    kFile,
    kOther
  } sec = Section::kNone;
  size_t pos = 0;
  int line_no = 0;
  bool data_found = false;
  auto fail = [&](int line, const std::string& field, const std::string& what) {
    throw InputError({src, line, field}, what);
  };
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view raw = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    if (!raw.empty() && raw.front() == '$') {
      if (raw.substr(0, 4) == "$$$$") {
        data_found = true;
        break;
      }
      std::string name =
          Upper(Trim(raw.substr(1, raw.find('!') == std::string_view::npos ? std::string_view::npos
                                                                           : raw.find('!') - 1)));
      if (const size_t sp = name.find_first_of(" \t"); sp != std::string::npos) name.resize(sp);
      if (name == "CT")
        sec = Section::kComment;
      else if (name == "ROAD_CRG")
        sec = Section::kRoad;
      else if (name == "KD_DEFINITION")
        sec = Section::kDef;
      else if (name == "ROAD_CRG_OPTS" || name == "ROAD_CRG_MPRO")
        sec = Section::kOpts;
      else if (name == "ROAD_CRG_MODS")
        sec = Section::kMods;
      else if (name == "ROAD_CRG_FILE")
        sec = Section::kFile;
      else if (name.empty())
        sec = Section::kNone;
      else
        sec = Section::kOther;
      continue;
    }
    if (sec == Section::kComment || sec == Section::kOpts || sec == Section::kOther) continue;
    std::string_view line = raw;
    if (const size_t bang = line.find('!'); bang != std::string_view::npos)
      line = line.substr(0, bang);
    line = Trim(line);
    if (line.empty() || line.front() == '*') continue;
    switch (sec) {
      case Section::kMods: {
        const std::string key = Upper(Trim(line.substr(0, line.find('='))));
        fail(line_no, key,
             "CRG modifiers ($ROAD_CRG_MODS) are not applied by roadprof; remove the block "
             "(or apply the modifier with the OpenCRG tools first)");
        break;
      }
      case Section::kFile:
        fail(line_no, "$ROAD_CRG_FILE",
             "CRG file references are not followed by roadprof; give the referenced file");
        break;
      case Section::kRoad: {
        const size_t eq = line.find('=');
        const std::string key = Upper(Trim(line.substr(0, eq)));
        if (eq == std::string_view::npos) fail(line_no, key, "expected KEY = value");
        if (std::find(KnownKeys().begin(), KnownKeys().end(), key) == KnownKeys().end())
          fail(line_no, key,
               "unknown $ROAD_CRG key (OpenCRG 1.2 defines REFERENCE_LINE_... and "
               "LONG_SECTION_V_...)");
        double v = 0;
        if (!ParseDouble(line.substr(eq + 1), v))
          fail(line_no, key, "not a finite number: " + QuoteForMessage(Trim(line.substr(eq + 1))));
        head[key] = {v, line_no};
        break;
      }
      case Section::kDef: {
        if (line.substr(0, 2) == "#:") {
          format = ParseCrgFormat(Trim(line.substr(2)).substr(0, 4), "#:");
          format_line = line_no;
        } else if (Upper(line.substr(0, 2)) == "U:") {
          // A virtual channel: not part of the data.
        } else if (Upper(line.substr(0, 2)) == "D:") {
          Channel c;
          c.line = line_no;
          std::string_view def = Trim(line.substr(2));
          const size_t comma = def.rfind(',');
          const std::string name = std::string(Trim(def.substr(0, comma)));
          const std::string lname = Upper(name);
          c.name = name;
          const std::string unit =
              comma == std::string_view::npos ? "" : std::string(Trim(def.substr(comma + 1)));
          if (lname.rfind("LONG SECTION", 0) == 0) {
            std::string_view rest = Trim(std::string_view(name).substr(12));
            if (Upper(rest).rfind("AT V", 0) == 0) {
              const size_t eq = rest.find('=');
              c.by_position = true;
              if (eq == std::string_view::npos || !ParseDouble(rest.substr(eq + 1), c.value))
                fail(line_no, "D:" + name, "expected 'long section at v = NUMBER,m'");
            } else if (!ParseDouble(rest, c.value) || c.value != std::floor(c.value)) {
              fail(line_no, "D:" + name, "expected 'long section N,m' (N = 1, 2, ...)");
            }
            if (unit != "m")
              fail(line_no, "D:" + name, "unit must be m, got " + QuoteForMessage(unit));
          } else if (lname == "REFERENCE LINE U") {
            c.kind = Channel::kU;
            if (unit != "m")
              fail(line_no, "D:" + name, "unit must be m, got " + QuoteForMessage(unit));
          } else if (lname == "REFERENCE LINE PHI" || lname == "REFERENCE LINE X" ||
                     lname == "REFERENCE LINE Y") {
            fail(line_no, "D:" + name,
                 "a curved reference line: roadprof reads straight reference lines only");
          } else if (lname == "REFERENCE LINE SLOPE") {
            fail(line_no, "D:" + name,
                 "a sloped reference line: roadprof reads flat reference lines only");
          } else if (lname == "REFERENCE LINE BANKING") {
            fail(line_no, "D:" + name,
                 "a banked reference line: roadprof reads unbanked reference lines only");
          } else {
            fail(line_no, "D:" + name, "unknown CRG data channel");
          }
          channels.push_back(c);
        }
        break;
      }
      default:
        break;
    }
  }
  if (!data_found)
    fail(line_no, "$$$$", "no data separator line ('$$$$...'): not a complete CRG file");
  const CrgFormat fmt = format.value_or(CrgFormat::kKrbi);
  g.format = fmt;
  auto has = [&](const char* k) { return head.count(k) > 0; };
  auto get = [&](const char* k, double dflt) { return has(k) ? head.at(k).first : dflt; };
  auto line_of = [&](const char* k) { return has(k) ? head.at(k).second : 0; };

  // Straight, flat, unbanked reference line only.
  if (std::abs(get("REFERENCE_LINE_START_S", 0)) > 0 ||
      std::abs(get("REFERENCE_LINE_END_S", 0)) > 0) {
    const char* k = has("REFERENCE_LINE_START_S") && get("REFERENCE_LINE_START_S", 0) != 0
                        ? "REFERENCE_LINE_START_S"
                        : "REFERENCE_LINE_END_S";
    fail(line_of(k), k, "a sloped reference line: roadprof reads flat reference lines only");
  }
  if (std::abs(get("REFERENCE_LINE_START_B", 0)) > 0 ||
      std::abs(get("REFERENCE_LINE_END_B", 0)) > 0) {
    const char* k = has("REFERENCE_LINE_START_B") && get("REFERENCE_LINE_START_B", 0) != 0
                        ? "REFERENCE_LINE_START_B"
                        : "REFERENCE_LINE_END_B";
    fail(line_of(k), k, "a banked reference line: roadprof reads unbanked reference lines only");
  }
  if (has("REFERENCE_LINE_END_PHI")) {
    const double d = get("REFERENCE_LINE_END_PHI", 0) - get("REFERENCE_LINE_START_PHI", 0);
    if (std::abs(std::remainder(d, 2.0 * kPi)) > 1e-9)
      fail(line_of("REFERENCE_LINE_END_PHI"), "REFERENCE_LINE_END_PHI",
           "differs from REFERENCE_LINE_START_PHI: a curved reference line (roadprof reads "
           "straight ones only)");
  }
  const double z_start = get("REFERENCE_LINE_START_Z", 0.0);
  if (has("REFERENCE_LINE_END_Z") && std::abs(get("REFERENCE_LINE_END_Z", 0) - z_start) > 1e-9)
    fail(line_of("REFERENCE_LINE_END_Z"), "REFERENCE_LINE_END_Z",
         "differs from REFERENCE_LINE_START_Z: a sloped reference line (roadprof reads flat ones "
         "only)");
  const double z_offset = z_start + get("REFERENCE_LINE_OFFSET_Z", 0.0);

  // Long sections and their lateral positions.
  std::vector<size_t> sections;
  int u_channel = -1;
  for (size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].kind == Channel::kU) {
      if (u_channel >= 0) fail(channels[i].line, "D:" + channels[i].name, "a second u channel");
      u_channel = static_cast<int>(i);
    } else {
      sections.push_back(i);
    }
  }
  if (sections.size() < 2)
    fail(line_no, "$KD_DEFINITION", "need at least two 'D:long section' channels");
  const bool by_pos = channels[sections[0]].by_position;
  for (size_t s : sections)
    if (channels[s].by_position != by_pos)
      fail(channels[s].line, "D:" + channels[s].name,
           "mixes 'long section N' and 'long section at v = X' definitions");
  const size_t nv = sections.size();
  std::vector<double> v(nv);
  if (by_pos) {
    for (size_t k = 0; k < nv; ++k) v[k] = channels[sections[k]].value;
  } else {
    for (size_t k = 0; k < nv; ++k)
      if (channels[sections[k]].value != static_cast<double>(k + 1))
        fail(channels[sections[k]].line, "D:" + channels[sections[k]].name,
             "long sections must be numbered 1, 2, ... in order");
    double inc = get("LONG_SECTION_V_INCREMENT", NAN);
    double right = get("LONG_SECTION_V_RIGHT", NAN);
    if (std::isnan(inc)) {
      if (std::isnan(right) || !has("LONG_SECTION_V_LEFT"))
        fail(line_no, "LONG_SECTION_V_INCREMENT",
             "missing: numbered long sections need it (or LONG_SECTION_V_RIGHT and _LEFT)");
      inc = (get("LONG_SECTION_V_LEFT", 0) - right) / static_cast<double>(nv - 1);
    }
    if (!(inc > 0))
      fail(line_of("LONG_SECTION_V_INCREMENT"), "LONG_SECTION_V_INCREMENT", "must be positive");
    if (std::isnan(right)) right = -0.5 * inc * static_cast<double>(nv - 1);  // centred
    if (has("LONG_SECTION_V_LEFT")) {
      const double left = right + inc * static_cast<double>(nv - 1);
      if (std::abs(left - get("LONG_SECTION_V_LEFT", 0)) > 1e-3 * inc)
        fail(line_of("LONG_SECTION_V_LEFT"), "LONG_SECTION_V_LEFT",
             "inconsistent with LONG_SECTION_V_RIGHT, _V_INCREMENT and " + std::to_string(nv) +
                 " long sections (expected " + FormatNumber(left, 10) + ")");
    }
    for (size_t k = 0; k < nv; ++k) v[k] = right + inc * static_cast<double>(k);
  }
  std::vector<size_t> order(nv);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  for (size_t k = 1; k < nv; ++k)
    if (!(v[order[k]] - v[order[k - 1]] >= 1e-6))
      fail(channels[sections[order[k]]].line, "D:" + channels[sections[order[k]]].name,
           "two long sections at the same v (closer than 1e-6 m)");
  g.v_m.resize(static_cast<Eigen::Index>(nv));
  for (size_t k = 0; k < nv; ++k) {
    g.v_m[static_cast<Eigen::Index>(k)] = v[order[k]];
    g.names.push_back("D:" + channels[sections[order[k]]].name);
  }

  // The u axis.
  const double u0 = get("REFERENCE_LINE_START_U", 0.0);
  const bool has_inc = has("REFERENCE_LINE_INCREMENT");
  const double du = get("REFERENCE_LINE_INCREMENT", NAN);
  if (u_channel < 0 && !has_inc)
    fail(line_no, "REFERENCE_LINE_INCREMENT",
         "missing (roadprof does not assume OpenCRG's fallback of 0.01 m)");
  if (has_inc && !(du >= 1e-6))
    fail(line_of("REFERENCE_LINE_INCREMENT"), "REFERENCE_LINE_INCREMENT",
         "must be at least 1e-6 m");
  std::optional<long> expected_rows;
  if (has("REFERENCE_LINE_END_U") && has_inc) {
    const double span = (get("REFERENCE_LINE_END_U", 0) - u0) / du;
    if (!(span >= 1.0) || span > 1e9 || std::abs(span - std::round(span)) > 1e-3)
      fail(line_of("REFERENCE_LINE_END_U"), "REFERENCE_LINE_END_U",
           "must lie a whole number (>= 1) of REFERENCE_LINE_INCREMENTs after "
           "REFERENCE_LINE_START_U");
    expected_rows = std::lround(span) + 1;
  }

  const size_t nc = channels.size();
  const bool text = fmt == CrgFormat::kLrfi || fmt == CrgFormat::kLdfi;
  const size_t width = fmt == CrgFormat::kLrfi ? 10 : fmt == CrgFormat::kLdfi ? 20 : 0;
  std::vector<double> values;  // row-major, nc per row
  if (text) {
    const size_t per_line = 80 / width;
    size_t k = 0;  // values of the current row so far
    while (pos < bytes.size()) {
      size_t end = bytes.find('\n', pos);
      if (end == std::string_view::npos) end = bytes.size();
      std::string_view raw = bytes.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
      if (Trim(raw).empty()) continue;
      if (k == 0) g.line_of_row.push_back(line_no);
      const size_t fields = std::min(per_line, nc - k);
      for (size_t f = 0; f < fields; ++f, ++k) {
        const size_t at = f * width;
        const std::string field_name =
            "column " + std::to_string(k + 1) + " (" +
            (channels[k].kind == Channel::kU ? "reference line u" : channels[k].name) + ")";
        if (at >= raw.size())
          fail(line_no, field_name,
               "line too short: " + std::to_string(nc) + " channels need " +
                   std::to_string(fields) + " fields of " + std::to_string(width) +
                   " characters here (" + CrgFormatName(fmt) + ")");
        std::string_view cell = Trim(raw.substr(at, width));
        double val = NAN;
        if (!cell.empty() && cell.front() == '*') {
          val = cell == "**unused**" ? 0.0 : NAN;  // OpenCRG's placeholders
        } else if (!ParseDouble(cell, val)) {
          fail(line_no, field_name, "not a number: " + QuoteForMessage(cell));
        }
        values.push_back(val);
      }
      if (!Trim(raw.substr(std::min(raw.size(), fields * width))).empty())
        fail(line_no, "column " + std::to_string(k + 1),
             "more fields on the line than channels defined (" + std::to_string(nc) + ")");
      if (k == nc) k = 0;
    }
    if (k != 0)
      fail(line_no, "column " + std::to_string(k + 1),
           "the last row is incomplete: " + std::to_string(k) + " of " + std::to_string(nc) +
               " values");
    const long rows = static_cast<long>(values.size() / nc);
    if (expected_rows && rows != *expected_rows)
      fail(line_of("REFERENCE_LINE_END_U"), "REFERENCE_LINE_END_U",
           "says " + std::to_string(*expected_rows) + " rows, the data have " +
               std::to_string(rows));
  } else {
    const size_t size = fmt == CrgFormat::kKrbi ? 4 : 8;
    if (!expected_rows)
      fail(line_no, "REFERENCE_LINE_END_U",
           "missing: a binary (" + CrgFormatName(fmt) +
               ") CRG needs it and REFERENCE_LINE_INCREMENT to count its rows");
    const size_t rows = static_cast<size_t>(*expected_rows);
    const size_t start = std::min(pos, bytes.size());
    const size_t need = rows * nc * size;
    const size_t have = bytes.size() - start;
    if (have < need)
      fail(0, "data",
           "the binary data section (from byte offset " + std::to_string(start) + ") holds " +
               std::to_string(have) + " bytes; " + std::to_string(rows) + " rows of " +
               std::to_string(nc) + " channels (REFERENCE_LINE_END_U) need " +
               std::to_string(need));
    if (have - need >= 80 + 2)
      fail(0, "REFERENCE_LINE_END_U",
           "the binary data section holds " + std::to_string(have) + " bytes, more than the " +
               std::to_string(rows) + " rows REFERENCE_LINE_END_U says (" + std::to_string(need) +
               " bytes and padding)");
    if (rows * nc > io::kMaxCsvCells)
      fail(0, "data", "more than " + std::to_string(io::kMaxCsvCells) + " heights");
    values.resize(rows * nc);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + start);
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
  }
  const Eigen::Index rows = static_cast<Eigen::Index>(values.size() / nc);
  if (rows < 2) fail(line_no, "data", "need at least two rows (cross sections)");
  if (values.size() > io::kMaxCsvCells)
    fail(line_no, "data", "more than " + std::to_string(io::kMaxCsvCells) + " heights");
  g.z_m.resize(rows, static_cast<Eigen::Index>(nv));
  for (Eigen::Index r = 0; r < rows; ++r)
    for (size_t k = 0; k < nv; ++k)
      g.z_m(r, static_cast<Eigen::Index>(k)) =
          values[static_cast<size_t>(r) * nc + sections[order[k]]] + z_offset;
  g.u_m.resize(rows);
  if (u_channel >= 0) {
    for (Eigen::Index r = 0; r < rows; ++r)
      g.u_m[r] = values[static_cast<size_t>(r) * nc + static_cast<size_t>(u_channel)];
    for (Eigen::Index r = 0; r < rows; ++r)
      if (!std::isfinite(g.u_m[r]) || (r > 0 && !(g.u_m[r] > g.u_m[r - 1]))) {
        const int line = g.line_of_row.empty() ? 0 : g.line_of_row[static_cast<size_t>(r)];
        fail(
            line, "D:reference line u",
            "u must be finite and increase, got " + FormatNumber(g.u_m[r], 10) +
                (g.byte_of_row.empty()
                     ? std::string()
                     : " at byte offset " + std::to_string(g.byte_of_row[static_cast<size_t>(r)])));
      }
  } else {
    for (Eigen::Index r = 0; r < rows; ++r) g.u_m[r] = u0 + du * static_cast<double>(r);
  }
  (void)format_line;
  return g;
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

std::string FormatCrg(const RoadProfile& road, const CrgWriteOptions& o) {
  o.Validate();
  const double zmin = std::min(road.left_m.minCoeff(), road.right_m.minCoeff());
  const double zmax = std::max(road.left_m.maxCoeff(), road.right_m.maxCoeff());
  // Single precision (KRBI, LRFI) keeps about 7 digits: heights relative
  // to a reference height lose nothing at an altitude. Double precision
  // writes them as they are, so the round trip is exact.
  const bool single = o.format == CrgFormat::kKrbi || o.format == CrgFormat::kLrfi;
  const double zref = single ? std::round(0.5 * (zmin + zmax) * 1000.0) / 1000.0 : 0.0;
  std::string s;
  char buf[160];
  auto line = [&](const std::string& l) { s += l + "\n"; };
  auto key = [&](const char* k, double v) {
    std::snprintf(buf, sizeof buf, "%-24s = %24.16e", k, v);
    line(buf);
  };
  line("$CT");
  for (const std::string& c : o.comments) {
    std::string t = SanitizeForMessage(c);
    for (size_t i = 0; i < t.size(); i += 70) {
      std::string piece = t.substr(i, 70);
      if (!piece.empty() && piece.front() == '$') piece = " " + piece;
      line(piece);
    }
  }
  line("$");
  line("$ROAD_CRG");
  key("REFERENCE_LINE_START_U", road.x0_m);
  key("REFERENCE_LINE_END_U", road.end_m());
  key("REFERENCE_LINE_INCREMENT", road.spacing_m);
  const bool left_first = o.left_offset_m < o.right_offset_m;
  const double v_lo = left_first ? o.left_offset_m : o.right_offset_m;
  const double v_hi = left_first ? o.right_offset_m : o.left_offset_m;
  key("LONG_SECTION_V_RIGHT", v_lo);
  key("LONG_SECTION_V_LEFT", v_hi);
  if (zref != 0.0) {
    key("REFERENCE_LINE_START_Z", zref);
    key("REFERENCE_LINE_END_Z", zref);
  }
  line("$");
  line("$KD_DEFINITION");
  line("#:" + CrgFormatName(o.format));
  std::snprintf(buf, sizeof buf, "U:reference line u,m,%.15g,%.15g", road.x0_m, road.spacing_m);
  line(buf);
  std::snprintf(buf, sizeof buf, "D:long section at v = %.15g,m", v_lo);
  line(buf);
  std::snprintf(buf, sizeof buf, "D:long section at v = %.15g,m", v_hi);
  line(buf);
  line("$");
  line(std::string(72, '$'));
  const Vec& a = left_first ? road.left_m : road.right_m;
  const Vec& b = left_first ? road.right_m : road.left_m;
  const Eigen::Index n = road.size();
  if (o.format == CrgFormat::kLrfi || o.format == CrgFormat::kLdfi) {
    const int width = o.format == CrgFormat::kLrfi ? 10 : 20;
    auto field = [&](double v) {
      // The most significant digits that fit the field (right-aligned, as
      // OpenCRG's examples: a full-width negative number has no space before
      // it; the reader takes fixed-width fields).
      int len = 0;
      for (int p = width - 1; p >= 1; --p) {
        len = std::snprintf(buf, sizeof buf, "%.*g", p, v);
        if (len <= width) break;
      }
      s.append(static_cast<size_t>(std::max(0, width - len)), ' ');
      s.append(buf, static_cast<size_t>(len));
    };
    s.reserve(s.size() + static_cast<size_t>(n) * static_cast<size_t>(2 * width + 3));
    for (Eigen::Index i = 0; i < n; ++i) {
      field(a[i] - zref);
      field(b[i] - zref);
      s += '\n';
    }
  } else {
    const size_t size = single ? 4 : 8;
    const size_t count = static_cast<size_t>(2 * n);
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
  return s;
}

void WriteCrg(const std::string& path, const RoadProfile& road, const CrgWriteOptions& o) {
  io::WriteFileAtomic(path, FormatCrg(road, o));
}

}  // namespace roadprof::road
