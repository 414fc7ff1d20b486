#include "common/error.h"

#include <cstdio>
#include <cstdlib>

namespace kpam2 {
namespace {
std::string Compose(const std::string& file, const std::string& where, const std::string& what) {
  std::string s = file.empty() ? std::string("input") : file;
  if (!where.empty()) s += ": at " + where;
  return s + ": " + what;
}
}  // namespace

InputError::InputError(std::string file, std::string where, std::string what)
    : std::runtime_error(Compose(file, where, what)),
      file_(std::move(file)),
      where_(std::move(where)),
      detail_(std::move(what)) {}

void InputErrors::Add(const std::string& file, const std::string& where, const std::string& what) {
  errors_.emplace_back(file, where, what);
}

void InputErrors::ThrowIfAny() const {
  if (errors_.empty()) return;
  if (errors_.size() == 1) throw errors_.front();
  std::string all = std::to_string(errors_.size()) + " errors:";
  for (const auto& e : errors_) all += std::string("\n  ") + e.what();
  throw InputError(errors_.front().file(), errors_.front().where(), all);
}

void AbortInvariant(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "kpam2: internal invariant broken at %s:%d: %s: %s\n", file, line, condition,
               message.c_str());
  std::abort();
}

}  // namespace kpam2
