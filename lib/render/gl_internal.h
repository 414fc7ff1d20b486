// Internal to kpam2_render: what renderer.cc (the context, Render) and photo.cc (RenderPhoto)
// share, namely the definition of OsmesaContext::Impl (the GL state) and the GL helpers.
#pragma once

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "render/mesh.h"
#include "render/renderer.h"

namespace kpam2::render {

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

  // Binds RenderPhoto's framebuffer, (re)allocated for w × h. Context must be current. In photo.cc.
  void BindPhotoFramebuffer(int w, int h);

  // Images of earlier frames, recycled by Render once no caller holds them any more.
  std::array<RenderOutput, 2> output_pool;

  // Read-back scratch for the colour image, reused between frames.
  std::vector<GLubyte> colour_rgba;

  // Binds `context` with its window-system buffer on this thread. Caller holds OsmesaApiMutex.
  void MakeCurrentLocked();

  // Allocates the framebuffer storage for width × height. Context must be current.
  void AllocateFramebuffer(int w, int h);
};

namespace internal {

// Throws std::runtime_error("`where`: <GL error>") if GL has recorded an error, clearing them all.
void ThrowOnGlError(const char* where);
// The GL projection matrix of the camera `k` (OpenCV convention; defined with its derivation).
Eigen::Matrix4d GlProjection(const CameraIntrinsics& k);
// Throw std::invalid_argument, as Render documents, on bad intrinsics or scene items.
void ValidateIntrinsics(const CameraIntrinsics& k);
void ValidateItems(const Scene& scene);
// Draws `mesh` from the enabled client arrays (vertices, and normals if `with_normals`).
void DrawMesh(const TriangleMesh& mesh, bool with_normals);

}  // namespace internal
}  // namespace kpam2::render
