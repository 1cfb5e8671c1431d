// The servo firmware actuator plugin ("mjfriction.servo"): a servo's firmware loop on its joint (plugin.h).

#include "plugin.h"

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
  int start_zero;        // start "zero": the limiter from 0 after a reset (BAM's); else from the joint's position
  int nsteps;            // physics steps per firmware period
  int nlatency;          // firmware periods of command latency
  double h;              // the physics step nsteps was found for
  Firmware fw;           // the firmware: its mode and constants (firmware.c)
  int goal_act, enable_act;  // actuator ids (-1: no enable actuator: always on)
  int qadr, dofadr;
  int seen;              // the run-time warnings given (SEEN_*)
  int pending;           // compute found an update due: its results, committed by advance
  double next[3];
} Servo;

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
  // the latency's periods (read with the one parser; a wrong value fails at init with its message)
  double latency = 0.0, period = 0.0;
  if (parse_value(m, instance, "", &SERVO_TABLE[SK_LATENCY].spec, 0, &latency) ||
      parse_value(m, instance, "", &SERVO_TABLE[SK_PERIOD].spec, 1, &period))
    return S_N;
  int n = (latency > 0.0 && isfinite(latency / period)) ? whole_steps(latency, period) : 0;
  return S_N + (n > 0 && n < 100000 ? n : 0);
}

static Servo* servo_build(const mjModel* m, int instance) {
  Servo* s = (Servo*)calloc(1, sizeof(Servo));
  if (!s) return NULL;
  char who[96];
  snprintf(who, sizeof(who), "mjfriction.servo (plugin instance %d)", instance);
  s->model = m;
  s->fw.mode = servo_choice(m, instance, who, "mode", SERVO_MODES, 1);
  int start = servo_choice(m, instance, who, "start", SERVO_START, 0);
  if (s->fw.mode < 0 || start < 0) {
    free(s);
    return NULL;
  }
  s->start_zero = start == 1;
  const char* mode = mj_getPluginConfig(m, instance, "mode");
  // the keys its mode reads (the others must be absent: a value the firmware would not use is refused)
  for (int k = 0; k < NSERVO; k++) {
    const ServoKey* key = &SERVO_TABLE[k];
    int needed = (key->modes >> s->fw.mode) & 1;
    const char* text = mj_getPluginConfig(m, instance, key->spec.name);
    if (!needed && text && text[0]) {
      say("%s: key '%s': expected only the keys of mode '%s'", who, key->spec.name, mode);
      free(s);
      return NULL;
    }
    if (needed && parse_value(m, instance, who, &key->spec, !key->optional, &s->fw.v.raw[k])) {
      free(s);
      return NULL;
    }
  }
  s->h = m->opt.timestep;
  s->nsteps = whole_steps(s->fw.v.period, s->h);
  if (!s->nsteps) {
    say("%s: key 'period': expected a whole number of physics steps of %g s (got %g s)", who, s->h,
        s->fw.v.period);
    free(s);
    return NULL;
  }
  s->nlatency = s->fw.v.latency > 0.0 ? whole_steps(s->fw.v.latency, s->fw.v.period) : 0;
  if (s->fw.v.latency > 0.0 && (!s->nlatency || s->nlatency >= 100000)) {
    say("%s: key 'latency': expected a whole number of firmware periods of %g s (got %g s)", who,
        s->fw.v.period, s->fw.v.latency);
    free(s);
    return NULL;
  }
  firmware_init(&s->fw);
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
    s->nsteps = whole_steps(s->fw.v.period, s->h);
    if (!s->nsteps) {
      warn_once(&s->seen, SEEN_TIMESTEP, "mjfriction.servo (actuator %d): expected a timestep that divides the "
                "firmware period %g s (got %g s): torque off while it does not", s->goal_act, s->fw.v.period, s->h);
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
    firmware_update(&s->fw, smooth, goal, q, dq, nsteps * m->opt.timestep, enable, s->next);
    cmd = s->next[1];
    emf = s->next[2];
  }
  int goal_on = actuation && !mjACTUATORDISABLED(s->goal_act);
  d->actuator_force[goal_out] = goal_on ? s->fw.motor_gain * cmd + 0.0 : 0.0;  // MuJoCo's gain * ctrl + bias
  if (s->enable_act >= 0) {  // affine gain 0 + 0 * length + emf_gain * velocity, times ctrl, plus bias
    int o = m->actuator_outadr[s->enable_act];
    double gain = 0.0 + 0.0 * d->actuator_length[o] + s->fw.emf_gain * d->actuator_velocity[o];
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

static const char* SERVO_ATTRIBUTES[NSERVO + 2];

void servo_register(void) {
  SERVO_ATTRIBUTES[0] = "mode";
  SERVO_ATTRIBUTES[1] = "start";
  for (int k = 0; k < NSERVO; k++) SERVO_ATTRIBUTES[2 + k] = SERVO_TABLE[k].spec.name;
  register_actuator_plugin("mjfriction.servo", NSERVO + 2, SERVO_ATTRIBUTES, servo_nstate, servo_init,
                           servo_destroy, servo_reset, servo_compute, servo_advance);
}
