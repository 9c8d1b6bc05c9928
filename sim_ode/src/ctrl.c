/* Controllers of the simulated robots (see ctrl.h). */
#include "ctrl.h"

#include <math.h>

#include "subgoal/catalogue.h" /* sg_wrap_angle */

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void sim_rng_seed(sim_rng *rng, uint64_t seed)
{
    uint64_t x = seed;
    int i;
    for (i = 0; i < 4; ++i)
        rng->s[i] = splitmix64(&x);
    rng->has_spare = 0;
    rng->spare = 0.0;
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t sim_rng_next(sim_rng *rng)
{
    uint64_t *s = rng->s;
    uint64_t result = rotl(s[1] * 5u, 7) * 9u;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double sim_rng_uniform(sim_rng *rng) { return (double)(sim_rng_next(rng) >> 11) * 0x1.0p-53; }

double sim_rng_normal(sim_rng *rng)
{
    double u, v, s;
    if (rng->has_spare) {
        rng->has_spare = 0;
        return rng->spare;
    }
    do {
        u = 2.0 * sim_rng_uniform(rng) - 1.0;
        v = 2.0 * sim_rng_uniform(rng) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    s = sqrt(-2.0 * log(s) / s);
    rng->spare = v * s;
    rng->has_spare = 1;
    return u * s;
}

static double sgn(double x) { return x < 0.0 ? -1.0 : 1.0; }

/* --- trapezoidal profile --------------------------------------------------------------------- */

void sim_profile_init(sim_profile *pr, double p0, double v0, double target, double v_target,
                      double vc, double acc)
{
    pr->p = p0;
    pr->v = v0;
    pr->a = 0.0;
    pr->target = target;
    pr->v_target = v_target;
    pr->vc = fabs(vc);
    pr->acc = fabs(acc);
    pr->arrived = 0;
    pr->t_arrived = 0.0;
    pr->exact_end = 0;
    /* already there with the right velocity */
    if (fabs(target - p0) < 1e-12 && fabs(v_target - v0) < 1e-12)
        pr->arrived = 1;
}

/* The exact profile (ctrl.h), in the frame of the travel: D = |target - p| >= 0, u the velocity
 * and w the target velocity along the travel (w < 0: against it). */

/* At the target with the target velocity, `rest` s before the end of the step. */
static void profile_arrive(sim_profile *pr, double rest)
{
    pr->arrived = 1;
    pr->a = 0.0;
    pr->v = pr->v_target;
    pr->p = pr->target + pr->v_target * rest;
    pr->t_arrived = rest;
}

/* The velocity along the travel at the end of this step, from the curves read where the step
 * ends: the largest u1 (<= vc) with u1^2 <= w^2 + 2 acc (D - (u + u1) dt / 2) when braking onto
 * w; the smallest u1 (>= vc) with u1^2 >= w^2 - 2 acc (D - (u + u1) dt / 2) when cruising slower
 * than w and speeding up onto it. On the curve these are u -+ acc dt exactly. */
static double exact_end_speed(const sim_profile *pr, double D, double u, double w, double dt)
{
    double adt = pr->acc * dt, disc;
    if (pr->vc >= fabs(w) || w < 0.0) {
        disc = adt * adt + 4.0 * (w * w + 2.0 * pr->acc * D - adt * u);
        return fmin(pr->vc, 0.5 * (sqrt(fmax(0.0, disc)) - adt));
    }
    /* u1 >= vc outside the roots of u1^2 - acc dt u1 = w^2 - 2 acc D + acc dt u: vc itself when
     * it lies below both (the curve is not reached in this step), else the larger root */
    disc = adt * adt + 4.0 * (w * w - 2.0 * pr->acc * D + adt * u);
    if (disc < 0.0 || pr->vc <= 0.5 * (adt - sqrt(disc)))
        return pr->vc;
    return fmax(pr->vc, 0.5 * (adt + sqrt(disc)));
}

static void exact_step(sim_profile *pr, double dt)
{
    double d = pr->target - pr->p, s = sgn(d), D = fabs(d);
    double u = s * pr->v, w = s * pr->v_target, u1, x;
    /* land: the target with velocity w at |accel| <= acc (|u^2 - w^2| <= 2 acc D), at
     * T = 2 D / (u + w) <= dt into the step. The tolerances only absorb rounding (a state on
     * the curve is on its edge; 1e-12 rad covers the rounding of D near the end). */
    if (u + w > 0.0 && 2.0 * D <= (u + w) * dt * (1.0 + 1e-9) &&
        fabs(u * u - w * w) <= 2.0 * pr->acc * (D + 1e-12)) {
        profile_arrive(pr, fmax(0.0, dt - 2.0 * D / (u + w)));
        return;
    }
    u1 = sim_clamp(exact_end_speed(pr, D, u, w, dt), u - pr->acc * dt, u + pr->acc * dt);
    x = 0.5 * (u + u1) * dt;
    if (x > 0.0 && x >= D) {
        /* crosses without landing: too slow to reach w (arrival, as fast as it can), or too
         * fast to brake onto it (beyond one step of acceleration: overshoot, come back) */
        double ux = sqrt(fmax(0.0, u * u + 2.0 * (u1 - u) / dt * D));
        if (ux <= w + pr->acc * dt) {
            profile_arrive(pr, D > 0.0 ? dt - 2.0 * D / (u + ux) : dt);
            return;
        }
    }
    pr->a = s * (u1 - u) / dt;
    pr->v = s * u1;
    pr->p += s * x;
}

void sim_profile_step(sim_profile *pr, double dt)
{
    double d, s, v_des, a, v_new, p_new, d_new;
    if (pr->arrived) {
        pr->a = 0.0;
        pr->v = pr->v_target;
        pr->p += pr->v * dt;
        pr->t_arrived += dt;
        return;
    }
    if (pr->exact_end) {
        exact_step(pr, dt);
        return;
    }
    d = pr->target - pr->p;
    s = sgn(d);
    if (pr->vc >= fabs(pr->v_target) || sgn(pr->v_target) != s) {
        /* the speed from which braking at acc ends at |v_target| exactly at the target (a target
         * velocity against the travel direction is reached by overshooting: same braking curve) */
        v_des = s * sqrt(pr->v_target * pr->v_target + 2.0 * pr->acc * fabs(d));
        v_des = sim_clamp(v_des, -pr->vc, pr->vc);
    } else {
        /* cruising slower than the target velocity (a synchronised joint with a short travel
         * that must arrive late but fast): cruise at vc, then accelerate at acc so as to reach
         * v_target exactly at the target */
        double up = pr->v_target * pr->v_target - 2.0 * pr->acc * fabs(d);
        v_des = s * fmax(pr->vc, sqrt(fmax(0.0, up)));
    }
    a = sim_clamp((v_des - pr->v) / dt, -pr->acc, pr->acc);
    v_new = pr->v + a * dt;
    p_new = pr->p + 0.5 * (pr->v + v_new) * dt;
    d_new = pr->target - p_new;
    if (d_new == 0.0 || sgn(d_new) != s) {
        /* crossed the target: arrival if moving in the direction of the target velocity */
        if (pr->v_target == 0.0 ? fabs(v_new) <= pr->acc * dt * 2.0 + 1e-9
                                : sgn(v_new) == sgn(pr->v_target)) {
            pr->arrived = 1;
            pr->a = 0.0;
            pr->v = pr->v_target;
            pr->p = pr->target;
            return;
        }
        /* crossed too fast or against the target velocity: the braking curve brings it back
         * from the far side */
    }
    pr->a = a;
    pr->v = v_new;
    pr->p = p_new;
}

/* --- PID ------------------------------------------------------------------------------------- */

double sim_pid_update(sim_pid *pid, double e, double de, double ff, double dt)
{
    double u;
    pid->integral = sim_clamp(pid->integral + e * dt, -pid->i_max, pid->i_max);
    u = pid->kp * e + pid->ki * pid->integral + pid->kd * de + ff;
    return sim_clamp(u, -pid->u_max, pid->u_max);
}

/* --- pose controller -------------------------------------------------------------------------- */

void sim_pose_ctrl_init(sim_pose_ctrl *c, const sim_base_limits *lim, double xg, double yg,
                        double phig, double vg, double v0, double w0, double pos_tol)
{
    c->lim = *lim;
    c->xg = xg;
    c->yg = yg;
    c->phig = phig;
    c->vg = vg;
    c->k_line = 0.5;
    c->k_turn = 3.0;
    c->r_near = pos_tol;
    c->pos_tol = pos_tol;
    c->v_ref = v0 > 0.0 ? v0 : 0.0;
    c->speed_tol = 0.2;
    c->runup = 0;
    c->runup_d = 0.0;
    c->runup_room = 0;
    c->w_ref = w0;
}

void sim_pose_ctrl_step(sim_pose_ctrl *c, double x, double y, double phi, double dt, double *v,
                        double *w)
{
    const sim_base_limits *L = &c->lim;
    double dx = c->xg - x, dy = c->yg - y;
    double rho = sqrt(dx * dx + dy * dy);
    double theta = atan2(dy, dx);
    double psi, alpha, w_cmd, v_cmd, v_brake, ca, dv, dw;
    if (rho > c->r_near) {
        /* bend the approach so that the line to the goal turns onto the goal heading */
        double delta = sg_wrap_angle(theta - c->phig);
        psi = theta + sim_clamp(c->k_line * delta, -1.2, 1.2);
    } else {
        psi = c->phig;
    }
    alpha = sg_wrap_angle(psi - phi);
    w_cmd = sim_clamp(c->k_turn * alpha, -L->omega_max, L->omega_max);
    v_brake = sqrt(c->vg * c->vg + 2.0 * L->dec * fmax(0.0, rho - 0.5 * c->pos_tol));
    /* the braking curve, and near the goal a speed proportional to the distance (the polar
     * pose-controller's stability needs k_rho < k_turn) */
    v_cmd = fmin(L->v_max, fmin(v_brake, c->vg + 0.4 * c->k_turn * rho));
    /* no driving while facing away: slow down with the heading error, turn in place beyond 90 deg */
    ca = cos(alpha);
    v_cmd *= ca > 0.0 ? ca * ca : 0.0;
    if (rho <= c->r_near) /* near the goal: creep at the goal speed, never faster */
        v_cmd = fmin(v_cmd, fmax(c->vg, v_brake));
    /* at the goal too slow to pass it at the goal speed: back up along the goal heading far
     * enough for a run-up, then come again */
    if (!c->runup && c->vg > 0.0 && rho < 1.5 * c->pos_tol && c->v_ref < c->vg - 0.5 * c->speed_tol &&
        fabs(sg_wrap_angle(phi - c->phig)) < 0.6 &&
        !(c->runup_room && c->v_ref * c->v_ref + 2.0 * L->acc * fmax(0.0, dx * cos(phi) + dy * sin(phi)) >=
                               (c->vg - 0.5 * c->speed_tol) * (c->vg - 0.5 * c->speed_tol))) {
        c->runup = 1;
        c->runup_d = 0.75 * c->vg * c->vg / L->acc + 3.0 * c->pos_tol;
    }
    if (c->runup) {
        double px = c->xg - c->runup_d * cos(c->phig), py = c->yg - c->runup_d * sin(c->phig);
        double along = (px - x) * cos(phi) + (py - y) * sin(phi); /* < 0: behind */
        if (along > -0.02 || fabs(sg_wrap_angle(phi - c->phig)) > 0.8) {
            c->runup = 0;
        } else {
            alpha = sg_wrap_angle(c->phig - phi);
            w_cmd = sim_clamp(c->k_turn * alpha, -L->omega_max, L->omega_max);
            v_cmd = -fmin(0.5, sqrt(2.0 * L->dec * (-along)));
            goto limits;
        }
    }
    /* just past the goal with about the right heading: back up slowly instead of looping */
    if (rho < 0.4 && cos(theta - phi) < 0.0 && fabs(sg_wrap_angle(phi - c->phig)) < 0.6 &&
        dx * cos(phi) + dy * sin(phi) < -0.5 * c->pos_tol) {
        double along = dx * cos(phi) + dy * sin(phi); /* < 0: the goal is behind */
        alpha = sg_wrap_angle(c->phig - phi);
        w_cmd = sim_clamp(c->k_turn * alpha, -L->omega_max, L->omega_max);
        v_cmd = -fmin(0.3, sqrt(2.0 * L->dec * fmax(0.0, -along - 0.25 * c->pos_tol)));
    }
    /* the turn the heading error asks for (before the turn-rate cap) bounds the speed, so that
     * a sharp turn is driven slowly and tightly instead of orbiting the goal */
    if (fabs(alpha) > 1e-9)
        v_cmd = fmin(v_cmd, L->lat_acc / (c->k_turn * fabs(alpha)));
    if (fabs(alpha) > 0.35) /* no circle through the goal wider than the turn rate allows */
        v_cmd = fmin(v_cmd, L->omega_max * rho / (2.0 * fabs(sin(alpha))));
limits:
    /* rate limits: the commanded speed changes at most acc/dec, the turn rate at most alpha */
    dv = sim_clamp(v_cmd - c->v_ref, -L->dec * dt, L->acc * dt);
    c->v_ref += dv;
    dw = sim_clamp(w_cmd - c->w_ref, -L->alpha_max * dt, L->alpha_max * dt);
    c->w_ref += dw;
    /* the turn rate also obeys the lateral acceleration at the current speed */
    if (fabs(c->v_ref) > 1e-9 && fabs(c->w_ref) > L->lat_acc / fabs(c->v_ref))
        c->w_ref = sgn(c->w_ref) * L->lat_acc / fabs(c->v_ref);
    *v = c->v_ref;
    *w = c->w_ref;
}

double sim_profile_duration(double p0, double v0, double target, double v_target, double vc,
                            double acc, double dt, double t_max, int exact_end)
{
    sim_profile pr;
    double t = 0.0;
    sim_profile_init(&pr, p0, v0, target, v_target, vc, acc);
    pr.exact_end = exact_end;
    while (!pr.arrived && t < t_max) {
        sim_profile_step(&pr, dt);
        t += dt;
    }
    return pr.arrived ? t : -1.0;
}

double sim_profile_sync_vc(double p0, double v0, double target, double v_target, double vc,
                           double acc, double dt, double t_want, int exact_end)
{
    double lo = 1e-3, hi = vc, t; /* the cruise speed may be below |v_target| (see step) */
    double t_max = 4.0 * t_want + 10.0;
    int i;
    t = sim_profile_duration(p0, v0, target, v_target, vc, acc, dt, t_max, exact_end);
    if (t < 0.0 || t >= t_want - dt)
        return vc;
    t = sim_profile_duration(p0, v0, target, v_target, lo, acc, dt, t_max, exact_end);
    if (t >= 0.0 && t < t_want)
        return lo; /* cannot be slowed down enough: as slow as possible */
    for (i = 0; i < 30; ++i) {
        double mid = 0.5 * (lo + hi);
        t = sim_profile_duration(p0, v0, target, v_target, mid, acc, dt, t_max, exact_end);
        if (t < 0.0 || t > t_want)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}
