// The one place GL headers are included (private to sim/render).
#pragma once

// clang-format off: the order matters (osmesa.h brings GL/gl.h, which glext.h needs first).
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/osmesa.h>
#include <GL/glext.h>
// clang-format on
