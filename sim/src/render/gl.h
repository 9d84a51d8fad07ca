// The one place GL headers are included (private to sim/render).
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/osmesa.h>  // includes GL/gl.h
#include <GL/glext.h>
