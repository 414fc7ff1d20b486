#include "scenario/json_fields.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace kpam2::experiment::internal {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

// "expected X (unit), got Y".
std::string Expected(const std::string& what, const Json& got) { return "expected " + what + ", got " + Excerpt(got); }

std::string TypeName(const Json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a bool";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

}  // namespace

const char* UnitName(Unit unit) {
  switch (unit) {
    case Unit::kMm:
      return "mm";
    case Unit::kDeg:
      return "deg";
    case Unit::kSi:
      break;
  }
  return "";
}

double ToSi(double value, Unit unit) {
  switch (unit) {
    case Unit::kMm:
      return value / 1000.0;
    case Unit::kDeg:
      return value * kRadPerDeg;
    case Unit::kSi:
      break;
  }
  return value;
}

double FromSi(double si, Unit unit) {
  if (unit == Unit::kSi || si == 0 || !std::isfinite(si)) return si;
  const double approx = unit == Unit::kMm ? si * 1000.0 : si / kRadPerDeg;
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    const auto end = std::to_chars(buf, buf + sizeof buf, approx, std::chars_format::general, precision).ptr;
    double d = 0;
    std::from_chars(buf, end, d);
    if (ToSi(d, unit) == si) return d;
  }
  double up = approx, down = approx;
  for (int i = 0; i < 64; ++i) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    if (ToSi(up, unit) == si) return up;
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    if (ToSi(down, unit) == si) return down;
  }
  return approx;
}

std::string PointerToken(const std::string& key) {
  std::string s;
  for (char c : key) {
    if (c == '~') {
      s += "~0";
    } else if (c == '/') {
      s += "~1";
    } else {
      s += c;
    }
  }
  return s;
}

std::string Child(const std::string& pointer, const std::string& key) { return pointer + "/" + PointerToken(key); }
std::string Child(const std::string& pointer, size_t index) { return pointer + "/" + std::to_string(index); }

namespace {
// Appends the compact dump of `j` to `s`, stopping once `s` is longer than `limit`: a prefix of
// j.dump(), without serialising (recursively) all of a large or deeply nested value.
void AppendDumpPrefix(const Json& j, size_t limit, std::string* s) {
  if (s->size() > limit) return;
  if (j.is_array() || j.is_object()) {
    *s += j.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = j.begin(); it != j.end() && s->size() <= limit; ++it) {
      if (!first) *s += ',';
      first = false;
      if (j.is_object()) *s += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) + ":";
      AppendDumpPrefix(*it, limit, s);
    }
    *s += j.is_array() ? ']' : '}';
    return;
  }
  *s += j.dump(-1, ' ', false, Json::error_handler_t::replace);
}
}  // namespace

std::string Excerpt(const Json& j) {
  std::string s;
  AppendDumpPrefix(j, 40, &s);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::string FormatFixed(double x, int decimals) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  char buf[400];
  const auto end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed, decimals).ptr;
  std::string s(buf, end);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string FormatShortest(double x) {
  if (std::isfinite(x) && x == std::round(x) && std::abs(x) < 1e15) return FormatFixed(x, 0);
  char buf[64];
  char* end = buf;
  for (int precision = 1; precision <= 17; ++precision) {
    end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, precision).ptr;
    double back = 0;
    std::from_chars(buf, end, back);
    if (back == x) break;
  }
  return std::string(buf, end);
}

bool Bounds::Contains(double x) const {
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  return above && below;
}

std::string Bounds::Describe(Unit unit) const {
  std::string s = "a number in ";
  s += lo_open ? "(" : "[";
  s += FormatShortest(lo) + ", " + FormatShortest(hi);
  s += hi_open ? ")" : "]";
  if (unit != Unit::kSi) s += std::string(" (") + UnitName(unit) + ")";
  return s;
}

bool FieldReader::Object(const Json& j, const std::string& pointer, const std::vector<std::string>& allowed) {
  if (!j.is_object()) {
    Error(pointer, "expected an object, got " + TypeName(j) + " " + Excerpt(j));
    return false;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& a : allowed) known = known || a == it.key();
    if (!known) Error(Child(pointer, it.key()), "unknown key \"" + it.key() + "\"; expected one of: " + Join(allowed));
  }
  return true;
}

bool FieldReader::Require(const Json& obj, const std::string& pointer, const std::string& key,
                          const std::string& expected) {
  if (obj.contains(key)) return true;
  Error(Child(pointer, key), "missing required key \"" + key + "\": expected " + expected);
  return false;
}

bool FieldReader::NumberAt(const Json& j, const std::string& pointer, Unit unit, const Bounds& bounds, double* si) {
  if (!j.is_number()) {
    Error(pointer, Expected(bounds.Describe(unit), j));
    return false;
  }
  const double v = j.get<double>();
  if (!bounds.Contains(v)) {
    Error(pointer, Expected(bounds.Describe(unit), j));
    return false;
  }
  *si = ToSi(v, unit);
  return true;
}

void FieldReader::Number(const Json& obj, const std::string& pointer, const std::string& key, Unit unit,
                         const Bounds& bounds, double* si) {
  if (!obj.contains(key)) return;
  NumberAt(obj.at(key), Child(pointer, key), unit, bounds, si);
}

void FieldReader::Integer(const Json& obj, const std::string& pointer, const std::string& key, int lo, int hi,
                          int* out) {
  if (!obj.contains(key)) return;
  const Json& j = obj.at(key);
  const std::string what = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!j.is_number_integer()) {
    Error(Child(pointer, key), Expected(what, j));
    return;
  }
  // Unsigned values beyond int64 would wrap in get<int64_t>(); they are out of range anyway.
  if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
    Error(Child(pointer, key), Expected(what, j));
    return;
  }
  const auto v = j.get<std::int64_t>();
  if (v < lo || v > hi) {
    Error(Child(pointer, key), Expected(what, j));
    return;
  }
  *out = static_cast<int>(v);
}

void FieldReader::Unsigned64(const Json& obj, const std::string& pointer, const std::string& key, std::uint64_t* out) {
  if (!obj.contains(key)) return;
  const Json& j = obj.at(key);
  if (!j.is_number_unsigned()) {
    Error(Child(pointer, key), Expected("an integer in [0, 18446744073709551615]", j));
    return;
  }
  *out = j.get<std::uint64_t>();
}

void FieldReader::Bool(const Json& obj, const std::string& pointer, const std::string& key, bool* out) {
  if (!obj.contains(key)) return;
  const Json& j = obj.at(key);
  if (!j.is_boolean()) {
    Error(Child(pointer, key), Expected("true or false", j));
    return;
  }
  *out = j.get<bool>();
}

void FieldReader::String(const Json& obj, const std::string& pointer, const std::string& key, bool nonempty,
                         std::string* out) {
  if (!obj.contains(key)) return;
  const Json& j = obj.at(key);
  if (!j.is_string() || (nonempty && j.get<std::string>().empty())) {
    Error(Child(pointer, key), Expected(nonempty ? "a non-empty string" : "a string", j));
    return;
  }
  *out = j.get<std::string>();
}

void FieldReader::RangeField(const Json& obj, const std::string& pointer, const std::string& key, Unit unit,
                             const Bounds& bounds, Range* si) {
  if (!obj.contains(key)) return;
  const Json& j = obj.at(key);
  const std::string here = Child(pointer, key);
  if (j.is_number()) {
    double v = 0;
    if (NumberAt(j, here, unit, bounds, &v)) *si = Range{v, v};
    return;
  }
  if (!j.is_array() || j.size() != 2) {
    Error(here, Expected("a number or a two-element array [lo, hi] of " + bounds.Describe(unit), j));
    return;
  }
  Range r;
  const bool lo_ok = NumberAt(j[0], Child(here, size_t{0}), unit, bounds, &r.lo);
  const bool hi_ok = NumberAt(j[1], Child(here, size_t{1}), unit, bounds, &r.hi);
  if (!lo_ok || !hi_ok) return;
  if (r.lo > r.hi) {
    Error(here, Expected("[lo, hi] with lo <= hi", j));
    return;
  }
  *si = r;
}

}  // namespace kpam2::experiment::internal
