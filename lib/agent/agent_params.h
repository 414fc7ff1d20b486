// The built-in agents' parameters by name, so that a scenario can set them (a method's "params":
// the tuning of an agent or a baseline lives in the scenario, where a sweep can vary it) and a
// resolved scenario records every value the run used. Each table lists every double field of its
// Params struct, in SI units, under the field's name (the struct's comment says what it is),
// except what the task sets from the scenario itself (the wiping strip, press force and pad).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace kpam2 {

struct InsertionAgentParams;
struct LegoAgentParams;
struct WipingAgentParams;
struct OpenLoopAgentParams;

struct ParamField {
  const char* name;
  double* value;
};
using ParamFields = std::vector<ParamField>;
// Parameter name → value, in a table's order.
using NamedParams = std::vector<std::pair<std::string, double>>;

ParamFields Fields(InsertionAgentParams& p);
ParamFields Fields(LegoAgentParams& p);
ParamFields Fields(WipingAgentParams& p);
ParamFields Fields(OpenLoopAgentParams& p);

// The table's current values.
NamedParams Values(const ParamFields& fields);
// Sets the named fields (`values` from a scenario, checked against the table when it was read);
// a name not in the table is a broken invariant (std::invalid_argument).
void Apply(const NamedParams& values, const ParamFields& fields);

// A Params struct's values after `values`: the task's defaults `p`, overridden.
template <class P>
P WithParams(P p, const NamedParams& values) {
  Apply(values, Fields(p));
  return p;
}
template <class P>
NamedParams ValuesOf(P p) {
  return Values(Fields(p));
}

}  // namespace kpam2
