// Horn's closed-form absolute orientation: the rotation is the eigenvector of the largest
// eigenvalue of a symmetric 4x4 matrix built from the cross-covariance. Eigenvectors come from a
// cyclic Jacobi sweep: deterministic, branch-light, no allocation.
#include "rigid.h"

#include <cmath>
#include <limits>

namespace romface {

namespace {

// Cyclic Jacobi on a symmetric N x N matrix `a` (destroyed); eigenvectors in the columns of `v`.
template <int N>
void jacobi_eigen(double a[N][N], double v[N][N], double eigenvalues[N]) {
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) v[i][j] = (i == j) ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = 0.0, scale = 0.0;
    for (int i = 0; i < N; ++i) {
      scale += a[i][i] * a[i][i];
      for (int j = i + 1; j < N; ++j) off += a[i][j] * a[i][j];
    }
    if (off <= 1e-30 * scale || off == 0.0) break;
    for (int p = 0; p < N; ++p) {
      for (int q = p + 1; q < N; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t =
            (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < N; ++k) {  // columns p, q
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < N; ++k) {  // rows p, q
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < N; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < N; ++i) eigenvalues[i] = a[i][i];
}

bool read_point(const FitInput& input, size_t i, double out[3]) {
  if (input.frame_xyz) {
    const float* p = input.frame_xyz + 3 * size_t(input.indices[i]);
    out[0] = double(p[0]);
    out[1] = double(p[1]);
    out[2] = double(p[2]);
  } else {
    out[0] = input.current_xyz[3 * i + 0];
    out[1] = input.current_xyz[3 * i + 1];
    out[2] = input.current_xyz[3 * i + 2];
  }
  const double* r = input.reference_xyz + 3 * i;
  return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]) &&
         std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]);
}

void rotate(const double q[4], const double p[3], double out[3]) {
  // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z)
  const double ux = q[0], uy = q[1], uz = q[2], w = q[3];
  const double cx = uy * p[2] - uz * p[1], cy = uz * p[0] - ux * p[2], cz = ux * p[1] - uy * p[0];
  const double ccx = uy * cz - uz * cy, ccy = uz * cx - ux * cz, ccz = ux * cy - uy * cx;
  out[0] = p[0] + 2.0 * (w * cx + ccx);
  out[1] = p[1] + 2.0 * (w * cy + ccy);
  out[2] = p[2] + 2.0 * (w * cz + ccz);
}

// Determinant of the 3x3 made of rows/columns `r`, `c` of a 4x4.
double minor3(const double m[4][4], const int r[3], const int c[3]) {
  return m[r[0]][c[0]] * (m[r[1]][c[1]] * m[r[2]][c[2]] - m[r[1]][c[2]] * m[r[2]][c[1]]) -
         m[r[0]][c[1]] * (m[r[1]][c[0]] * m[r[2]][c[2]] - m[r[1]][c[2]] * m[r[2]][c[0]]) +
         m[r[0]][c[2]] * (m[r[1]][c[0]] * m[r[2]][c[1]] - m[r[1]][c[1]] * m[r[2]][c[0]]);
}

double det4(const double m[4][4]) {
  static const int rows[3] = {1, 2, 3};
  static const int cols[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  double d = 0.0;
  for (int c = 0; c < 4; ++c) d += ((c & 1) ? -1.0 : 1.0) * m[0][c] * minor3(m, rows, cols[c]);
  return d;
}

// The eigenvector of the largest eigenvalue of Horn's symmetric, traceless 4x4 `n`.
// Newton on the characteristic polynomial from an upper bound (Theobald's QCP), then the
// eigenvector from the adjugate of (n - lambda I); Jacobi when that is ill-conditioned (nearly
// repeated eigenvalues). Returns lambda.
double largest_eigenvector(const double n[4][4], double upper_bound, double q_out[4]) {
  double sum_sq = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) sum_sq += n[i][j] * n[i][j];
  // Characteristic polynomial of a traceless symmetric 4x4: x^4 + c2 x^2 + c1 x + c0.
  const double c2 = -0.5 * sum_sq;
  double c1 = 0.0;
  {
    // c1 = -(sum of the principal 3x3 minors)
    static const int idx[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
    for (const auto& i : idx) c1 -= minor3(n, i, i);
  }
  const double c0 = det4(n);
  double lambda = upper_bound;
  for (int it = 0; it < 50; ++it) {
    const double x2 = lambda * lambda;
    const double f = (x2 + c2) * x2 + c1 * lambda + c0;
    const double df = 4.0 * x2 * lambda + 2.0 * c2 * lambda + c1;
    if (df == 0.0) break;
    const double next = lambda - f / df;
    if (std::fabs(next - lambda) <= 1e-14 * std::fabs(next)) {
      lambda = next;
      break;
    }
    lambda = next;
  }
  double m[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = n[i][j] - (i == j ? lambda : 0.0);
  // Columns of adj(m) are eigenvectors; take the longest.
  static const int all[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  double best[4] = {0, 0, 0, 0}, best_norm = 0.0;
  for (int col = 0; col < 4; ++col) {
    double v[4];
    for (int row = 0; row < 4; ++row)
      v[row] = (((row + col) & 1) ? -1.0 : 1.0) * minor3(m, all[col], all[row]);
    const double norm = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    if (norm > best_norm) {
      best_norm = norm;
      for (int k = 0; k < 4; ++k) best[k] = v[k];
    }
  }
  const double scale = sum_sq > 0.0 ? sum_sq : 1.0;
  if (!(best_norm > 1e-18 * scale * scale * scale) || !std::isfinite(best_norm)) {
    double a[4][4], vec[4][4], e[4];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) a[i][j] = n[i][j];
    jacobi_eigen<4>(a, vec, e);
    int top = 0;
    for (int i = 1; i < 4; ++i)
      if (e[i] > e[top]) top = i;
    for (int k = 0; k < 4; ++k) q_out[k] = vec[k][top];
    return e[top];
  }
  const double inv = 1.0 / std::sqrt(best_norm);
  for (int k = 0; k < 4; ++k) q_out[k] = best[k] * inv;
  return lambda;
}

}  // namespace

romface_rigid identity_rigid() {
  romface_rigid r{};
  r.rotation[3] = 1.0;
  return r;
}

romface_result fit_rigid(const FitInput& input, romface_rigid* out) {
  *out = identity_rigid();
  // The points live on the stack: more than kMaxFitPoints is refused, never truncated (a fit of
  // the first 64 would silently ignore the rest). The loaders refuse such profiles first.
  if (input.count > kMaxFitPoints) return ROMFACE_ERROR_INVALID_ARGUMENT;
  // Gather the usable points once.
  double cur[kMaxFitPoints][3], ref[kMaxFitPoints][3];
  uint32_t used = 0;
  for (size_t i = 0; i < input.count; ++i) {
    if (!read_point(input, i, cur[used])) continue;
    for (int k = 0; k < 3; ++k) ref[used][k] = input.reference_xyz[3 * i + k];
    ++used;
  }
  out->points_used = used;
  if (used < 3) return ROMFACE_ERROR_DEGENERATE;
  double cur_mean[3] = {0, 0, 0}, ref_mean[3] = {0, 0, 0};
  for (uint32_t i = 0; i < used; ++i)
    for (int k = 0; k < 3; ++k) {
      cur_mean[k] += cur[i][k];
      ref_mean[k] += ref[i][k];
    }
  for (int k = 0; k < 3; ++k) {
    cur_mean[k] /= double(used);
    ref_mean[k] /= double(used);
  }
  // Cross-covariance S[a][b] = sum c_a f_b, the current points' scatter, and both spreads.
  double s[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  double scatter[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  double spread_cur = 0.0, spread_ref = 0.0;
  for (uint32_t i = 0; i < used; ++i) {
    double c[3], f[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = cur[i][k] - cur_mean[k];
      f[k] = ref[i][k] - ref_mean[k];
      spread_cur += c[k] * c[k];
      spread_ref += f[k] * f[k];
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        s[a][b] += c[a] * f[b];
        scatter[a][b] += c[a] * c[b];
      }
  }
  // Collinear (or coincident) points: the scatter's two smaller eigenvalues vanish, so does the
  // sum of its principal 2x2 minors (l1 l2 + l1 l3 + l2 l3) relative to trace^2.
  {
    const double trace = scatter[0][0] + scatter[1][1] + scatter[2][2];
    const double minors = scatter[0][0] * scatter[1][1] - scatter[0][1] * scatter[1][0] +
                          scatter[0][0] * scatter[2][2] - scatter[0][2] * scatter[2][0] +
                          scatter[1][1] * scatter[2][2] - scatter[1][2] * scatter[2][1];
    if (!(trace > 0.0) || !(minors > 1e-12 * trace * trace)) return ROMFACE_ERROR_DEGENERATE;
  }
  const double sxx = s[0][0], sxy = s[0][1], sxz = s[0][2];
  const double syx = s[1][0], syy = s[1][1], syz = s[1][2];
  const double szx = s[2][0], szy = s[2][1], szz = s[2][2];
  const double n[4][4] = {
      {sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
      {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
      {szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy},
      {sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz},
  };
  double v[4];
  const double lambda = largest_eigenvector(n, 0.5 * (spread_cur + spread_ref), v);
  // Horn's quaternion is (w, x, y, z); keep w >= 0 so the result is unique.
  double q[4] = {v[1], v[2], v[3], v[0]};
  double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 0.0) || !std::isfinite(norm)) return ROMFACE_ERROR_DEGENERATE;
  if (q[3] < 0.0) norm = -norm;
  for (double& c : q) c /= norm;
  double rotated_mean[3];
  rotate(q, cur_mean, rotated_mean);
  for (int k = 0; k < 4; ++k) out->rotation[k] = q[k];
  for (int k = 0; k < 3; ++k) out->translation[k] = ref_mean[k] - rotated_mean[k];
  // Least-squares residual in closed form: sum |R c - f|^2 = spread_cur + spread_ref - 2 lambda.
  const double residual = spread_cur + spread_ref - 2.0 * lambda;
  out->rms = residual > 0.0 ? std::sqrt(residual / double(used)) : 0.0;
  return ROMFACE_OK;
}

RigidMatrix rigid_matrix(const romface_rigid& rigid) {
  const double x = rigid.rotation[0], y = rigid.rotation[1], z = rigid.rotation[2],
               w = rigid.rotation[3];
  RigidMatrix r{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)},
                {rigid.translation[0], rigid.translation[1], rigid.translation[2]}};
  return r;
}

}  // namespace romface

extern "C" romface_result romface_rigid_fit(const double* current, const double* reference,
                                            size_t count, romface_rigid* out_rigid) {
  if (!out_rigid) return ROMFACE_ERROR_INVALID_ARGUMENT;
  if (!current || !reference) {
    *out_rigid = romface::identity_rigid();
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  }
  romface::FitInput input{nullptr, nullptr, current, reference, count};
  return romface::fit_rigid(input, out_rigid);
}

extern "C" void romface_rigid_apply(const romface_rigid* rigid, const double* in, double* out,
                                    size_t count) {
  if (!rigid || !in || !out) return;
  for (size_t i = 0; i < count; ++i) {
    const double p[3] = {in[3 * i], in[3 * i + 1], in[3 * i + 2]};
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    double r[3];
    romface::rotate(rigid->rotation, p, r);
    for (int k = 0; k < 3; ++k) out[3 * i + k] = r[k] + rigid->translation[k];
  }
}
