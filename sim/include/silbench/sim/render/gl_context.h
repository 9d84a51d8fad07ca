// An offscreen OpenGL 3.3+ core context, behind a small interface so the backend can change
// (OSMesa today; EGL surfaceless is the alternative since Mesa 25.1 removed OSMesa).
// Rendering always goes to framebuffer objects, so the context needs no drawable of its own size.
#pragma once

#include <memory>
#include <string>

namespace silbench::sim::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on the calling thread.
  virtual void MakeCurrent() = 0;
  // "backend: GL_RENDERER, GL_VERSION", for reports.
  virtual std::string Description() const = 0;
};

enum class GlBackend { kOsMesa };

// Creates a context; throws std::runtime_error with the backend's reason when it cannot.
std::unique_ptr<GlContext> CreateGlContext(GlBackend backend = GlBackend::kOsMesa);

}  // namespace silbench::sim::render
