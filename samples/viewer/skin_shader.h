// GLSL 3.30 sources of the skinned, lit mesh shader and the GL program they build.
#pragma once

#include <string>

#include <epoxy/gl.h>

namespace romface_viewer {

constexpr int kMaxShaderJoints = 256;  // size of the std140 joint block (16 KiB, GL 3.3 minimum)

// Attribute locations.
enum SkinAttribute : GLuint {
  kAttributePosition = 0,
  kAttributeNormal = 1,
  kAttributeJoints0 = 2,
  kAttributeJoints1 = 3,
  kAttributeWeights0 = 4,
  kAttributeWeights1 = 5,
};
constexpr GLuint kJointBlockBinding = 0;

// Compiles and links the program; 0 with `error` holding the GL info log on failure.
GLuint create_skin_program(std::string& error);

}  // namespace romface_viewer
