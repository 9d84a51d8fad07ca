// The renderer's two lighting programs (private to sim/render): per vertex (Lambert, Gouraud)
// for everything but relief and gloss, and per pixel for primitives with a height map or a
// highlight (gpu_asset.h's per_pixel); each with the locations of its uniforms. The context
// must be current.
#pragma once

#include <cstddef>
#include <cstdint>

#include "gl_api.h"
#include "gl_program.h"

namespace silbench::sim::render {

// A linked program and the locations of its uniforms (-1 where it has none).
struct ProgramSlots {
  GLuint id = 0;
  GLint vp = -1, has_tex = -1, tex = -1, sun = -1, sun_color = -1, ambient = -1, eye = -1,
        has_relief = -1, relief = -1, relief_height = -1, specular = -1, shininess = -1;

  ProgramSlots() = default;
  ProgramSlots(const GlApi& gl, const char* vertex, const char* fragment)
      : id(LinkProgram(gl, vertex, fragment)) {
    const auto at = [&](const char* name) { return gl.GetUniformLocation(id, name); };
    vp = at("u_view_projection");
    has_tex = at("u_has_texture");
    tex = at("u_texture");
    sun = at("u_to_sun_W");
    sun_color = at("u_sun_color");
    ambient = at("u_ambient");
    eye = at("u_eye_W");
    has_relief = at("u_has_relief");
    relief = at("u_relief");
    relief_height = at("u_relief_height");
    specular = at("u_specular");
    shininess = at("u_shininess");
  }
};

// One item's per-instance attributes (locations 3-12 of both programs): its model matrix and
// normal matrix (column-major), its colour (the primitive's base colour times the item's), its
// texture scale and offset, and its instance id.
struct InstanceData {
  float model[16];
  float normal_matrix[9];
  float base_color[4];
  float uv[4];  // scale x, y; offset x, y
  std::uint32_t id;
};
static_assert(sizeof(InstanceData) == 34 * 4, "InstanceData is packed");

// Points the bound vertex array's per-instance attributes at `buffer` from instance `first` on
// (the attributes must have been enabled with a divisor of 1: EnableInstanceAttributes).
void PointInstanceAttributes(const GlApi& gl, GLuint buffer, std::size_t first);
// Enables the bound vertex array's per-instance attributes, one value per instance.
void EnableInstanceAttributes(const GlApi& gl);

ProgramSlots PlainProgram(const GlApi& gl);
ProgramSlots ReliefProgram(const GlApi& gl);

}  // namespace silbench::sim::render
