// Strict reading of JSON input fields, each problem collected with the file, the JSON pointer and
// what was expected; exact unit conversion between the JSON units (mm, deg) and the SI values the
// structs hold; locale-independent number formatting. For the scenario format (kpam2_scenario)
// and the readers built on it (the tasks' own blocks, the records).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "scenario/scenario.h"

namespace kpam2::experiment::internal {

using Json = nlohmann::json;

// The unit of a JSON value. Structs hold SI (m, rad); the JSON carries mm and deg.
enum class Unit { kSi, kMm, kDeg };
const char* UnitName(Unit unit);  // "mm", "deg", "" (for messages)

// JSON unit → SI: mm / 1000, deg · π / 180.
double ToSi(double value, Unit unit);
// SI → JSON unit: the shortest decimal that ToSi maps back to exactly `si` (so writing a resolved
// file and reading it again gives the same doubles). Falls back to the plain product when no such
// double exists near it (then the round trip is off by one ulp).
double FromSi(double si, Unit unit);

// Escapes a key for use as a JSON-pointer token (RFC 6901: "~" → "~0", "/" → "~1").
std::string PointerToken(const std::string& key);
// `pointer` + "/" + escaped `key`.
std::string Child(const std::string& pointer, const std::string& key);
std::string Child(const std::string& pointer, size_t index);

// A value as JSON text for messages, shortened to about 40 characters.
std::string Excerpt(const Json& j);

// `x` with `decimals` digits after the point, C locale, "-0.00" normalised to "0.00".
std::string FormatFixed(double x, int decimals);
// `x` in the shortest form that reads back exactly (for messages and bounds).
std::string FormatShortest(double x);

// Allowed values of a number, in the JSON unit; open ends exclude the bound.
struct Bounds {
  double lo = 0;
  double hi = 0;
  bool lo_open = false;
  bool hi_open = false;
  bool Contains(double x) const;
  std::string Describe(Unit unit) const;  // "a number in (0, 10] (mm)"
};

// Reads fields of JSON objects into struct members. A field that is missing keeps the member's
// value (the struct default); a field present with a bad value is an error and keeps it too.
class FieldReader {
 public:
  FieldReader(std::string file, InputErrors* errors) : file_(std::move(file)), errors_(errors) {}

  const std::string& file() const { return file_; }
  InputErrors& errors() { return *errors_; }
  void Error(const std::string& pointer, const std::string& what) { errors_->Add(file_, pointer, what); }

  // True when `j` is an object; records "expected an object" otherwise. Each key not in `allowed`
  // is an error naming the allowed keys.
  bool Object(const Json& j, const std::string& pointer, const std::vector<std::string>& allowed);
  // Records "missing required key" at `pointer`/`key` when absent; returns whether present.
  bool Require(const Json& obj, const std::string& pointer, const std::string& key, const std::string& expected);

  void Number(const Json& obj, const std::string& pointer, const std::string& key, Unit unit, const Bounds& bounds,
              double* si);
  void Integer(const Json& obj, const std::string& pointer, const std::string& key, int lo, int hi, int* out);
  void Unsigned64(const Json& obj, const std::string& pointer, const std::string& key, std::uint64_t* out);
  void Bool(const Json& obj, const std::string& pointer, const std::string& key, bool* out);
  // `nonempty`: an empty string is an error too.
  void String(const Json& obj, const std::string& pointer, const std::string& key, bool nonempty, std::string* out);
  // A number (constant) or a two-element array [lo, hi] with lo ≤ hi, each within `bounds`.
  void RangeField(const Json& obj, const std::string& pointer, const std::string& key, Unit unit, const Bounds& bounds,
                  Range* si);
  // A number checked against `bounds`, at `pointer` (not a child).
  bool NumberAt(const Json& j, const std::string& pointer, Unit unit, const Bounds& bounds, double* si);

 private:
  std::string file_;
  InputErrors* errors_;
};

}  // namespace kpam2::experiment::internal
