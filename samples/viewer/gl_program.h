// Building a GL program from GLSL sources, shared by the skin shader and the marker renderer.
#pragma once

#include <string>

#include <epoxy/gl.h>

namespace romface_viewer {

// Compiles both stages and links them; 0 with `error` ("<name> vertex shader does not compile:
// <GL info log>", "<name> program does not link: ...") on failure. The shaders are deleted either
// way; the caller owns the program.
GLuint build_gl_program(const char* name, const char* vertex_source, const char* fragment_source,
                        std::string& error);

}  // namespace romface_viewer
