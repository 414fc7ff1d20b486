#include "robot/urdf_transmissions.h"

#include <cmath>
#include <cstdlib>

#include <tinyxml.h>

#include "common/error.h"

namespace kpam2::internal {
namespace {

// The "value" attribute of `parent`'s child `name` as a finite number; `fallback` when absent.
double Value(const std::string& path, const std::string& where, const TiXmlElement* parent, const char* name,
             double fallback, bool positive) {
  const TiXmlElement* e = parent->FirstChildElement(name);
  if (!e) return fallback;
  const std::string at = where + "/" + name + "/@value";
  const char* text = e->Attribute("value");
  if (!text) throw InputError(path, at, "missing value attribute");
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v < 0 || (positive && v == 0))
    throw InputError(path, at, std::string("expected a finite number ") + (positive ? "> 0" : ">= 0") + ", got \"" +
                                   text + "\"");
  return v;
}

}  // namespace

std::map<std::string, double> ReadReflectedInertia(const std::string& path, const std::string& xml) {
  std::map<std::string, double> out;
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) return out;  // urdfdom has parsed it already: its diagnosis stands
  const TiXmlElement* robot = doc.RootElement();
  if (!robot) return out;
  int k = 0;
  for (const TiXmlElement* t = robot->FirstChildElement("transmission"); t; t = t->NextSiblingElement("transmission"), ++k) {
    const char* tname = t->Attribute("name");
    const std::string where =
        "/robot/transmission" + (tname ? "[@name='" + std::string(tname) + "']" : "[" + std::to_string(k) + "]");
    const TiXmlElement* actuator = t->FirstChildElement("actuator");
    if (!actuator || !actuator->FirstChildElement("drake:rotor_inertia")) continue;
    const TiXmlElement* joint = t->FirstChildElement("joint");
    const char* jname = joint ? joint->Attribute("name") : nullptr;
    if (!jname) throw InputError(path, where + "/joint", "a transmission with a rotor inertia names no joint");
    const std::string a = where + "/actuator";
    const double rotor = Value(path, a, actuator, "drake:rotor_inertia", 0, false);
    const double ratio = Value(path, a, actuator, "drake:gear_ratio", 1, true);
    out[jname] = rotor * ratio * ratio;
  }
  return out;
}

}  // namespace kpam2::internal
