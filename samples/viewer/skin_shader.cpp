#include "skin_shader.h"

#include "gl_program.h"

#include <vector>

namespace romface_viewer {
namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in uvec4 a_joints0;
layout(location = 3) in uvec4 a_joints1;
layout(location = 4) in vec4 a_weights0;
layout(location = 5) in vec4 a_weights1;

layout(std140) uniform Joints { mat4 u_joints[256]; };
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_projection;
// Per joint 0..1 (4 joints per vec4): how strongly to tint the vertices it moves.
uniform vec4 u_highlight[64];

out vec3 v_normal_view;
out vec3 v_position_view;
out float v_highlight;

float joint_highlight(uint joint) { return u_highlight[joint / 4u][joint % 4u]; }

void main() {
  mat4 skin = a_weights0.x * u_joints[a_joints0.x] + a_weights0.y * u_joints[a_joints0.y]
            + a_weights0.z * u_joints[a_joints0.z] + a_weights0.w * u_joints[a_joints0.w]
            + a_weights1.x * u_joints[a_joints1.x] + a_weights1.y * u_joints[a_joints1.y]
            + a_weights1.z * u_joints[a_joints1.z] + a_weights1.w * u_joints[a_joints1.w];
  vec4 position_view = u_view * u_model * skin * vec4(a_position, 1.0);
  // Skinning and model matrices are rigid or uniformly scaled, so mat3 transforms normals too.
  v_normal_view = mat3(u_view) * mat3(u_model) * mat3(skin) * a_normal;
  v_highlight = a_weights0.x * joint_highlight(a_joints0.x) + a_weights0.y * joint_highlight(a_joints0.y)
              + a_weights0.z * joint_highlight(a_joints0.z) + a_weights0.w * joint_highlight(a_joints0.w)
              + a_weights1.x * joint_highlight(a_joints1.x) + a_weights1.y * joint_highlight(a_joints1.y)
              + a_weights1.z * joint_highlight(a_joints1.z) + a_weights1.w * joint_highlight(a_joints1.w);
  v_position_view = position_view.xyz;
  gl_Position = u_projection * position_view;
}
)";

// Lights are fixed in view space so the face stays lit as the camera orbits.
const char* const kFragmentShader = R"(#version 330 core
in vec3 v_normal_view;
in vec3 v_position_view;
in float v_highlight;
out vec4 f_colour;

const vec3 kSkin = vec3(0.72, 0.44, 0.33);
const vec3 kClamped = vec3(0.95, 0.10, 0.05);  // bones at a limit
const vec3 kKeyDirection = normalize(vec3(0.65, 0.50, 0.55));
const vec3 kKeyColour = vec3(1.00, 0.96, 0.90) * 1.05;
const vec3 kFillDirection = normalize(vec3(-0.70, 0.10, 0.55));
const vec3 kFillColour = vec3(0.55, 0.62, 0.75) * 0.30;
const vec3 kRimDirection = normalize(vec3(-0.30, 0.50, -0.85));
const vec3 kRimColour = vec3(0.90, 0.90, 1.00) * 0.8;
const vec3 kAmbient = vec3(0.05, 0.045, 0.05);

void main() {
  vec3 normal = normalize(v_normal_view);
  vec3 to_eye = normalize(-v_position_view);
  if (dot(normal, to_eye) < 0.0) normal = -normal;  // open mesh edges show their inside lit
  // Wrapped diffuse softens the terminator, as light scattering in skin does.
  float key = max((dot(normal, kKeyDirection) + 0.15) / 1.15, 0.0);
  float fill = max(dot(normal, kFillDirection), 0.0);
  float rim = pow(1.0 - max(dot(normal, to_eye), 0.0), 3.0) *
              max(dot(normal, kRimDirection) + 0.6, 0.0);
  vec3 half_vector = normalize(kKeyDirection + to_eye);
  float specular = pow(max(dot(normal, half_vector), 0.0), 40.0) * 0.12;
  vec3 albedo = mix(kSkin, kClamped, 0.75 * clamp(v_highlight, 0.0, 1.0));
  vec3 linear = albedo * (kAmbient + key * kKeyColour + fill * kFillColour)
              + rim * kRimColour * 0.35 + specular * kKeyColour;
  f_colour = vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}
)";

}  // namespace

GLuint create_skin_program(std::string& error) {
  const GLuint program = build_gl_program("skin", kVertexShader, kFragmentShader, error);
  if (!program) return 0;
  const GLuint block = glGetUniformBlockIndex(program, "Joints");
  if (block == GL_INVALID_INDEX) {
    error = "skin program has no Joints uniform block";
    glDeleteProgram(program);
    return 0;
  }
  glUniformBlockBinding(program, block, kJointBlockBinding);
  return program;
}

}  // namespace romface_viewer
