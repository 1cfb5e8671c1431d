// mjfriction's friction laws and servo firmwares as MuJoCo engine plugins (actuator plugins
// "mjfriction.friction" and "mjfriction.servo").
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
//
// The engine plugin's internals, shared by its files (laid out as MuJoCo's own plugin/actuator):
//   config.c    the one configuration parser and the messages
//   laws.c      the laws: each law's force and state update, named parameter structs
//   stick.c     the stick solve: the friction of one or of coupled joints in a step
//   friction.c  the friction actuator plugin ("mjfriction.friction")
//   firmware.c  the servo firmwares: each mode's update from its constants
//   servo.c     the servo firmware actuator plugin ("mjfriction.servo")
//   bench.c     the identification's bench: lanes of (candidate, log) replayed in one call, on every core
//   register.c  what MuJoCo and the Python side see (registration, introspection)
// generated/params.h: the laws' and firmwares' parameters (names, ranges, modes), written from the Python
// declarations (mjfriction docs). Only the functions marked MJF_API leave the library.
#ifndef MJFRICTION_PLUGIN_H
#define MJFRICTION_PLUGIN_H

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "generated/params.h"

#define MJF_API __attribute__((visibility("default")))


enum { TUSTIN = LAW_TUSTIN, CLASSICAL = LAW_CLASSICAL, STRIBECK = LAW_STRIBECK, KARNOPP = LAW_KARNOPP,
       LUGRE = LAW_LUGRE, DAHL = LAW_DAHL, MODIFIED_DAHL = LAW_MODIFIED_DAHL, WALRATH = LAW_WALRATH,
       EXTENDED = LAW_EXTENDED };
enum { ROLE_FREE = 0, ROLE_HELD = 1, ROLE_SLIDING = 2 };
#define STICK 1.0
#define SLIP 0.0

// config.c
extern _Thread_local char REASON[1024];  // why the last build failed (the text of its init's error)
void say(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void warn_once(int* seen, int bit, const char* fmt, ...) __attribute__((format(printf, 3, 4)));
enum { SEEN_RK4 = 1, SEEN_GEAR0 = 2, SEEN_TIMESTEP = 4 };
int parse_value(const mjModel* m, int instance, const char* who, const ParamSpec* ps, int required, double* out);

// laws.c
double sgn(double x);
int is_static(int code);
int role(int code, const LawParams* p, double v, double state);
double hold_limit(int code, const LawParams* p, double s);
void breakaway_force(int code, const LawParams* p, double s, double* f, double* state);
void slide(int code, const LawParams* p, double v, double* f, double* state);
double held_state(int code);
void step(int code, const LawParams* p, double v, double state, double a, double w, double h, double* f,
          double* next);

// stick.c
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
void solve(int k, const int* codes, const LawParams* params, const double* v, const double* states,
           const double* a, const double* W, double h, double* f, double* next, Work* w);

// firmware.c: one servo firmware (mode, constants, the gains they give)
typedef struct {
  int mode;        // MODE_VOLTAGE, MODE_CURRENT_PD, MODE_TORQUE_PD
  ServoValues v;   // the constants by name (generated/params.h)
  double duty_gain, motor_gain, emf_gain;
} Firmware;
double clip(double x, double lo, double hi);
void firmware_init(Firmware* s);
void firmware_update(const Firmware* s, double goal_smooth, double goal, double q, double dq, double period,
                     double enable, double* out);

// actuator.c
int register_actuator_plugin(const char* name, int nattribute, const char* const* attributes,
                             int (*nstate)(const mjModel*, int), int (*init)(const mjModel*, mjData*, int),
                             void (*destroy)(mjData*, int), void (*reset)(const mjModel*, mjtNum*, void*, int),
                             void (*compute)(const mjModel*, mjData*, int, int),
                             void (*advance)(const mjModel*, mjData*, int));

// friction.c, servo.c: each registers its plugin
void friction_register(void);
void servo_register(void);

#endif
