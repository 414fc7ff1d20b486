// Offscreen rendering of RGB, metric depth and segmentation images through OSMesa (software
// OpenGL, fixed-function pipeline), plus PNG writing helpers.
//
// Frames (see common/notation.h):
//   W  world (z up)
//   C  camera, OpenCV convention: x right, y down, z forward (optical axis)
//   M  a mesh's own frame; TriangleMesh vertices are p_MV
// Units: metres, radians. Pixel coordinates follow OpenCV: (u, v) = (column, row), row 0 at the
// top of the image, and integer coordinates at pixel centres, so pixel (i, j) covers
// u ∈ [i - 0.5, i + 0.5], v ∈ [j - 0.5, j + 0.5]. A point p_CP = (x, y, z) projects to
// u = fx x / z + cx, v = fy y / z + cy.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "render/mesh.h"

namespace kpam2::render {

/// Pinhole intrinsics of an image of `width` × `height` pixels: focal lengths fx, fy and principal
/// point cx, cy in pixels (OpenCV convention, see the file comment), and the depth range
/// [near_m, far_m] in metres along C's z axis outside which geometry is clipped.
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0;
  double fy = 0;
  double cx = 0;
  double cy = 0;
  double near_m = 0.01;
  double far_m = 10.0;

  /// Square pixels with the vertical field of view `fov_y_rad` spanning the full image height
  /// (edge to edge) and the principal point at the image centre ((width-1)/2, (height-1)/2).
  static CameraIntrinsics FromVerticalFov(int width, int height, double fov_y_rad,
                                          double near_m = 0.01, double far_m = 10.0);

  /// The 3×3 camera matrix [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d K() const;

  /// Pixel coordinates (u, v) of the point p_CP (metres, in C, z > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_CP) const;
};

/// One mesh instance to draw. `mesh` is not owned and must outlive the Render call. X_WM is the
/// pose of the mesh frame M in W, `rgb` its diffuse colour (each channel in [0, 1]), and
/// `segmentation_id` the value its pixels take in the segmentation image, in
/// [-1, kMaxSegmentationId]; -1 makes the item occlude but read as background. Back faces of
/// meshes with `closed` set are culled.
struct RenderItem {
  const TriangleMesh* mesh = nullptr;
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  Eigen::Vector3f rgb = Eigen::Vector3f(0.7f, 0.7f, 0.7f);
  int segmentation_id = -1;
};

/// Largest segmentation id the 24-bit colour encoding can carry.
constexpr int kMaxSegmentationId = (1 << 24) - 2;

/// What to draw and how to light it. Lighting is fixed-function Gouraud shading: a directional
/// key light fixed in W, a weaker directional headlight shining along the camera's optical axis so
/// that faces seen head-on are never black, and a uniform ambient term. Intensities are fractions
/// of full white; key + headlight + ambient ≈ 1 keeps white surfaces from saturating.
struct Scene {
  std::vector<RenderItem> items;
  /// Colour of pixels without geometry, each channel in [0, 1].
  Eigen::Vector3f background = Eigen::Vector3f(0.80f, 0.82f, 0.85f);
  /// Direction in which the key light travels (from the light into the scene), expressed in W;
  /// need not be unit length. The default comes from above, from −x and +y: over the left
  /// shoulder of a camera looking along +x.
  Eigen::Vector3d light_direction_W = Eigen::Vector3d(0.4, -0.45, -0.85);
  float light_intensity = 0.60f;
  float headlight_intensity = 0.25f;
  float ambient = 0.22f;
};

/// Which images Render produces; images not requested are left empty.
struct RenderRequest {
  bool rgb = true;
  bool depth = true;
  bool segmentation = true;
};

/// Images from one camera pose, all `height` rows × `width` columns, row 0 at the top.
struct RenderOutput {
  /// CV_8UC3 in **BGR** channel order (OpenCV's native order, so cv::imwrite / WritePng write the
  /// right colours).
  cv::Mat rgb;
  /// CV_32FC1: z of the surface point in C (metres along the optical axis, not the ray length);
  /// exactly 0 where there is no geometry within [near_m, far_m] (geometry outside that range is
  /// clipped away, so what lies behind it shows through).
  cv::Mat depth;
  /// CV_32SC1: the segmentation_id of the RenderItem seen at each pixel, -1 for background.
  cv::Mat segmentation;
};

class OsmesaContext;

/// Renders `scene` from a camera with pose X_WC (pose of C in W; C in the OpenCV convention) and
/// `intrinsics`. `context` is resized to intrinsics.width × height if it differs and is made
/// current on the calling thread. The returned images are the caller's: the context recycles the
/// buffers of up to two earlier frames, but only once every cv::Mat referring to them is gone.
/// Throws std::invalid_argument on bad intrinsics, an item with a null or malformed mesh, or a
/// segmentation id out of range; std::runtime_error on a GL error.
RenderOutput Render(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                    const CameraIntrinsics& intrinsics, const RenderRequest& request = {});

/// As Render, but writes into `output`, reusing its buffers when they already have the right size
/// and type (cv::Mat::create), which saves the allocation per frame. Any other cv::Mat header that
/// shares those buffers sees the new images. Images not requested are released.
void RenderInto(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                const CameraIntrinsics& intrinsics, const RenderRequest& request,
                RenderOutput* output);

/// An OSMesa (software OpenGL) context with its own offscreen framebuffer of width × height pixels
/// (RGBA8 colour, 32-bit float depth; the OSMesa context itself is created with a compatibility
/// profile and a 24-bit depth buffer, used only where framebuffer objects are unavailable). RAII:
/// the context is destroyed with the object. Not copyable or movable.
///
/// Threading: a GL context is current on at most one thread at a time, so an OsmesaContext must be
/// used by one thread at a time. Give every rendering thread its own OsmesaContext (rendering into
/// it makes it current on that thread); contexts do not share state. The framebuffer is a
/// per-context GL framebuffer object, not OSMesa's window-system buffer, because OSMesa shares the
/// latter between all contexts of equal size and format. To hand a context over to another
/// thread, stop using it on the first thread before using it on the second.
///
/// Mesa's llvmpipe rasterises each context with its own pool of worker threads, one per core by
/// default; the LP_NUM_THREADS environment variable (read when the first context is created)
/// caps it, e.g. when several rendering threads share few cores.
class OsmesaContext {
 public:
  /// Creates a compatibility-profile context and a width × height framebuffer. Throws
  /// std::runtime_error if OSMesa cannot create the context or framebuffer,
  /// std::invalid_argument if a size is not positive.
  OsmesaContext(int width, int height);
  ~OsmesaContext();

  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;
  OsmesaContext(OsmesaContext&&) = delete;
  OsmesaContext& operator=(OsmesaContext&&) = delete;

  int width() const;
  int height() const;

  /// Reallocates the framebuffer for a new size (no-op if unchanged); makes the context current.
  void Resize(int width, int height);

  /// Makes this context current on the calling thread and binds its framebuffer.
  void MakeCurrent();

  /// The GL_RENDERER string, e.g. "llvmpipe (LLVM 15.0.7, 256 bits)".
  const std::string& renderer_name() const;

 private:
  friend RenderOutput Render(OsmesaContext&, const Scene&, const Eigen::Isometry3d&,
                             const CameraIntrinsics&, const RenderRequest&);
  friend void RenderInto(OsmesaContext&, const Scene&, const Eigen::Isometry3d&,
                         const CameraIntrinsics&, const RenderRequest&, RenderOutput*);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Pose X_WC of a camera (OpenCV convention) at p_WEye looking at p_WTarget, rolled so that
/// `up_W` appears up in the image (C's −y axis is the projection of up_W). Throws
/// std::invalid_argument if eye and target coincide or the view direction is parallel to up_W.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WEye, const Eigen::Vector3d& p_WTarget,
                         const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ());

/// Writes `image` as PNG (8- or 16-bit, 1, 3 or 4 channels in OpenCV's BGR(A) order) with
/// OpenCV's default (fast) compression, PNG regardless of the extension of `path`. Throws std::runtime_error naming `path` on failure.
void WritePng(const cv::Mat& image, const std::string& path);

/// Converts a CV_32F depth image in metres to CV_16UC1 millimetres (rounded); pixels that are 0,
/// non-finite, negative or beyond 65.535 m become 0 (no data).
cv::Mat DepthToMillimetres16(const cv::Mat& depth_m);

/// WritePng(DepthToMillimetres16(depth_m), path).
void WriteDepthPng(const cv::Mat& depth_m, const std::string& path);

/// A CV_8UC3 BGR image for viewing a CV_32S segmentation image: background (-1) black, every id a
/// distinct, stable, saturated colour.
cv::Mat ColorizeSegmentation(const cv::Mat& segmentation);

}  // namespace kpam2::render
