#include "render/renderer.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

// (Re)allocates `image` as a continuous rows × cols matrix of `type`, reusing its buffer if it
// already is one, so that glReadPixels can write straight into it.
void CreateContinuous(cv::Mat* image, int rows, int cols, int type) {
  if (!image->isContinuous()) image->release();
  image->create(rows, cols, type);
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

}  // namespace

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

struct OsmesaContext::Impl {
  OSMesaContext context = nullptr;
  int width = 0;
  int height = 0;
  std::string renderer_name;

  // OSMesa's window-system buffer: 1×1 when rendering goes to the framebuffer object below,
  // width × height in the fallback for drivers without framebuffer objects.
  std::vector<GLubyte> winsys_buffer;
  int winsys_width = 1;
  int winsys_height = 1;

  bool use_fbo = false;
  GLuint fbo = 0;
  GLuint color_rb = 0;
  GLuint depth_rb = 0;
  GLenum depth_format = GL_DEPTH_COMPONENT32F;
  PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
  PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
  PFNGLFRAMEBUFFERRENDERBUFFERPROC FramebufferRenderbuffer = nullptr;
  PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus = nullptr;
  PFNGLGENRENDERBUFFERSPROC GenRenderbuffers = nullptr;
  PFNGLBINDRENDERBUFFERPROC BindRenderbuffer = nullptr;
  PFNGLRENDERBUFFERSTORAGEPROC RenderbufferStorage = nullptr;

  // RenderPhoto's framebuffer (colour and packed depth-stencil, the stencil letting each shadow
  // pass darken a pixel once), made at its first use and sized for the supersampled image.
  GLuint photo_fbo = 0;
  GLuint photo_colour_rb = 0;
  GLuint photo_depth_stencil_rb = 0;
  int photo_width = 0;
  int photo_height = 0;
  std::vector<GLubyte> photo_rgba;
  std::vector<uint8_t> photo_scratch;  // SmoothEdges'

  // Binds RenderPhoto's framebuffer, (re)allocated for w × h. Context must be current.
  void BindPhotoFramebuffer(int w, int h) {
    if (!use_fbo) throw std::runtime_error("RenderPhoto: this OSMesa has no framebuffer objects");
    if (photo_fbo == 0) {
      GenFramebuffers(1, &photo_fbo);
      GenRenderbuffers(1, &photo_colour_rb);
      GenRenderbuffers(1, &photo_depth_stencil_rb);
      BindRenderbuffer(GL_RENDERBUFFER, photo_colour_rb);
      BindRenderbuffer(GL_RENDERBUFFER, photo_depth_stencil_rb);
      BindRenderbuffer(GL_RENDERBUFFER, 0);
      BindFramebuffer(GL_FRAMEBUFFER, photo_fbo);
      FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, photo_colour_rb);
      FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, photo_depth_stencil_rb);
      FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, photo_depth_stencil_rb);
    }
    BindFramebuffer(GL_FRAMEBUFFER, photo_fbo);
    if (w == photo_width && h == photo_height) return;
    BindRenderbuffer(GL_RENDERBUFFER, photo_colour_rb);
    RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    BindRenderbuffer(GL_RENDERBUFFER, photo_depth_stencil_rb);
    RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
    BindRenderbuffer(GL_RENDERBUFFER, 0);
    const GLenum status = CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      photo_width = photo_height = 0;
      throw std::runtime_error("RenderPhoto: framebuffer of " + std::to_string(w) + "x" + std::to_string(h) +
                               " incomplete (status " + std::to_string(status) + ")");
    }
    ThrowOnGlError("RenderPhoto: allocating the framebuffer");
    photo_width = w;
    photo_height = h;
  }

  // Images of earlier frames, recycled by Render once no caller holds them any more.
  std::array<RenderOutput, 2> output_pool;

  // Read-back scratch for the colour image, reused between frames.
  std::vector<GLubyte> colour_rgba;

  // Binds `context` with its window-system buffer on this thread. Caller holds OsmesaApiMutex.
  void MakeCurrentLocked() {
    if (!OSMesaMakeCurrent(context, winsys_buffer.data(), GL_UNSIGNED_BYTE, winsys_width,
                           winsys_height)) {
      throw std::runtime_error("OsmesaContext: OSMesaMakeCurrent failed");
    }
  }

  // Allocates the framebuffer storage for width × height. Context must be current.
  void AllocateFramebuffer(int w, int h) {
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
};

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
// RenderPhoto

namespace {

// The matrix that projects a point of W along the direction `d_W` (d_W.z() ≠ 0) onto the plane
// z = z0: p ↦ p − d (p_z − z0) / d_z.
Eigen::Matrix4d PlanarProjection(const Eigen::Vector3d& d_W, double z0) {
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S(0, 2) = -d_W.x() / d_W.z();
  S(0, 3) = d_W.x() * z0 / d_W.z();
  S(1, 2) = -d_W.y() / d_W.z();
  S(1, 3) = d_W.y() * z0 / d_W.z();
  S(2, 2) = 0;
  S(2, 3) = z0;
  return S;
}

void SetDirectionalLight(GLenum light, const Eigen::Vector3d& to_light_W, float diffuse, float specular) {
  const Eigen::Vector3d u = to_light_W.normalized();
  const GLfloat position[] = {static_cast<GLfloat>(u.x()), static_cast<GLfloat>(u.y()),
                              static_cast<GLfloat>(u.z()), 0.0f};
  const GLfloat black[] = {0, 0, 0, 1};
  const GLfloat d[] = {diffuse, diffuse, diffuse, 1};
  const GLfloat s[] = {specular, specular, specular, 1};
  glEnable(light);
  glLightfv(light, GL_POSITION, position);  // under the view matrix: fixed in W
  glLightfv(light, GL_AMBIENT, black);
  glLightfv(light, GL_DIFFUSE, d);
  glLightfv(light, GL_SPECULAR, s);
}


// Where the luminance in a pixel's 3 × 3 neighbourhood spans more than `threshold` (a silhouette
// or a crease, jagged at one sample per pixel), replaces the pixel of the CV_8UC3 `image` by the
// 3 × 3 binomial mean of its neighbourhood (of the unsmoothed image); border pixels stay.
// Written out rather than with OpenCV filters, whose thread pool costs more than the work on an
// image this small. `scratch` is reused between calls.
void SmoothEdges(int threshold, std::vector<uint8_t>* scratch, cv::Mat* image) {
  const int w = image->cols, h = image->rows;
  if (w < 3 || h < 3) return;
  const size_t n = static_cast<size_t>(w) * h;
  scratch->resize(3 * n + 6 * static_cast<size_t>(w));
  uint8_t* luma = scratch->data();
  uint8_t* row_min = luma + n;  // min and max over each pixel's row neighbours
  uint8_t* row_max = row_min + n;
  uint8_t* out_rows = row_max + n;  // two smoothed rows: the current one and the one before
  for (int r = 0; r < h; ++r) {
    const uint8_t* p = image->ptr<uint8_t>(r);
    uint8_t* y = luma + static_cast<size_t>(r) * w;
    for (int c = 0; c < w; ++c) y[c] = static_cast<uint8_t>((29 * p[3 * c] + 150 * p[3 * c + 1] + 77 * p[3 * c + 2]) >> 8);
    uint8_t* lo = row_min + static_cast<size_t>(r) * w;
    uint8_t* hi = row_max + static_cast<size_t>(r) * w;
    lo[0] = hi[0] = y[0];
    lo[w - 1] = hi[w - 1] = y[w - 1];
    for (int c = 1; c < w - 1; ++c) {
      lo[c] = std::min(y[c - 1], std::min(y[c], y[c + 1]));
      hi[c] = std::max(y[c - 1], std::max(y[c], y[c + 1]));
    }
  }
  // Smoothed row r goes back into the image once row r + 1 is done (which reads row r as it was).
  uint8_t* previous = out_rows;
  uint8_t* current = out_rows + 3 * static_cast<size_t>(w);
  for (int r = 1; r < h - 1; ++r) {
    const uint8_t* above = image->ptr<uint8_t>(r - 1);
    const uint8_t* here = image->ptr<uint8_t>(r);
    const uint8_t* below = image->ptr<uint8_t>(r + 1);
    std::memcpy(current, here, 3 * static_cast<size_t>(w));
    const size_t i0 = static_cast<size_t>(r) * w;
    for (int c = 1; c < w - 1; ++c) {
      const size_t i = i0 + c;
      const int lo = std::min(row_min[i - w], std::min(row_min[i], row_min[i + w]));
      const int hi = std::max(row_max[i - w], std::max(row_max[i], row_max[i + w]));
      if (hi - lo <= threshold) continue;
      for (int ch = 0; ch < 3; ++ch) {
        const int k = 3 * c + ch;
        const int sum = above[k - 3] + 2 * above[k] + above[k + 3] + 2 * (here[k - 3] + 2 * here[k] + here[k + 3]) +
                        below[k - 3] + 2 * below[k] + below[k + 3];
        current[k] = static_cast<uint8_t>((sum + 8) >> 4);
      }
    }
    if (r > 1) std::memcpy(image->ptr<uint8_t>(r - 1), previous, 3 * static_cast<size_t>(w));
    std::swap(previous, current);
  }
  std::memcpy(image->ptr<uint8_t>(h - 2), previous, 3 * static_cast<size_t>(w));
}

}  // namespace

cv::Mat RenderPhoto(OsmesaContext& context, const Scene& scene, const Eigen::Isometry3d& X_WC,
                    const CameraIntrinsics& intrinsics, const PhotoStyle& style) {
  ValidateIntrinsics(intrinsics);
  ValidateItems(scene);
  if (!(style.supersample >= 1 && style.supersample <= 4)) {
    throw std::invalid_argument("RenderPhoto: supersample must be in [1, 4], got " +
                                std::to_string(style.supersample));
  }
  // The supersampled camera, sx × sy times the size: pixel (i, j) of the final image covers the
  // pixels whose centres lie within it, so u_s + 0.5 = sx (u + 0.5).
  const int w = intrinsics.width, h = intrinsics.height;
  CameraIntrinsics k = intrinsics;
  k.width = static_cast<int>(std::lround(w * style.supersample));
  k.height = static_cast<int>(std::lround(h * style.supersample));
  const double sx = static_cast<double>(k.width) / w, sy = static_cast<double>(k.height) / h;
  k.fx *= sx;
  k.fy *= sy;
  k.cx = (intrinsics.cx + 0.5) * sx - 0.5;
  k.cy = (intrinsics.cy + 0.5) * sy - 0.5;
  const int W = k.width, H = k.height;

  context.MakeCurrent();
  OsmesaContext::Impl& im = *context.impl_;
  im.BindPhotoFramebuffer(W, H);
  glViewport(0, 0, W, H);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_FOG);
  glDisable(GL_TEXTURE_2D);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDepthRange(0.0, 1.0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glStencilMask(0xff);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_DEPTH_TEST);
  glFrontFace(GL_CW);  // P mirrors y; see GlProjection
  glCullFace(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glClearColor(0, 0, 0, 1);
  glClearStencil(0xff);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  glEnable(GL_DEPTH_TEST);
  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d P = GlProjection(k);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  Eigen::Matrix4d X_GlC = Eigen::Matrix4d::Identity();
  X_GlC(1, 1) = -1;
  X_GlC(2, 2) = -1;
  const Eigen::Matrix4d view = X_GlC * X_WC.inverse(Eigen::Isometry).matrix();

  // The camera's horizontal frame: behind (opposite the view, horizontally), left, up.
  const Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d forward_W = X_WC.linear().col(2);
  forward_W.z() = 0;
  if (forward_W.norm() < 1e-6) {  // looking straight down or up: forward is the image's up
    forward_W = -X_WC.linear().col(1);
    forward_W.z() = 0;
  }
  if (forward_W.norm() < 1e-9) forward_W = Eigen::Vector3d::UnitX();
  forward_W.normalize();
  const Eigen::Vector3d left_W = up_W.cross(forward_W);
  const auto from_camera = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(v.x() * left_W - v.y() * forward_W + v.z() * up_W);
  };
  const Eigen::Vector3d to_key_W = from_camera(style.key_from).normalized();

  glEnable(GL_LIGHTING);
  glEnable(GL_NORMALIZE);
  const GLfloat ambient[] = {style.ambient, style.ambient, style.ambient, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
  glLoadMatrixd(view.data());
  SetDirectionalLight(GL_LIGHT0, to_key_W, style.key_intensity, style.key_intensity);
  SetDirectionalLight(GL_LIGHT1, from_camera(style.fill_from), style.fill_intensity, 0.0f);
  SetDirectionalLight(GL_LIGHT2, from_camera(style.rim_from), style.rim_intensity, style.rim_intensity);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat black[] = {0, 0, 0, 1};
  glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, black);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  const bool shadows = style.shadows && to_key_W.z() > 1e-3 && style.shadow_strength > 0;
  bool culling = false;
  for (const RenderItem& item : scene.items) {
    if (item.mesh->closed != culling) {
      culling = item.mesh->closed;
      if (culling) {
        glEnable(GL_CULL_FACE);
      } else {
        glDisable(GL_CULL_FACE);
      }
    }
    const float sp = std::clamp(item.specular, 0.0f, 1.0f);
    const GLfloat specular[] = {sp, sp, sp, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, std::clamp(item.shininess, 0.0f, 128.0f));
    const Eigen::Matrix4d modelview = view * item.X_WM.matrix();
    glLoadMatrixd(modelview.data());
    glColor4f(item.rgb.x(), item.rgb.y(), item.rgb.z(), 1.0f);
    DrawMesh(*item.mesh, true);
  }
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisable(GL_COLOR_MATERIAL);
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);

  // Drop shadows, soft: for each of `samples` light directions spread over the key light's disc,
  // the casters flattened onto the shadow plane multiply the alpha of the pixels seen in the plane
  // by (1 − strength)^(1/samples), each pixel at most once per direction (stencil bit i, cleared
  // when hit in pass i), so that overlapping casters do not darken twice. The colours are
  // multiplied by their alpha below, after downsampling.
  if (shadows) {
    // Which items cast: not the receivers, and only those reaching below shadow_max_height_m.
    std::vector<bool> casts(scene.items.size(), false);
    for (size_t i = 0; i < scene.items.size(); ++i) {
      const RenderItem& item = scene.items[i];
      if (item.shadow_receiver || !item.casts_shadow) continue;
      const Eigen::RowVector3f z_row = item.X_WM.linear().row(2).cast<float>();
      const float z0 = static_cast<float>(item.X_WM.translation().z() - style.shadow_z_W);
      const float limit = static_cast<float>(style.shadow_max_height_m);
      for (const Eigen::Vector3f& p_MV : item.mesh->vertices) {
        if (z_row.dot(p_MV) + z0 < limit) {
          casts[i] = true;
          break;
        }
      }
    }
    const int samples = std::clamp(style.shadow_samples, 1, 8);
    const Eigen::Vector3d a_W = to_key_W.unitOrthogonal(), b_W = to_key_W.cross(a_W);
    const float strength = std::clamp(style.shadow_strength, 0.0f, 0.999f);
    // Only where the visible surface lies in the shadow plane (or behind it): the flattened
    // casters are drawn at the plane, pulled slightly towards the camera, against the depth
    // buffer, which they leave as it is.
    glDepthMask(GL_FALSE);
    glDepthFunc(GL_LEQUAL);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-2.0f, -4.0f);
    glClear(GL_STENCIL_BUFFER_BIT);  // cleared to 0xff: every pass's bit set
    glEnable(GL_STENCIL_TEST);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ZERO, GL_SRC_ALPHA);
    glColor4f(0, 0, 0, std::pow(1.0f - strength, 1.0f / samples));
    glStencilOp(GL_KEEP, GL_KEEP, GL_ZERO);
    for (int i = 0; i < samples; ++i) {
      // A Vogel spiral over the disc of angular radius shadow_softness_rad.
      const double r = style.shadow_softness_rad * std::sqrt((i + 0.5) / samples);
      const double phi = 2.399963229728653 * i;
      const Eigen::Vector3d to_light_W = (to_key_W + r * (std::cos(phi) * a_W + std::sin(phi) * b_W)).normalized();
      const Eigen::Matrix4d S = PlanarProjection(-to_light_W, style.shadow_z_W);
      const GLuint bit = 1u << i;
      glStencilMask(bit);
      glStencilFunc(GL_EQUAL, 0xff, bit);
      for (const RenderItem& item : scene.items) {
        if (!casts[&item - scene.items.data()]) continue;
        // Of a closed mesh, the faces turned towards the light cover its shadow once; flattened,
        // they still face the camera above the plane, while the others turn over and are culled.
        if (item.mesh->closed) {
          glEnable(GL_CULL_FACE);
        } else {
          glDisable(GL_CULL_FACE);
        }
        const Eigen::Matrix4d modelview = view * S * item.X_WM.matrix();
        glLoadMatrixd(modelview.data());
        DrawMesh(*item.mesh, false);
      }
      glDisable(GL_CULL_FACE);
    }
    glStencilMask(0xff);
    glDisable(GL_BLEND);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
  }
  glDisable(GL_STENCIL_TEST);
  glDisableClientState(GL_VERTEX_ARRAY);

  // The backdrop, last, where nothing else was drawn (depth still cleared, 1): a full-screen quad
  // just in front of the far plane, in the lit pass's depth state (one shader variant fewer for
  // llvmpipe to compile). Window row 0 is image row 0 (the top), and with identity matrices
  // y_ndc = −1 lands on it.
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);
  glShadeModel(GL_SMOOTH);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glBegin(GL_QUADS);
  glColor4f(style.backdrop_top.x(), style.backdrop_top.y(), style.backdrop_top.z(), 1.0f);
  const float z_far = 1.0f - 1e-5f;  // window depth 1 − 5e-6: in front of the cleared 1
  glVertex3f(-1, -1, z_far);
  glVertex3f(1, -1, z_far);
  glColor4f(style.backdrop_bottom.x(), style.backdrop_bottom.y(), style.backdrop_bottom.z(), 1.0f);
  glVertex3f(1, 1, z_far);
  glVertex3f(-1, 1, z_far);
  glEnd();
  // Leave the state Render does not set as Render expects it.
  glDisable(GL_LIGHT2);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_FALSE);

  im.photo_rgba.resize(static_cast<size_t>(W) * H * 4);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, im.photo_rgba.data());
  ThrowOnGlError("RenderPhoto");

  const cv::Mat big(H, W, CV_8UC4, im.photo_rgba.data());
  cv::Mat small;
  if (W == w && H == h) {
    small = big;
  } else {
    cv::resize(big, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  }
  // Vignetting, gain 1 − vignette · r² with r = 1 at the corners, times the shadows' alpha, in
  // fixed point without divisions (gains ≤ 1, so no channel overflows): the vignette in units of
  // 2^-8, alpha / 255 as alpha · 257 / 2^16.
  std::vector<uint32_t> col_gain(w);
  const float vignette = std::clamp(style.vignette, 0.0f, 1.0f);
  for (int c = 0; c < w; ++c) {
    const float x = (c - 0.5f * (w - 1)) / (0.5f * w);
    col_gain[c] = static_cast<uint32_t>(std::lround(256.0f * (1.0f - vignette * 0.5f * x * x)));
  }
  std::vector<uint32_t> gain(w);
  cv::Mat bgr(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    const float y = (r - 0.5f * (h - 1)) / (0.5f * h);
    const uint32_t row_gain = static_cast<uint32_t>(std::lround(256.0f * (1.0f - vignette * 0.5f * y * y)));
    const uint8_t* src = small.ptr<uint8_t>(r);
    uint8_t* dst = bgr.ptr<uint8_t>(r);
    for (int c = 0; c < w; ++c) {
      const uint32_t vignette_gain = (row_gain * col_gain[c] + 128) >> 8;  // ≤ 256
      gain[c] = shadows ? (vignette_gain * src[4 * c + 3] * 257u) >> 16 : vignette_gain;
    }
    for (int c = 0; c < w; ++c) {
      dst[3 * c + 0] = static_cast<uint8_t>((src[4 * c + 2] * gain[c] + 128) >> 8);  // RGBA → BGR
      dst[3 * c + 1] = static_cast<uint8_t>((src[4 * c + 1] * gain[c] + 128) >> 8);
      dst[3 * c + 2] = static_cast<uint8_t>((src[4 * c + 0] * gain[c] + 128) >> 8);
    }
  }
  if (style.edge_smoothing) SmoothEdges(style.edge_threshold, &im.photo_scratch, &bgr);
  return bgr;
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

// WritePng is in png_writer.cc, beside its asynchronous form.

cv::Mat DepthToMillimetres16(const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1) {
    throw std::invalid_argument("DepthToMillimetres16: depth image must be CV_32FC1");
  }
  cv::Mat mm(depth_m.rows, depth_m.cols, CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* src = depth_m.ptr<float>(r);
    uint16_t* dst = mm.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float millimetres = src[c] * 1000.0f;
      // Written so that NaN fails the test and becomes 0.
      dst[c] = (millimetres > 0.0f && millimetres <= 65535.0f)
                   ? static_cast<uint16_t>(std::lround(millimetres))
                   : uint16_t{0};
    }
  }
  return mm;
}

void WriteDepthPng(const cv::Mat& depth_m, const std::string& path) {
  WritePng(DepthToMillimetres16(depth_m), path);
}

cv::Mat ColorizeSegmentation(const cv::Mat& segmentation) {
  if (segmentation.type() != CV_32SC1) {
    throw std::invalid_argument("ColorizeSegmentation: segmentation image must be CV_32SC1");
  }
  // Hue steps by the golden ratio so that consecutive ids differ strongly; value alternates.
  auto colour_of = [](int id) {
    const double hue = std::fmod(id * 0.6180339887498949, 1.0) * 6.0;  // sector in [0, 6)
    const double s = 0.85;
    const double v = (id % 2 == 0) ? 0.95 : 0.75;
    const int sector = static_cast<int>(hue);
    const double frac = hue - sector;
    const double p = v * (1 - s), q = v * (1 - s * frac), t = v * (1 - s * (1 - frac));
    double r = v, g = t, b = p;
    switch (sector) {
      case 0: r = v; g = t; b = p; break;
      case 1: r = q; g = v; b = p; break;
      case 2: r = p; g = v; b = t; break;
      case 3: r = p; g = q; b = v; break;
      case 4: r = t; g = p; b = v; break;
      default: r = v; g = p; b = q; break;
    }
    return cv::Vec3b(static_cast<uchar>(std::lround(b * 255)),
                     static_cast<uchar>(std::lround(g * 255)),
                     static_cast<uchar>(std::lround(r * 255)));
  };
  cv::Mat bgr(segmentation.rows, segmentation.cols, CV_8UC3);
  int last_id = -1;
  cv::Vec3b last_colour(0, 0, 0);
  for (int r = 0; r < segmentation.rows; ++r) {
    const int32_t* src = segmentation.ptr<int32_t>(r);
    cv::Vec3b* dst = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < segmentation.cols; ++c) {
      const int id = src[c];
      if (id < 0) {
        dst[c] = cv::Vec3b(0, 0, 0);
        continue;
      }
      if (id != last_id) {
        last_id = id;
        last_colour = colour_of(id);
      }
      dst[c] = last_colour;
    }
  }
  return bgr;
}

}  // namespace kpam2::render
