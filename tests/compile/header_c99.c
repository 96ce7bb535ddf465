/* The public header compiles alone as strict C99. */
#include "romface/romface.h"
int main(void) {
  romface_error error = {ROMFACE_OK, 0, 0, "", ""};
  return (int)error.code + (romface_result_string(ROMFACE_OK)[0] == 'o' ? 0 : 1);
}
