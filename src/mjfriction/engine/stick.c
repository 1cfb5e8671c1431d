// The stick solve (mjfriction.friction.stick.solve_stick): the friction forces and next states of one joint or
// of coupled joints in a step, the stuck set held together through the mass matrix (plugin.h).

#include "plugin.h"

// --------------------------------------------------------------------------------------------------------
// The stick solve (mjfriction.friction.stick.solve_stick)

static void solve_one(int code, const LawParams* p, double v, double state, double a, double w, double h,
                      double* f, double* next) {
  int r = role(code, p, v, state);
  if (r == ROLE_FREE) {
    step(code, p, v, state, a, w, h, f, next);
    return;
  }
  if (r == ROLE_HELD) {
    double fh = (v / h + a) / w;
    double s = sgn(fh);
    if (s != 0.0 && fabs(fh) > hold_limit(code, p, s)) {
      breakaway_force(code, p, s, f, next);
      return;
    }
    *f = fh;
    *next = held_state(code);
    return;
  }
  slide(code, p, v, f, next);
  if ((v + h * (a - w * *f)) * sgn(v) <= 0.0) {  // the velocity reaches or crosses zero in this step
    double f_hold = (v / h + a) / w;
    double s = sgn(f_hold);
    double level = fabs(*f);
    if (s == 0.0 || fabs(f_hold) <= fmax(hold_limit(code, p, s), level)) {
      *f = f_hold;
      *next = held_state(code);
    } else {
      *f = s * level;  // an unheld reversal: the friction opposes the end-of-step motion
    }
  }
}

// the most a sliding joint caught at rest in this step is held with: the larger of its static level and its
// friction at the step's speed (a friction that could stop the joint never reverses it)
static double catch_limit(int code, const LawParams* p, double s, double v) {
  double f, state;
  slide(code, p, v, &f, &state);
  return fmax(hold_limit(code, p, s), fabs(f));
}

static double a_eff(int i, int k, const double* a, const double* W, const double* f) {
  double others = 0.0;
  for (int q = 0; q < k; q++) {
    if (q != i && f[q] != 0.0) others += W[i * k + q] * f[q];
  }
  return others != 0.0 ? a[i] - others : a[i];
}

static double coupled(int j, int k, const double* W, const double* f) {
  double acc = 0.0;
  for (int q = 0; q < k; q++) {
    if (f[q] != 0.0 || q == j) acc += W[j * k + q] * f[q];
  }
  return acc;
}

// A x = b for a small dense system (n x n, row-major), in place: LU with partial pivoting
static void dense_solve(int n, double* A, double* b) {
  for (int c = 0; c < n; c++) {
    int piv = c;
    for (int r = c + 1; r < n; r++) {
      if (fabs(A[r * n + c]) > fabs(A[piv * n + c])) piv = r;
    }
    if (piv != c) {
      for (int q = 0; q < n; q++) {
        double t = A[c * n + q];
        A[c * n + q] = A[piv * n + q];
        A[piv * n + q] = t;
      }
      double t = b[c];
      b[c] = b[piv];
      b[piv] = t;
    }
    for (int r = c + 1; r < n; r++) {
      double l = A[r * n + c] / A[c * n + c];
      for (int q = c + 1; q < n; q++) A[r * n + q] -= l * A[c * n + q];
      b[r] -= l * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    double s = b[r];
    for (int q = r + 1; q < n; q++) s -= A[r * n + q] * b[q];
    b[r] = s / A[r * n + r];
  }
}

// LAPACK's dgesv, where the host hands one over (mjfriction_set_gesv: the testbed gives SciPy's, the very
// function its compiled kernels call, so that its runs keep their numbers to the last bit); otherwise, as in a
// plain MuJoCo program, the LU above (the same to about 1e-15 relative). Set once, before any model is made.
typedef void (*gesv_fn)(int* n, int* nrhs, double* a, int* lda, int* ipiv, double* b, int* ldb, int* info);
static gesv_fn GESV = NULL;

MJF_API void mjfriction_set_gesv(void* f) { GESV = (gesv_fn)f; }

MJF_API int mjfriction_has_gesv(void) { return GESV != NULL; }


static void hold_forces(const int* stuck, int n, int k, const double* v, const double* a, const double* W,
                        double* f, double h, Work* w) {
  if (n == 1) {
    int i = stuck[0];
    f[i] = 0.0;
    f[i] = (v[i] / h + a_eff(i, k, a, W, f)) / W[i * k + i];
    return;
  }
  for (int q = 0; q < n; q++) f[stuck[q]] = 0.0;
  if (GESV) {  // column-major, as LAPACK (and NumPy's and Numba's solve, which copy to Fortran order) take it
    for (int q = 0; q < n; q++) {
      int i = stuck[q];
      w->rhs[q] = v[i] / h + a_eff(i, k, a, W, f);
      for (int r = 0; r < n; r++) w->A[q + r * n] = W[i * k + stuck[r]];
    }
    int nn = n, one = 1, info = 0;
    GESV(&nn, &one, w->A, &nn, w->ipiv, w->rhs, &nn, &info);
    if (info == 0) {
      for (int q = 0; q < n; q++) f[stuck[q]] = w->rhs[q];
      return;
    }
  }
  for (int q = 0; q < n; q++) {
    int i = stuck[q];
    w->rhs[q] = v[i] / h + a_eff(i, k, a, W, f);
    for (int r = 0; r < n; r++) w->A[q * n + r] = W[i * k + stuck[r]];
  }
  dense_solve(n, w->A, w->rhs);
  for (int q = 0; q < n; q++) f[stuck[q]] = w->rhs[q];
}

// forces f and next states of k coupled frictional joints (solve_stick's active-set search)
void solve(int k, const int* codes, const LawParams* params, const double* v, const double* states,
                  const double* a, const double* W, double h, double* f, double* next, Work* w) {
  if (k == 1) {
    solve_one(codes[0], params, v[0], states[0], a[0], W[0], h, &f[0], &next[0]);
    return;
  }
  for (int i = 0; i < k; i++) {
    f[i] = 0.0;
    next[i] = states[i];
    w->roles[i] = role(codes[i], params + i, v[i], states[i]);
  }
  for (int i = 0; i < k; i++) {
    if (w->roles[i] == ROLE_SLIDING) slide(codes[i], params + i, v[i], &f[i], &next[i]);
  }
  for (int i = 0; i < k; i++) {
    if (w->roles[i] == ROLE_FREE) {
      step(codes[i], params + i, v[i], states[i], a_eff(i, k, a, W, f), W[i * k + i], h, &f[i],
           &next[i]);
    }
  }
  // held + caught, in that order: held joints in index order, then the caught ones in the order caught
  int n_caught = 0;
  for (int i = 0; i < k; i++) {
    w->held[i] = w->roles[i] == ROLE_HELD;
    w->is_caught[i] = 0;
    w->released[i] = 0;
  }
  for (int round = 0; round < 2 * k + 1; round++) {
    int n = 0;
    for (int i = 0; i < k; i++) {
      if (w->held[i]) w->stuck[n++] = i;
    }
    for (int q = 0; q < n_caught; q++) w->stuck[n++] = w->caught_order[q];
    if (n) hold_forces(w->stuck, n, k, v, a, W, f, h, w);
    int worst = -1;
    double worst_ratio = 0.0;
    for (int q = 0; q < n; q++) {
      int i = w->stuck[q];
      double s = sgn(f[i]);
      if (s == 0.0) continue;
      double level = w->held[i] ? hold_limit(codes[i], params + i, s) : catch_limit(codes[i], params + i, s, v[i]);
      if (fabs(f[i]) > level) {
        double ratio = level > 0 ? fabs(f[i]) / level : INFINITY;
        if (worst < 0 || ratio > worst_ratio) {
          worst = i;
          worst_ratio = ratio;
        }
      }
    }
    if (worst >= 0) {
      w->released[worst] = 1;
      if (w->held[worst]) {
        w->held[worst] = 0;
        breakaway_force(codes[worst], params + worst, sgn(f[worst]), &f[worst], &next[worst]);
      } else {
        int m = 0;
        for (int q = 0; q < n_caught; q++) {
          if (w->caught_order[q] != worst) w->caught_order[m++] = w->caught_order[q];
        }
        n_caught = m;
        w->is_caught[worst] = 0;
        double s = sgn(f[worst]);  // it cannot be stopped: its friction at its speed opposes the new motion
        slide(codes[worst], params + worst, v[worst], &f[worst], &next[worst]);
        f[worst] = s * fabs(f[worst]);
      }
      continue;
    }
    int added = 0;
    for (int j = 0; j < k; j++) {
      if (w->roles[j] == ROLE_SLIDING && !w->is_caught[j] && !w->released[j] &&
          (v[j] + h * (a[j] - coupled(j, k, W, f))) * sgn(v[j]) <= 0.0) {
        w->catch_[added++] = j;
      }
    }
    if (added == 0) break;
    for (int q = 0; q < added; q++) {
      w->caught_order[n_caught++] = w->catch_[q];
      w->is_caught[w->catch_[q]] = 1;
    }
  }
  for (int i = 0; i < k; i++) {
    if (w->held[i] || w->is_caught[i]) next[i] = held_state(codes[i]);
  }
}

// the coupled solve on given arrays (tests compare it with the Python reference directly)
MJF_API int mjfriction_solve(int k, const int* codes, const double* params, const double* v, const double* states,
                     const double* a, const double* W, double h, double* f, double* next) {
  Work w;
  w.roles = (int*)calloc(k, sizeof(int));
  w.stuck = (int*)calloc(k, sizeof(int));
  w.caught_order = (int*)calloc(k, sizeof(int));
  w.catch_ = (int*)calloc(k, sizeof(int));
  w.held = (char*)calloc(k, 1);
  w.is_caught = (char*)calloc(k, 1);
  w.released = (char*)calloc(k, 1);
  w.A = (double*)calloc(k * k, sizeof(double));
  w.rhs = (double*)calloc(k, sizeof(double));
  w.ipiv = (int*)calloc(k, sizeof(int));
  int ok = w.roles && w.stuck && w.caught_order && w.catch_ && w.held && w.is_caught && w.released && w.A && w.rhs &&
           w.ipiv;
  if (ok) solve(k, codes, (const LawParams*)params, v, states, a, W, h, f, next, &w);
  free(w.roles);
  free(w.stuck);
  free(w.caught_order);
  free(w.catch_);
  free(w.held);
  free(w.is_caught);
  free(w.released);
  free(w.A);
  free(w.rhs);
  free(w.ipiv);
  return ok ? 0 : -1;
}

