// The backends behind CreateGlContext (private to sim/render).
#pragma once

#include <memory>

#include "silbench/sim/render/gl_context.h"

namespace silbench::sim::render {

std::unique_ptr<GlContext> CreateOsMesaContext();
// The EGL device platform's GPU when there is one (SILBENCH_EGL_DEVICE=N picks the N-th device the
// platform lists), otherwise Mesa's surfaceless platform (llvmpipe).
std::unique_ptr<GlContext> CreateEglContext();

}  // namespace silbench::sim::render
