// KeepMethods (declared in scenario.h): a scenario cut down to some of its methods.
#include <algorithm>
#include <string>
#include <vector>

#include "common/error.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {

void KeepMethods(const std::string& names, const std::string& option, Scenario* scenario) {
  std::vector<std::string> keep;
  for (size_t begin = 0, comma = 0; comma != std::string::npos; begin = comma + 1) {
    comma = names.find(',', begin);
    const std::string name = names.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (!name.empty()) keep.push_back(name);
  }
  std::string have;
  for (const MethodSpec& m : scenario->methods) have += (have.empty() ? "" : ", ") + m.name;
  if (keep.empty()) throw InputError("", option, "expected method names, one or more of: " + have);
  std::vector<MethodSpec> kept;
  for (const MethodSpec& m : scenario->methods) {
    if (std::find(keep.begin(), keep.end(), m.name) != keep.end()) kept.push_back(m);
  }
  for (const std::string& k : keep) {
    const auto named = [&](const MethodSpec& m) { return m.name == k; };
    if (std::none_of(kept.begin(), kept.end(), named))
      throw InputError("", option, "the scenario has no method \"" + k + "\"; it has: " + have);
  }
  scenario->methods = kept;
}

}  // namespace kpam2::experiment
