// The servo firmwares (plugin.h): mjfriction.actuators.firmware.Firmware.update in C, for the servo plugin
// (servo.c) and the identification's bench (bench.c). The arithmetic is the Python reference's, in the same order
// of floating-point operations (Python's min/max written as their comparisons); tests/plants/test_engine_plugin.py
// and tests/system/test_bench.py hold them to the same doubles.

#include "plugin.h"

// the gains of a mode from its constants (the bench's motor gainprm[0], its emf gainprm[2], the duty per rad)
void firmware_init(Firmware* s) {
  const ServoValues* v = &s->v;
  s->duty_gain = v->kp * v->error_gain * v->error_gain_ratio;
  s->motor_gain = s->mode == MODE_VOLTAGE ? v->kt / v->R : 1.0;
  s->emf_gain = s->mode == MODE_VOLTAGE ? -(v->kt * v->kt) / v->R : 0.0;
}

double clip(double x, double lo, double hi) {  // Python's min(max(x, lo), hi)
  double y = lo > x ? lo : x;
  return hi < y ? hi : y;
}

// Firmware.update: the next (goal_smooth, motor command, emf command) from the held goal_smooth
void firmware_update(const Firmware* s, double goal_smooth, double goal, double q, double dq, double period,
                            double enable, double* out) {
  const ServoValues* v = &s->v;
  double before = goal_smooth;
  if (v->goal_rate > 0.0) {
    double step = v->goal_rate * period;
    double lo = goal_smooth - step, hi = goal_smooth + step;
    double y = lo > goal ? lo : goal;  // max(goal, gs - step): the first argument on a tie
    goal_smooth = hi < y ? hi : y;     // min(., gs + step)
  } else {
    goal_smooth = goal;
  }
  double g = goal_smooth;
  out[0] = goal_smooth;
  if (s->mode == MODE_VOLTAGE) {  // BAM's VoltageControlledActuator (bam/actuator.py), docs/your-own-servo.md
    double duty = (g - q) * s->duty_gain;
    if (v->ff_coulomb != 0.0 || v->ff_viscous != 0.0) {
      double r = (g - before) / period;
      int sign = (r > 0.0) - (r < 0.0);
      duty += v->R / v->kt * (v->ff_coulomb * sign + v->ff_viscous * r) / v->vin;
    }
    if (v->current_limit > 0.0) {
      double center = v->kt * dq / v->vin;
      double span = v->R * v->current_limit / v->vin;
      duty = clip(duty, center - span, center + span);
    }
    duty = clip(duty, -v->max_duty, v->max_duty);
    out[1] = v->vin * duty * enable;
    out[2] = enable;
    return;
  }
  if (s->mode == MODE_CURRENT_PD) {  // BAM's ErobActuator (bam/erob/actuator.py): current PD, back-EMF bounds
    double amps = (g - q) * v->kp - v->damping * sqrt(v->kp) * dq;
    amps = clip(amps, -v->max_current, v->max_current) * enable;
    double bound = v->kt / v->R * v->vin;
    double emf = v->kt * v->kt * dq / v->R;
    out[1] = clip(v->kt * amps, -bound - emf, bound - emf);
    out[2] = 0.0;
    return;
  }
  // torque_pd: BAM's UnitreeGo1Actuator (bam/unitree/actuator.py), a torque PD
  double tau = (g - q) * v->kp * v->torque_ratio - v->damping * dq;
  out[1] = clip(tau, -v->max_torque, v->max_torque) * enable;
  out[2] = 0.0;
}

