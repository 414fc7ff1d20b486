// The one rendering context of each thread, for code that renders now and then on whatever
// thread it runs on (the trial workers' depth views and keyframes).
#pragma once

#include "render/renderer.h"

namespace kpam2::render {

/// The calling thread's OsmesaContext: made (width × height) at the first call on the thread and
/// kept until the thread ends, since making a context costs more than a frame; later calls resize
/// its framebuffer to width × height (reallocated only when the size differs, as Render does for
/// its intrinsics). A resize changes no pixel of what is rendered afterwards: every frame clears
/// all it reads back, and RenderPhoto uses a framebuffer of its own. The reference stays valid
/// until the thread ends and must be used on this thread only. Throws as OsmesaContext's
/// constructor and Resize do.
OsmesaContext& ThreadContext(int width, int height);

}  // namespace kpam2::render
