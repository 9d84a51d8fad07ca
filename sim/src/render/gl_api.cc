#include "gl_api.h"

#include <stdexcept>
#include <string>

#include "silbench/sim/render/gl_context.h"

namespace silbench::sim::render {

GlApi LoadGlApi(const GlContext& context) {
  GlApi api;
#define SILBENCH_GL_LOAD(type, name)                                              \
  api.name = reinterpret_cast<type>(context.ProcAddress("gl" #name));             \
  if (api.name == nullptr) {                                                      \
    throw std::runtime_error(context.BackendName() +                              \
                             ": the OpenGL function gl" #name                     \
                             " is missing (the renderer needs OpenGL 3.3 core)"); \
  }
  SILBENCH_GL_FUNCTIONS(SILBENCH_GL_LOAD)
#undef SILBENCH_GL_LOAD
  return api;
}

}  // namespace silbench::sim::render
