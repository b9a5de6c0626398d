// SPDX-License-Identifier: GPL-3.0-or-later
// Moments of point-to-plane pairs: ICP's 6x6 system of a set of pairs at any rigid
// transform, in O(1) from sums made once per pair (internal; used by icp_impl.h).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <utility>

namespace graft::internal {

// Sums over point-to-plane pairs (source point s, relative to the source's centroid; target
// normal n; qn = (q - c) . n; weight w) from which the 6x6 system of those pairs at any rigid
// transform follows in O(1) (see plane_system): the passes that keep most matches then pay
// nothing per kept pair for the system. Indices: a, c over n (symmetric, 6 pairs), e, f over s.
struct PairMoments {
  std::array<double, 6> P{};   // w n_a n_c
  std::array<double, 18> U{};  // w n_a n_c s_e        [ac * 3 + e]
  std::array<double, 36> T{};  // w n_a n_c s_e s_f    [ac * 6 + ef]
  std::array<double, 9> Qs{};  // w qn n_a s_e         [a * 3 + e]
  std::array<double, 3> Qn{};  // w qn n_a
  void add(double w, const std::array<double, 3>& s, const std::array<double, 3>& n, double qn) {
    double wn[6], ss[6];
    int i = 0;
    for (int a = 0; a < 3; ++a)
      for (int c = a; c < 3; ++c, ++i) wn[i] = w * n[a] * n[c], ss[i] = s[a] * s[c];
#pragma GCC unroll 6
    for (int ac = 0; ac < 6; ++ac) {
      P[ac] += wn[ac];
      for (int e = 0; e < 3; ++e) U[ac * 3 + e] += wn[ac] * s[e];
      for (int ef = 0; ef < 6; ++ef) T[ac * 6 + ef] += wn[ac] * ss[ef];
    }
    for (int a = 0; a < 3; ++a) {
      const double x = w * qn * n[a];
      Qn[a] += x;
      for (int e = 0; e < 3; ++e) Qs[a * 3 + e] += x * s[e];
    }
  }
  void operator+=(const PairMoments& o) {
    for (int i = 0; i < 6; ++i) P[i] += o.P[i];
    for (int i = 0; i < 18; ++i) U[i] += o.U[i];
    for (int i = 0; i < 36; ++i) T[i] += o.T[i];
    for (int i = 0; i < 9; ++i) Qs[i] += o.Qs[i];
    for (int i = 0; i < 3; ++i) Qn[i] += o.Qn[i];
  }
};

inline int sym6(int a, int c) {  // (0,0) (0,1) (0,2) (1,1) (1,2) (2,2)
  if (a > c) std::swap(a, c);
  return a == 0 ? c : (a == 1 ? 2 + c : 5);
}
inline double levi(int i, int a, int b) {
  if (i == a || a == b || i == b) return 0;
  return ((a - i + 3) % 3 == 1) ? 1.0 : -1.0;  // (0,1,2) and its rotations: +1
}

// The point-to-plane system (upper triangle of A, row-major, then g; as the row sums) of the
// pairs in `m` when each source point s moves to u = M s + t (relative to the target's
// centroid): rows (u x n, n), right-hand side qn - u . n.
inline void plane_system(const PairMoments& m, const Eigen::Matrix3d& M, const Eigen::Vector3d& t, double* ag) {
  double Z[6][3], Y[6][3][3], G[3][3][3], H[3][3];
  for (int ac = 0; ac < 6; ++ac) {
    double R[3][3];  // M T_ac M^T, T_ac the 3x3 of s_e s_f
    double TM[3][3];
    for (int e = 0; e < 3; ++e)
      for (int d = 0; d < 3; ++d) {
        double x = 0;
        for (int f = 0; f < 3; ++f) x += m.T[ac * 6 + sym6(e, f)] * M(d, f);
        TM[e][d] = x;
      }
    for (int b = 0; b < 3; ++b)
      for (int d = 0; d < 3; ++d) {
        double x = 0;
        for (int e = 0; e < 3; ++e) x += M(b, e) * TM[e][d];
        R[b][d] = x;
      }
    for (int b = 0; b < 3; ++b) {
      double z = 0;
      for (int e = 0; e < 3; ++e) z += M(b, e) * m.U[ac * 3 + e];
      Z[ac][b] = z;
    }
    for (int b = 0; b < 3; ++b)
      for (int d = 0; d < 3; ++d) Y[ac][b][d] = R[b][d] + Z[ac][b] * t[d] + t[b] * Z[ac][d] + t[b] * t[d] * m.P[ac];
  }
  for (int a = 0; a < 3; ++a)
    for (int j = 0; j < 3; ++j)
      for (int b = 0; b < 3; ++b) G[a][j][b] = Z[sym6(a, j)][b] + t[b] * m.P[sym6(a, j)];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double x = t[b] * m.Qn[a];
      for (int e = 0; e < 3; ++e) x += M(b, e) * m.Qs[a * 3 + e];
      H[a][b] = x;
    }
  double A[6][6] = {}, g[6] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double ww = 0, wt = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double ei = levi(i, a, b);
          if (ei == 0) continue;
          wt -= ei * G[a][j][b];
          for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d) {
              const double ej = levi(j, c, d);
              if (ej != 0) ww += ei * ej * Y[sym6(a, c)][b][d];
            }
        }
      A[i][j] = ww;
      A[i][3 + j] = wt;
      A[3 + i][3 + j] = m.P[sym6(i, j)];
    }
  for (int i = 0; i < 3; ++i) {
    double x = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double ei = levi(i, a, b);
        if (ei == 0) continue;
        double y = H[a][b];
        for (int c = 0; c < 3; ++c) y -= Y[sym6(a, c)][b][c];
        x += ei * y;
      }
    g[i] = -x;
    double gt = m.Qn[i];
    for (int a = 0; a < 3; ++a) gt -= G[a][i][a];
    g[3 + i] = gt;
  }
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) ag[k++] += A[i][j];
  for (int i = 0; i < 6; ++i) ag[28 + i] += g[i];
}

}  // namespace graft::internal
