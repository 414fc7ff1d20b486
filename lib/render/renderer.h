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
  /// Material, used by RenderPhoto only (Render keeps its fixed material): the specular
  /// reflectance (fraction of white, in [0, 1]) and the Phong exponent in [0, 128].
  float specular = 0.30f;
  float shininess = 32.0f;
  /// RenderPhoto only: a shadow receiver (the faces lying in the shadow plane, e.g. a table's top)
  /// casts no shadow; other items cast them if casts_shadow (unset it for geometry below the
  /// plane, e.g. a table's sides, whose flattened image would cover the whole table).
  bool shadow_receiver = false;
  bool casts_shadow = true;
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

/// How RenderPhoto makes a "lab photograph" of a Scene (the scene's own background and light
/// settings are not used). Directions are expressed relative to the camera's view so that every
/// camera sees its subject lit the same way: "left", "behind" and "forward" are the camera's, taken
/// horizontally (perpendicular to W's z), "up" is W's z.
struct PhotoStyle {
  /// Supersampling factor in [1, 4]: the scene is rendered at (about) factor × the width and the
  /// height and area-averaged down (anti-aliasing; 2 costs about 3× the time of 1 on llvmpipe).
  double supersample = 1;
  /// Smooths the final image's edges (where the luminance in a 3 × 3 neighbourhood spans more than
  /// edge_threshold, in 8-bit steps) with a 3 × 3 binomial filter: anti-aliasing for a fraction of
  /// supersampling's cost.
  bool edge_smoothing = true;
  int edge_threshold = 24;
  /// Vertical gradient behind the scene (the lab's back wall), top and bottom rows, RGB in [0, 1].
  Eigen::Vector3f backdrop_top = Eigen::Vector3f(0.80f, 0.82f, 0.85f);
  Eigen::Vector3f backdrop_bottom = Eigen::Vector3f(0.55f, 0.57f, 0.60f);
  /// Key light: comes from (left, behind, up) = key_from (it travels the opposite way); it casts the
  /// shadows. Fill: weaker, from the other side, no highlights. Rim: from behind the subject, for
  /// edges that stand out from the backdrop. Intensities are fractions of white.
  Eigen::Vector3d key_from = Eigen::Vector3d(0.6, -0.35, 2.0);
  Eigen::Vector3d fill_from = Eigen::Vector3d(-1.0, -0.4, 0.5);
  Eigen::Vector3d rim_from = Eigen::Vector3d(0.2, 1.0, 0.8);
  float key_intensity = 0.62f;
  float fill_intensity = 0.32f;
  float rim_intensity = 0.30f;
  float ambient = 0.20f;
  /// Drop shadows of the casting items, projected along the key light onto the plane z = shadow_z_W
  /// (metres, in W), darkening what is seen in that plane (or beyond it: keep the receiver larger
  /// than the shadows): each shadowed pixel keeps 1 − shadow_strength of its colour. Soft: the key
  /// light is a disc of angular radius shadow_softness_rad sampled in shadow_samples ∈ [1, 8]
  /// directions (a pass each), so a penumbra widens with the caster's height above the plane.
  bool shadows = true;
  double shadow_z_W = 0.0;
  float shadow_strength = 0.40f;
  double shadow_softness_rad = 0.03;
  int shadow_samples = 2;
  /// Items all of whose vertices are higher than this above the plane (metres) cast no shadow: in
  /// a lab's diffuse light, what is far above the table leaves only a faint, wide shade.
  double shadow_max_height_m = 0.30;
  /// Darkening of the image corners (a lens's vignetting): the corners keep 1 − vignette.
  float vignette = 0.12f;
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

/// A lit, shaded, anti-aliased colour image of `scene` (CV_8UC3, BGR, intrinsics.width ×
/// height) from the camera X_WC, styled by `style`: backdrop gradient, three-point lighting,
/// per-item specular, drop shadows onto the shadow plane, vignetting, edge smoothing. For looking at, not measuring:
/// Render's images are the measurements. Uses its own framebuffer in `context` (the one Render
/// uses is left as it is). Throws as Render does, and std::invalid_argument on a bad style.
cv::Mat RenderPhoto(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                    const CameraIntrinsics& intrinsics, const PhotoStyle& style = {});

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
  friend cv::Mat RenderPhoto(OsmesaContext&, const Scene&, const Eigen::Isometry3d&,
                             const CameraIntrinsics&, const PhotoStyle&);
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
