// The identification's bench in C (plugin.h): BAM's pendulum testbench (mjfriction.plants.servo_pendulum) driven
// by a servo's firmware, replayed for many lanes in one call. A lane is one candidate model on one log: its
// firmware (firmware.c), its friction law (laws.c, the stick solve of stick.c) and the bench's body. Each
// physics step is the step MuJoCo takes on the exported bench (mjfriction export of a servo scenario, the
// servo and friction plugins on its 1-dof hinge), written out for one dof:
//
//   mj_step:    mj_checkPos, mj_checkVel (|x| > mjMAXVAL or NaN: the lane diverged)
//   mj_rne:     bias = G sin(q + q_offset)                 (G = (m + m_a/2) g l: the gravity torque's amplitude)
//   actuators:  motor = gain * cmd + 0, emf = (0 + 0 * q + emf_gain * dq) * on + 0   (the servo plugin's)
//   friction:   tau = 0 + 0 - bias (+ motor + emf), a = tau / M, W = 1 / M; the stick solve's f and next state
//   mj_fwdAcceleration: qacc = ((0 - bias) + 0 + ((0 + motor) + emf + (-f + 0))) / M;  mj_checkAcc
//   mj_Euler:   act += h * (next - act) / h, dq += h * qacc, q += h * dq
//
// with M the hinge's inertia (the composite inertia MuJoCo computes for the model plus the armature: given per
// lane) and the firmware updated once per sample from the angle and velocity at the sample (the goal limiter from
// 0, BAM's bench: the servo plugin's start "zero"), its command held over the sample's n_sub physics steps.
// tests/system/test_bench.py holds each law and firmware mode to MuJoCo stepping the exported bench.
//
// The lanes are shared among threads by an atomic counter; every lane is computed on its own, so the doubles do
// not depend on the number of threads. The caller (ctypes) releases the GIL for the call.

#include "plugin.h"

#include <stdatomic.h>

#define MAXVAL 1e10  // mjMAXVAL: MuJoCo's bound on a finite state (its warnings mjWARN_BADQPOS/QVEL/QACC)

enum { LI_LOG = 0, LI_CODE, LI_MODE, LI_NSUB, LI_N, LI_GOAL, LI_COUNT };  // lane_int columns
enum { LB_INERTIA = 0, LB_GRAVITY, LB_OFFSET, LB_Q0, LB_DQ0, LB_ACT0, LB_H, LB_COUNT };  // lane_body columns

typedef struct {
  int nlane;
  const int64_t* lane_int;
  const double* lane_law;
  const double* lane_fw;
  const double* lane_body;
  const double* goal;
  const double* enable;
  const int64_t* log_start;
  int nlog;
  int64_t total;
  double* out;
  int64_t* nsim;
  atomic_int next;
} Job;

static int bad(double x) { return !(fabs(x) <= MAXVAL); }

// a lane that diverged in sample k: the samples after it NaN; the samples simulated (k + 1)
static int64_t diverged(double* out, int64_t k, int64_t n) {
  for (int64_t j = k + 1; j < n; j++) out[j] = NAN;
  return k + 1;
}

// one lane: out[0..n) the angle at each sample (NaN from the sample after the one where it diverged); returns
// the samples simulated (n, or the sample of the divergence + 1, as the Python replay counts them)
static int64_t lane(const Job* job, int i) {
  const int64_t* li = job->lane_int + LI_COUNT * i;
  const double* body = job->lane_body + LB_COUNT * i;
  int code = (int)li[LI_CODE], n_sub = (int)li[LI_NSUB];
  int64_t n = li[LI_N];
  LawParams p;
  memcpy(p.raw, job->lane_law + NPARAM * i, sizeof(p.raw));
  Firmware fw;
  fw.mode = (int)li[LI_MODE];
  memcpy(fw.v.raw, job->lane_fw + NSERVO * i, sizeof(fw.v.raw));
  firmware_init(&fw);
  const double* goal = job->goal + li[LI_GOAL];
  const double* enable = job->enable + job->log_start[li[LI_LOG]];
  double* out = job->out + (i / job->nlog) * job->total + job->log_start[li[LI_LOG]];
  double inv_m = 1.0 / body[LB_INERTIA], grav = body[LB_GRAVITY], offset = body[LB_OFFSET], h = body[LB_H];
  double period = n_sub * h;
  double q = body[LB_Q0], dq = body[LB_DQ0], act = body[LB_ACT0], smooth = 0.0;
  double next_fw[3];
  for (int64_t k = 0; k < n; k++) {
    out[k] = q;
    double on = enable[k] != 0.0 ? 1.0 : 0.0;
    firmware_update(&fw, smooth, goal[k], q, dq, period, on, next_fw);
    smooth = next_fw[0];
    double cmd = next_fw[1], emf_cmd = next_fw[2];
    for (int s = 0; s < n_sub; s++) {
      if (bad(q) || bad(dq)) return diverged(out, k, n);
      double bias = grav * sin(q + offset);
      double motor = fw.motor_gain * cmd + 0.0;
      double emf = (0.0 + 0.0 * q + fw.emf_gain * dq) * emf_cmd + 0.0;
      double f = 0.0, next = act;
      if (code) {
        double tau = 0.0 + 0.0 - bias;
        if (code == EXTENDED) p.extended.load_external = tau;
        tau += 1.0 * motor;
        tau += 1.0 * emf;
        if (code == EXTENDED) p.extended.load_drive = tau - p.extended.load_external;
        double a = tau * inv_m, w = 1.0 * inv_m;
        solve(1, &code, &p, &dq, &act, &a, &w, h, &f, &next, NULL);
      }
      double friction = -f + 0.0;
      double actuator = 0.0 + motor;
      actuator += emf;
      if (code) actuator += friction;
      double smooth_force = 0.0 - bias;
      smooth_force += 0.0;
      smooth_force += actuator;
      double qacc = smooth_force * inv_m;
      if (bad(qacc)) return diverged(out, k, n);
      if (code) act = act + ((next - act) / h) * h;
      dq = dq + qacc * h;
      q = q + dq * h;
    }
  }
  return n;
}

static void* worker(void* arg) {
  Job* job = (Job*)arg;
  for (;;) {
    int i = atomic_fetch_add(&job->next, 1);
    if (i >= job->nlane) return NULL;
    job->nsim[i] = lane(job, i);
  }
}

// Replay `nlane` lanes on `nthread` threads (<= 1: this one); lane i is model i / nlog on log i % nlog.
// lane_int: per lane (log index, law code or 0 for no friction, firmware mode, physics steps per sample, samples,
// where its goals start in `goal`); lane_law: per lane the law's NPARAM doubles (its parameters in declaration
// order, a flag 1/0, a choice its index); lane_fw: per lane the NSERVO firmware constants (SK_* order);
// lane_body: per lane (M kg·m², G N·m, q_offset rad, q0 rad, dq0 rad/s, the law's state at rest, h s);
// enable: every log's samples, log l from log_start[l]; out: lane i's angles from (i / nlog) * (the logs'
// samples) + log_start[i % nlog]; nsim: per lane the samples simulated (fewer than its samples: it diverged, the
// rest NaN). Returns 0, or -1 if a thread could not be started (its lanes then run on the others).
MJF_API int mjfriction_bench(int nlane, const int64_t* lane_int, const double* lane_law, const double* lane_fw,
                             const double* lane_body, const double* goal, const double* enable, int nlog,
                             const int64_t* log_start, double* out, int64_t* nsim, int nthread) {
  int64_t total = 0;
  for (int l = 0; l < nlog && nlane; l++) total += lane_int[LI_COUNT * l + LI_N];
  Job job = {nlane, lane_int, lane_law, lane_fw, lane_body, goal, enable, log_start, nlog, total, out, nsim, 0};
  atomic_init(&job.next, 0);
  if (nthread > nlane) nthread = nlane;
  if (nthread <= 1) {
    worker(&job);
    return 0;
  }
  pthread_t* threads = (pthread_t*)calloc((size_t)nthread, sizeof(pthread_t));
  int started = 0, status = 0;
  if (threads) {
    for (; started < nthread - 1; started++) {
      if (pthread_create(&threads[started], NULL, worker, &job)) {
        status = -1;
        break;
      }
    }
  } else {
    status = -1;
  }
  worker(&job);  // this thread takes lanes too
  for (int t = 0; t < started; t++) pthread_join(threads[t], NULL);
  free(threads);
  return status;
}
