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
// The first friction actuator's instance (in instance order) solves every friction force of the step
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

#include <mujoco/mujoco.h>

#define NPARAM 16
#define LOAD_DRIVE (NPARAM - 2)
#define LOAD_EXT (NPARAM - 1)
#define MAXNAMES 14

enum { TUSTIN = 1, CLASSICAL, STRIBECK, KARNOPP, LUGRE, DAHL, MODIFIED_DAHL, WALRATH, EXTENDED };
enum { ROLE_FREE = 0, ROLE_HELD = 1, ROLE_SLIDING = 2 };
static const double STICK = 1.0, SLIP = 0.0;

// --------------------------------------------------------------------------------------------------------
// The laws: name, code, number of states, parameters in the kernel's order (a test holds the table to the
// Python laws' fields and numbers of states).

typedef struct {
  const char* name;
  int code;
  int nstate;
  int nparam;
  const char* params[MAXNAMES];
} Law;

static const Law LAWS[] = {
  {"tustin", TUSTIN, 1, 4, {"alpha0", "mu", "alpha2", "x_stri"}},
  {"classical", CLASSICAL, 1, 6, {"fs_pos", "fs_neg", "fk_pos", "fk_neg", "viscous_pos", "viscous_neg"}},
  {"stribeck", STRIBECK, 1, 5, {"fs", "fk", "viscous", "v_stribeck", "shape"}},
  {"karnopp", KARNOPP, 0, 5, {"fc", "fs", "dv", "viscous", "deadbeat"}},
  {"lugre", LUGRE, 1, 6, {"sigma0", "sigma1", "sigma2", "fc", "fs", "vs"}},
  {"dahl", DAHL, 1, 3, {"sigma", "fc", "exponent"}},
  {"modified_dahl", MODIFIED_DAHL, 1, 7, {"alpha0", "alpha1", "alpha2", "eps", "v0", "discretisation",
                                          "switch_ratio"}},
  {"walrath", WALRATH, 1, 3, {"tc", "sigma", "omega"}},
  {"extended", EXTENDED, 1, 14, {"friction_base", "friction_stribeck", "load_friction_base",
                                 "load_friction_stribeck", "load_friction_motor", "load_friction_external",
                                 "load_friction_motor_stribeck", "load_friction_external_stribeck",
                                 "load_friction_motor_quad", "load_friction_external_quad", "dtheta_stribeck",
                                 "alpha", "friction_viscous", "directional"}},
};
#define NLAWS ((int)(sizeof(LAWS) / sizeof(LAWS[0])))

// every configuration attribute of the plugin: "law", the union of the laws' parameters and the optional
// position-periodic torque on the joint (built at load)
static const char* RIPPLE_KEYS[3] = {"ripple_amplitude", "ripple_periods", "ripple_phase"};
static const char* ATTRIBUTES[1 + NLAWS * MAXNAMES + 3];
static int NATTRIBUTES = 0;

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
  double stribeck = exp(-pow(fabs(v / p[10]), p[11]));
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
// The plugin instance: the configuration of one friction actuator; the first instance's context serves all.

typedef struct {
  const mjModel* model;  // the model it was built for (a rollout may step one MjData with several models)
  int leader;       // this instance solves every friction of the step
  int k, nv;        // friction actuators, dofs
  int* actuators;   // friction actuators' force outputs, in actuator order
  int* codes;
  int* dofs;
  int* act_adr;     // -1: no state
  double* params;   // k x NPARAM
  int ndrive;       // every other actuator's force outputs: on a hinge or slide by gear, the others by moment rows
  int* drive_ids;   // output addresses
  int* drive_dofs;  // -1: not a joint transmission
  double* drive_gears;
  double h;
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

static int config_number(const mjModel* m, int instance, const char* key, const Law* law, double* out) {
  const char* text = mj_getPluginConfig(m, instance, key);
  if (!text || !text[0]) {
    mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected a value for law '%s'", instance,
                key, law->name);
    return -1;
  }
  if (!strcmp(key, "deadbeat") || !strcmp(key, "directional")) {
    if (!strcmp(text, "true") || !strcmp(text, "1")) {
      *out = 1.0;
      return 0;
    }
    if (!strcmp(text, "false") || !strcmp(text, "0")) {
      *out = 0.0;
      return 0;
    }
    mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected true or false (got '%s')",
                instance, key, text);
    return -1;
  }
  if (!strcmp(key, "discretisation")) {
    if (!strcmp(text, "paper") || !strcmp(text, "exact")) {
      *out = strcmp(text, "paper") ? 0.0 : 1.0;
      return 0;
    }
    mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected paper or exact (got '%s')",
                instance, key, text);
    return -1;
  }
  char* end = NULL;
  double x = strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (!end || *end || !isfinite(x)) {
    mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected a finite number (got '%s')",
                instance, key, text);
    return -1;
  }
  *out = x;
  return 0;
}

// the law and parameters of one instance; -1 (and a warning naming the key) where the configuration is wrong
static int read_config(const mjModel* m, int instance, int* code, double* p, int* nstate) {
  const char* name = mj_getPluginConfig(m, instance, "law");
  int q = name ? law_index(name) : -1;
  if (q < 0) {
    char known[256] = "";
    for (int r = 0; r < NLAWS; r++) {
      strncat(known, r ? ", " : "", sizeof(known) - strlen(known) - 1);
      strncat(known, LAWS[r].name, sizeof(known) - strlen(known) - 1);
    }
    mju_warning("mjfriction.friction (plugin instance %d): key 'law': expected one of %s (got '%s')", instance,
                known, name ? name : "");
    return -1;
  }
  const Law* law = &LAWS[q];
  memset(p, 0, NPARAM * sizeof(double));
  for (int j = 0; j < law->nparam; j++) {
    if (config_number(m, instance, law->params[j], law, &p[j])) return -1;
  }
  for (int a = 1; a < NATTRIBUTES - 3; a++) {  // a value the law does not use is refused, not ignored
    int used = 0;
    for (int j = 0; j < law->nparam; j++) used |= !strcmp(ATTRIBUTES[a], law->params[j]);
    const char* text = mj_getPluginConfig(m, instance, ATTRIBUTES[a]);
    if (!used && text && text[0]) {
      mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected only the keys of law '%s'",
                  instance, ATTRIBUTES[a], law->name);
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
  free(c->drive_gears);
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
    mju_warning("mjfriction.friction (plugin instance %d): key 'ripple_amplitude': expected ripple_amplitude, "
                "ripple_periods and ripple_phase together", instance);
    return -1;
  }
  double* r = c->ripple + 3 * c->nripple;
  for (int k = 0; k < 3; k++) {
    char* end = NULL;
    const char* text = mj_getPluginConfig(m, instance, RIPPLE_KEYS[k]);
    r[k] = strtod(text, &end);
    if (!end || *end || !isfinite(r[k])) {
      mju_warning("mjfriction.friction (plugin instance %d): key '%s': expected a finite number (got '%s')",
                  instance, RIPPLE_KEYS[k], text);
      return -1;
    }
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
    mju_warning("mjfriction.friction (plugin instance %d): expected one actuator per instance (got %d)", instance,
                count);
    return NULL;
  }
  if (m->actuator_trntype[mine] != mjTRN_JOINT ||
      (m->jnt_type[m->actuator_trnid[2 * mine]] != mjJNT_SLIDE &&
       m->jnt_type[m->actuator_trnid[2 * mine]] != mjJNT_HINGE)) {
    mju_warning("mjfriction.friction (actuator %d): expected a joint transmission on a slide or hinge joint", mine);
    return NULL;
  }
  if (m->actuator_gear[6 * m->actuator_outadr[mine]] != 1.0) {
    mju_warning("mjfriction.friction (actuator %d): expected gear 1 (the friction force is in joint units)", mine);
    return NULL;
  }
  if (m->actuator_actnum[mine] != nstate) {
    mju_warning("mjfriction.friction (actuator %d): expected actdim=\"%d\" for its law", mine, nstate);
    return NULL;
  }
  if (m->opt.integrator == mjINT_RK4) {
    mju_warning("mjfriction.friction: expected the Euler or implicitfast integrator (RK4 would evaluate the "
                "friction state update four times per step)");
    return NULL;
  }
  int leader = -1;
  for (int q = 0; q < m->nplugin; q++) {
    if (is_friction_instance(m, q)) {
      leader = q;
      break;
    }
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
  c->h = m->opt.timestep;
  c->actuators = (int*)calloc(k, sizeof(int));
  c->codes = (int*)calloc(k, sizeof(int));
  c->dofs = (int*)calloc(k, sizeof(int));
  c->act_adr = (int*)calloc(k, sizeof(int));
  c->params = (double*)calloc(k * NPARAM, sizeof(double));
  c->drive_ids = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->drive_dofs = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->drive_gears = (double*)calloc(m->nout ? m->nout : 1, sizeof(double));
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
      !c->drive_gears || !c->rhs || !c->sol || !c->v || !c->states || !c->a || !c->W || !c->f || !c->next ||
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
      c->dofs[j] = m->jnt_dofadr[m->actuator_trnid[2 * i]];
      c->act_adr[j] = ns ? m->actuator_actadr[i] : -1;
      for (int q = 0; q < j; q++) {
        if (c->dofs[q] == c->dofs[j]) {
          mju_warning("mjfriction.friction: expected one friction actuator per joint (actuators %d and %d)",
                      c->actuators[q], i);
          return fail(c);
        }
      }
      c->rhs[(j + 1) * nv + c->dofs[j]] = 1.0;  // rows 1..k: the friction dofs' unit vectors
      if (read_ripple(m, inst, c, c->dofs[j], m->jnt_qposadr[m->actuator_trnid[2 * i]])) return fail(c);
      j++;
    } else {
      if (inst >= 0 && inst > instance) {  // its force would be computed after this solve: last step's
        mju_warning("mjfriction.friction: expected every other plugin actuator (actuator %d) before the first "
                    "friction actuator's plugin instance", i);
        return fail(c);
      }
      int single = m->actuator_trntype[i] == mjTRN_JOINT && m->actuator_outnum[i] == 1 &&
                   (m->jnt_type[m->actuator_trnid[2 * i]] == mjJNT_HINGE ||
                    m->jnt_type[m->actuator_trnid[2 * i]] == mjJNT_SLIDE);
      for (int o = m->actuator_outadr[i]; o < m->actuator_outadr[i] + m->actuator_outnum[i]; o++) {
        c->drive_ids[c->ndrive] = o;  // a force output
        c->drive_dofs[c->ndrive] = single ? m->jnt_dofadr[m->actuator_trnid[2 * i]] : -1;
        c->drive_gears[c->ndrive] = m->actuator_gear[6 * o];
        c->ndrive++;
      }
    }
  }
  return c;
}

static int friction_init(const mjModel* m, mjData* d, int instance) {
  Ctx* c = friction_build(m, instance);
  if (!c) return -1;
  d->plugin_data[instance] = (uintptr_t)c;
  return 0;
}

static void friction_destroy(mjData* d, int instance) {
  free_ctx((Ctx*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static int friction_nstate(const mjModel* m, int instance) { return 0; }

static void friction_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data, int instance) {}

// Dispatcher._solve (mjfriction.injection.dispatch) in C: every friction force of the step
static void friction_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  Ctx* c = (Ctx*)d->plugin_data[instance];
  if (c && c->model != m) {  // the data is stepped with another model (mujoco.rollout over several): rebuild
    free_ctx(c);
    c = friction_build(m, instance);
    d->plugin_data[instance] = (uintptr_t)c;
  }
  if (!c || !c->leader) return;  // the leader wrote this actuator's force
  int k = c->k, nv = c->nv;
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
    if (c->drive_dofs[q] >= 0) tau[c->drive_dofs[q]] += c->drive_gears[q] * d->actuator_force[c->drive_ids[q]];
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
  mj_solveM(m, d, c->sol, c->rhs, k + 1);
  for (int i = 0; i < k; i++) {
    c->a[i] = c->sol[c->dofs[i]];
    for (int j = 0; j < k; j++) c->W[i * k + j] = c->sol[(1 + i) * nv + c->dofs[j]];
    c->v[i] = d->qvel[c->dofs[i]];
    c->states[i] = c->act_adr[i] >= 0 ? d->act[c->act_adr[i]] : 0.0;
  }
  solve(k, c->codes, c->params, c->v, c->states, c->a, c->W, c->h, c->f, c->next, &c->work);
  for (int i = 0; i < k; i++) {
    d->actuator_force[c->actuators[i]] = -c->f[i] + 0.0;  // a general actuator's 0*ctrl + bias: +0 for -0
    if (c->act_adr[i] >= 0) d->act_dot[c->act_adr[i]] = (c->next[i] - c->states[i]) / c->h;
  }
}


// --------------------------------------------------------------------------------------------------------
// The servo's firmware ("mjfriction.servo"): mjfriction.actuators.firmware.Firmware.update, once per firmware
// period, held between updates (the servo bench's ServoPendulum.drive/step). Two actuators on one instance, on
// the servo's joint, in this order: the goal (ctrl: the goal position, rad; force: the motor term) and,
// optionally, the torque enable (ctrl: 1 on, 0 off; force: the back-EMF term in voltage mode, 0 otherwise):
// the bench's `motor` and `emf` actuators with their forces computed as MuJoCo computes theirs
// (gain * ctrl + bias). Its state (plugin_state): the rate-limited goal, the held motor command, the held
// enable, the physics steps left until the next update.

enum { MODE_VOLTAGE = 0, MODE_CURRENT_PD = 1, MODE_TORQUE_PD = 2 };
enum { S_GOAL = 0, S_CMD, S_EMF, S_COUNT, S_N };

static const char* SERVO_KEYS[] = {"mode", "period", "kp", "vin", "error_gain", "error_gain_ratio", "max_duty",
                                   "goal_rate", "kt", "R", "current_limit", "damping", "max_current",
                                   "max_torque", "torque_ratio", "ff_coulomb", "ff_viscous"};
#define NSERVO ((int)(sizeof(SERVO_KEYS) / sizeof(SERVO_KEYS[0])))

typedef struct {
  const mjModel* model;  // the model it was built for
  int mode;
  int nsteps;  // physics steps per firmware period
  double period, kp, vin, error_gain, error_gain_ratio, max_duty, goal_rate, kt, R, current_limit, damping,
      max_current, max_torque, torque_ratio, ff_coulomb, ff_viscous;
  double duty_gain, motor_gain, emf_gain;
  int goal_act, enable_act;  // actuator ids (-1: no enable actuator: always on)
  int qadr, dofadr;
  int pending;               // compute found an update due: its results, committed by advance
  double next[3];
} Servo;

static double clip(double x, double lo, double hi) {  // Python's min(max(x, lo), hi)
  double y = lo > x ? lo : x;
  return hi < y ? hi : y;
}

// Firmware.update: the next (goal_smooth, motor command, emf command) from the held goal_smooth
static void firmware_update(const Servo* s, double goal_smooth, double goal, double q, double dq, double period,
                            double enable, double* out) {
  double before = goal_smooth;
  if (s->goal_rate > 0.0) {
    double step = s->goal_rate * period;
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
    if (s->ff_coulomb != 0.0 || s->ff_viscous != 0.0) {
      double r = (g - before) / period;
      int sign = (r > 0.0) - (r < 0.0);
      duty += s->R / s->kt * (s->ff_coulomb * sign + s->ff_viscous * r) / s->vin;
    }
    if (s->current_limit > 0.0) {
      double center = s->kt * dq / s->vin;
      double span = s->R * s->current_limit / s->vin;
      duty = clip(duty, center - span, center + span);
    }
    duty = clip(duty, -s->max_duty, s->max_duty);
    out[1] = s->vin * duty * enable;
    out[2] = enable;
    return;
  }
  if (s->mode == MODE_CURRENT_PD) {
    double amps = (g - q) * s->kp - s->damping * sqrt(s->kp) * dq;
    amps = clip(amps, -s->max_current, s->max_current) * enable;
    double bound = s->kt / s->R * s->vin;
    double emf = s->kt * s->kt * dq / s->R;
    out[1] = clip(s->kt * amps, -bound - emf, bound - emf);
    out[2] = 0.0;
    return;
  }
  double tau = (g - q) * s->kp * s->torque_ratio - s->damping * dq;
  out[1] = clip(tau, -s->max_torque, s->max_torque) * enable;
  out[2] = 0.0;
}

static int servo_number(const mjModel* m, int instance, const char* key, double* out, int required) {
  const char* text = mj_getPluginConfig(m, instance, key);
  if (!text || !text[0]) {
    if (required) {
      mju_warning("mjfriction.servo (plugin instance %d): key '%s': expected a value", instance, key);
      return -1;
    }
    *out = 0.0;
    return 0;
  }
  char* end = NULL;
  double x = strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (!end || *end || !isfinite(x)) {
    mju_warning("mjfriction.servo (plugin instance %d): key '%s': expected a finite number (got '%s')", instance,
                key, text);
    return -1;
  }
  *out = x;
  return 0;
}

static Servo* servo_build(const mjModel* m, int instance) {
  Servo* s = (Servo*)calloc(1, sizeof(Servo));
  if (!s) return NULL;
  s->model = m;
  const char* mode = mj_getPluginConfig(m, instance, "mode");
  if (mode && !strcmp(mode, "voltage")) {
    s->mode = MODE_VOLTAGE;
  } else if (mode && !strcmp(mode, "current_pd")) {
    s->mode = MODE_CURRENT_PD;
  } else if (mode && !strcmp(mode, "torque_pd")) {
    s->mode = MODE_TORQUE_PD;
  } else {
    mju_warning("mjfriction.servo (plugin instance %d): key 'mode': expected voltage, current_pd or torque_pd "
                "(got '%s')", instance, mode ? mode : "");
    free(s);
    return NULL;
  }
  // the keys each mode reads (the others must be absent: a value the firmware would not use is refused)
  static const char* NEEDS[3][16] = {
    {"period", "kp", "vin", "error_gain", "error_gain_ratio", "max_duty", "goal_rate", "kt", "R", "current_limit",
     "ff_coulomb", "ff_viscous", NULL},
    {"period", "kp", "vin", "goal_rate", "kt", "R", "damping", "max_current", NULL},
    {"period", "kp", "goal_rate", "damping", "max_torque", "torque_ratio", NULL},
  };
  double* fields[] = {&s->period, &s->kp, &s->vin, &s->error_gain, &s->error_gain_ratio, &s->max_duty,
                      &s->goal_rate, &s->kt, &s->R, &s->current_limit, &s->damping, &s->max_current,
                      &s->max_torque, &s->torque_ratio, &s->ff_coulomb, &s->ff_viscous};
  for (int k = 1; k < NSERVO; k++) {
    int needed = 0;
    for (int j = 0; NEEDS[s->mode][j]; j++) needed |= !strcmp(NEEDS[s->mode][j], SERVO_KEYS[k]);
    const char* text = mj_getPluginConfig(m, instance, SERVO_KEYS[k]);
    if (!needed && text && text[0]) {
      mju_warning("mjfriction.servo (plugin instance %d): key '%s': expected only the keys of mode '%s'",
                  instance, SERVO_KEYS[k], mode);
      free(s);
      return NULL;
    }
    int optional = !strcmp(SERVO_KEYS[k], "ff_coulomb") || !strcmp(SERVO_KEYS[k], "ff_viscous");
    if (needed && servo_number(m, instance, SERVO_KEYS[k], fields[k - 1], !optional)) {
      free(s);
      return NULL;
    }
  }
  double h = m->opt.timestep;
  s->nsteps = (int)floor(s->period / h + 0.5);
  if (s->nsteps < 1 || fabs(s->nsteps * h - s->period) > 1e-9 * s->period) {
    mju_warning("mjfriction.servo (plugin instance %d): key 'period': expected a whole number of physics steps "
                "of %g s (got %g s)", instance, h, s->period);
    free(s);
    return NULL;
  }
  if ((s->mode != MODE_TORQUE_PD && (s->kt <= 0.0 || s->R <= 0.0 || s->vin <= 0.0)) || s->kp < 0.0) {
    mju_warning("mjfriction.servo (plugin instance %d): keys 'kt', 'R', 'vin': expected positive values, "
                "'kp' non-negative", instance);
    free(s);
    return NULL;
  }
  s->duty_gain = s->kp * s->error_gain * s->error_gain_ratio;
  s->motor_gain = s->mode == MODE_VOLTAGE ? s->kt / s->R : 1.0;        // the bench's motor gainprm[0]
  s->emf_gain = s->mode == MODE_VOLTAGE ? -(s->kt * s->kt) / s->R : 0.0;  // the bench's emf gainprm[2]
  s->goal_act = s->enable_act = -1;
  int n = 0;
  for (int i = 0; i < m->nactuator; i++) {
    if (m->actuator_plugin[i] != instance) continue;
    if (n == 0) s->goal_act = i;
    if (n == 1) s->enable_act = i;
    n++;
  }
  if (n < 1 || n > 2) {
    mju_warning("mjfriction.servo (plugin instance %d): expected one or two actuators (the goal, then the torque "
                "enable; got %d)", instance, n);
    free(s);
    return NULL;
  }
  for (int q = 0; q < n; q++) {
    int a = q ? s->enable_act : s->goal_act;
    int j = m->actuator_trnid[2 * a];
    if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_gear[6 * m->actuator_outadr[a]] != 1.0 ||
        j != m->actuator_trnid[2 * s->goal_act] || (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) ||
        m->actuator_actnum[a] != 0) {
      mju_warning("mjfriction.servo (actuator %d): expected a joint transmission with gear 1 on the servo's slide or "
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
  Servo* s = servo_build(m, instance);
  if (!s) return -1;
  d->plugin_data[instance] = (uintptr_t)s;
  return 0;
}

// the data's servo for model m (rebuilt where the data is stepped with another model)
static Servo* servo_of(const mjModel* m, mjData* d, int instance) {
  Servo* s = (Servo*)d->plugin_data[instance];
  if (s && s->model != m) {
    free(s);
    s = servo_build(m, instance);
    d->plugin_data[instance] = (uintptr_t)s;
  }
  return s;
}

static void servo_destroy(mjData* d, int instance) {
  free((Servo*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static int servo_nstate(const mjModel* m, int instance) { return S_N; }

static void servo_reset(const mjModel* m, mjtNum* plugin_state, void* plugin_data, int instance) {
  for (int k = 0; k < S_N; k++) plugin_state[k] = 0.0;  // Firmware.reset: the limiter from 0; update at once
  if (plugin_data) ((Servo*)plugin_data)->pending = 0;
}

static void servo_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  Servo* s = servo_of(m, d, instance);
  if (!s) return;
  mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  double q = d->qpos[s->qadr], dq = d->qvel[s->dofadr];
  double cmd = state[S_CMD], emf = state[S_EMF];
  s->pending = state[S_COUNT] <= 0.0;
  if (s->pending) {  // a firmware sample: the drive from the angle and velocity now, held for the period
    double enable = s->enable_act < 0 ? 1.0 : (d->ctrl[m->actuator_ctrladr[s->enable_act]] != 0.0 ? 1.0 : 0.0);
    firmware_update(s, state[S_GOAL], d->ctrl[m->actuator_ctrladr[s->goal_act]], q, dq, s->nsteps * m->opt.timestep, enable, s->next);
    cmd = s->next[1];
    emf = s->next[2];
  }
  d->actuator_force[m->actuator_outadr[s->goal_act]] = s->motor_gain * cmd + 0.0;  // MuJoCo's fixed gain: gain * ctrl + bias
  if (s->enable_act >= 0) {  // affine gain 0 + 0 * length + emf_gain * velocity, times ctrl, plus bias
    int o = m->actuator_outadr[s->enable_act];
    double gain = 0.0 + 0.0 * d->actuator_length[o] + s->emf_gain * d->actuator_velocity[o];
    d->actuator_force[o] = gain * emf + 0.0;
  }
}

static void servo_advance(const mjModel* m, mjData* d, int instance) {
  Servo* s = servo_of(m, d, instance);
  if (!s) return;
  mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  if (state[S_COUNT] <= 0.0 && s->pending) {
    state[S_GOAL] = s->next[0];
    state[S_CMD] = s->next[1];
    state[S_EMF] = s->next[2];
    state[S_COUNT] = s->nsteps - 1;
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
  return (q >= 0 && q < NLAWS && j >= 0 && j < LAWS[q].nparam) ? LAWS[q].params[j] : NULL;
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

mjPLUGIN_LIB_INIT(mjfriction) {
  NATTRIBUTES = 0;
  ATTRIBUTES[NATTRIBUTES++] = "law";
  for (int q = 0; q < NLAWS; q++) {
    for (int j = 0; j < LAWS[q].nparam; j++) {
      int seen = 0;
      for (int a = 0; a < NATTRIBUTES; a++) seen |= !strcmp(ATTRIBUTES[a], LAWS[q].params[j]);
      if (!seen) ATTRIBUTES[NATTRIBUTES++] = LAWS[q].params[j];
    }
  }
  for (int k = 0; k < 3; k++) ATTRIBUTES[NATTRIBUTES++] = RIPPLE_KEYS[k];
  FRICTION_SLOT = register_actuator_plugin(PLUGIN_NAME, NATTRIBUTES, ATTRIBUTES, friction_nstate, friction_init,
                                           friction_destroy, friction_reset, friction_compute, NULL);
  register_actuator_plugin("mjfriction.servo", NSERVO, SERVO_KEYS, servo_nstate, servo_init, servo_destroy,
                           servo_reset, servo_compute, servo_advance);
}
