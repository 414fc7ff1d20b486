// The LEGO category (paper Fig. 1 c, Table I row 3): bricks of several footprints with studs on top
// and, underneath, the skirt, tubes (2 × N) or pins (1 × N) that locate them on the studs of a
// baseplate — at LEGO dimensions: 8.0 mm pitch, 4.8 mm studs 1.7 mm high, 9.6 mm brick height,
// 0.1 mm gap to the neighbour on every side.
//
// How the fit is modelled (rigid bodies; see the README): a real brick grips the studs by a few
// hundredths of a millimetre of elastic interference (the clutch). Bullet bodies are rigid, so the
// fit here is a clearance fit: every surface that locates a stud (the skirt's inner face — the
// ridges moulded on it —, the tubes between stud pairs, the pins of 1 × N bricks) stands
// `clearance_m / 2` back from the stud, and the top of every stud has a 45° lead-in (the stud's
// rounded edge). A brick goes home only when it arrives within the lead-in of the stud grid, in x,
// y and yaw at once, and is pressed down past the friction on the studs; nothing holds it there
// but friction, which is why the trial ends with the brick still in the hand.
//
// Frames. Brick O: origin at the centre of the bottom face, z pointing down out of the bottom
// (like a peg's tip), x along the long side: the brick body lies at z ∈ [−9.6 mm, 0] and its top
// studs above that. Keypoint `brick_bottom` = identity in O. Baseplate O: origin at the centre of
// the target stud pattern (the studs the brick must cover) on the plate's top surface, z up, x
// along the brick's long side; keypoint `stud_target` = identity. Seated: brick_bottom on
// stud_target with the z axes opposed and the x axes aligned (a brick is symmetric under a half
// turn about z, so x may also be opposed).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/error.h"
#include "objects/object_instance.h"

namespace kpam2::objects {

constexpr double kLegoPitchM = 0.0080;
constexpr double kLegoGapM = 0.0001;             // outer size = studs · pitch − 2 · gap
constexpr double kLegoBrickHeightM = 0.0096;
constexpr double kLegoTopThicknessM = 0.0010;
constexpr double kLegoWallM = 0.0012;            // the skirt (its ridges reach the studs)
constexpr double kLegoStudDiameterM = 0.0048;
constexpr double kLegoStudHeightM = 0.0017;
constexpr double kLegoPlateThicknessM = 0.0032;  // the baseplate under its studs
constexpr int kLegoMaxStuds = 8;

struct BrickParams {
  std::string name;
  int studs_x = 4;                // along the long side, 1..8
  int studs_y = 2;                // 1 or 2, ≤ studs_x
  Eigen::Vector4d rgba{0.80, 0.10, 0.10, 1.0};
  double density_kg_m3 = 1050;    // ABS
};

// The fit (one per scenario: the "lego" block).
struct LegoFitParams {
  double clearance_m = 0.0001;       // total, at every locating surface (each side clearance / 2)
  double stud_lead_in_m = 0.0004;    // 45° lead-in on the top of every stud
  int margin_studs = 1;              // studs around the target pattern on the baseplate
};

// Bounds enforced by MakeBrick, BrickParamsFromJson and the scenario reader.
constexpr double kMaxLegoClearanceM = 0.0008;
constexpr double kMaxLegoLeadInM = 0.0010;
constexpr int kMaxLegoMarginStuds = 3;

// Builds a brick (collision: boxes; tubes, pins and studs as octagonal prisms — flats facing the
// grid axes and the diagonals, where they touch — rendered with 16 facets). The grasp X_OG_nominal:
// from above (G's z = O's z), closing across the short side, G kLegoGraspAboveBottomM above the
// bottom so that the fingertips (15 mm beyond G on this arm) end 4 mm above it. Writes
// `<out_dir>/<name>.obj` and `.keypoints.json`. Throws std::invalid_argument on bad params.
constexpr double kLegoGraspAboveBottomM = 0.019;
ObjectInstance MakeBrick(const BrickParams& params, const LegoFitParams& fit, const std::string& out_dir);
ObjectInstance BuildBrick(const BrickParams& params, const LegoFitParams& fit);  // writes nothing

// The baseplate for `brick`: a plate whose studs cover the brick's footprint and `margin_studs`
// more on every side, centred on stud_target, and a flat plate beyond. Mass 0; parameter
// "top_z_m" = the plate's thickness (its origin's height above the table).
ObjectInstance MakeBaseplateFor(const ObjectInstance& brick, const LegoFitParams& fit, const std::string& out_dir);
ObjectInstance BuildBaseplateFor(const ObjectInstance& brick, const LegoFitParams& fit);

// Catalog (objects/lego/<name>.json): {"name": …, "params": {"studs": [x, y], "rgba": [r, g, b, a],
// "density_kg_m3": 1050}, "notes": "…"}. Problems are InputErrors with file and JSON pointer.
BrickParams BrickParamsFromJson(const nlohmann::json& j, const std::string& file, const std::string& pointer,
                                InputErrors& errors);
BrickParams LoadCatalogBrick(const std::string& objects_dir, const std::string& name);

}  // namespace kpam2::objects
