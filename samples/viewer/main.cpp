// romface_viewer: shows a skinned glTF head, or renders it headless to a PNG (--screenshot).
// Later the runtime's solved local poses replace the rest/test pose handed to SkeletonPoser.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/gtc/quaternion.hpp>

#include <romface/romface.h>

#include "animation_sampler.h"
#include "gltf_model.h"
#include "offscreen_target.h"
#include "orbit_camera.h"
#include "png_writer.h"
#include "renderer.h"
#include "skeleton_pose.h"
#include "viewer_options.h"

namespace {

using namespace romface_viewer;
using namespace romface_gltf;

int fail(const std::string& message) {
  std::fprintf(stderr, "romface_viewer: %s\n", message.c_str());
  return 1;
}

void print_glfw_error(int code, const char* description) {
  std::fprintf(stderr, "romface_viewer: GLFW error %d: %s\n", code, description);
}

bool apply_test_pose(const GltfModel& model, const std::vector<TestPoseRotation>& rotations,
                     std::vector<LocalTransform>& pose, std::string& error) {
  for (const TestPoseRotation& rotation : rotations) {
    const int joint = model.find_joint(rotation.joint);
    if (joint < 0) {
      error = "--test-pose: joint \"" + rotation.joint + "\" is not in the skin of " +
              model.source_path;
      return false;
    }
    LocalTransform& local = pose[static_cast<size_t>(joint)];
    local.rotation = local.rotation * glm::angleAxis(glm::radians(rotation.degrees),
                                                     glm::vec3(1.0f, 0.0f, 0.0f));
  }
  return true;
}

// What the viewer shows: rest pose, then the animation at a time, then the test rotations.
// (The runtime's solved poses will take the animation's place.)
struct PoseSource {
  const GltfModel* model = nullptr;
  const ViewerOptions* options = nullptr;
  int animation = -1;

  bool pose_at(float time_seconds, SkeletonPoser& poser, std::string& error) const {
    std::vector<LocalTransform> pose = model->rest_pose();
    if (animation >= 0)
      sample_animation(*model, model->animations[static_cast<size_t>(animation)], time_seconds,
                       pose);
    if (!apply_test_pose(*model, options->test_pose, pose, error)) return false;
    poser.pose(pose.data(), pose.size());
    return true;
  }
  float duration() const {
    return animation < 0 ? 0.0f : model->animations[static_cast<size_t>(animation)].duration;
  }
};

struct InteractiveState {
  OrbitCamera* camera = nullptr;
  bool dragging = false;
  double last_x = 0.0;
  double last_y = 0.0;
};

void on_mouse_button(GLFWwindow* window, int button, int action, int /*mods*/) {
  auto* state = static_cast<InteractiveState*>(glfwGetWindowUserPointer(window));
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  state->dragging = action == GLFW_PRESS;
  glfwGetCursorPos(window, &state->last_x, &state->last_y);
}

void on_cursor(GLFWwindow* window, double x, double y) {
  auto* state = static_cast<InteractiveState*>(glfwGetWindowUserPointer(window));
  if (!state->dragging) return;
  const float degrees_per_pixel = 0.3f;
  state->camera->orbit(-static_cast<float>(x - state->last_x) * degrees_per_pixel,
                       static_cast<float>(y - state->last_y) * degrees_per_pixel);
  state->last_x = x;
  state->last_y = y;
}

void on_scroll(GLFWwindow* window, double /*x_offset*/, double y_offset) {
  static_cast<InteractiveState*>(glfwGetWindowUserPointer(window))
      ->camera->zoom(static_cast<float>(y_offset));
}

void on_key(GLFWwindow* window, int key, int /*scancode*/, int action, int /*mods*/) {
  if (key == GLFW_KEY_ESCAPE && action == GLFW_PRESS) glfwSetWindowShouldClose(window, GLFW_TRUE);
}

int render_screenshot(const ViewerOptions& options, Renderer& renderer, OrbitCamera& camera,
                      const SkeletonPoser& poser) {
  OffscreenTarget target;
  std::string error;
  if (!target.create(options.width, options.height, options.samples, error)) return fail(error);
  target.bind();
  const float aspect = static_cast<float>(options.width) / static_cast<float>(options.height);
  renderer.draw(camera.view(), camera.projection(aspect), poser.skinning_matrices(),
                options.width, options.height);
  std::vector<unsigned char> pixels;
  target.read_rgba(pixels);
  const GLenum gl_error = glGetError();
  if (gl_error != GL_NO_ERROR) return fail("GL error " + std::to_string(gl_error) + " rendering");
  if (!write_png(options.screenshot_path, options.width, options.height, pixels, error))
    return fail(error);
  std::printf("romface_viewer: wrote %s (%dx%d, %d MSAA samples)\n",
              options.screenshot_path.c_str(), options.width, options.height, target.samples());
  return 0;
}

int run_interactive(GLFWwindow* window, Renderer& renderer, OrbitCamera& camera,
                    SkeletonPoser& poser, const PoseSource& source) {
  InteractiveState state;
  state.camera = &camera;
  glfwSetWindowUserPointer(window, &state);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetKeyCallback(window, on_key);
  glfwSwapInterval(1);
  glEnable(GL_MULTISAMPLE);
  const bool animated = source.duration() > 0.0f;
  std::string error;
  while (!glfwWindowShouldClose(window)) {
    if (animated &&
        !source.pose_at(std::fmod(static_cast<float>(glfwGetTime()), source.duration()), poser,
                        error))
      return fail(error);
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    if (width > 0 && height > 0) {
      const float aspect = static_cast<float>(width) / static_cast<float>(height);
      renderer.draw(camera.view(), camera.projection(aspect), poser.skinning_matrices(), width,
                    height);
    }
    glfwSwapBuffers(window);
    if (animated) glfwPollEvents();
    else glfwWaitEvents();
  }
  return 0;
}

int run(const ViewerOptions& options) {
  GltfModel model;
  std::string error;
  if (!load_gltf_model(options.model_path, model, error)) return fail(error);
  SkeletonPoser poser;
  if (!poser.create(model, error)) return fail(options.model_path + ": " + error);
  PoseSource source;
  source.model = &model;
  source.options = &options;
  if (!options.animation.empty()) {
    source.animation = find_animation(model, options.animation);
    if (source.animation < 0)
      return fail("--animation: \"" + options.animation + "\" is not an animation of " +
                  options.model_path + " (it has " + std::to_string(model.animations.size()) +
                  ")");
  }
  if (!source.pose_at(options.time_seconds, poser, error)) return fail(error);

  OrbitCamera camera;
  camera.frame(model.mesh.bounds_min, model.mesh.bounds_max,
               static_cast<float>(options.width) / static_cast<float>(options.height));
  camera.set_angles(options.yaw_degrees, options.pitch_degrees);

  const bool headless = !options.screenshot_path.empty();
  glfwSetErrorCallback(print_glfw_error);
  if (!glfwInit()) return fail("cannot initialise GLFW (no display? try xvfb-run -a)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, headless ? GLFW_FALSE : GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, headless ? 0 : 4);
  GLFWwindow* window = glfwCreateWindow(headless ? 64 : options.width,
                                        headless ? 64 : options.height,
                                        "romface viewer", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return fail("cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(window);

  int result = 1;
  {
    Renderer renderer;
    if (epoxy_gl_version() < 33) {
      result = fail("OpenGL 3.3 is required, the context has " +
                    std::to_string(epoxy_gl_version() / 10) + "." +
                    std::to_string(epoxy_gl_version() % 10));
    } else if (!renderer.create(model.mesh, model.joints.size(), error)) {
      result = fail(options.model_path + ": " + error);
    } else {
      result = headless ? render_screenshot(options, renderer, camera, poser)
                        : run_interactive(window, renderer, camera, poser, source);
    }
  }  // GL objects go while the context is current
  glfwDestroyWindow(window);
  glfwTerminate();
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  ViewerOptions options;
  std::string error;
  if (!parse_viewer_options(argc, argv, options, error)) {
    std::fprintf(stderr, "romface_viewer: %s\n%s", error.c_str(), viewer_usage());
    return 1;
  }
  if (options.show_help) {
    const uint32_t version = romface_version();
    std::printf("romface_viewer (romface %u.%u.%u)\n%s", (version >> 16) & 0xffu,
                (version >> 8) & 0xffu, version & 0xffu, viewer_usage());
    return 0;
  }
  return run(options);
}
