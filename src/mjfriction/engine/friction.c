// The friction actuator plugin ("mjfriction.friction"): one actuator per frictional joint, its <config> the law
// and its parameters; the last instance solves every friction force of the step (plugin.h).

#include "plugin.h"

// every configuration attribute of the plugin: "law", the union of the laws' parameters and the optional
// position-periodic torque on the joint (built at registration)
static const char* RIPPLE_KEYS[3] = {"ripple_amplitude", "ripple_periods", "ripple_phase"};
static const char* ATTRIBUTES[1 + NLAWS * MAXNAMES + 3];
static int NATTRIBUTES = 0;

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
  LawParams* sub_params;
  int* codes;
  int* dofs;
  int* act_adr;     // -1: no state
  LawParams* params;  // k laws' parameters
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
static int read_config(const mjModel* m, int instance, int* code, LawParams* params, int* nstate) {
  double* p = params->raw;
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
  LawParams p;
  if (read_config(m, instance, &code, &p, &nstate)) return NULL;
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
  c->params = (LawParams*)calloc(k, sizeof(LawParams));
  c->drive_ids = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->drive_dofs = (int*)calloc(m->nout ? m->nout : 1, sizeof(int));
  c->act_ids = (int*)calloc(k, sizeof(int));
  c->ld = (double*)calloc(m->nC ? m->nC : 1, sizeof(double));
  c->on = (char*)calloc(k, 1);
  c->idx = (int*)calloc(k, sizeof(int));
  c->sub_codes = (int*)calloc(k, sizeof(int));
  c->sub_params = (LawParams*)calloc(k, sizeof(LawParams));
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
      if (read_config(m, inst, &c->codes[j], c->params + j, &ns)) return fail(c);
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
    if (c->codes[i] == EXTENDED) c->params[i].extended.load_external = tau[c->dofs[i]];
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
      c->params[i].extended.load_drive = tau[c->dofs[i]] - c->params[i].extended.load_external;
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
  LawParams* params = c->params;
  int n = 0;
  for (int i = 0; i < k; i++) {
    if (!c->on[i]) continue;
    c->idx[n++] = i;
  }
  if (kk < k) {
    for (int q = 0; q < kk; q++) {
      c->sub_codes[q] = c->codes[c->idx[q]];
      c->sub_params[q] = c->params[c->idx[q]];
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

void friction_register(void) {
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
}
