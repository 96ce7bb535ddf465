// The quaternion product both the per-bone solve (float) and the whole-face fit (double) use.
#pragma once

namespace romface {

// out = a * b, quaternions (x, y, z, w); out may be a or b.
template <typename T>
inline void quat_mul(const T* a, const T* b, T* out) {
  const T x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  const T y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  const T z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  const T w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
  out[0] = x;
  out[1] = y;
  out[2] = z;
  out[3] = w;
}

}  // namespace romface
