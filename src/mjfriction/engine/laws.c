// The laws (mjfriction.friction's classes, in their order of floating-point operations): each law's force and
// state update in the roles of the stick solve (plugin.h).

#include "plugin.h"

double sgn(double x) { return (double)((x > 0.0) - (x < 0.0)); }

static double exp_relax(double x, double target, double rate, double h) {
  return target + (x - target) * exp(-rate * h);
}

int is_static(int code) {
  return code == TUSTIN || code == CLASSICAL || code == STRIBECK || code == EXTENDED;
}

// ExtendedFriction.level at the loads the solve wrote (load_drive, load_external)
static double extended_level(const ExtendedParams* p, double v) {
  double tm = p->load_drive, te = p->load_external;
  // the Stribeck factor without its two calls where its value cannot matter: at rest it is exactly 1 (pow(0,
  // alpha > 0) is +0, exp(-0) is 1: a held joint's limit), and where it multiplies only zero coefficients (M1,
  // M2: every product is +0 whatever the factor in [0, 1], the same doubles)
  int unused = p->friction_stribeck == 0.0 && (p->directional != 0.0
      ? p->load_friction_external_stribeck == 0.0 && p->load_friction_motor_stribeck == 0.0 &&
        p->load_friction_external_quad == 0.0 && p->load_friction_motor_quad == 0.0
      : p->load_friction_stribeck == 0.0);
  double stribeck = ((v == 0.0 && p->alpha > 0.0) || unused) ? 1.0
                                                             : exp(-pow(fabs(v / p->dtheta_stribeck), p->alpha));
  if (p->directional != 0.0) {
    double f = p->friction_base + fabs(te * p->load_friction_external - tm * p->load_friction_motor);
    f += stribeck * p->friction_stribeck;
    f += fabs(te * p->load_friction_external_stribeck - tm * p->load_friction_motor_stribeck) * stribeck;
    if (sgn(te) != sgn(tm)) {
      double quad = 0.0;
      if (fabs(te) < fabs(tm)) quad += p->load_friction_external_quad * pow(fabs(te), 2.0);
      if (fabs(te) > fabs(tm)) quad += p->load_friction_motor_quad * pow(fabs(tm), 2.0);
      f += stribeck * quad;
    }
    return f;
  }
  double g = fabs(te - tm);
  double f = p->friction_base + p->load_friction_base * g;
  f += stribeck * p->friction_stribeck;
  f += p->load_friction_stribeck * g * stribeck;
  return f;
}

// slip_force of the static laws
static double slip_force(int code, const LawParams* p, double v, double s) {
  if (code == EXTENDED) return s * extended_level(&p->extended, v) + p->extended.friction_viscous * v;
  if (code == TUSTIN) {
    const TustinParams* t = &p->tustin;
    double e = exp(-fabs(v) / t->x_stri);
    double f = t->mu + (t->alpha0 - t->mu) * e - t->alpha2 * fabs(v);
    return (f > 0.0 ? f : 0.0) * s;
  }
  if (code == CLASSICAL) {
    const ClassicalParams* c = &p->classical;
    if (s > 0) return c->fk_pos + c->viscous_pos * v;
    return -c->fk_neg + c->viscous_neg * v;
  }
  const StribeckParams* b = &p->stribeck;
  double drop = (b->fs - b->fk) * exp(-pow(fabs(v) / b->v_stribeck, b->shape));
  return (b->fk + drop) * s + b->viscous * v;
}

int role(int code, const LawParams* p, double v, double state) {
  if (is_static(code)) return (state == STICK || v == 0.0) ? ROLE_HELD : ROLE_SLIDING;
  if (code == KARNOPP) return (p->karnopp.deadbeat != 0.0 && fabs(v) < p->karnopp.dv) ? ROLE_HELD : ROLE_FREE;
  return ROLE_FREE;
}

double hold_limit(int code, const LawParams* p, double s) {
  if (code == TUSTIN) return p->tustin.alpha0;
  if (code == CLASSICAL) return s > 0 ? p->classical.fs_pos : p->classical.fs_neg;
  if (code == STRIBECK) return p->stribeck.fs;
  if (code == EXTENDED) return extended_level(&p->extended, 0.0);
  return p->karnopp.fs;  // KARNOPP
}

// (force, state) of a held joint breaking away in direction s
void breakaway_force(int code, const LawParams* p, double s, double* f, double* state) {
  if (code == KARNOPP) {
    *f = s * p->karnopp.fs;
    *state = 0.0;
    return;
  }
  *f = slip_force(code, p, 0.0, s);
  *state = SLIP;
}

void slide(int code, const LawParams* p, double v, double* f, double* state) {
  *f = slip_force(code, p, v, sgn(v));
  *state = SLIP;
}

double held_state(int code) { return is_static(code) ? STICK : 0.0; }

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
void step(int code, const LawParams* p, double v, double state, double a, double w, double h, double* f,
          double* next) {
  if (code == LUGRE) {
    const LugreParams* l = &p->lugre;
    double z = state;
    if (v == 0.0) {
      *f = l->sigma0 * z;
      *next = z;
      return;
    }
    double g = l->fc + (l->fs - l->fc) * exp(-pow(v / l->vs, 2.0));
    double z_new = exp_relax(z, g * sgn(v) / l->sigma0, l->sigma0 * fabs(v) / g, h);
    *f = l->sigma0 * z + l->sigma1 * (z_new - z) / h + l->sigma2 * v;
    *next = z_new;
    return;
  }
  if (code == DAHL) {
    *f = state;
    *next = dahl_relax(state, v, h, p->dahl.sigma, p->dahl.fc, p->dahl.exponent);
    return;
  }
  if (code == MODIFIED_DAHL) {
    const ModifiedDahlParams* md = &p->modified_dahl;
    double z = state;
    *f = z + md->alpha2 * v;
    if (md->discretisation == 0.0) {  // exact
      double fv = (md->alpha0 + md->alpha1 * exp(-pow(v / md->v0, 2.0))) * sgn(v);
      *next = exp_relax(z, fv, fabs(v) / md->eps, h);
    } else {  // paper: P2 eq. (9)
      double r = h * fabs(v) / md->eps;
      if (r > md->switch_ratio) {
        *next = md->alpha0 * sgn(v);
      } else {
        double fv = (md->alpha0 + md->alpha1 * exp(-pow(v / md->v0, 2.0))) * sgn(v);
        *next = (1.0 - r) * z + r * fv;
      }
    }
    return;
  }
  if (code == WALRATH) {
    const WalrathParams* r = &p->walrath;
    double rate;
    if (r->omega > 0.0) {
      rate = r->omega;
    } else {
      rate = r->tc > 0.0 ? r->sigma * fabs(v) / r->tc : 0.0;
    }
    *f = state;
    *next = exp_relax(state, r->tc * sgn(v), rate, h);
    return;
  }
  if (code == KARNOPP) {
    const KarnoppParams* k = &p->karnopp;
    if (fabs(v) >= k->dv) {
      *f = k->fc * sgn(v) + k->viscous * v;
      *next = 0.0;
      return;
    }
    double fb = a / w;  // the original (not dead-beat) band force; the dead-beat band is the HELD role
    *f = copysign(fmin(fabs(fb), k->fs), fb);
    *next = 0.0;
    return;
  }
  *f = 0.0;  // static laws never take this role
  *next = state;
}
