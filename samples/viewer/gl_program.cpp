#include "gl_program.h"

#include <vector>

namespace romface_viewer {
namespace {

std::string info_log(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  else glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(length > 1 ? length : 1), '\0');
  if (is_program) glGetProgramInfoLog(object, length, nullptr, log.data());
  else glGetShaderInfoLog(object, length, nullptr, log.data());
  return std::string(log.data());
}

GLuint compile(const char* name, GLenum stage, const char* source, std::string& error) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    error = std::string(name) + (stage == GL_VERTEX_SHADER ? " vertex" : " fragment") +
            " shader does not compile: " + info_log(shader, false);
    glDeleteShader(shader);
    return 0;
  }
  return shader;
}

}  // namespace

GLuint build_gl_program(const char* name, const char* vertex_source, const char* fragment_source,
                        std::string& error) {
  const GLuint vertex = compile(name, GL_VERTEX_SHADER, vertex_source, error);
  if (!vertex) return 0;
  const GLuint fragment = compile(name, GL_FRAGMENT_SHADER, fragment_source, error);
  if (!fragment) {
    glDeleteShader(vertex);
    return 0;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    error = std::string(name) + " program does not link: " + info_log(program, true);
    glDeleteProgram(program);
    return 0;
  }
  return program;
}

}  // namespace romface_viewer
