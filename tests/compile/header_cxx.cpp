// The public header compiles alone as C++ (and leaves nothing behind that clashes).
#include "romface/romface.h"
#include <cstring>
int main() {
  romface_error error{};
  return int(error.code) + (std::strcmp(romface_result_string(ROMFACE_OK), "ok") == 0 ? 0 : 1);
}
