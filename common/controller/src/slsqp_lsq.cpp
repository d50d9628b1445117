// The LSQ subproblem of SLSQP for inequality constraints only: the same mathematics as Kraft's
// LSQ -> LSEI -> LSI -> LDP -> NNLS chain in NLopt's slsqp.c, without its detours.
//
// Profile of NLopt's version on the NMPC (n = 10 variables, 20 rate rows + 20 bound rows):
// ~180k instructions per subproblem, 73 % of a solve, mostly in h12 (Householder) calls and
// strided dot products. What this version saves, in exact arithmetic changing nothing:
//  - E = D^1/2 L^T from the LDL^T factor is already upper triangular: LSI's QR of E (10
//    Householder reflections of already-zero columns, which only flip signs) is skipped;
//  - G E^-1 is formed from E^-1 and the rows' non-zeros (bounds have one, rates two) instead of
//    a triangular solve per dense row;
//  - no copies between the stages; Householder steps are inlined on contiguous columns.
// NNLS (Lawson & Hanson, as revised by Kraft) is the same algorithm, step for step. Results
// agree with the original to round-off (tests/test_slsqp.cpp); every case it does not handle
// (equality constraints, the augmented problem of an inconsistent linearisation, infinite
// bounds, a workspace too small) goes to the original, skein_slsqp_lsq_reference.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "slsqp_core.h"

namespace {

constexpr double kEpsMachine = 2.22e-16;  // LSI's epmach

// dnrm2 of slsqp.c (scaled two-norm).
double norm2(int n, const double* x) {
  double xmax = 0;
  for (int i = 0; i < n; ++i) xmax = std::max(xmax, std::fabs(x[i]));
  if (xmax == 0) return 0;
  const double scale = 1.0 / xmax;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double xs = scale * x[i];
    sum += xs * xs;
  }
  return xmax * std::sqrt(sum);
}

// Householder reflection of Lawson & Hanson (h12 of slsqp.c) on contiguous vectors, 0-based:
// pivot row p, rows l1..m-1 below it. construct() builds it in u (and up), apply() applies it to
// one vector c.
struct Householder {
  static bool construct(int p, int l1, int m, double* u, double& up) {
    if (p < 0 || p >= l1 || l1 > m) return false;
    double cl = std::fabs(u[p]);
    for (int j = l1; j < m; ++j) cl = std::max(std::fabs(u[j]), cl);
    if (cl <= 0.0) return false;
    const double clinv = 1.0 / cl;
    double d = u[p] * clinv, sm = d * d;
    for (int j = l1; j < m; ++j) {
      d = u[j] * clinv;
      sm += d * d;
    }
    cl *= std::sqrt(sm);
    if (u[p] > 0.0) cl = -cl;
    up = u[p] - cl;
    u[p] = cl;
    return true;
  }
  // 1 / (up u_p), or 0 when the reflection is the identity (h12's early returns).
  static double scale(int p, int l1, int m, const double* u, double up) {
    if (p < 0 || p >= l1 || l1 > m) return 0.0;
    if (std::fabs(u[p]) <= 0.0) return 0.0;
    const double b = up * u[p];
    return b >= 0.0 ? 0.0 : 1.0 / b;
  }
  static void apply(int p, int l1, int m, const double* u, double up, double binv, double* c) {
    if (binv == 0.0) return;
    double sm = c[p] * up;
    for (int i = l1; i < m; ++i) sm += c[i] * u[i];
    if (sm == 0.0) return;
    sm *= binv;
    c[p] += sm * up;
    for (int i = l1; i < m; ++i) c[i] += sm * u[i];
  }
  static void apply(int p, int l1, int m, const double* u, double up, double* c) {
    apply(p, l1, m, u, up, scale(p, l1, m, u, up), c);
  }
};

// Givens rotation of slsqp.c (dsrotg).
void givens(double& da, double& db, double& c, double& s) {
  const double absa = std::fabs(da), absb = std::fabs(db);
  const double roe = absa > absb ? da : db, scale = absa > absb ? absa : absb;
  if (scale != 0) {
    const double iscale = 1 / scale, ta = da * iscale, tb = db * iscale;
    const double r = (roe < 0 ? -scale : scale) * std::sqrt(ta * ta + tb * tb);
    c = da / r;
    s = db / r;
    da = r;
    db = (c != 0 && std::fabs(c) <= s) ? 1 / c : s;
  } else {
    c = 1;
    s = da = db = 0;
  }
}

// NNLS: min ||A x - b|| subject to x >= 0, A m x n column-major (lda = m); the algorithm of
// slsqp.c's nnls_ (Lawson & Hanson 23.10, Kraft's revision), in 0-based indices. a and b are
// overwritten (Q A, Q b); w (n) receives the dual vector, z (m) is work, indx (n) the sets.
// Returns 1 on success, 3 when more than 3n iterations were needed.
int nnls(double* a, int m, int n, double* b, double* x, double& rnorm, double* w, double* z,
         int* indx) {
  constexpr double factor = 0.01;
  int mode = 1, iter = 0;
  const int itmax = 3 * n;
  for (int i = 0; i < n; ++i) indx[i] = i;
  int iz1 = 0;           // Z set: indx[iz1 .. n-1]; P set: indx[0 .. nsetp-1]
  int nsetp = 0;
  std::fill(x, x + n, 0.0);
  auto col = [&](int j) { return a + static_cast<std::ptrdiff_t>(j) * m; };
  double up = 0;
  int izmax = 0;

  for (;;) {  // loop A: add a column
    if (iz1 >= n || nsetp >= m) break;
    for (int iz = iz1; iz < n; ++iz) {  // dual variables
      const int j = indx[iz];
      const double* aj = col(j);
      double sum = 0;
      for (int i = nsetp; i < m; ++i) sum += aj[i] * b[i];
      w[j] = sum;
    }
    int j = -1;
    for (;;) {  // test the dual variables
      double wmax = 0.0;
      for (int iz = iz1; iz < n; ++iz) {
        const int jj = indx[iz];
        if (w[jj] > wmax) {
          wmax = w[jj];
          izmax = iz;
        }
      }
      if (wmax <= 0.0) {
        j = -1;
        break;
      }
      j = indx[izmax];
      double* aj = col(j);
      const double asave = aj[nsetp];
      Householder::construct(nsetp, nsetp + 1, m, aj, up);
      const double unorm = norm2(nsetp, aj);
      const double t = factor * std::fabs(aj[nsetp]);
      if ((unorm + t) - unorm > 0.0) {
        std::memcpy(z, b, sizeof(double) * m);
        Householder::apply(nsetp, nsetp + 1, m, aj, up, z);
        if (z[nsetp] / aj[nsetp] > 0.0) break;  // column j enters
      }
      aj[nsetp] = asave;  // linearly dependent or wrong sign: try the next
      w[j] = 0.0;
    }
    if (j < 0) break;

    // Add column j to the P set.
    std::memcpy(b, z, sizeof(double) * m);
    indx[izmax] = indx[iz1];
    indx[iz1] = j;
    ++iz1;
    const int pivot = nsetp;
    nsetp = pivot + 1;
    const double* aj = col(j);
    const double binv = Householder::scale(pivot, nsetp, m, aj, up);  // once for every column
    for (int jz = iz1; jz < n; ++jz) Householder::apply(pivot, nsetp, m, aj, up, binv, col(indx[jz]));
    w[j] = 0.0;
    std::fill(col(j) + nsetp, col(j) + m, 0.0);

    for (;;) {  // loop B: solve the least-squares subproblem on P, step towards it
      int jj = 0;
      for (int ip = nsetp - 1; ip >= 0; --ip) {
        if (ip != nsetp - 1) {
          const double d = -z[ip + 1];
          const double* ajj = col(jj);
          for (int r = 0; r <= ip; ++r) z[r] += d * ajj[r];
        }
        jj = indx[ip];
        z[ip] /= col(jj)[ip];
      }
      if (++iter > itmax) {
        mode = 3;
        goto done;
      }
      double alpha = 1.0;
      int jdel = -1;
      for (int ip = 0; ip < nsetp; ++ip) {
        if (z[ip] > 0.0) continue;
        const int l = indx[ip];
        const double t = -x[l] / (z[ip] - x[l]);
        if (alpha < t) continue;
        alpha = t;
        jdel = ip;
      }
      for (int ip = 0; ip < nsetp; ++ip) {
        const int l = indx[ip];
        x[l] = (1.0 - alpha) * x[l] + alpha * z[ip];
      }
      if (jdel < 0) break;  // back to loop A

      // Delete columns from P while some x <= 0 (Givens rotations restore the triangle).
      for (;;) {
        const int i = indx[jdel];
        x[i] = 0.0;
        for (int jp = jdel + 1; jp < nsetp; ++jp) {
          const int ii = indx[jp];
          indx[jp - 1] = ii;
          double c = 0, s = 0;
          double* aii = col(ii);
          givens(aii[jp - 1], aii[jp], c, s);
          const double t = aii[jp - 1];
          for (int k = 0; k < n; ++k) {  // rows jp-1 and jp of every column
            double* ak = col(k);
            const double xr = ak[jp - 1], yr = ak[jp];
            ak[jp - 1] = c * xr + s * yr;
            ak[jp] = c * yr - s * xr;
          }
          aii[jp - 1] = t;
          aii[jp] = 0.0;
          const double xb = b[jp - 1], yb = b[jp];
          b[jp - 1] = c * xb + s * yb;
          b[jp] = c * yb - s * xb;
        }
        --nsetp;
        --iz1;
        indx[iz1] = i;
        if (nsetp <= 0) {
          mode = 3;
          goto done;
        }
        jdel = -1;
        for (int jp = 0; jp < nsetp; ++jp)
          if (x[indx[jp]] <= 0.0) {
            jdel = jp;
            break;
          }
        if (jdel < 0) break;
      }
      std::memcpy(z, b, sizeof(double) * m);
    }
  }
done:
  {
    const int k = std::min(nsetp, m - 1);
    rnorm = norm2(m - nsetp, b + k);
    if (nsetp >= m) std::fill(w, w + n, 0.0);
  }
  return mode;
}

// Doubles of workspace the fast path needs for n variables and mg inequality rows.
int workspaceNeeded(int n, int mg) {
  return 2 * n * n      // E, E^-1
         + n            // f
         + mg * n       // G E^-1
         + mg           // h~
         + (n + 1) * mg // NNLS matrix
         + 2 * (n + 1)  // NNLS b, z
         + 2 * mg       // NNLS x (dual of LDP), w
         + n;           // y of LDP
}

}  // namespace

extern "C" int skein_lsq_workspace(int m, int n) { return workspaceNeeded(n, m + 2 * n); }

extern "C" void skein_lsq(const slsqpb_state* state, int* m_, int* meq_, int* n_, int* nl_,
                          int* la_, double* l, double* g, double* a, double* b, const double* xl,
                          const double* xu, double* x, double* y, double* w, int* jw, int* mode) {
  const int m = *m_, n = *n_, la = *la_;
  const int mg = m + 2 * n;  // inequality rows and both bounds
  bool fast = *meq_ == 0 && *nl_ == (n + 1) * n / 2 + 1 && n >= 1 && state && state->lsq_w &&
              workspaceNeeded(n, mg) <= state->lsq_len_w;
  for (int i = 0; fast && i < n; ++i) fast = !nlopt_isinf(xl[i]) && !nlopt_isinf(xu[i]);
  if (!fast) {
    skein_slsqp_lsq_reference(m_, meq_, n_, nl_, la_, l, g, a, b, xl, xu, x, y, w, jw, mode);
    return;
  }

  double* ws = state->lsq_w;
  auto take = [&ws](int count) {
    double* p = ws;
    ws += count;
    return p;
  };
  double* E = take(n * n);      // column-major n x n, upper triangular
  double* Einv = take(n * n);   // column-major, upper triangular
  double* f = take(n);
  double* Gt = take(mg * n);    // row-major mg x n: G E^-1
  double* ht = take(mg);
  double* A = take((n + 1) * mg);  // NNLS matrix, column-major (n+1) x mg
  double* nb = take(n + 1);
  double* nz = take(n + 1);
  double* u = take(mg);         // NNLS solution
  double* nw = take(mg);        // NNLS dual
  double* yl = take(n);         // LDP solution
  int* indx = jw;               // length >= mg (len_jw of the driver)

  // E = D^1/2 L^T from the LDL^T factor (L column-wise with D on its diagonal), and
  // f = -E^-T g (LSQ's "recover matrix E and vector F").
  std::fill(E, E + n * n, 0.0);
  for (int i = 0, p = 0; i < n; p += n - i, ++i) {
    const double diag = std::sqrt(l[p]);
    E[i + i * n] = diag;
    for (int j = i + 1; j < n; ++j) E[i + j * n] = l[p + (j - i)] * diag;
    double sum = 0;
    for (int k = 0; k < i; ++k) sum += E[k + i * n] * f[k];
    f[i] = (g[i] - sum) / diag;
  }
  for (int i = 0; i < n; ++i) {
    f[i] = -f[i];
    if (!(std::fabs(E[i + i * n]) >= kEpsMachine)) {  // LSI: E not of full rank
      *mode = 5;
      return;
    }
  }
  // E^-1 by back substitution, column by column.
  std::fill(Einv, Einv + n * n, 0.0);
  for (int c = 0; c < n; ++c) {
    double* inv_c = Einv + c * n;  // column c of E^-1: rows 0..c
    inv_c[c] = 1.0 / E[c + c * n];
    for (int i = 1; i <= c; ++i) {
      const int r = c - i;
      double sum = 0;
      for (int k = r + 1; k <= c; ++k) sum += E[r + k * n] * inv_c[k];
      inv_c[r] = -sum / E[r + r * n];
    }
  }
  // Rows of G x >= h: A x >= -b (the linearised constraints), x >= xl, -x >= -xu; each as
  // G E^-1, from the row's non-zeros, and h~ = h - (G E^-1) f.
  auto finishRow = [&](int r, double h) {
    double* gr = Gt + r * n;
    double sum = 0;
    for (int j = 0; j < n; ++j) sum += gr[j] * f[j];
    ht[r] = h - sum;
  };
  for (int r = 0; r < m; ++r) {
    double* gr = Gt + r * n;
    std::fill(gr, gr + n, 0.0);
    for (int k = 0; k < n; ++k) {
      const double ark = a[r + k * la];
      if (ark == 0.0) continue;
      for (int j = k; j < n; ++j) gr[j] += ark * Einv[k + j * n];  // row k of E^-1 starts at k
    }
    finishRow(r, -b[r]);
  }
  for (int i = 0; i < n; ++i) {
    double* lo = Gt + (m + i) * n;
    double* hi = Gt + (m + n + i) * n;
    for (int j = 0; j < n; ++j) {
      lo[j] = j < i ? 0.0 : Einv[i + j * n];
      hi[j] = -lo[j];
    }
    finishRow(m + i, xl[i]);
    finishRow(m + n + i, -xu[i]);
  }

  // LDP: min ||y|| s.t. Gt y >= ht, through its dual NNLS: columns [Gt(r,:)^T; ht_r], rhs e_{n+1}.
  const int n1 = n + 1;
  for (int r = 0; r < mg; ++r) {
    double* ar = A + r * n1;
    std::memcpy(ar, Gt + r * n, sizeof(double) * n);
    ar[n] = ht[r];
  }
  std::fill(nb, nb + n, 0.0);
  nb[n] = 1.0;
  double rnorm = 0;
  *mode = nnls(A, n1, mg, nb, u, rnorm, nw, nz, indx);
  if (*mode != 1) return;
  *mode = 4;  // inequality constraints incompatible
  if (rnorm <= 0.0) return;
  double hu = 0;
  for (int r = 0; r < mg; ++r) hu += ht[r] * u[r];
  double fac = 1.0 - hu;
  if ((1.0 + fac) - 1.0 <= 0.0) return;
  *mode = 1;
  fac = 1.0 / fac;
  std::fill(yl, yl + n, 0.0);
  for (int r = 0; r < mg; ++r) {
    if (u[r] == 0.0) continue;
    const double* gr = Gt + r * n;
    for (int j = 0; j < n; ++j) yl[j] += gr[j] * u[r];
  }
  for (int j = 0; j < n; ++j) yl[j] *= fac;

  // x = E^-1 (y + f); multipliers fac * u in row order (constraints, lower, upper bounds).
  for (int j = 0; j < n; ++j) yl[j] += f[j];
  for (int r = 0; r < n; ++r) {
    double sum = 0;
    for (int k = r; k < n; ++k) sum += Einv[r + k * n] * yl[k];
    x[r] = sum;
  }
  for (int r = 0; r < mg; ++r) y[r] = fac * u[r];
  // NLopt: bounds are strictly obeyed despite round-off.
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], xl[i], xu[i]);
}
