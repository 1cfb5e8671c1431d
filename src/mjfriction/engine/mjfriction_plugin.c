// mjfriction's friction laws and servo firmwares as MuJoCo engine plugins (actuator plugins
// "mjfriction.friction" and "mjfriction.servo", the latter at the end of this file).
//
// Each frictional joint carries one actuator <plugin plugin="mjfriction.friction" joint="..." actdim="n">
// whose <config> names the law ("law") and its parameters, in the units and under the names of the scenario's
// [friction] table (docs/engine-plugin.md). The law's internal state (LuGre's z, the stick/slip mode of a
// static law) is the actuator's activation: MuJoCo integrates it, so mj_resetData, mj_getState/mj_setState,
// mjd_transitionFD, mujoco.rollout and mujoco.batch see it.
//
// The arithmetic is the readable Python reference's (mjfriction.friction, the stick solve of
// mjfriction.friction.stick and the dispatcher's force assembly in mjfriction.injection.dispatch) in the same
// order of floating-point operations (Python's min/max written as their comparisons);
// tests/plants/test_engine_plugin.py compares them law by law, bit for bit on one joint, and where several
// stuck joints are solved together bit for bit with LAPACK's dgesv handed over (mjfriction_set_gesv), to 1e-12
// with the library's own LU.
//
// The last friction actuator's instance (in instance order) solves every friction force of the step
// together in its `compute` (MuJoCo calls actuator plugins after every built-in actuator force): the
// generalised force of everything but friction (passive, applied, Cartesian applied, bias and every other
// actuator through its moment), M^-1 of it and of the friction dofs' unit vectors (mj_solveM), and the
// coupled stick solve; it writes each friction actuator's force and its law's next state as the activation
// rate (next - now)/h, which MuJoCo's Euler update of the activation turns into the next state.

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <float.h>
#include <pthread.h>
#include <stdarg.h>

#include <mujoco/mujoco.h>

#include "generated/params.h"  // the laws' and firmwares' parameters, written from the Python declarations

#define NPARAM 16
#define LOAD_DRIVE (NPARAM - 2)
#define LOAD_EXT (NPARAM - 1)

enum { TUSTIN = LAW_TUSTIN, CLASSICAL = LAW_CLASSICAL, STRIBECK = LAW_STRIBECK, KARNOPP = LAW_KARNOPP,
       LUGRE = LAW_LUGRE, DAHL = LAW_DAHL, MODIFIED_DAHL = LAW_MODIFIED_DAHL, WALRATH = LAW_WALRATH,
       EXTENDED = LAW_EXTENDED };
enum { ROLE_FREE = 0, ROLE_HELD = 1, ROLE_SLIDING = 2 };
static const double STICK = 1.0, SLIP = 0.0;

// every configuration attribute of the plugin: "law", the union of the laws' parameters and the optional
// position-periodic torque on the joint (built at load)
static const char* RIPPLE_KEYS[3] = {"ripple_amplitude", "ripple_periods", "ripple_phase"};
static const char* ATTRIBUTES[1 + NLAWS * MAXNAMES + 3];
static int NATTRIBUTES = 0;

// --------------------------------------------------------------------------------------------------------
// Messages, each once. A configuration the plugin refuses fails its `init` with MuJoCo's error (mju_error: the
// compiler's or mj_makeData's one message, naming the key; a warning before a failed init would be repeated by
// MuJoCo's "plugin->init failed" message). An edit at run time that cannot be honoured is refused with MuJoCo's
// warning (mju_warning) the first time the data meets it.

static _Thread_local char REASON[1024];  // why the last build failed

static void say(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
static void say(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  vsnprintf(REASON, sizeof(REASON), fmt, args);
  va_end(args);
}

// a run-time warning, the first time *seen lacks `bit`
static void warn_once(int* seen, int bit, const char* fmt, ...) __attribute__((format(printf, 3, 4)));
static void warn_once(int* seen, int bit, const char* fmt, ...) {
  if (*seen & bit) return;
  *seen |= bit;
  char text[1024];
  va_list args;
  va_start(args, fmt);
  vsnprintf(text, sizeof(text), fmt, args);
  va_end(args);
  mju_warning("%s", text);
}

enum { SEEN_RK4 = 1, SEEN_GEAR0 = 2, SEEN_TIMESTEP = 4 };

// --------------------------------------------------------------------------------------------------------
// The one configuration parser: a key's text read against its declaration (generated/params.h)

// 0 and the value in *out; -1 after a message naming the key. `who` names the plugin and instance.
static int parse_value(const mjModel* m, int instance, const char* who, const ParamSpec* ps, int required,
                       double* out) {
  const char* text = mj_getPluginConfig(m, instance, ps->name);
  if (!text || !text[0]) {
    if (required) {
      say("%s: key '%s': expected a value", who, ps->name);
      return -1;
    }
    *out = 0.0;
    return 0;
  }
  if (ps->kind == 1) {
    if (!strcmp(text, "true") || !strcmp(text, "1")) {
      *out = 1.0;
      return 0;
    }
    if (!strcmp(text, "false") || !strcmp(text, "0")) {
      *out = 0.0;
      return 0;
    }
    say("%s: key '%s': expected true or false (got '%s')", who, ps->name, text);
    return -1;
  }
  if (ps->kind == 2) {
    const char* c = ps->choices;
    for (int index = 0; *c; index++) {
      const char* bar = strchr(c, '|');
      size_t n = bar ? (size_t)(bar - c) : strlen(c);
      if (strlen(text) == n && !strncmp(text, c, n)) {
        *out = index;
        return 0;
      }
      c += n + (bar ? 1 : 0);
    }
    say("%s: key '%s': expected one of %s (got '%s')", who, ps->name, ps->choices, text);
    return -1;
  }
  char* end = NULL;
  double x = strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (!end || *end || !isfinite(x)) {
    say("%s: key '%s': expected a finite number (got '%s')", who, ps->name, text);
    return -1;
  }
  // the Python parameters' ranges (mjfriction.params._check_range), a positive value a normal double
  if (ps->has_min && (x < ps->min || (ps->exclusive_min && x == ps->min))) {
    say("%s: key '%s': expected a value %s %g (got %s)", who, ps->name, ps->exclusive_min ? ">" : ">=", ps->min,
        text);
    return -1;
  }
  if (ps->has_min && ps->exclusive_min && ps->min == 0.0 && x < DBL_MIN) {  // a subnormal: 1/x overflows
    say("%s: key '%s': expected a value > 0 that is a normal double (>= %g) (got %s)", who, ps->name, DBL_MIN,
        text);
    return -1;
  }
  if (ps->has_max && x > ps->max) {
    say("%s: key '%s': expected a value <= %g (got %s)", who, ps->name, ps->max, text);
    return -1;
  }
  *out = x;
  return 0;
}

static double sgn(double x) { return (double)((x > 0.0) - (x < 0.0)); }

static double exp_relax(double x, double target, double rate, double h) {
  return target + (x - target) * exp(-rate * h);
}

static int is_static(int code) {
  return code == TUSTIN || code == CLASSICAL || code == STRIBECK || code == EXTENDED;
}

// ExtendedFriction.level at the loads in p[LOAD_DRIVE], p[LOAD_EXT]
static double extended_level(const double* p, double v) {
  double tm = p[LOAD_DRIVE], te = p[LOAD_EXT];
  // at rest the Stribeck factor is exactly 1 (pow(0, alpha > 0) is +0, exp(-0) is 1): a held joint's limit
  // without the two calls
  double stribeck = (v == 0.0 && p[11] > 0.0) ? 1.0 : exp(-pow(fabs(v / p[10]), p[11]));
  if (p[13] != 0.0) {  // directional
    double f = p[0] + fabs(te * p[5] - tm * p[4]);
    f += stribeck * p[1];
    f += fabs(te * p[7] - tm * p[6]) * stribeck;
    if (sgn(te) != sgn(tm)) {
      double quad = 0.0;
      if (fabs(te) < fabs(tm)) quad += p[9] * pow(fabs(te), 2.0);
      if (fabs(te) > fabs(tm)) quad += p[8] * pow(fabs(tm), 2.0);
      f += stribeck * quad;
    }
    return f;
  }
  double g = fabs(te - tm);
  double f = p[0] + p[2] * g;
  f += stribeck * p[1];
  f += p[3] * g * stribeck;
  return f;
}

// slip_force of the static laws
static double slip_force(int code, const double* p, double v, double s) {
  if (code == EXTENDED) return s * extended_level(p, v) + p[12] * v;
  if (code == TUSTIN) {
    double e = exp(-fabs(v) / p[3]);
    double f = p[1] + (p[0] - p[1]) * e - p[2] * fabs(v);
    return (f > 0.0 ? f : 0.0) * s;
  }
  if (code == CLASSICAL) {
    if (s > 0) return p[2] + p[4] * v;
    return -p[3] + p[5] * v;
  }
  double drop = (p[0] - p[1]) * exp(-pow(fabs(v) / p[3], p[4]));  // STRIBECK
  return (p[1] + drop) * s + p[2] * v;
}

static int role(int code, const double* p, double v, double state) {
  if (is_static(code)) return (state == STICK || v == 0.0) ? ROLE_HELD : ROLE_SLIDING;
  if (code == KARNOPP) return (p[4] != 0.0 && fabs(v) < p[2]) ? ROLE_HELD : ROLE_FREE;
  return ROLE_FREE;
}

static double hold_limit(int code, const double* p, double s) {
  if (code == TUSTIN) return p[0];
  if (code == CLASSICAL) return s > 0 ? p[0] : p[1];
  if (code == STRIBECK) return p[0];
  if (code == EXTENDED) return extended_level(p, 0.0);
  return p[1];  // KARNOPP: fs
}

// (force, state) of a held joint breaking away in direction s
static void breakaway_force(int code, const double* p, double s, double* f, double* state) {
  if (code == KARNOPP) {
    *f = s * p[1];
    *state = 0.0;
    return;
  }
  *f = slip_force(code, p, 0.0, s);
  *state = SLIP;
}

static void slide(int code, const double* p, double v, double* f, double* state) {
  *f = slip_force(code, p, v, sgn(v));
  *state = SLIP;
}

static double held_state(int code) { return is_static(code) ? STICK : 0.0; }

static double dahl_relax(double f, double v, double h, double sigma, double fc, double i) {
  double s = sgn(v);
  if (s == 0.0 || h <= 0.0) return f;
  double u = 1.0 - f * s / fc;
  double w = fabs(u);
  double a = sigma * fabs(v) / fc;
  double w_new;
  if (w == 0.0) {
    w_new = 0.0;
  } else if (i == 1.0) {
    w_new = w * exp(-a * h);
  } else {
    double base = pow(w, 1.0 - i) - (1.0 - i) * a * h;
    w_new = base <= 0.0 ? 0.0 : pow(base, 1.0 / (1.0 - i));
  }
  return s * fc * (1.0 - copysign(w_new, u));
}

// step of a law in the FREE role: force and the state at the end of the step
static void step(int code, const double* p, double v, double state, double a, double w, double h, double* f,
                 double* next) {
  if (code == LUGRE) {
    double z = state;
    if (v == 0.0) {
      *f = p[0] * z;
      *next = z;
      return;
    }
    double g = p[3] + (p[4] - p[3]) * exp(-pow(v / p[5], 2.0));
    double z_new = exp_relax(z, g * sgn(v) / p[0], p[0] * fabs(v) / g, h);
    *f = p[0] * z + p[1] * (z_new - z) / h + p[2] * v;
    *next = z_new;
    return;
  }
  if (code == DAHL) {
    *f = state;
    *next = dahl_relax(state, v, h, p[0], p[1], p[2]);
    return;
  }
  if (code == MODIFIED_DAHL) {
    double z = state;
    *f = z + p[2] * v;
    if (p[5] == 0.0) {  // exact
      double fv = (p[0] + p[1] * exp(-pow(v / p[4], 2.0))) * sgn(v);
      *next = exp_relax(z, fv, fabs(v) / p[3], h);
    } else {
      double r = h * fabs(v) / p[3];
      if (r > p[6]) {
        *next = p[0] * sgn(v);
      } else {
        double fv = (p[0] + p[1] * exp(-pow(v / p[4], 2.0))) * sgn(v);
        *next = (1.0 - r) * z + r * fv;
      }
    }
    return;
  }
  if (code == WALRATH) {
    double rate;
    if (p[2] > 0.0) {
      rate = p[2];
    } else {
      rate = p[0] > 0.0 ? p[1] * fabs(v) / p[0] : 0.0;
    }
    *f = state;
    *next = exp_relax(state, p[0] * sgn(v), rate, h);
    return;
  }
  if (code == KARNOPP) {
    if (fabs(v) >= p[2]) {
      *f = p[0] * sgn(v) + p[3] * v;
      *next = 0.0;
      return;
    }
    double fb = a / w;  // the original (not dead-beat) band force; the dead-beat band is the HELD role
    *f = copysign(fmin(fabs(fb), p[1]), fb);
    *next = 0.0;
    return;
  }
  *f = 0.0;  // static laws never take this role
  *next = state;
}

// --------------------------------------------------------------------------------------------------------
// The stick solve (mjfriction.friction.stick.solve_stick)

static void solve_one(int code, const double* p, double v, double state, double a, double w, double h,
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
    if (s == 0.0 || fabs(f_hold) <= hold_limit(code, p, s)) {
      *f = f_hold;
      *next = held_state(code);
    }
  }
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

void mjfriction_set_gesv(void* f) { GESV = (gesv_fn)f; }

int mjfriction_has_gesv(void) { return GESV != NULL; }

typedef struct {
  int* roles;
  int* stuck;
  int* caught_order;
  int* catch_;
  char* held;
  char* is_caught;
  char* released;
  double* A;
  double* rhs;
  int* ipiv;
} Work;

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
static void solve(int k, const int* codes, const double* params, const double* v, const double* states,
                  const double* a, const double* W, double h, double* f, double* next, Work* w) {
  if (k == 1) {
    solve_one(codes[0], params, v[0], states[0], a[0], W[0], h, &f[0], &next[0]);
    return;
  }
  for (int i = 0; i < k; i++) {
    f[i] = 0.0;
    next[i] = states[i];
    w->roles[i] = role(codes[i], params + i * NPARAM, v[i], states[i]);
  }
  for (int i = 0; i < k; i++) {
    if (w->roles[i] == ROLE_SLIDING) slide(codes[i], params + i * NPARAM, v[i], &f[i], &next[i]);
  }
  for (int i = 0; i < k; i++) {
    if (w->roles[i] == ROLE_FREE) {
      step(codes[i], params + i * NPARAM, v[i], states[i], a_eff(i, k, a, W, f), W[i * k + i], h, &f[i],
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
      double level = hold_limit(codes[i], params + i * NPARAM, s);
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
        breakaway_force(codes[worst], params + worst * NPARAM, sgn(f[worst]), &f[worst], &next[worst]);
      } else {
        int m = 0;
        for (int q = 0; q < n_caught; q++) {
          if (w->caught_order[q] != worst) w->caught_order[m++] = w->caught_order[q];
        }
        n_caught = m;
        w->is_caught[worst] = 0;
        slide(codes[worst], params + worst * NPARAM, v[worst], &f[worst], &next[worst]);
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

// --------------------------------------------------------------------------------------------------------
// The plugin instance: the configuration of one friction actuator; the last instance's context serves all.

typedef struct {
  const mjModel* model;  // the model it was built for (a rollout may step one MjData with several models)
  int leader;       // this instance solves every friction of the step
  int k, nv;        // friction actuators, dofs
  int* actuators;   // friction actuators' force outputs, in actuator order
  int* act_ids;     // ... and their actuator ids
  char* on;         // ... which act this step
  int* idx;         // the acting ones' indices
  int* sub_codes;   // their codes and parameters, compacted, where some do not act
  double* sub_params;
  int* codes;
  int* dofs;
  int* act_adr;     // -1: no state
  double* params;   // k x NPARAM
  int ndrive;       // every other actuator's force outputs: on a hinge or slide by gear, the others by moment rows
  int* drive_ids;   // output addresses
  int* drive_dofs;  // -1: not a joint transmission
  int seen;         // the run-time warnings given (SEEN_*)
  double* ld;       // the factor of M the columns of M^-1 in sol were solved with
  int ld_valid;
  int nripple;      // position-periodic torques A sin(N q + phi) written into qfrc_applied before the solve
  int* ripple_dof;
  int* ripple_qadr;
  double* ripple;   // nripple x (A, N, phi)
  double *rhs, *sol, *v, *states, *a, *W, *f, *next;
  Work work;
} Ctx;

static const char* PLUGIN_NAME = "mjfriction.friction";
static int FRICTION_SLOT = -1;

static int law_index(const char* name) {
  for (int q = 0; q < NLAWS; q++) {
    if (!strcmp(LAWS[q].name, name)) return q;
  }
  return -1;
}

static int is_friction_instance(const mjModel* m, int instance) {
  return m->plugin[instance] == FRICTION_SLOT;
}

// the law and parameters of one instance; -1 (and a message naming the key) where the configuration is wrong
static int read_config(const mjModel* m, int instance, int* code, double* p, int* nstate) {
  char who[96];
  snprintf(who, sizeof(who), "mjfriction.friction (plugin instance %d)", instance);
  const char* name = mj_getPluginConfig(m, instance, "law");
  int q = name ? law_index(name) : -1;
  if (q < 0) {
    char known[256] = "";
    for (int r = 0; r < NLAWS; r++) {
      strncat(known, r ? ", " : "", sizeof(known) - strlen(known) - 1);
      strncat(known, LAWS[r].name, sizeof(known) - strlen(known) - 1);
    }
    say("%s: key 'law': expected one of %s (got '%s')", who, known, name ? name : "");
    return -1;
  }
  const LawSpec* law = &LAWS[q];
  memset(p, 0, NPARAM * sizeof(double));
  for (int j = 0; j < law->nparam; j++) {
    if (parse_value(m, instance, who, &law->params[j], 1, &p[j])) return -1;
  }
  for (int r = 0; r < law->nordered; r++) {  // the law's ordered pairs (low <= high), as its validate()
    int lo = law->ordered[r][0], hi = law->ordered[r][1];
    if (p[lo] > p[hi]) {
      say("%s: key '%s': expected a value <= %s = %g (got %g)", who, law->params[lo].name, law->params[hi].name,
          p[hi], p[lo]);
      return -1;
    }
  }
  if (law->one_positive[0] >= 0 && (p[law->one_positive[0]] > 0.0) == (p[law->one_positive[1]] > 0.0)) {
    say("%s: key '%s': expected exactly one of %s and %s to be positive", who,
        law->params[law->one_positive[0]].name, law->params[law->one_positive[0]].name,
        law->params[law->one_positive[1]].name);
    return -1;
  }
  for (int a = 1; a < NATTRIBUTES - 3; a++) {  // a value the law does not use is refused, not ignored
    int used = 0;
    for (int j = 0; j < law->nparam; j++) used |= !strcmp(ATTRIBUTES[a], law->params[j].name);
    const char* text = mj_getPluginConfig(m, instance, ATTRIBUTES[a]);
    if (!used && text && text[0]) {
      say("%s: key '%s': expected only the keys of law '%s'", who, ATTRIBUTES[a], law->name);
      return -1;
    }
  }
  *code = law->code;
  *nstate = law->nstate;
  return 0;
}

static void free_ctx(Ctx* c) {
  if (!c) return;
  free(c->actuators);
  free(c->codes);
  free(c->dofs);
  free(c->act_adr);
  free(c->params);
  free(c->drive_ids);
  free(c->drive_dofs);
  free(c->act_ids);
  free(c->ld);
  free(c->on);
  free(c->idx);
  free(c->sub_codes);
  free(c->sub_params);
  free(c->ripple_dof);
  free(c->ripple_qadr);
  free(c->ripple);
  free(c->rhs);
  free(c->sol);
  free(c->v);
  free(c->states);
  free(c->a);
  free(c->W);
  free(c->f);
  free(c->next);
  free(c->work.roles);
  free(c->work.stuck);
  free(c->work.caught_order);
  free(c->work.catch_);
  free(c->work.held);
  free(c->work.is_caught);
  free(c->work.released);
  free(c->work.A);
  free(c->work.rhs);
  free(c->work.ipiv);
  free(c);
}

static Ctx* fail(Ctx* c) {
  free_ctx(c);
  return NULL;
}

// the optional ripple of an instance: all three keys or none
static int read_ripple(const mjModel* m, int instance, Ctx* c, int dof, int qadr) {
  int given = 0;
  for (int k = 0; k < 3; k++) {
    const char* text = mj_getPluginConfig(m, instance, RIPPLE_KEYS[k]);
    given += text && text[0];
  }
  if (!given) return 0;
  if (given != 3) {
    say("mjfriction.friction (plugin instance %d): key 'ripple_amplitude': expected ripple_amplitude, "
                "ripple_periods and ripple_phase together", instance);
    return -1;
  }
  double* r = c->ripple + 3 * c->nripple;
  char who[96];
  snprintf(who, sizeof(who), "mjfriction.friction (plugin instance %d)", instance);
  for (int k = 0; k < 3; k++) {
    ParamSpec spec = {RIPPLE_KEYS[k], 0, 0, 0.0, 0, 0, 0.0, ""};
    if (parse_value(m, instance, who, &spec, 1, &r[k])) return -1;
  }
  c->ripple_dof[c->nripple] = dof;
  c->ripple_qadr[c->nripple] = qadr;
  c->nripple++;
  return 0;
}

// the context of one instance for model m (NULL, with a warning, where the model is wrong)
static Ctx* friction_build(const mjModel* m, int instance) {
  int code, nstate;
  double p[NPARAM];
  if (read_config(m, instance, &code, p, &nstate)) return NULL;
  int mine = -1, count = 0;
  for (int i = 0; i < m->nactuator; i++) {
    if (m->actuator_plugin[i] == instance) {
      mine = i;
      count++;
    }
  }
  if (count != 1) {
    say("mjfriction.friction (plugin instance %d): expected one actuator per instance (got %d)", instance,
                count);
    return NULL;
  }
  if (m->actuator_trntype[mine] != mjTRN_JOINT ||
      (m->jnt_type[m->actuator_trnid[2 * mine]] != mjJNT_SLIDE &&
       m->jnt_type[m->actuator_trnid[2 * mine]] != mjJNT_HINGE)) {
    say("mjfriction.friction (actuator %d): expected a joint transmission on a slide or hinge joint", mine);
    return NULL;
  }
  if (m->actuator_gear[6 * m->actuator_outadr[mine]] != 1.0) {
    say("mjfriction.friction (actuator %d): expected gear 1 (the friction force is in joint units)", mine);
    return NULL;
  }
  if (m->actuator_actnum[mine] != nstate) {
    say("mjfriction.friction (actuator %d): expected actdim=\"%d\" for its law", mine, nstate);
    return NULL;
  }
  if (m->opt.integrator == mjINT_RK4) {
    say("mjfriction.friction: expected the Euler or implicitfast integrator (RK4 would evaluate the "
                "friction state update four times per step)");
    return NULL;
  }
  int leader = -1;  // the last friction instance: every other plugin actuator's force is computed before it
  for (int q = 0; q < m->nplugin; q++) {
    if (is_friction_instance(m, q)) leader = q;
  }
  Ctx* c = (Ctx*)calloc(1, sizeof(Ctx));
  if (!c) return NULL;
  c->model = m;
  c->leader = leader == instance;
  if (!c->leader) return c;
  // the leader's context: every friction actuator of the model, in actuator order
  int k = 0;
  for (int i = 0; i < m->nactuator; i++) {
    k += m->actuator_plugin[i] >= 0 && is_friction_instance(m, m->actuator_plugin[i]);
  }
  int nv = m->nv;
  c->k = k;
  c->nv = nv;
  c->actuators = (int*)calloc(k, sizeof(int));
  c->codes = (int*)calloc(k, sizeof(int));
  c->dofs = (int*)calloc(k, sizeof(int));
  c->act_adr = (int*)calloc(k, sizeof(int));
  c->params = (double*)calloc(k * NPARAM, sizeof(double));
  c->drive_ids = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->drive_dofs = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->act_ids = (int*)calloc(k, sizeof(int));
  c->ld = (double*)calloc(m->nC ? m->nC : 1, sizeof(double));
  c->on = (char*)calloc(k, 1);
  c->idx = (int*)calloc(k, sizeof(int));
  c->sub_codes = (int*)calloc(k, sizeof(int));
  c->sub_params = (double*)calloc(k * NPARAM, sizeof(double));
  c->rhs = (double*)calloc((k + 1) * nv, sizeof(double));
  c->sol = (double*)calloc((k + 1) * nv, sizeof(double));
  c->v = (double*)calloc(k, sizeof(double));
  c->states = (double*)calloc(k, sizeof(double));
  c->a = (double*)calloc(k, sizeof(double));
  c->W = (double*)calloc(k * k, sizeof(double));
  c->f = (double*)calloc(k, sizeof(double));
  c->next = (double*)calloc(k, sizeof(double));
  c->work.roles = (int*)calloc(k, sizeof(int));
  c->work.stuck = (int*)calloc(k, sizeof(int));
  c->work.caught_order = (int*)calloc(k, sizeof(int));
  c->work.catch_ = (int*)calloc(k, sizeof(int));
  c->work.held = (char*)calloc(k, 1);
  c->work.is_caught = (char*)calloc(k, 1);
  c->work.released = (char*)calloc(k, 1);
  c->work.A = (double*)calloc(k * k, sizeof(double));
  c->work.rhs = (double*)calloc(k, sizeof(double));
  c->work.ipiv = (int*)calloc(k, sizeof(int));
  c->ripple_dof = (int*)calloc(k, sizeof(int));
  c->ripple_qadr = (int*)calloc(k, sizeof(int));
  c->ripple = (double*)calloc(3 * k, sizeof(double));
  if (!c->ripple_dof || !c->ripple_qadr || !c->ripple || !c->actuators || !c->codes || !c->dofs || !c->act_adr || !c->params || !c->drive_ids || !c->drive_dofs ||
      !c->act_ids || !c->ld || !c->on || !c->idx || !c->sub_codes || !c->sub_params || !c->rhs || !c->sol || !c->v || !c->states || !c->a || !c->W || !c->f || !c->next ||
      !c->work.roles || !c->work.stuck || !c->work.caught_order || !c->work.catch_ || !c->work.held ||
      !c->work.is_caught || !c->work.released || !c->work.A || !c->work.rhs || !c->work.ipiv) {
    return fail(c);
  }
  int j = 0;
  for (int i = 0; i < m->nactuator; i++) {
    int inst = m->actuator_plugin[i];
    if (inst >= 0 && is_friction_instance(m, inst)) {
      int ns;
      if (read_config(m, inst, &c->codes[j], c->params + j * NPARAM, &ns)) return fail(c);
      c->actuators[j] = m->actuator_outadr[i];  // where its force goes
      c->act_ids[j] = i;
      c->dofs[j] = m->jnt_dofadr[m->actuator_trnid[2 * i]];
      c->act_adr[j] = ns ? m->actuator_actadr[i] : -1;
      for (int q = 0; q < j; q++) {
        if (c->dofs[q] == c->dofs[j]) {
          say("mjfriction.friction: expected one friction actuator per joint (actuators %d and %d)",
                      c->actuators[q], i);
          return fail(c);
        }
      }
      c->rhs[(j + 1) * nv + c->dofs[j]] = 1.0;  // rows 1..k: the friction dofs' unit vectors
      if (read_ripple(m, inst, c, c->dofs[j], m->jnt_qposadr[m->actuator_trnid[2 * i]])) return fail(c);
      j++;
    } else {
      if (inst >= 0 && inst > instance) {  // its force would be computed after this solve: last step's
        say("mjfriction.friction: expected every other plugin actuator (actuator %d) before the last "
                    "friction actuator's plugin instance", i);
        return fail(c);
      }
      int single = m->actuator_trntype[i] == mjTRN_JOINT && m->actuator_outnum[i] == 1 &&
                   (m->jnt_type[m->actuator_trnid[2 * i]] == mjJNT_HINGE ||
                    m->jnt_type[m->actuator_trnid[2 * i]] == mjJNT_SLIDE);
      for (int o = m->actuator_outadr[i]; o < m->actuator_outadr[i] + m->actuator_outnum[i]; o++) {
        c->drive_ids[c->ndrive] = o;  // a force output
        c->drive_dofs[c->ndrive] = single ? m->jnt_dofadr[m->actuator_trnid[2 * i]] : -1;
        c->ndrive++;
      }
    }
  }
  return c;
}

static int friction_init(const mjModel* m, mjData* d, int instance) {
  REASON[0] = 0;
  Ctx* c = friction_build(m, instance);
  if (!c) {
    mju_error("%s", REASON[0] ? REASON : "mjfriction.friction: out of memory");
    return -1;
  }
  d->plugin_data[instance] = (uintptr_t)c;
  return 0;
}

static void friction_destroy(mjData* d, int instance) {
  free_ctx((Ctx*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static int friction_nstate(const mjModel* m, int instance) { return 0; }

static void friction_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data, int instance) {}

// every friction actuator's force 0 and its state unchanged (disabled, or refused)
static void friction_off(const Ctx* c, mjData* d) {
  for (int i = 0; i < c->k; i++) {
    d->actuator_force[c->actuators[i]] = 0.0;
    if (c->act_adr[i] >= 0) d->act_dot[c->act_adr[i]] = 0.0;
  }
}

// Dispatcher._solve (mjfriction.injection.dispatch) in C: every friction force of the step. The model is read
// here, at each step, for what a host may change between steps (the timestep, every gear, the integrator, the
// disabled actuator groups): an edit is honoured, or refused with one message and no friction at all.
static void friction_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  Ctx* c = (Ctx*)d->plugin_data[instance];
  if (c && c->model != m) {  // the data is stepped with another model (mujoco.rollout over several): rebuild
    free_ctx(c);
    REASON[0] = 0;
    c = friction_build(m, instance);
    d->plugin_data[instance] = (uintptr_t)c;
    if (!c) {
      mju_error("mjfriction.friction: the plugin could not be rebuilt for the model this data is stepped with: %s",
                REASON);
      return;
    }
  }
  if (!c || !c->leader) return;  // the leader wrote this actuator's force
  int k = c->k, nv = c->nv;
  if (m->opt.integrator == mjINT_RK4) {
    warn_once(&c->seen, SEEN_RK4, "mjfriction.friction: expected the Euler or implicitfast integrator (RK4 "
              "would evaluate the friction state update four times per step): no friction while it is RK4");
    friction_off(c, d);
    return;
  }
  double h = m->opt.timestep;
  int kk = 0;  // the friction actuators that act this step (not in a disabled group, gear not 0)
  int all_actuation = !(m->opt.disableflags & mjDSBL_ACTUATION);
  for (int i = 0; i < k; i++) {
    int id = c->act_ids[i];
    double gear = m->actuator_gear[6 * c->actuators[i]];
    int on = all_actuation && !mjACTUATORDISABLED(id);
    if (on && gear == 0.0) {
      warn_once(&c->seen, SEEN_GEAR0, "mjfriction.friction (actuator %d): expected a nonzero gear (the friction "
                "force is in joint units, divided by the gear): no friction on its joint while it is 0", id);
      on = 0;
    }
    c->on[i] = on;
    kk += on;
  }
  if (kk < k) friction_off(c, d);
  if (kk == 0) return;
  double* tau = c->rhs;
  for (int q = 0; q < c->nripple; q++) {  // position-periodic torques into qfrc_applied, before it is read
    const double* r = c->ripple + 3 * q;
    d->qfrc_applied[c->ripple_dof[q]] = r[0] * sin(r[1] * d->qpos[c->ripple_qadr[q]] + r[2]);
  }
  for (int j = 0; j < nv; j++) tau[j] = d->qfrc_passive[j] + d->qfrc_applied[j] - d->qfrc_bias[j];
  for (int body = 0; body < m->nbody; body++) {
    const mjtNum* x = d->xfrc_applied + 6 * body;
    double s = 0.0;
    for (int q = 0; q < 6; q++) s += fabs(x[q]);
    if (s != 0.0) mj_applyFT(m, d, x, x + 3, d->xipos + 3 * body, body, tau);
  }
  for (int i = 0; i < k; i++) {  // a load-dependent law's external torque: everything but the drives
    if (c->codes[i] == EXTENDED) c->params[i * NPARAM + LOAD_EXT] = tau[c->dofs[i]];
  }
  // the drives: joint transmissions first (their moment is the gear), then the others by their moment rows
  for (int q = 0; q < c->ndrive; q++) {
    int o = c->drive_ids[q];
    if (c->drive_dofs[q] >= 0) tau[c->drive_dofs[q]] += m->actuator_gear[6 * o] * d->actuator_force[o];
  }
  for (int q = 0; q < c->ndrive; q++) {
    if (c->drive_dofs[q] >= 0) continue;
    int act = c->drive_ids[q];
    int adr = d->moment_rowadr[act], nnz = d->moment_rownnz[act];
    for (int r = 0; r < nnz; r++) tau[d->moment_colind[adr + r]] += d->actuator_moment[adr + r] * d->actuator_force[act];
  }
  for (int i = 0; i < k; i++) {  // ... and its drive torque: what the drives added
    if (c->codes[i] == EXTENDED) {
      c->params[i * NPARAM + LOAD_DRIVE] = tau[c->dofs[i]] - c->params[i * NPARAM + LOAD_EXT];
    }
  }
  // M^-1 of the friction dofs' unit vectors depends on the factor of M alone: solved again only where it changed
  // (a held robot keeps its configuration, so its factor, bit for bit)
  if (c->ld_valid && !memcmp(c->ld, d->qLD, m->nC * sizeof(mjtNum))) {
    mj_solveM(m, d, c->sol, c->rhs, 1);
  } else {
    mj_solveM(m, d, c->sol, c->rhs, k + 1);
    memcpy(c->ld, d->qLD, m->nC * sizeof(mjtNum));
    c->ld_valid = 1;
  }
  // the acting ones, compacted (all of them: the arrays themselves)
  int* codes = c->codes;
  double* params = c->params;
  int n = 0;
  for (int i = 0; i < k; i++) {
    if (!c->on[i]) continue;
    c->idx[n++] = i;
  }
  if (kk < k) {
    for (int q = 0; q < kk; q++) {
      c->sub_codes[q] = c->codes[c->idx[q]];
      memcpy(c->sub_params + q * NPARAM, c->params + c->idx[q] * NPARAM, NPARAM * sizeof(double));
    }
    codes = c->sub_codes;
    params = c->sub_params;
  }
  for (int q = 0; q < kk; q++) {
    int i = c->idx[q];
    c->a[q] = c->sol[c->dofs[i]];
    for (int r = 0; r < kk; r++) c->W[q * kk + r] = c->sol[(1 + i) * nv + c->dofs[c->idx[r]]];
    c->v[q] = d->qvel[c->dofs[i]];
    c->states[q] = c->act_adr[i] >= 0 ? d->act[c->act_adr[i]] : 0.0;
  }
  solve(kk, codes, params, c->v, c->states, c->a, c->W, h, c->f, c->next, &c->work);
  for (int q = 0; q < kk; q++) {
    int i = c->idx[q];
    double gear = m->actuator_gear[6 * c->actuators[i]];
    // a general actuator's 0*ctrl + bias: +0 for -0; the joint sees gear * force
    d->actuator_force[c->actuators[i]] = (gear == 1.0 ? -c->f[q] : -c->f[q] / gear) + 0.0;
    if (c->act_adr[i] >= 0) d->act_dot[c->act_adr[i]] = (c->next[q] - c->states[q]) / h;
  }
}


// --------------------------------------------------------------------------------------------------------
// The servo's firmware ("mjfriction.servo"): mjfriction.actuators.firmware.Firmware.update, once per firmware
// period, held between updates (the servo bench's ServoPendulum.drive/step). Two actuators on one instance, on
// the servo's joint, in this order: the goal (ctrl: the goal position, rad; force: the motor term) and,
// optionally, the torque enable (ctrl: 1 on, 0 off; force: the back-EMF term in voltage mode, 0 otherwise):
// the bench's `motor` and `emf` actuators with their forces computed as MuJoCo computes theirs
// (gain * ctrl + bias). Its state (plugin_state): the rate-limited goal, the held motor command, the held
// enable, the physics steps left until the next update, whether it has started since the last reset, and the
// goals in flight (the command latency: `latency` s, a whole number of periods, the first goal held before it
// arrives). At the first step after a reset the rate-limited goal starts at the joint's position (start
// "position", a robot's: a keyframe reset holds the pose) or at 0 (start "zero", BAM's bench).

enum { S_GOAL = 0, S_CMD, S_EMF, S_COUNT, S_STARTED, S_N };

typedef struct {
  const mjModel* model;  // the model it was built for
  int mode;
  int start_zero;        // start "zero": the limiter from 0 after a reset (BAM's); else from the joint's position
  int nsteps;            // physics steps per firmware period
  int nlatency;          // firmware periods of command latency
  double h;              // the physics step nsteps was found for
  double v[NSERVO];      // the constants, SK_* (generated/params.h)
  double duty_gain, motor_gain, emf_gain;
  int goal_act, enable_act;  // actuator ids (-1: no enable actuator: always on)
  int qadr, dofadr;
  int seen;              // the run-time warnings given (SEEN_*)
  int pending;           // compute found an update due: its results, committed by advance
  double next[3];
} Servo;

static double clip(double x, double lo, double hi) {  // Python's min(max(x, lo), hi)
  double y = lo > x ? lo : x;
  return hi < y ? hi : y;
}

// Firmware.update: the next (goal_smooth, motor command, emf command) from the held goal_smooth
static void firmware_update(const Servo* s, double goal_smooth, double goal, double q, double dq, double period,
                            double enable, double* out) {
  const double* v = s->v;
  double before = goal_smooth;
  if (v[SK_GOAL_RATE] > 0.0) {
    double step = v[SK_GOAL_RATE] * period;
    double lo = goal_smooth - step, hi = goal_smooth + step;
    double y = lo > goal ? lo : goal;  // max(goal, gs - step): the first argument on a tie
    goal_smooth = hi < y ? hi : y;     // min(., gs + step)
  } else {
    goal_smooth = goal;
  }
  double g = goal_smooth;
  out[0] = goal_smooth;
  if (s->mode == MODE_VOLTAGE) {
    double duty = (g - q) * s->duty_gain;
    if (v[SK_FF_COULOMB] != 0.0 || v[SK_FF_VISCOUS] != 0.0) {
      double r = (g - before) / period;
      int sign = (r > 0.0) - (r < 0.0);
      duty += v[SK_R] / v[SK_KT] * (v[SK_FF_COULOMB] * sign + v[SK_FF_VISCOUS] * r) / v[SK_VIN];
    }
    if (v[SK_CURRENT_LIMIT] > 0.0) {
      double center = v[SK_KT] * dq / v[SK_VIN];
      double span = v[SK_R] * v[SK_CURRENT_LIMIT] / v[SK_VIN];
      duty = clip(duty, center - span, center + span);
    }
    duty = clip(duty, -v[SK_MAX_DUTY], v[SK_MAX_DUTY]);
    out[1] = v[SK_VIN] * duty * enable;
    out[2] = enable;
    return;
  }
  if (s->mode == MODE_CURRENT_PD) {
    double amps = (g - q) * v[SK_KP] - v[SK_DAMPING] * sqrt(v[SK_KP]) * dq;
    amps = clip(amps, -v[SK_MAX_CURRENT], v[SK_MAX_CURRENT]) * enable;
    double bound = v[SK_KT] / v[SK_R] * v[SK_VIN];
    double emf = v[SK_KT] * v[SK_KT] * dq / v[SK_R];
    out[1] = clip(v[SK_KT] * amps, -bound - emf, bound - emf);
    out[2] = 0.0;
    return;
  }
  double tau = (g - q) * v[SK_KP] * v[SK_TORQUE_RATIO] - v[SK_DAMPING] * dq;
  out[1] = clip(tau, -v[SK_MAX_TORQUE], v[SK_MAX_TORQUE]) * enable;
  out[2] = 0.0;
}

// a choice key of the servo: its index in `choices`, -1 after a message
static int servo_choice(const mjModel* m, int instance, const char* who, const char* key, const char* choices,
                        int required) {
  ParamSpec spec = {key, 2, 0, 0.0, 0, 0, 0.0, choices};
  const char* text = mj_getPluginConfig(m, instance, key);
  if (!required && (!text || !text[0])) return 0;
  double index;
  return parse_value(m, instance, who, &spec, 1, &index) ? -1 : (int)index;
}

// whole multiples: n steps of h make period (0 where they do not)
static int whole_steps(double period, double h) {
  int n = (int)floor(period / h + 0.5);
  return (n >= 1 && fabs(n * h - period) <= 1e-9 * period) ? n : 0;
}

static int servo_nstate(const mjModel* m, int instance) {
  // the latency's periods (read again, checked, at init: a wrong value fails there with its message)
  const char* lat = mj_getPluginConfig(m, instance, "latency");
  const char* per = mj_getPluginConfig(m, instance, "period");
  double latency = lat && lat[0] ? strtod(lat, NULL) : 0.0, period = per && per[0] ? strtod(per, NULL) : 0.0;
  int n = (latency > 0.0 && period > 0.0 && isfinite(latency / period)) ? whole_steps(latency, period) : 0;
  return S_N + (n > 0 && n < 100000 ? n : 0);
}

static Servo* servo_build(const mjModel* m, int instance) {
  Servo* s = (Servo*)calloc(1, sizeof(Servo));
  if (!s) return NULL;
  char who[96];
  snprintf(who, sizeof(who), "mjfriction.servo (plugin instance %d)", instance);
  s->model = m;
  s->mode = servo_choice(m, instance, who, "mode", SERVO_MODES, 1);
  int start = servo_choice(m, instance, who, "start", SERVO_START, 0);
  if (s->mode < 0 || start < 0) {
    free(s);
    return NULL;
  }
  s->start_zero = start == 1;
  const char* mode = mj_getPluginConfig(m, instance, "mode");
  // the keys its mode reads (the others must be absent: a value the firmware would not use is refused)
  for (int k = 0; k < NSERVO; k++) {
    const ServoKey* key = &SERVO_TABLE[k];
    int needed = (key->modes >> s->mode) & 1;
    const char* text = mj_getPluginConfig(m, instance, key->spec.name);
    if (!needed && text && text[0]) {
      say("%s: key '%s': expected only the keys of mode '%s'", who, key->spec.name, mode);
      free(s);
      return NULL;
    }
    if (needed && parse_value(m, instance, who, &key->spec, !key->optional, &s->v[k])) {
      free(s);
      return NULL;
    }
  }
  s->h = m->opt.timestep;
  s->nsteps = whole_steps(s->v[SK_PERIOD], s->h);
  if (!s->nsteps) {
    say("%s: key 'period': expected a whole number of physics steps of %g s (got %g s)", who, s->h,
        s->v[SK_PERIOD]);
    free(s);
    return NULL;
  }
  s->nlatency = s->v[SK_LATENCY] > 0.0 ? whole_steps(s->v[SK_LATENCY], s->v[SK_PERIOD]) : 0;
  if (s->v[SK_LATENCY] > 0.0 && (!s->nlatency || s->nlatency >= 100000)) {
    say("%s: key 'latency': expected a whole number of firmware periods of %g s (got %g s)", who,
        s->v[SK_PERIOD], s->v[SK_LATENCY]);
    free(s);
    return NULL;
  }
  s->duty_gain = s->v[SK_KP] * s->v[SK_ERROR_GAIN] * s->v[SK_ERROR_GAIN_RATIO];
  s->motor_gain = s->mode == MODE_VOLTAGE ? s->v[SK_KT] / s->v[SK_R] : 1.0;        // the bench's motor gainprm[0]
  s->emf_gain = s->mode == MODE_VOLTAGE ? -(s->v[SK_KT] * s->v[SK_KT]) / s->v[SK_R] : 0.0;  // its emf gainprm[2]
  s->goal_act = s->enable_act = -1;
  int n = 0;
  for (int i = 0; i < m->nactuator; i++) {
    if (m->actuator_plugin[i] != instance) continue;
    if (n == 0) s->goal_act = i;
    if (n == 1) s->enable_act = i;
    n++;
  }
  if (n < 1 || n > 2) {
    say("%s: expected one or two actuators (the goal, then the torque enable; got %d)", who, n);
    free(s);
    return NULL;
  }
  for (int q = 0; q < n; q++) {
    int a = q ? s->enable_act : s->goal_act;
    int j = m->actuator_trnid[2 * a];
    if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_gear[6 * m->actuator_outadr[a]] != 1.0 ||
        j != m->actuator_trnid[2 * s->goal_act] || (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) ||
        m->actuator_actnum[a] != 0) {
      say("mjfriction.servo (actuator %d): expected a joint transmission with gear 1 on the servo's slide or "
          "hinge joint, and no actdim", a);
      free(s);
      return NULL;
    }
  }
  s->qadr = m->jnt_qposadr[m->actuator_trnid[2 * s->goal_act]];
  s->dofadr = m->jnt_dofadr[m->actuator_trnid[2 * s->goal_act]];
  return s;
}

static int servo_init(const mjModel* m, mjData* d, int instance) {
  REASON[0] = 0;
  Servo* s = servo_build(m, instance);
  if (!s) {
    mju_error("%s", REASON[0] ? REASON : "mjfriction.servo: out of memory");
    return -1;
  }
  d->plugin_data[instance] = (uintptr_t)s;
  return 0;
}

// the data's servo for model m (rebuilt where the data is stepped with another model; a failure is an error)
static Servo* servo_of(const mjModel* m, mjData* d, int instance) {
  Servo* s = (Servo*)d->plugin_data[instance];
  if (s && s->model != m) {
    free(s);
    REASON[0] = 0;
    s = servo_build(m, instance);
    d->plugin_data[instance] = (uintptr_t)s;
    if (!s) mju_error("mjfriction.servo: the plugin could not be rebuilt for the model this data is stepped with: %s", REASON);
  }
  return s;
}

static void servo_destroy(mjData* d, int instance) {
  free((Servo*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void servo_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data, int instance) {
  // not started: the first step takes the limiter from the joint's position (or 0) and fills the latency line
  for (int k = 0; k < servo_nstate(m, instance); k++) plugin_state[k] = 0.0;
  if (plugin_data) ((Servo*)plugin_data)->pending = 0;
}

// the servo's physics-step count for the model's timestep now (0, after one message, where the period is not a
// whole number of it: the servo is refused, its torque off, until the timestep fits again)
static int servo_steps(const mjModel* m, Servo* s) {
  if (m->opt.timestep != s->h) {
    s->h = m->opt.timestep;
    s->nsteps = whole_steps(s->v[SK_PERIOD], s->h);
    if (!s->nsteps) {
      warn_once(&s->seen, SEEN_TIMESTEP, "mjfriction.servo (actuator %d): expected a timestep that divides the "
                "firmware period %g s (got %g s): torque off while it does not", s->goal_act, s->v[SK_PERIOD], s->h);
    }
  }
  return s->nsteps;
}

static void servo_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  Servo* s = servo_of(m, d, instance);
  if (!s) return;
  int goal_out = m->actuator_outadr[s->goal_act];
  int nsteps = servo_steps(m, s);
  int actuation = !(m->opt.disableflags & mjDSBL_ACTUATION);
  if (!nsteps) {
    d->actuator_force[goal_out] = 0.0;
    if (s->enable_act >= 0) d->actuator_force[m->actuator_outadr[s->enable_act]] = 0.0;
    s->pending = 0;
    return;
  }
  mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  double q = d->qpos[s->qadr], dq = d->qvel[s->dofadr];
  double cmd = state[S_CMD], emf = state[S_EMF];
  s->pending = state[S_COUNT] <= 0.0;
  if (s->pending) {  // a firmware sample: the drive from the angle and velocity now, held for the period
    double enable = s->enable_act < 0 ? 1.0 : (d->ctrl[m->actuator_ctrladr[s->enable_act]] != 0.0 ? 1.0 : 0.0);
    double goal = d->ctrl[m->actuator_ctrladr[s->goal_act]];
    double smooth = state[S_GOAL];
    if (state[S_STARTED] == 0.0) smooth = s->start_zero ? 0.0 : q;
    if (s->nlatency) {  // the goal sent nlatency periods ago (the first one, before it arrives)
      const mjtNum* line = state + S_N;
      goal = state[S_STARTED] == 0.0 ? goal : line[0];
    }
    firmware_update(s, smooth, goal, q, dq, nsteps * m->opt.timestep, enable, s->next);
    cmd = s->next[1];
    emf = s->next[2];
  }
  int goal_on = actuation && !mjACTUATORDISABLED(s->goal_act);
  d->actuator_force[goal_out] = goal_on ? s->motor_gain * cmd + 0.0 : 0.0;  // MuJoCo's gain * ctrl + bias
  if (s->enable_act >= 0) {  // affine gain 0 + 0 * length + emf_gain * velocity, times ctrl, plus bias
    int o = m->actuator_outadr[s->enable_act];
    double gain = 0.0 + 0.0 * d->actuator_length[o] + s->emf_gain * d->actuator_velocity[o];
    d->actuator_force[o] = actuation && !mjACTUATORDISABLED(s->enable_act) ? gain * emf + 0.0 : 0.0;
  }
}

static void servo_advance(const mjModel* m, mjData* d, int instance) {
  Servo* s = servo_of(m, d, instance);
  if (!s) return;
  if (!s->nsteps) return;
  mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  if (state[S_COUNT] <= 0.0 && s->pending) {
    if (s->nlatency) {  // the goal of this sample enters the line, the oldest leaves it
      mjtNum* line = state + S_N;
      double goal = d->ctrl[m->actuator_ctrladr[s->goal_act]];
      if (state[S_STARTED] == 0.0) {
        for (int q = 0; q < s->nlatency; q++) line[q] = goal;
      }
      for (int q = 0; q + 1 < s->nlatency; q++) line[q] = line[q + 1];
      line[s->nlatency - 1] = goal;
    }
    state[S_GOAL] = s->next[0];
    state[S_CMD] = s->next[1];
    state[S_EMF] = s->next[2];
    state[S_COUNT] = s->nsteps - 1;
    state[S_STARTED] = 1.0;
  } else {
    state[S_COUNT] -= 1.0;
  }
  s->pending = 0;
}

// --------------------------------------------------------------------------------------------------------
// Introspection for the Python side (mjfriction.engine): the laws' table and the kernels themselves

int mjfriction_law_count(void) { return NLAWS; }

const char* mjfriction_law_name(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].name : NULL; }

int mjfriction_law_code(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].code : -1; }

int mjfriction_law_nstate(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].nstate : -1; }

int mjfriction_law_nparam(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].nparam : -1; }

const char* mjfriction_law_param(int q, int j) {
  return (q >= 0 && q < NLAWS && j >= 0 && j < LAWS[q].nparam) ? LAWS[q].params[j].name : NULL;
}

// the coupled solve on given arrays (tests compare it with the Python reference directly)
int mjfriction_solve(int k, const int* codes, const double* params, const double* v, const double* states,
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
  if (ok) solve(k, codes, params, v, states, a, W, h, f, next, &w);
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

// --------------------------------------------------------------------------------------------------------
// Registration, when the library is loaded (mj_loadPluginLibrary, or mjfriction.load_plugin())

static int register_actuator_plugin(const char* name, int nattribute, const char* const* attributes,
                                    int (*nstate)(const mjModel*, int), int (*init)(const mjModel*, mjData*, int),
                                    void (*destroy)(mjData*, int),
                                    void (*reset)(const mjModel*, mjtNum*, void*, int),
                                    void (*compute)(const mjModel*, mjData*, int, int),
                                    void (*advance)(const mjModel*, mjData*, int)) {
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = name;
  plugin.capabilityflags |= mjPLUGIN_ACTUATOR;
  plugin.nattribute = nattribute;
  plugin.attributes = attributes;
  plugin.nstate = nstate;
  plugin.init = init;
  plugin.destroy = destroy;
  plugin.reset = reset;
  plugin.compute = compute;
  plugin.advance = advance;
  return mjp_registerPlugin(&plugin);
}

static const char* SERVO_ATTRIBUTES[NSERVO + 2];

mjPLUGIN_LIB_INIT(mjfriction) {
  NATTRIBUTES = 0;
  ATTRIBUTES[NATTRIBUTES++] = "law";
  for (int q = 0; q < NLAWS; q++) {
    for (int j = 0; j < LAWS[q].nparam; j++) {
      int seen = 0;
      for (int a = 0; a < NATTRIBUTES; a++) seen |= !strcmp(ATTRIBUTES[a], LAWS[q].params[j].name);
      if (!seen) ATTRIBUTES[NATTRIBUTES++] = LAWS[q].params[j].name;
    }
  }
  for (int k = 0; k < 3; k++) ATTRIBUTES[NATTRIBUTES++] = RIPPLE_KEYS[k];
  FRICTION_SLOT = register_actuator_plugin(PLUGIN_NAME, NATTRIBUTES, ATTRIBUTES, friction_nstate, friction_init,
                                           friction_destroy, friction_reset, friction_compute, NULL);
  SERVO_ATTRIBUTES[0] = "mode";
  SERVO_ATTRIBUTES[1] = "start";
  for (int k = 0; k < NSERVO; k++) SERVO_ATTRIBUTES[2 + k] = SERVO_TABLE[k].spec.name;
  register_actuator_plugin("mjfriction.servo", NSERVO + 2, SERVO_ATTRIBUTES, servo_nstate, servo_init, servo_destroy,
                           servo_reset, servo_compute, servo_advance);
}
