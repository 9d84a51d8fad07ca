// An offscreen OpenGL 3.3+ core context, behind a small interface so the backend can change:
// OSMesa (Mesa's software rasteriser llvmpipe, in this process), or EGL without a window — the
// device platform on a GPU (NVIDIA's or Mesa's driver), Mesa's surfaceless platform (llvmpipe)
// where there is none. Mesa 25.1 removed OSMesa; EGL is the path that stays.
// Rendering always goes to framebuffer objects, so the context needs no drawable of its own size.
// The renderer calls OpenGL only through the entry points ProcAddress gives (one backend's
// pointers never reach another's context).
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace silbench::sim::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on the calling thread.
  virtual void MakeCurrent() = 0;
  // The backend's entry point for an OpenGL function ("glDrawElements"); null when it has none.
  virtual void* ProcAddress(const char* name) const = 0;
  // "osmesa" or "egl (device N)" / "egl (surfaceless)", for errors.
  virtual std::string BackendName() const = 0;
  // "backend: GL_RENDERER, GL_VERSION", for reports.
  virtual std::string Description() const = 0;
};

// kAuto: EGL on a GPU when the EGL device platform lists one, otherwise OSMesa (so a machine
// without a GPU renders exactly as it always has).
enum class GlBackend { kAuto, kOsMesa, kEgl };

// "auto", "osmesa", "egl".
std::string_view GlBackendName(GlBackend backend);
// The backend named by a word; false for any other word.
bool ParseGlBackend(std::string_view word, GlBackend* backend);

// Creates a context; throws std::runtime_error with the backend's reason when it cannot.
std::unique_ptr<GlContext> CreateGlContext(GlBackend backend = GlBackend::kAuto);

// Whether the EGL device platform lists a GPU (a device that is not Mesa's software one).
bool EglGpuAvailable();

}  // namespace silbench::sim::render
