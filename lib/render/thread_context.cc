#include "render/thread_context.h"

#include <memory>

namespace kpam2::render {

OsmesaContext& ThreadContext(int width, int height) {
  thread_local std::unique_ptr<OsmesaContext> context;
  if (!context) {
    context = std::make_unique<OsmesaContext>(width, height);
  } else {
    context->Resize(width, height);
  }
  return *context;
}

}  // namespace kpam2::render
