// Benchmarks of the offscreen renderer: one 640×480 frame (RGB + depth + segmentation, RGB alone,
// and the keyframe photo) of a table-top scene of ~20 boxes and cylinders, and PNG encoding of the
// RGB image, synchronous and through the background writer.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "render/mesh.h"
#include "render/png_writer.h"
#include "render/renderer.h"

namespace kpam2::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A table with 20 objects on it, seen from above the near edge, looking down at 35°.
struct TableScene {
  TableScene() {
    meshes.reserve(8);
    meshes.push_back(MakeBoxMesh({0.8, 1.2, 0.05}));   // 0 table top
    meshes.push_back(MakeBoxMesh({0.05, 0.05, 0.7}));  // 1 leg
    meshes.push_back(MakeBoxMesh({0.08, 0.08, 0.08}));
    meshes.push_back(MakeBoxMesh({0.05, 0.12, 0.20}));
    meshes.push_back(MakeCylinderMesh(0.04, 0.10, 32));
    meshes.push_back(MakeCylinderMesh(0.03, 0.16, 32));
    auto at = [](double x, double y, double z, double yaw) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translate(Eigen::Vector3d(x, y, z));
      X.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      return X;
    };
    const double top = 0.75;
    scene.items.push_back({&meshes[0], at(0.6, 0, top - 0.025, 0), {0.6f, 0.6f, 0.62f}, 0});
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        scene.items.push_back(
            {&meshes[1], at(0.6 + 0.35 * sx, 0.55 * sy, 0.35, 0), {0.3f, 0.3f, 0.32f}, 1});
      }
    }
    for (int i = 0; i < 16; ++i) {
      const int kind = 2 + i % 4;
      const double x = 0.3 + 0.15 * (i % 4), y = -0.45 + 0.3 * (i / 4);
      const double half_height = (kind == 2) ? 0.04 : (kind == 3) ? 0.10 : (kind == 4) ? 0.05 : 0.08;
      const float hue = static_cast<float>(i) / 16;
      scene.items.push_back({&meshes[kind], at(x, y, top + half_height, 0.4 * i),
                             {0.3f + 0.6f * hue, 0.8f - 0.5f * hue, 0.4f}, 10 + i});
    }
    intrinsics = CameraIntrinsics::FromVerticalFov(640, 480, 55 * kPi / 180);
    const Eigen::Vector3d eye(-0.2, 0, 1.3);
    X_WC = LookAt(eye, eye + Eigen::Vector3d(std::cos(35 * kPi / 180), 0,
                                             -std::sin(35 * kPi / 180)));
  }
  std::vector<TriangleMesh> meshes;
  Scene scene;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC;
};

void BM_Render640x480All(benchmark::State& state) {
  TableScene table;
  OsmesaContext context(640, 480);
  RenderOutput out;
  for (auto _ : state) {
    out = Render(context, table.scene, table.X_WC, table.intrinsics);
    benchmark::DoNotOptimize(out.rgb.data);
  }
  state.counters["items"] = static_cast<double>(table.scene.items.size());
  // Fraction of pixels showing an object rather than the table or background (ids ≥ 10).
  state.counters["object_px"] =
      static_cast<double>(cv::countNonZero(out.segmentation >= 10)) / out.segmentation.total();
  state.counters["geometry_px"] =
      static_cast<double>(cv::countNonZero(out.segmentation >= 0)) / out.segmentation.total();
}
BENCHMARK(BM_Render640x480All)->Unit(benchmark::kMillisecond);

void BM_RenderInto640x480All(benchmark::State& state) {
  TableScene table;
  OsmesaContext context(640, 480);
  RenderOutput out;
  for (auto _ : state) {
    RenderInto(context, table.scene, table.X_WC, table.intrinsics, {}, &out);
    benchmark::DoNotOptimize(out.rgb.data);
  }
}
BENCHMARK(BM_RenderInto640x480All)->Unit(benchmark::kMillisecond);

void BM_Render640x480RgbOnly(benchmark::State& state) {
  TableScene table;
  OsmesaContext context(640, 480);
  RenderOutput out;
  for (auto _ : state) {
    RenderInto(context, table.scene, table.X_WC, table.intrinsics, {true, false, false}, &out);
    benchmark::DoNotOptimize(out.rgb.data);
  }
}
BENCHMARK(BM_Render640x480RgbOnly)->Unit(benchmark::kMillisecond);

// The keyframe "photo" (RenderPhoto) at a supersampling factor of state.range(0) / 2, with the
// table top as the shadow receiver and the objects on it as casters; range(1): shadow samples
// (0: no shadows).
void BM_RenderPhoto640x480(benchmark::State& state) {
  TableScene table;
  table.scene.items[0].shadow_receiver = true;
  for (int leg = 1; leg <= 4; ++leg) table.scene.items[leg].casts_shadow = false;  // below the top
  OsmesaContext context(640, 480);
  PhotoStyle style;
  style.supersample = 0.5 * static_cast<double>(state.range(0));
  style.shadows = state.range(1) != 0;
  style.shadow_samples = std::max<int>(1, static_cast<int>(state.range(1)));
  style.shadow_z_W = 0.75;
  for (auto _ : state) {
    const cv::Mat rgb = RenderPhoto(context, table.scene, table.X_WC, table.intrinsics, style);
    benchmark::DoNotOptimize(rgb.data);
  }
}
BENCHMARK(BM_RenderPhoto640x480)->Args({2, 0})->Args({2, 4})->Args({4, 0})->Args({4, 4})->Unit(benchmark::kMillisecond);

// What the simulation thread pays for a keyframe PNG with the background writer (the copy and
// the queueing; the encoding overlaps with the next frames), flushed every 8 frames.
void BM_WritePngAsyncRgb640x480(benchmark::State& state) {
  TableScene table;
  OsmesaContext context(640, 480);
  const RenderOutput out = Render(context, table.scene, table.X_WC, table.intrinsics);
  PngWriter writer(16);
  int n = 0;
  for (auto _ : state) {
    writer.Write(out.rgb, "/tmp/kpam2_render_bench_async_" + std::to_string(n % 8) + ".png");
    if (++n % 8 == 0) {
      state.PauseTiming();
      writer.Flush();
      state.ResumeTiming();
    }
  }
  writer.Flush();
}
BENCHMARK(BM_WritePngAsyncRgb640x480)->Unit(benchmark::kMillisecond);

void BM_WritePngRgb640x480(benchmark::State& state) {
  TableScene table;
  OsmesaContext context(640, 480);
  const RenderOutput out = Render(context, table.scene, table.X_WC, table.intrinsics);
  const std::string path = "/tmp/kpam2_render_bench.png";
  for (auto _ : state) WritePng(out.rgb, path);
}
BENCHMARK(BM_WritePngRgb640x480)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kpam2::render

BENCHMARK_MAIN();
