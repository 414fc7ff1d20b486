// PegParams ⇄ JSON, shared by the object catalog (objects/pegs/<name>.json) and inline instance
// parameters in scenarios. Keys carry units: {"section": "square"|"rectangle"|"round"|"polygon"|"usb_a",
// "sides": 6, "width_mm": 20, "depth_mm": 0, "length_mm": 80, "chamfer_mm": 0,
// "handle": "box"|"cylinder"|"tee"|"none", "handle_size_mm": [30, 20, 40], "handle_offset_mm": 0,
// "density_kg_m3": 1240}. Missing keys take the PegParams defaults.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "common/error.h"
#include "objects/peg_hole.h"

namespace kpam2::objects {

// Reads `j` (an object) into PegParams; every problem (unknown key, wrong type, out of range:
// width 8–30 mm, length 40–150 mm, sides 3–8, chamfer < width/4, …) is added to `errors` with
// `file` and the JSON pointer `pointer` + "/key". Returns the params read so far.
PegParams PegParamsFromJson(const nlohmann::json& j, const std::string& file, const std::string& pointer,
                            InputErrors& errors);
nlohmann::json PegParamsToJson(const PegParams& params);

// The catalog: objects/<category_dir>/<name>.json holds {"name": …, "params": {…}, "notes": "…"};
// category_dir "pegs" (the peg-hole task) or "usb" (USB drives: section "usb_a").
// Throws InputError naming the file when missing or bad.
PegParams LoadCatalogPeg(const std::string& objects_dir, const std::string& name,
                         const std::string& category_dir = "pegs");
std::vector<std::string> ListCatalogPegs(const std::string& objects_dir, const std::string& category_dir = "pegs");

}  // namespace kpam2::objects
