#include "render/renderer.h"

#include <cmath>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "render/gl_internal.h"

namespace kpam2::render {
namespace {

// Gallium's OSMesa keeps its window-system buffers in one process-wide list (without a lock in
// some versions); serialise the OSMesa calls that touch it. Rendering itself is not serialised.
std::mutex& OsmesaApiMutex() {
  static std::mutex mutex;
  return mutex;
}

template <typename Function>
Function GetGlProc(const char* name) {
  return reinterpret_cast<Function>(OSMesaGetProcAddress(name));
}

std::string GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "GL error " + std::to_string(error);
  }
}

// (Re)allocates `image` as a continuous rows × cols matrix of `type`, reusing its buffer if it
// already is one, so that glReadPixels can write straight into it.
void CreateContinuous(cv::Mat* image, int rows, int cols, int type) {
  if (!image->isContinuous()) image->release();
  image->create(rows, cols, type);
}

}  // namespace

namespace internal {

void ThrowOnGlError(const char* where) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    while (glGetError() != GL_NO_ERROR) {
    }
    throw std::runtime_error(std::string(where) + ": " + GlErrorName(error));
  }
}

// GL projection matrix that maps eye coordinates (GL: x right, y up, z backward) to clip
// coordinates such that a point at OpenCV camera coordinates (x, y, z) lands at
// u = fx x/z + cx, v = fy y/z + cy with integer (u, v) at pixel centres. GL window coordinates put
// pixel centres at half-integers, so x_window = u + 0.5, and this matrix mirrors y so that GL's
// window row j *is* image row v (y_window = v + 0.5): glReadPixels then returns rows top-down,
// and no flip is needed. The mirror turns counter-clockwise triangles clockwise on screen, hence
// glFrontFace(GL_CW) below.
Eigen::Matrix4d GlProjection(const CameraIntrinsics& k) {
  const double w = k.width, h = k.height, n = k.near_m, f = k.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2 * k.fx / w;
  P(0, 2) = 1 - 2 * (k.cx + 0.5) / w;
  P(1, 1) = -2 * k.fy / h;
  P(1, 2) = 1 - 2 * (k.cy + 0.5) / h;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  return P;
}

void ValidateIntrinsics(const CameraIntrinsics& k) {
  const bool ok = k.width > 0 && k.height > 0 && std::isfinite(k.fx) && k.fx > 0 &&
                  std::isfinite(k.fy) && k.fy > 0 && std::isfinite(k.cx) && std::isfinite(k.cy) &&
                  std::isfinite(k.near_m) && std::isfinite(k.far_m) && k.near_m > 0 &&
                  k.far_m > k.near_m;
  if (!ok) {
    throw std::invalid_argument(
        "Render: invalid CameraIntrinsics (need width, height, fx, fy > 0 and "
        "0 < near_m < far_m)");
  }
}

void ValidateItems(const Scene& scene) {
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const RenderItem& item = scene.items[i];
    const std::string which = "Render: scene item " + std::to_string(i);
    if (item.mesh == nullptr) throw std::invalid_argument(which + " has a null mesh");
    if (item.mesh->normals.size() != item.mesh->vertices.size() ||
        item.mesh->indices.size() % 3 != 0) {
      throw std::invalid_argument(which + " has a malformed mesh (normals/indices)");
    }
    if (item.segmentation_id < -1 || item.segmentation_id > kMaxSegmentationId) {
      throw std::invalid_argument(which + " has segmentation_id " +
                                  std::to_string(item.segmentation_id) + " outside [-1, " +
                                  std::to_string(kMaxSegmentationId) + "]");
    }
  }
}

void DrawMesh(const TriangleMesh& mesh, bool with_normals) {
  if (mesh.indices.empty()) return;
  glVertexPointer(3, GL_FLOAT, sizeof(Eigen::Vector3f), mesh.vertices.data());
  if (with_normals) glNormalPointer(GL_FLOAT, sizeof(Eigen::Vector3f), mesh.normals.data());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT,
                 mesh.indices.data());
}

}  // namespace internal

using internal::DrawMesh;
using internal::GlProjection;
using internal::ThrowOnGlError;
using internal::ValidateIntrinsics;
using internal::ValidateItems;

// ------------------------------------------------------------------------------------------------
// CameraIntrinsics

CameraIntrinsics CameraIntrinsics::FromVerticalFov(int width, int height, double fov_y_rad,
                                                   double near_m, double far_m) {
  if (width <= 0 || height <= 0 || !(fov_y_rad > 0 && fov_y_rad < 3.14159265358979323846)) {
    throw std::invalid_argument(
        "CameraIntrinsics::FromVerticalFov: need positive size and 0 < fov_y < pi");
  }
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fov_y_rad);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  k.near_m = near_m;
  k.far_m = far_m;
  return k;
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& p_CP) const {
  return Eigen::Vector2d(fx * p_CP.x() / p_CP.z() + cx, fy * p_CP.y() / p_CP.z() + cy);
}

// ------------------------------------------------------------------------------------------------
// OsmesaContext

// OsmesaContext::Impl is in gl_internal.h, its BindPhotoFramebuffer in photo.cc.

void OsmesaContext::Impl::MakeCurrentLocked() {
  if (!OSMesaMakeCurrent(context, winsys_buffer.data(), GL_UNSIGNED_BYTE, winsys_width,
                         winsys_height)) {
    throw std::runtime_error("OsmesaContext: OSMesaMakeCurrent failed");
  }
}

void OsmesaContext::Impl::AllocateFramebuffer(int w, int h) {
  if (use_fbo) {
    BindFramebuffer(GL_FRAMEBUFFER, fbo);
    BindRenderbuffer(GL_RENDERBUFFER, color_rb);
    RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    BindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    // Float depth: at least the 24 bits asked of OSMesa, and read back without conversion.
    // Drivers without float depth get 24-bit fixed point.
    RenderbufferStorage(GL_RENDERBUFFER, depth_format, w, h);
    GLenum status = CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE && depth_format != GL_DEPTH_COMPONENT24) {
      while (glGetError() != GL_NO_ERROR) {
      }
      depth_format = GL_DEPTH_COMPONENT24;
      RenderbufferStorage(GL_RENDERBUFFER, depth_format, w, h);
      status = CheckFramebufferStatus(GL_FRAMEBUFFER);
    }
    BindRenderbuffer(GL_RENDERBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("OsmesaContext: framebuffer of " + std::to_string(w) + "x" +
                               std::to_string(h) + " incomplete (status " +
                               std::to_string(status) + ")");
    }
  } else {
    winsys_width = w;
    winsys_height = h;
    winsys_buffer.assign(static_cast<size_t>(w) * h * 4, 0);
    std::lock_guard<std::mutex> lock(OsmesaApiMutex());
    MakeCurrentLocked();
  }
  ThrowOnGlError("OsmesaContext: allocating the framebuffer");
  width = w;
  height = h;
}

OsmesaContext::OsmesaContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OsmesaContext: size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  Impl& im = *impl_;
  {
    std::lock_guard<std::mutex> lock(OsmesaApiMutex());
    const int attribs[] = {OSMESA_FORMAT,       OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,   24,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS,   0,
                           OSMESA_PROFILE,      OSMESA_COMPAT_PROFILE,
                           0};
    im.context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (im.context == nullptr) im.context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (im.context == nullptr) {
      throw std::runtime_error("OsmesaContext: OSMesa could not create a GL context");
    }
  }
  try {
    im.GenFramebuffers = GetGlProc<PFNGLGENFRAMEBUFFERSPROC>("glGenFramebuffers");
    im.BindFramebuffer = GetGlProc<PFNGLBINDFRAMEBUFFERPROC>("glBindFramebuffer");
    im.FramebufferRenderbuffer =
        GetGlProc<PFNGLFRAMEBUFFERRENDERBUFFERPROC>("glFramebufferRenderbuffer");
    im.CheckFramebufferStatus =
        GetGlProc<PFNGLCHECKFRAMEBUFFERSTATUSPROC>("glCheckFramebufferStatus");
    im.GenRenderbuffers = GetGlProc<PFNGLGENRENDERBUFFERSPROC>("glGenRenderbuffers");
    im.BindRenderbuffer = GetGlProc<PFNGLBINDRENDERBUFFERPROC>("glBindRenderbuffer");
    im.RenderbufferStorage = GetGlProc<PFNGLRENDERBUFFERSTORAGEPROC>("glRenderbufferStorage");
    im.use_fbo = im.GenFramebuffers && im.BindFramebuffer && im.FramebufferRenderbuffer &&
                 im.CheckFramebufferStatus && im.GenRenderbuffers && im.BindRenderbuffer &&
                 im.RenderbufferStorage;
    im.winsys_width = im.use_fbo ? 1 : width;
    im.winsys_height = im.use_fbo ? 1 : height;
    im.winsys_buffer.assign(static_cast<size_t>(im.winsys_width) * im.winsys_height * 4, 0);
    {
      std::lock_guard<std::mutex> lock(OsmesaApiMutex());
      im.MakeCurrentLocked();
    }
    const GLubyte* name = glGetString(GL_RENDERER);
    im.renderer_name = name ? reinterpret_cast<const char*>(name) : "unknown";
    if (im.use_fbo) {
      im.GenFramebuffers(1, &im.fbo);
      im.GenRenderbuffers(1, &im.color_rb);
      im.GenRenderbuffers(1, &im.depth_rb);
      // Names from glGen* become objects when first bound; attach only existing objects.
      im.BindRenderbuffer(GL_RENDERBUFFER, im.color_rb);
      im.BindRenderbuffer(GL_RENDERBUFFER, im.depth_rb);
      im.BindRenderbuffer(GL_RENDERBUFFER, 0);
      im.BindFramebuffer(GL_FRAMEBUFFER, im.fbo);
      im.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                 im.color_rb);
      im.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                 im.depth_rb);
      im.AllocateFramebuffer(width, height);  // storage + completeness check
    } else {
      im.width = width;
      im.height = height;
    }
    ThrowOnGlError("OsmesaContext: creating the framebuffer");
  } catch (...) {
    std::lock_guard<std::mutex> lock(OsmesaApiMutex());
    if (OSMesaGetCurrentContext() == im.context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(im.context);
    throw;
  }
}

OsmesaContext::~OsmesaContext() {
  std::lock_guard<std::mutex> lock(OsmesaApiMutex());
  // The GL objects die with the context (nothing is shared).
  if (OSMesaGetCurrentContext() == impl_->context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(impl_->context);
}

int OsmesaContext::width() const { return impl_->width; }
int OsmesaContext::height() const { return impl_->height; }
const std::string& OsmesaContext::renderer_name() const { return impl_->renderer_name; }

void OsmesaContext::MakeCurrent() {
  Impl& im = *impl_;
  if (OSMesaGetCurrentContext() != im.context) {
    std::lock_guard<std::mutex> lock(OsmesaApiMutex());
    im.MakeCurrentLocked();
  }
  if (im.use_fbo) im.BindFramebuffer(GL_FRAMEBUFFER, im.fbo);
}

void OsmesaContext::Resize(int width, int height) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OsmesaContext::Resize: size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  MakeCurrent();
  if (width != impl_->width || height != impl_->height) impl_->AllocateFramebuffer(width, height);
}

// ------------------------------------------------------------------------------------------------
// Render

namespace {

// True if no cv::Mat outside `output` shares any of its buffers. The atomic add of 0 reads the
// count without racing a release on another thread; a count of 1 cannot rise concurrently,
// since nobody else holds a reference to copy from.
bool Unshared(RenderOutput& output) {
  for (cv::Mat* image : {&output.rgb, &output.depth, &output.segmentation}) {
    if (image->u != nullptr && CV_XADD(&image->u->refcount, 0) != 1) return false;
  }
  return true;
}

}  // namespace

RenderOutput Render(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                    const CameraIntrinsics& intrinsics, const RenderRequest& request) {
  // Fresh images every frame would cost a few milliseconds of page faults for ~3 MB of new
  // memory, so recycle the buffers of an earlier frame once the caller has let go of them.
  for (RenderOutput& slot : context.impl_->output_pool) {
    if (Unshared(slot)) {
      RenderInto(context, scene, X_WC, intrinsics, request, &slot);
      return slot;  // shares the buffers until the caller drops them
    }
  }
  RenderOutput output;
  RenderInto(context, scene, X_WC, intrinsics, request, &output);
  return output;
}

void RenderInto(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                const CameraIntrinsics& intrinsics, const RenderRequest& request,
                RenderOutput* output) {
  if (output == nullptr) throw std::invalid_argument("RenderInto: output is null");
  ValidateIntrinsics(intrinsics);
  ValidateItems(scene);
  context.Resize(intrinsics.width, intrinsics.height);  // also makes it current
  OsmesaContext::Impl& im = *context.impl_;
  const int W = intrinsics.width, H = intrinsics.height;
  const size_t num_pixels = static_cast<size_t>(W) * H;

  // Fixed state shared by both passes.
  glViewport(0, 0, W, H);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_FOG);
  glDisable(GL_TEXTURE_2D);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDepthRange(0.0, 1.0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glFrontFace(GL_CW);  // P mirrors y; see GlProjection
  glCullFace(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d P = GlProjection(intrinsics);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  // GL's eye frame (x right, y up, z backward) is C rotated by pi about its x axis.
  Eigen::Matrix4d X_GlC = Eigen::Matrix4d::Identity();
  X_GlC(1, 1) = -1;
  X_GlC(2, 2) = -1;
  const Eigen::Matrix4d view = X_GlC * X_WC.inverse(Eigen::Isometry).matrix();
  glEnableClientState(GL_VERTEX_ARRAY);

  auto draw_items = [&](bool lit) {
    bool culling = false;
    glDisable(GL_CULL_FACE);
    for (const RenderItem& item : scene.items) {
      if (item.mesh->closed != culling) {
        culling = item.mesh->closed;
        if (culling) {
          glEnable(GL_CULL_FACE);
        } else {
          glDisable(GL_CULL_FACE);
        }
      }
      const Eigen::Matrix4d modelview = view * item.X_WM.matrix();
      glLoadMatrixd(modelview.data());
      if (lit) {
        glColor3f(item.rgb.x(), item.rgb.y(), item.rgb.z());
      } else {
        const uint32_t code = static_cast<uint32_t>(item.segmentation_id + 1);
        glColor4ub(code & 0xff, (code >> 8) & 0xff, (code >> 16) & 0xff, 255);
      }
      DrawMesh(*item.mesh, lit);
    }
    glDisable(GL_CULL_FACE);
  };

  // The passes: the lit colour pass when RGB is wanted (or depth alone), the flat segmentation
  // pass when segmentation is wanted. Depth comes from whichever pass runs first; both draw the
  // same geometry with the same transforms, so their depth buffers agree.
  const bool colour_pass = request.rgb || (request.depth && !request.segmentation);
  const bool seg_pass = request.segmentation;
  bool depth_read = false;

  if (colour_pass) {
    glClearColor(scene.background.x(), scene.background.y(), scene.background.z(), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_LIGHTING);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_NORMALIZE);
    const GLfloat ambient[] = {scene.ambient, scene.ambient, scene.ambient, 1.0f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_FALSE);
    const GLfloat black[] = {0, 0, 0, 1};
    // Key light, fixed in W: GL transforms a light position by the modelview current when it is
    // set, so set it under the view matrix. A directional light's "position" points to the light.
    glLoadMatrixd(view.data());
    const Eigen::Vector3d to_light_W = -scene.light_direction_W.normalized();
    const GLfloat key_position[] = {static_cast<GLfloat>(to_light_W.x()),
                                    static_cast<GLfloat>(to_light_W.y()),
                                    static_cast<GLfloat>(to_light_W.z()), 0.0f};
    const float k = scene.light_intensity;
    const GLfloat key_diffuse[] = {k, k, k, 1};
    const GLfloat key_specular[] = {0.6f * k, 0.6f * k, 0.6f * k, 1};
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, key_position);
    glLightfv(GL_LIGHT0, GL_AMBIENT, black);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, key_specular);
    // Headlight, fixed in the eye frame: points to +z_gl, i.e. shines along C's +z.
    glLoadIdentity();
    const GLfloat head_position[] = {0, 0, 1, 0};
    const float h = scene.headlight_intensity;
    const GLfloat head_diffuse[] = {h, h, h, 1};
    glEnable(GL_LIGHT1);
    glLightfv(GL_LIGHT1, GL_POSITION, head_position);
    glLightfv(GL_LIGHT1, GL_AMBIENT, black);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, head_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, black);
    // Materials: colour drives ambient + diffuse; a mild, fairly tight white highlight.
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    const GLfloat specular[] = {0.35f, 0.35f, 0.35f, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
    glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, black);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 40.0f);
    glEnableClientState(GL_NORMAL_ARRAY);

    draw_items(true);

    glDisableClientState(GL_NORMAL_ARRAY);
    glDisable(GL_COLOR_MATERIAL);
    glDisable(GL_LIGHTING);
    // RGBA is the renderbuffer's native layout (the fastest read); converted further below.
    // Depth goes straight into the output and is linearised in place.
    if (request.rgb) {
      im.colour_rgba.resize(num_pixels * 4);
      glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, im.colour_rgba.data());
    }
    if (request.depth) {
      CreateContinuous(&output->depth, H, W, CV_32FC1);
      glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, output->depth.ptr<float>());
      depth_read = true;
    }
  }

  if (seg_pass) {
    // Exact flat colours: no lighting, blending or dithering; id + 1 in the 24 RGB bits so that
    // the black clear colour decodes to -1.
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glShadeModel(GL_FLAT);
    draw_items(false);
    // Let the rasteriser threads work on this pass while this thread converts the first one.
    glFlush();
  }

  if (request.rgb) {
    const cv::Mat rgba(H, W, CV_8UC4, im.colour_rgba.data());
    cv::cvtColor(rgba, output->rgb, cv::COLOR_RGBA2BGR);
  }
  // Window depth d = (z_ndc + 1) / 2 inverts to z = f n / (n + (1 - d)(f - n)); written with
  // (1 - d), which is exact in float near the far plane, to avoid cancellation. d = 1 is the
  // cleared value: no geometry.
  auto linearise_depth = [&]() {
    const float n = static_cast<float>(intrinsics.near_m);
    const float f = static_cast<float>(intrinsics.far_m);
    Eigen::Map<Eigen::ArrayXf> d(output->depth.ptr<float>(), static_cast<Eigen::Index>(num_pixels));
    d = (d < 1.0f).select((f * n) / (n + (1.0f - d) * (f - n)), 0.0f);
  };
  if (depth_read) linearise_depth();

  if (seg_pass) {
    // Read the RGBA bytes straight into the int32 image and decode in place: each pixel's four
    // bytes are read before the same four bytes are overwritten with its id.
    static_assert(sizeof(int32_t) == 4, "one RGBA pixel per int32");
    CreateContinuous(&output->segmentation, H, W, CV_32SC1);
    int32_t* ids = output->segmentation.ptr<int32_t>();
    glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, ids);
    const uint8_t* bytes = reinterpret_cast<const uint8_t*>(ids);
    for (size_t i = 0; i < num_pixels; ++i) {
      const uint32_t code = static_cast<uint32_t>(bytes[4 * i]) |
                            (static_cast<uint32_t>(bytes[4 * i + 1]) << 8) |
                            (static_cast<uint32_t>(bytes[4 * i + 2]) << 16);
      ids[i] = static_cast<int32_t>(code) - 1;
    }
    if (request.depth && !depth_read) {
      CreateContinuous(&output->depth, H, W, CV_32FC1);
      glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, output->depth.ptr<float>());
      linearise_depth();
    }
  }

  glDisableClientState(GL_VERTEX_ARRAY);
  if (!request.rgb) output->rgb.release();
  if (!request.depth) output->depth.release();
  if (!request.segmentation) output->segmentation.release();
  ThrowOnGlError("Render");
}

// ------------------------------------------------------------------------------------------------
// Helpers

Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WEye, const Eigen::Vector3d& p_WTarget,
                         const Eigen::Vector3d& up_W) {
  const Eigen::Vector3d forward = p_WTarget - p_WEye;
  if (!(forward.norm() > 0)) throw std::invalid_argument("LookAt: eye and target coincide");
  const Eigen::Vector3d z_W = forward.normalized();
  const Eigen::Vector3d x_unnormalised = z_W.cross(up_W);
  if (!(x_unnormalised.norm() > 1e-9 * up_W.norm())) {
    throw std::invalid_argument("LookAt: view direction is parallel to up");
  }
  const Eigen::Vector3d x_W = x_unnormalised.normalized();
  const Eigen::Vector3d y_W = z_W.cross(x_W);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x_W;
  X_WC.linear().col(1) = y_W;
  X_WC.linear().col(2) = z_W;
  X_WC.translation() = p_WEye;
  return X_WC;
}

// WritePng, DepthToMillimetres16, WriteDepthPng and ColorizeSegmentation are in png_writer.cc.

}  // namespace kpam2::render
