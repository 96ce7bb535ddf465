// tinygltf's implementation, compiled once from Debian's header (libtinygltf-dev) into our own
// static library instead of linking libtinygltf.so: the tools then need no shared libstdc++
// (see editor_tools/cli/CMakeLists.txt; a process starts ~2 ms sooner). Images are decoded and
// encoded by Debian's libstb (stb_image, stb_image_write), a C library.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
