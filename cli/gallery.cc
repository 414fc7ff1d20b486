// kpam2 gallery: every instance of a scenario's category beside its fixture, with the oriented
// keypoints drawn as small coordinate frames (x red, y green, z blue) — the paper's Fig. 1 top
// row and Fig. 3 (d, e). One PNG per instance and a contact sheet.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "cli/commands.h"
#include "common/error.h"
#include "run/runner.h"
#include "scenario/scenario.h"
#include "render/mesh.h"
#include "render/renderer.h"

namespace kpam2::cli {
namespace {

namespace fs = std::filesystem;

// A keypoint's frame as three thin bars of `length` from its origin.
void AddFrame(const Isometry3& X_WK, double length, const render::TriangleMesh& bar, render::Scene* scene) {
  const Eigen::Vector3f colours[3] = {{0.85f, 0.12f, 0.10f}, {0.10f, 0.70f, 0.15f}, {0.12f, 0.25f, 0.90f}};
  for (int axis = 0; axis < 3; ++axis) {
    // The bar mesh is a cylinder along its z; turn z onto the axis and move its middle out.
    Isometry3 X_KB = Isometry3::Identity();
    if (axis == 0) X_KB.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY()).toRotationMatrix();
    if (axis == 1) X_KB.linear() = Eigen::AngleAxisd(-M_PI / 2, Vector3::UnitX()).toRotationMatrix();
    X_KB.translation() = 0.5 * length * Vector3::Unit(axis);
    render::RenderItem item;
    item.mesh = &bar;
    item.X_WM = X_WK * X_KB;
    item.rgb = colours[axis];
    scene->items.push_back(item);
  }
}

}  // namespace

int RunGallery(const std::string& scenario_path, const std::string& out_dir) {
  const experiment::Scenario s = experiment::LoadScenario(scenario_path, std::string(KPAM2_SOURCE_DIR) + "/objects");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw InputError("", "--out", "cannot create the output directory " + out_dir + ": " +
                                      (ec ? ec.message() : std::string("not a directory")));
  }
  const std::string objects_out = out_dir + "/objects";
  const int size = 480;
  render::OsmesaContext context(size, size);
  const auto intrinsics = render::CameraIntrinsics::FromVerticalFov(size, size, 35 * M_PI / 180);
  std::vector<cv::Mat> tiles;
  for (const experiment::InstanceSpec& spec : s.instances) {
    const experiment::InstanceObjects inst = experiment::BuildInstanceObjects(s, spec, objects_out);
    const render::TriangleMesh peg_mesh = render::LoadMesh(inst.held.render_mesh_path);
    const render::TriangleMesh hole_mesh = render::LoadMesh(inst.fixture.render_mesh_path);
    const Eigen::AlignedBox3f peg_box = render::BoundingBox(peg_mesh), hole_box = render::BoundingBox(hole_mesh);
    const double peg_len = peg_box.sizes().z(), reach = std::max<double>(peg_box.sizes().maxCoeff(), hole_box.sizes().maxCoeff());
    const double frame_len = std::clamp(0.25 * reach, 0.012, 0.04);
    const render::TriangleMesh bar = render::MakeCylinderMesh(0.04 * frame_len, frame_len, 12);
    const render::TriangleMesh ground = render::MakeBoxMesh(Vector3(1.0, 1.0, 0.01));

    // The fixture on the ground, its opening facing up; the peg standing beside it, tip down, as
    // it would be inserted (O's z down), lifted so that its tip is at the fixture's top.
    const double fixture_height = -hole_box.min().z();
    const double gap = 0.5 * hole_box.sizes().x() + 0.5 * peg_box.sizes().x() + 0.015;
    Isometry3 X_WH = Isometry3::Identity();
    X_WH.translation() = Vector3(0, -0.5 * gap, fixture_height);
    Isometry3 X_WO = Isometry3::Identity();
    X_WO.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    X_WO.translation() = Vector3(0, 0.5 * gap, fixture_height + 0.01);

    render::Scene scene;
    render::RenderItem g;
    g.mesh = &ground;
    g.X_WM.translation() = Vector3(0, 0, -0.005);
    g.rgb = Eigen::Vector3f(0.78f, 0.76f, 0.72f);
    g.specular = 0.05f;
    g.shadow_receiver = true;  // its top; its sides are out of view
    scene.items.push_back(g);
    render::RenderItem h;
    h.mesh = &hole_mesh;
    h.X_WM = X_WH;
    h.rgb = inst.fixture.rgba.head<3>().cast<float>();
    scene.items.push_back(h);
    render::RenderItem p;
    p.mesh = &peg_mesh;
    p.X_WM = X_WO;
    p.rgb = inst.held.rgba.head<3>().cast<float>();
    scene.items.push_back(p);
    for (const auto& [name, X_OK] : inst.held.keypoints) {
      if (name == "peg_end") AddFrame(X_WO * X_OK, frame_len, bar, &scene);
    }
    for (const auto& [name, X_HK] : inst.fixture.keypoints) AddFrame(X_WH * X_HK, frame_len, bar, &scene);

    const Vector3 target(0, 0, 0.5 * (fixture_height + fixture_height + 0.01 + peg_len));
    const double distance = 2.2 * std::max(gap + reach, peg_len + fixture_height);
    const Vector3 eye = target + distance * Vector3(0.80, -0.35, 0.48).normalized();
    render::PhotoStyle style;
    style.backdrop_top = Eigen::Vector3f(0.93f, 0.94f, 0.96f);
    style.backdrop_bottom = Eigen::Vector3f(0.80f, 0.81f, 0.84f);
    style.shadow_z_W = 0;
    style.supersample = 2;     // not timed: true anti-aliasing and the smoothest penumbra
    style.edge_smoothing = false;
    style.shadow_samples = 8;
    cv::Mat tile = render::RenderPhoto(context, scene, render::LookAt(eye, target), intrinsics, style);
    cv::putText(tile, spec.name + (spec.tuned_on ? " (tuned on)" : ""), cv::Point(12, size - 16), cv::FONT_HERSHEY_SIMPLEX,
                0.6, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    render::WritePng(tile, out_dir + "/" + spec.name + ".png");
    tiles.push_back(tile);
  }
  // The contact sheet: four columns.
  const int cols = std::min<int>(4, static_cast<int>(tiles.size())), rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat sheet(rows * size, cols * size, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    tiles[i].copyTo(sheet(cv::Rect(static_cast<int>(i % cols) * size, static_cast<int>(i / cols) * size, size, size)));
  }
  render::WritePng(sheet, out_dir + "/gallery.png");
  std::printf("gallery: %zu instances of %s in %s/ (gallery.png and one PNG each)\n", tiles.size(), s.task.c_str(),
              out_dir.c_str());
  return 0;
}

}  // namespace kpam2::cli
