// The whiteboard-wiping category (paper Fig. 1a, Table I row 1): erasers of different footprints,
// rounded ends, pad thicknesses and handles, and the whiteboard they wipe. Box-only collision
// models (DESIGN.md), exact mass properties, OBJ render meshes and oriented keypoints.
//
// Eraser frame O: origin at the centre of the pad's face, z out of the pad (the face normal,
// pointing away from the eraser), x along the eraser's length; the eraser lies at z ≤ 0 (felt pad
// z ∈ [−t_pad, 0], body above it, handle above the body) — like the peg's O at its tip.
// Keypoint `pad_center` = identity in O.
//
// Whiteboard frame O (= keypoint `board_edge`): on the writing surface at the start of the strip,
// on the foot of the raised frame's inner face; x along the strip, y towards the frame, z up (the
// surface normal). The board's slab lies at z ≤ 0, the frame (rim) along its +y edge rises above
// z = 0 at y ≥ 0; the strip to wipe is x ∈ [0, strip_length], y ∈ [−strip_width, 0].
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/error.h"
#include "objects/object_instance.h"

namespace kpam2::objects {

enum class EraserHandle { kNone, kBar, kKnob };
std::string ToString(EraserHandle handle);

struct EraserParams {
  std::string name;
  double length_m = 0.100;         // footprint along O x, 50–160 mm
  double width_m = 0.040;          // footprint along O y, 25–70 mm (≤ length)
  double end_radius_m = 0.0;       // rounded ends in plan (0: square corners), ≤ width / 2
  double pad_thickness_m = 0.008;  // felt pad, 3–15 mm
  double body_height_m = 0.025;    // the block above the pad, 5–50 mm
  EraserHandle handle = EraserHandle::kNone;
  // kBar: a bar along x (x, y, z sizes) standing on two posts at its ends; kKnob: a box knob
  // (x, y, z) centred on the body's top. Ignored for kNone.
  Vector3 handle_size_m{0.06, 0.016, 0.025};
  double density_kg_m3 = 600.0;    // felt and wood/plastic back, averaged
};

// Parameter ranges (SI), enforced by BuildEraser and EraserParamsFromJson.
constexpr double kMinEraserLengthM = 0.050, kMaxEraserLengthM = 0.160;
constexpr double kMinEraserWidthM = 0.025, kMaxEraserWidthM = 0.070;
constexpr double kMinPadThicknessM = 0.003, kMaxPadThicknessM = 0.015;
constexpr double kMinBodyHeightM = 0.005, kMaxBodyHeightM = 0.050;
constexpr double kMaxEraserHandleM = 0.120;
constexpr int kEraserEndFacets = 3;  // boxes per rounded end
// The gripper's closed fingers reach 15 mm beyond the tool frame G; G is placed so that their tips
// stay at least this far above the pad face (clear of the whiteboard's frame).
constexpr double kFingerReachM = 0.015;
constexpr double kMinFingerClearanceM = 0.012;
// Handle kNone: the fingers hold the block's sides with their tips this far above the pad face.
constexpr double kBlockGraspTipHeightM = 0.014;

// The eraser (collision boxes, inertia, keypoint pad_center, grasp). Throws std::invalid_argument
// naming the parameter when out of range or when the grasp would put the fingers below
// kMinFingerClearanceM. `parameters` records the pad's length and width ("pad_length_m",
// "pad_width_m") among others.
ObjectInstance BuildEraser(const EraserParams& params);
// BuildEraser plus its render mesh (<out_dir>/<name>.obj) and keypoint file.
ObjectInstance MakeEraser(const EraserParams& params, const std::string& out_dir);

// Reads `j` (an object: {"length_mm", "width_mm", "end_radius_mm", "pad_thickness_mm",
// "body_height_mm", "handle": "none"|"bar"|"knob", "handle_size_mm": [x, y, z], "density_kg_m3"})
// into EraserParams; every problem is added to `errors` with `file` and `pointer` + "/key".
EraserParams EraserParamsFromJson(const nlohmann::json& j, const std::string& file, const std::string& pointer,
                                  InputErrors& errors);
// The catalog: objects/erasers/<name>.json holds {"name": …, "params": {…}, "notes": "…"}.
// Throws InputError naming the file when missing or bad.
EraserParams LoadCatalogEraser(const std::string& objects_dir, const std::string& name);

struct WhiteboardParams {
  double strip_length_m = 0.250;  // along O x
  double strip_width_m = 0.020;   // along O y, from the frame's inner face
  double margin_m = 0.120;        // board beyond each end of the strip (x)
  double depth_m = 0.250;         // board across, from the frame's inner face (y)
  double thickness_m = 0.015;     // slab (z)
  double rim_height_m = 0.006;    // the frame above the writing surface
  double rim_width_m = 0.015;
};
// The whiteboard: a slab and its frame along +y; mass 0 (a fixture); keypoint board_edge.
ObjectInstance BuildWhiteboard(const WhiteboardParams& params);
ObjectInstance MakeWhiteboard(const WhiteboardParams& params, const std::string& out_dir);

}  // namespace kpam2::objects
