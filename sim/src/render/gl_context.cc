#include "silbench/sim/render/gl_context.h"

#include <stdexcept>

#include "gl_backends.h"

namespace silbench::sim::render {

std::string_view GlBackendName(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto:
      return "auto";
    case GlBackend::kOsMesa:
      return "osmesa";
    case GlBackend::kEgl:
      return "egl";
  }
  return "?";
}

bool ParseGlBackend(std::string_view word, GlBackend* backend) {
  for (GlBackend b : {GlBackend::kAuto, GlBackend::kOsMesa, GlBackend::kEgl}) {
    if (word == GlBackendName(b)) {
      *backend = b;
      return true;
    }
  }
  return false;
}

std::unique_ptr<GlContext> CreateGlContext(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto:
      return EglGpuAvailable() ? CreateEglContext() : CreateOsMesaContext();
    case GlBackend::kOsMesa:
      return CreateOsMesaContext();
    case GlBackend::kEgl:
      return CreateEglContext();
  }
  throw std::runtime_error("unknown GL backend");
}

}  // namespace silbench::sim::render
