// What the renderer's GL passes share: shader programs compiled and linked through a context's
// entry points (GlApi), and Eigen matrices handed to GL as GLM's (column-major floats).
// Inputs: GLSL sources; outputs: a program handle (std::runtime_error with the compiler's log when
// a shader does not compile or the program does not link). The context must be current.
// Private to sim/render.
#pragma once

#include <Eigen/Core>
#include <cstdlib>
#include <glm/glm.hpp>
#include <stdexcept>
#include <string>

#include "gl_api.h"

namespace silbench::sim::render {

inline GLuint CompileShader(const GlApi& gl, GLenum type, const char* src) {
  GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    gl.GetShaderInfoLog(s, sizeof(log), nullptr, log);
    // The log names lines as "0:N(col)": quote the line it names.
    std::string message = std::string("GL shader compile failed: ") + log;
    const std::string text(log), source(src);
    const std::size_t colon = text.find("0:");
    if (colon != std::string::npos) {
      const int line = std::atoi(text.c_str() + colon + 2);
      std::size_t begin = 0;
      for (int i = 1; i < line && begin != std::string::npos; ++i) {
        begin = source.find('\n', begin);
        if (begin != std::string::npos) ++begin;
      }
      if (begin != std::string::npos) {
        message += " (line " + std::to_string(line) + ": " +
                   source.substr(begin, source.find('\n', begin) - begin) + ")";
      }
    }
    throw std::runtime_error(message);
  }
  return s;
}

inline glm::mat4 ToGlm(const Eigen::Matrix4d& m) {
  glm::mat4 g(1.0f);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) g[c][r] = static_cast<float>(m(r, c));
  return g;
}

inline GLuint LinkProgram(const GlApi& gl, const char* vertex, const char* fragment) {
  const GLuint vs = CompileShader(gl, GL_VERTEX_SHADER, vertex);
  const GLuint fs = CompileShader(gl, GL_FRAGMENT_SHADER, fragment);
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("GL program link failed");
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  return program;
}

}  // namespace silbench::sim::render
