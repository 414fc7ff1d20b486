#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "render/gl_internal.h"

namespace kpam2::render {

using internal::DrawMesh;
using internal::GlProjection;
using internal::ThrowOnGlError;
using internal::ValidateIntrinsics;
using internal::ValidateItems;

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

void OsmesaContext::Impl::BindPhotoFramebuffer(int w, int h) {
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

}  // namespace kpam2::render
