#include "lit_programs.h"

#include <string>

namespace silbench::sim::render {
namespace {

// Both vertex shaders' inputs: the vertex's, then the item's as an instance (InstanceData).
constexpr const char* kVertexInputs = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in mat4 i_model;
layout(location = 7) in mat3 i_normal_matrix;
layout(location = 10) in vec4 i_base_color;
layout(location = 11) in vec4 i_uv;
layout(location = 12) in uint i_id;
)";

// Lambert lighting per vertex (Gouraud): exact for the flat boxes, and the 32-sided tubes shade
// smoothly; it halves llvmpipe's per-pixel cost compared with per-fragment lighting.
// Each item is an instance: its model and normal matrices, colour, texture placement and id
// come as per-instance attributes (InstanceData), so a run of items of one asset is one draw.
constexpr const char* kVertexShader = R"(
uniform mat4 u_view_projection;
uniform vec3 u_to_sun_W;
uniform vec3 u_sun_color;
uniform vec3 u_ambient;
out vec3 v_color;
out vec2 v_uv;
flat out uint v_id;
void main() {
  gl_Position = u_view_projection * (i_model * vec4(a_position, 1.0));
  vec3 n = normalize(i_normal_matrix * a_normal);
  float lambert = max(dot(n, u_to_sun_W), 0.0);
  v_color = i_base_color.rgb * (u_ambient + u_sun_color * lambert);
  v_uv = a_uv * i_uv.xy + i_uv.zw;
  v_id = i_id;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_color;
in vec2 v_uv;
flat in uint v_id;
uniform int u_has_texture;
uniform sampler2D u_texture;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_id;
void main() {
  vec3 c = v_color;
  if (u_has_texture != 0) c *= texture(u_texture, v_uv).rgb;
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
  o_id = v_id;
}
)";

// Per-pixel lighting for primitives with relief or gloss (the litchi's skin): the height map
// bends the normal by the screen-space derivatives of the surface and of its height (bump mapping
// without tangents, after Mikkelsen 2010), in the asset frame, before the normal matrix takes it
// to the world; the sun adds a Blinn-Phong highlight where it lights the surface.
constexpr const char* kReliefVertexShader = R"(
uniform mat4 u_view_projection;
out vec3 v_p;
out vec3 v_n;
out vec3 v_pw;
out vec2 v_uv;
flat out mat3 v_normal_matrix;
flat out vec4 v_base_color;
flat out uint v_id;
void main() {
  vec4 pw = i_model * vec4(a_position, 1.0);
  gl_Position = u_view_projection * pw;
  v_p = a_position;
  v_n = a_normal;
  v_pw = pw.xyz;
  v_uv = a_uv * i_uv.xy + i_uv.zw;
  v_normal_matrix = i_normal_matrix;
  v_base_color = i_base_color;
  v_id = i_id;
}
)";

constexpr const char* kReliefFragmentShader = R"(#version 330 core
in vec3 v_p;
in vec3 v_n;
in vec3 v_pw;
in vec2 v_uv;
flat in mat3 v_normal_matrix;
flat in vec4 v_base_color;
flat in uint v_id;
uniform vec3 u_to_sun_W;
uniform vec3 u_sun_color;
uniform vec3 u_ambient;
uniform vec3 u_eye_W;
uniform int u_has_texture;
uniform sampler2D u_texture;
uniform int u_has_relief;
uniform sampler2D u_relief;
uniform float u_relief_height;
uniform float u_specular;
uniform float u_shininess;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_id;
void main() {
  vec3 n = normalize(v_n);
  if (u_has_relief != 0) {
    float h = texture(u_relief, v_uv).r * u_relief_height;
    vec3 dpdx = dFdx(v_p), dpdy = dFdy(v_p);
    vec3 r1 = cross(dpdy, n), r2 = cross(n, dpdx);
    float det = dot(dpdx, r1);
    vec3 grad = sign(det) * (dFdx(h) * r1 + dFdy(h) * r2);
    vec3 bent = abs(det) * n - grad;
    if (dot(bent, bent) > 0.0) n = normalize(bent);
  }
  vec3 nw = normalize(v_normal_matrix * n);
  float lambert = max(dot(nw, u_to_sun_W), 0.0);
  vec3 c = v_base_color.rgb * (u_ambient + u_sun_color * lambert);
  if (u_has_texture != 0) c *= texture(u_texture, v_uv).rgb;
  if (lambert > 0.0 && u_specular > 0.0) {
    vec3 half_vector = normalize(normalize(u_eye_W - v_pw) + u_to_sun_W);
    c += u_specular * u_sun_color * pow(max(dot(nw, half_vector), 0.0), u_shininess);
  }
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
  o_id = v_id;
}
)";

}  // namespace

void EnableInstanceAttributes(const GlApi& gl) {
  for (GLuint loc = 3; loc <= 12; ++loc) {
    gl.EnableVertexAttribArray(loc);
    gl.VertexAttribDivisor(loc, 1);
  }
}

void PointInstanceAttributes(const GlApi& gl, GLuint buffer, std::size_t first) {
  gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
  const GLsizei stride = sizeof(InstanceData);
  const std::size_t base = first * sizeof(InstanceData);
  const auto at = [&](std::size_t offset) { return reinterpret_cast<void*>(base + offset); };
  for (GLuint c = 0; c < 4; ++c) {  // the model matrix's columns
    gl.VertexAttribPointer(3 + c, 4, GL_FLOAT, GL_FALSE, stride,
                           at(offsetof(InstanceData, model) + 16 * c));
  }
  for (GLuint c = 0; c < 3; ++c) {  // the normal matrix's columns
    gl.VertexAttribPointer(7 + c, 3, GL_FLOAT, GL_FALSE, stride,
                           at(offsetof(InstanceData, normal_matrix) + 12 * c));
  }
  gl.VertexAttribPointer(10, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(InstanceData, base_color)));
  gl.VertexAttribPointer(11, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(InstanceData, uv)));
  gl.VertexAttribIPointer(12, 1, GL_UNSIGNED_INT, stride, at(offsetof(InstanceData, id)));
}

ProgramSlots PlainProgram(const GlApi& gl) {
  return ProgramSlots(gl, (std::string(kVertexInputs) + kVertexShader).c_str(), kFragmentShader);
}

ProgramSlots ReliefProgram(const GlApi& gl) {
  return ProgramSlots(gl, (std::string(kVertexInputs) + kReliefVertexShader).c_str(),
                      kReliefFragmentShader);
}

}  // namespace silbench::sim::render
