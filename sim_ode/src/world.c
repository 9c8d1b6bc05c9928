/* World lifetime and ODE plumbing (API in sim_ode/sim.h, numbers in docs/sim.md): creating,
 * seeding and resetting worlds, building the ODE bodies from a state (the robots' parts come
 * from base.c and arm.c), the ball, tables and cups, the collision callback, one physics step,
 * reading and validating states, options and names. */
#include "world_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void sw_set_err(sim_world *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->err, sizeof w->err, fmt, ap);
    va_end(ap);
}

static int ode_ready;
static void ode_quiet(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
}

static void ensure_ode(void)
{
    if (!ode_ready) {
        dInitODE2(0);
        dSetMessageHandler(ode_quiet);
        ode_ready = 1;
    }
}

/* --- building the ODE world from a state ------------------------------------------------------ */

static void teardown(sim_world *w)
{
    if (w->contacts) dJointGroupDestroy(w->contacts);
    if (w->space) dSpaceDestroy(w->space); /* destroys its geoms (cleanup mode on) */
    if (w->w) dWorldDestroy(w->w);         /* destroys bodies and joints */
    w->contacts = NULL;
    w->space = NULL;
    w->w = NULL;
    w->chassis = w->wheel[0] = w->wheel[1] = w->ball = w->link[0] = w->link[1] = w->wrist = NULL;
    w->ball_geom = NULL;
    w->grasp_j = NULL;
    memset(w->cup, 0, sizeof w->cup);
    memset(w->table_geom, 0, sizeof w->table_geom);
}

static void build_cup(sim_world *w, int i, double x, double y, double z)
{
    dMass m;
    dGeomID g;
    w->cup[i] = dBodyCreate(w->w);
    dMassSetCylinderTotal(&m, CUP_M, 3, CUP_R, CUP_H);
    dBodySetMass(w->cup[i], &m);
    dBodySetPosition(w->cup[i], x, y, z);
    g = dCreateCylinder(w->space, CUP_R, CUP_H);
    dGeomSetData(g, sw_tag(TAG_CUP));
    dGeomSetBody(g, w->cup[i]);
    dBodySetAutoDisableFlag(w->cup[i], 1);
}

void sw_cup_attach(sim_world *w, int i)
{
    w->grasp_j = dJointCreateFixed(w->w, 0);
    dJointAttach(w->grasp_j, w->cup[i], w->wrist);
    dJointSetFixed(w->grasp_j);
    dBodyEnable(w->cup[i]);
    w->held_cup = i;
}

void sw_cup_detach(sim_world *w)
{
    if (w->grasp_j) {
        dJointDestroy(w->grasp_j);
        w->grasp_j = NULL;
    }
    w->held_cup = -1;
}

static void build_ball(sim_world *w, const sim_state *st)
{
    dMass m;
    w->ball = dBodyCreate(w->w);
    dMassSetSphereTotal(&m, BALL_M, BALL_R);
    /* a hollow ball: I = 2/3 m r^2 */
    m.I[0] = m.I[5] = m.I[10] = 2.0 / 3.0 * BALL_M * BALL_R * BALL_R;
    dBodySetMass(w->ball, &m);
    w->ball_geom = dCreateSphere(w->space, BALL_R);
    dGeomSetData(w->ball_geom, sw_tag(TAG_BALL));
    dGeomSetBody(w->ball_geom, w->ball);
    dBodySetAngularDamping(w->ball, 0.002);
    if (st->ball_present) {
        dBodySetPosition(w->ball, st->ball[0], st->ball[1], BALL_R);
        dBodySetLinearVel(w->ball, st->ball_v[0], st->ball_v[1], 0);
        /* rolling */
        dBodySetAngularVel(w->ball, -st->ball_v[1] / BALL_R, st->ball_v[0] / BALL_R, 0);
    } else {
        dBodySetPosition(w->ball, 100.0, 100.0, BALL_R);
        dBodyDisable(w->ball);
        dGeomDisable(w->ball_geom);
    }
}

/* Tables, the arm on the base (axle centre ax, ay), the cups (a held one at the wrist). */
static void build_kitchen(sim_world *w, const sim_state *st, double ax, double ay)
{
    uint32_t i;
    for (i = 0; i < st->n_tables; ++i) {
        const sim_table *tb = &st->tables[i];
        dGeomID g = dCreateBox(w->space, tb->sx, tb->sy, tb->h);
        dGeomSetData(g, sw_tag(TAG_TABLE));
        dGeomSetPosition(g, tb->x, tb->y, 0.5 * tb->h);
        w->table_geom[i] = g;
    }
    sw_kitchen_arm_build(w, ax, ay, st->phi, st->v, st->omega, st->q, st->dq, st->lift);
    for (i = 0; i < st->n_cups; ++i) {
        if ((int)i == st->held_cup) {
            const dReal *p = dBodyGetPosition(w->wrist);
            build_cup(w, (int)i, p[0], p[1], p[2]);
            dBodySetLinearVel(w->cup[i], dBodyGetLinearVel(w->wrist)[0],
                              dBodyGetLinearVel(w->wrist)[1], 0);
            sw_cup_attach(w, (int)i);
        } else {
            build_cup(w, (int)i, st->cups[i].x, st->cups[i].y, st->cups[i].z);
        }
    }
}

static void create_ode_world(sim_world *w)
{
    w->w = dWorldCreate();
    w->space = dSimpleSpaceCreate(0);
    w->contacts = dJointGroupCreate(0);
    dWorldSetGravity(w->w, 0, 0, -GRAVITY);
    dWorldSetQuickStepNumIterations(w->w, (int)w->opt.solver_iterations);
    dWorldSetERP(w->w, 0.2);
    dWorldSetCFM(w->w, 1e-9);
    dWorldSetContactSurfaceLayer(w->w, 0.001);
    dWorldSetAutoDisableLinearThreshold(w->w, 0.005);
    dWorldSetAutoDisableAngularThreshold(w->w, 0.01);
    dWorldSetAutoDisableSteps(w->w, 20);
}

void sw_build(sim_world *w, const sim_state *st)
{
    double ax, ay;
    ensure_ode();
    teardown(w);
    create_ode_world(w);
    w->t = st->t;
    w->hold_init = 0;
    w->held_cup = -1;
    w->collided = 0;
    w->grip = st->grip;
    if (w->kind == SIM_WORLD_ARM2) {
        sw_arm2_build(w, st->q, st->dq);
        w->st = *st;
        return;
    }
    w->ground = dCreatePlane(w->space, 0, 0, 1, 0);
    dGeomSetData(w->ground, sw_tag(TAG_GROUND));
    sw_axle_from_pose(w->kind, st->x, st->y, st->phi, &ax, &ay);
    sw_base_build(w, ax, ay, st->phi, st->v, st->omega);
    if (w->kind == SIM_WORLD_SOCCER)
        build_ball(w, st);
    else
        build_kitchen(w, st, ax, ay);
    w->st = *st;
}

/* --- reading the state ------------------------------------------------------------------------ */

static void read_joints(const sim_world *w, sim_state *st)
{
    st->q[0] = dJointGetHingeAngle(w->arm_j[0]);
    st->q[1] = dJointGetHingeAngle(w->arm_j[1]);
    st->dq[0] = dJointGetHingeAngleRate(w->arm_j[0]);
    st->dq[1] = dJointGetHingeAngleRate(w->arm_j[1]);
}

void sw_read_state(const sim_world *w, sim_state *st)
{
    uint32_t i;
    double phi;
    *st = w->st; /* layout */
    st->t = w->t;
    st->held_cup = w->held_cup;
    st->grip = w->grip;
    if (w->kind == SIM_WORLD_ARM2) {
        read_joints(w, st);
        return;
    }
    sw_base_true(w, &st->x, &st->y, &phi, &st->v, &st->omega);
    st->phi = sg_wrap_angle(phi);
    if (w->kind == SIM_WORLD_SOCCER) {
        if (st->ball_present) {
            const dReal *b = dBodyGetPosition(w->ball), *bv = dBodyGetLinearVel(w->ball);
            st->ball[0] = b[0];
            st->ball[1] = b[1];
            st->ball_v[0] = bv[0];
            st->ball_v[1] = bv[1];
        }
        return;
    }
    read_joints(w, st);
    st->lift = dJointGetSliderPosition(w->lift_j);
    for (i = 0; i < st->n_cups; ++i) {
        const dReal *p = dBodyGetPosition(w->cup[i]);
        st->cups[i].x = p[0];
        st->cups[i].y = p[1];
        st->cups[i].z = p[2];
    }
}

/* --- collisions and the physics step ---------------------------------------------------------- */

static int is_robot(int t)
{
    return t == TAG_WHEEL || t == TAG_CASTER || t == TAG_CHASSIS || t == TAG_BAR;
}

/* Friction and bounce of a contact between tags ta <= tb. */
static void surface_of(int ta, int tb, double *mu, double *bounce)
{
    *mu = 0.5;
    *bounce = 0.0;
    if (ta == TAG_GROUND && tb == TAG_WHEEL) *mu = 1.0;
    else if (ta == TAG_GROUND && tb == TAG_CASTER) *mu = 0.0;
    else if (ta == TAG_GROUND && tb == TAG_BALL) *mu = 0.8;
    else if (tb == TAG_BALL) { *mu = 0.2; *bounce = 0.1; }
    else if (tb == TAG_CUP) *mu = 0.6;
}

static void near_cb(void *data, dGeomID a, dGeomID b)
{
    sim_world *w = (sim_world *)data;
    int ta = *(int *)dGeomGetData(a), tb = *(int *)dGeomGetData(b);
    dContact c[4];
    int n, i, tmp;
    double mu, bounce;
    dGeomID gt;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (is_robot(ta) && is_robot(tb))
        return;
    if (ba && bb && dAreConnectedExcluding(ba, bb, dJointTypeContact))
        return;
    if (ta > tb) { tmp = ta; ta = tb; tb = tmp; gt = a; a = b; b = gt; }
    if (ta == TAG_TABLE && tb == TAG_TABLE)
        return;
    if (ta == TAG_GROUND && tb == TAG_TABLE)
        return;
    n = dCollide(a, b, 4, &c[0].geom, sizeof(dContact));
    if (n <= 0)
        return;
    surface_of(ta, tb, &mu, &bounce);
    if ((ta == TAG_CHASSIS || ta == TAG_WHEEL || ta == TAG_CASTER) && tb == TAG_TABLE)
        w->collided = 1;
    for (i = 0; i < n; ++i) {
        dJointID j;
        c[i].surface.mode = dContactApprox1 | dContactSoftCFM | dContactSoftERP |
                            (bounce > 0 ? dContactBounce : 0);
        c[i].surface.mu = mu;
        c[i].surface.bounce = bounce;
        c[i].surface.bounce_vel = 0.1;
        c[i].surface.soft_cfm = 1e-7;
        c[i].surface.soft_erp = 0.5;
        j = dJointCreateContact(w->w, w->contacts, &c[i]);
        dJointAttach(j, dGeomGetBody(c[i].geom.g1), dGeomGetBody(c[i].geom.g2));
    }
}

void sw_physics_step(sim_world *w)
{
    unsigned long saved;
    if (w->space) {
        dSpaceCollide(w->space, w, near_cb);
    }
    saved = dRandGetSeed();
    dRandSetSeed(w->ode_seed);
    if (w->opt.exact_solver)
        dWorldStep(w->w, w->opt.dt);
    else
        dWorldQuickStep(w->w, w->opt.dt);
    w->ode_seed = dRandGetSeed();
    dRandSetSeed(saved);
    if (w->contacts)
        dJointGroupEmpty(w->contacts);
    w->t += w->opt.dt;
}

static int body_ok(dBodyID b)
{
    const dReal *p = dBodyGetPosition(b), *v = dBodyGetLinearVel(b), *a = dBodyGetAngularVel(b);
    int i;
    for (i = 0; i < 3; ++i)
        if (!(fabs(p[i]) < 1e5) || !(fabs(v[i]) < 1e5) || !(fabs(a[i]) < 1e5))
            return 0;
    return 1;
}

int sw_physics_ok(const sim_world *w)
{
    int i;
    if (w->chassis && (!body_ok(w->chassis) || !body_ok(w->wheel[0]) || !body_ok(w->wheel[1])))
        return 0;
    for (i = 0; i < 2; ++i)
        if (w->link[i] && !body_ok(w->link[i]))
            return 0;
    if (w->ball && w->st.ball_present && !body_ok(w->ball))
        return 0;
    return 1;
}

/* Rolling resistance of the carpet: 0.4 m/s^2 against the ball's motion. */
void sw_ball_roll(sim_world *w)
{
    const dReal *bv = dBodyGetLinearVel(w->ball);
    double sp = sqrt(bv[0] * bv[0] + bv[1] * bv[1]);
    if (sp > 1e-3) {
        double f = BALL_ROLL_DECEL * BALL_M * fmin(1.0, sp / 0.02);
        dBodyAddForce(w->ball, -f * bv[0] / sp, -f * bv[1] / sp, 0);
    }
}

/* --- the tables' geometry --------------------------------------------------------------------- */

/* Where the ray (o, d) enters the box lo..hi (-1 if it does not). */
static double ray_entry(const double *o, const double *d, const double *lo, const double *hi)
{
    double tin = -1e30, tout = 1e30;
    int k, ok = 1;
    for (k = 0; k < 2; ++k) {
        if (fabs(d[k]) < 1e-12) {
            if (o[k] < lo[k] || o[k] > hi[k]) ok = 0;
        } else {
            double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
            if (a > b) { double tmp = a; a = b; b = tmp; }
            if (a > tin) tin = a;
            if (b < tout) tout = b;
        }
    }
    return ok && tin <= tout && tin >= 0.0 ? tin : -1.0;
}

double sw_edge_distance(const sim_world *w, double x, double y, double phi, int *table)
{
    double dx = cos(phi), dy = sin(phi), best = -1.0;
    uint32_t i;
    *table = -1;
    for (i = 0; i < w->st.n_tables; ++i) {
        const sim_table *t = &w->st.tables[i];
        double lo[2] = {t->x - 0.5 * t->sx, t->y - 0.5 * t->sy}, hi[2] = {t->x + 0.5 * t->sx, t->y + 0.5 * t->sy};
        double o[2] = {x, y}, d[2] = {dx, dy};
        double tin = ray_entry(o, d, lo, hi);
        if (tin >= 0.0 && (best < 0.0 || tin < best)) {
            best = tin;
            *table = (int)i;
        }
    }
    return best;
}

int sw_over_table(const sim_world *w, double x, double y, double margin)
{
    uint32_t i;
    for (i = 0; i < w->st.n_tables; ++i) {
        const sim_table *t = &w->st.tables[i];
        if (fabs(x - t->x) <= 0.5 * t->sx - margin && fabs(y - t->y) <= 0.5 * t->sy - margin)
            return (int)i;
    }
    return -1;
}

/* --- options, defaults, names ----------------------------------------------------------------- */

sim_status sim_options_default(sim_world_kind kind, sim_options *o)
{
    if (!o)
        return SIM_E_NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    memset(o, 0, sizeof *o);
    o->dt = kind == SIM_WORLD_ARM2 ? 0.002 : 0.01;
    o->time_limit = 0.0;
    o->noise_scale = 1.0;
    o->gain_scale = 1.0;
    o->torque_scale = 1.0;
    o->dribble_v_max = 1.0;
    o->dribble_acc = 0.8;
    o->dribble_lat_acc = 0.8;
    o->dribble_omega_max = 1.0;
    o->solver_iterations = 10;
    /* the arm chains need the exact (LCP) solver: quickstep lets a 1 kg link on a 60 kg base sag */
    o->exact_solver = kind != SIM_WORLD_SOCCER;
    return SIM_OK;
}

static sim_status check_options(const sim_options *o)
{
    if (!(o->dt > 0.0 && o->dt <= 1.0) || !(o->time_limit >= 0.0 && o->time_limit <= 1e5) ||
        !(o->noise_scale >= 0.0 && o->noise_scale <= 100.0) || !(o->gain_scale > 0.0) ||
        !(o->torque_scale > 0.0) || !isfinite(o->gain_scale) || !isfinite(o->torque_scale) ||
        !(o->dribble_v_max > 0.0 && o->dribble_v_max <= 5.0) ||
        !(o->dribble_acc > 0.0 && o->dribble_acc <= 50.0) ||
        !(o->dribble_lat_acc > 0.0 && o->dribble_lat_acc <= 50.0) ||
        !(o->dribble_omega_max > 0.0 && o->dribble_omega_max <= 20.0) ||
        o->solver_iterations < 1 || o->solver_iterations > 1000)
        return SIM_E_ARGUMENT;
    return SIM_OK;
}

sim_status sim_default_state(sim_world_kind kind, sim_state *s)
{
    if (!s)
        return SIM_E_NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    memset(s, 0, sizeof *s);
    s->held_cup = -1;
    if (kind == SIM_WORLD_SOCCER) {
        s->x = -3.0;
        s->ball_present = 1;
        s->ball[0] = 0.0;
        s->ball[1] = 0.0;
    } else if (kind == SIM_WORLD_KITCHEN) {
        s->grip = KIT_GRIP_OPEN;
        s->q[0] = 1.2; /* arm folded in: q1 left, q2 back */
        s->q[1] = -2.4;
        s->n_tables = 2;
        s->tables[0].x = 2.0; s->tables[0].y = 0.0; s->tables[0].sx = 0.8; s->tables[0].sy = 1.2;
        s->tables[0].h = TABLE_H;
        s->tables[1].x = 0.0; s->tables[1].y = 2.5; s->tables[1].sx = 1.2; s->tables[1].sy = 0.8;
        s->tables[1].h = TABLE_H;
        s->n_cups = 1;
        s->cups[0].x = 1.75; s->cups[0].y = 0.1; s->cups[0].z = TABLE_H + 0.5 * CUP_H;
    }
    return SIM_OK;
}

const char *sim_strerror(sim_status s)
{
    switch (s) {
    case SIM_OK: return "ok";
    case SIM_E_NULL: return "a required pointer is NULL";
    case SIM_E_ARGUMENT: return "an argument is out of range";
    case SIM_E_UNKNOWN_ACTION: return "unknown action name";
    case SIM_E_WRONG_WORLD: return "the action does not exist in this world";
    case SIM_E_PARAM_COUNT: return "wrong number of action parameters";
    case SIM_E_PARAM_RANGE: return "an action parameter is non-finite or out of range";
    case SIM_E_PRECONDITION: return "the action's precondition does not hold";
    case SIM_E_STATE: return "invalid world state";
    case SIM_E_NEEDS_RESET: return "the world blew up: reset it or set a state";
    case SIM_E_BUSY: return "an action is running";
    case SIM_E_IDLE: return "no action is running or has ended";
    case SIM_E_NOMEM: return "out of memory";
    case SIM_E_TRAJ: return "inconsistent trajectory buffer";
    default: return "unknown sim_status";
    }
}

const char *sim_failure_name(sim_failure f)
{
    static const char *const names[] = {"none", "timeout", "ball_lost", "collision", "blowup",
                                        "unreachable", "grasp", "joint_limit"};
    return ((int)f >= 0 && f < SIM_FAIL_END_) ? names[f] : "unknown";
}

static const char *const k_world_names[] = {"arm2", "soccer", "kitchen"};

const char *sim_world_name(sim_world_kind k)
{
    return ((int)k >= 0 && k < SIM_WORLD_END_) ? k_world_names[k] : "unknown";
}

sim_status sim_world_kind_from_name(const char *name, sim_world_kind *k)
{
    int i;
    if (!name || !k)
        return SIM_E_NULL;
    for (i = 0; i < (int)SIM_WORLD_END_; ++i)
        if (strcmp(name, k_world_names[i]) == 0) {
            *k = (sim_world_kind)i;
            return SIM_OK;
        }
    return SIM_E_ARGUMENT;
}

/* --- world lifetime --------------------------------------------------------------------------- */

sim_status sim_world_create(sim_world_kind kind, const sim_options *options, uint64_t seed,
                            sim_world **out)
{
    sim_world *w;
    sim_state st;
    sim_status s;
    if (!out)
        return SIM_E_NULL;
    *out = NULL;
    if ((int)kind < 0 || kind >= SIM_WORLD_END_)
        return SIM_E_ARGUMENT;
    w = (sim_world *)calloc(1, sizeof *w);
    if (!w)
        return SIM_E_NOMEM;
    w->kind = kind;
    if (options)
        w->opt = *options;
    else
        sim_options_default(kind, &w->opt);
    s = check_options(&w->opt);
    if (s != SIM_OK) {
        free(w);
        return s;
    }
    sim_default_state(kind, &st);
    sim_world_seed(w, seed);
    sw_build(w, &st);
    *out = w;
    return SIM_OK;
}

void sim_world_destroy(sim_world *w)
{
    if (!w)
        return;
    teardown(w);
    free(w);
}

sim_status sim_world_seed(sim_world *w, uint64_t seed)
{
    if (!w)
        return SIM_E_NULL;
    sim_rng_seed(&w->rng, seed);
    /* ODE's solver reorders constraints with its own generator: give each world its own seed */
    w->ode_seed = (unsigned long)(sim_rng_next(&w->rng) & 0xffffffffu);
    /* the vision stream: the n-th grip after seeding sees the n-th location error whatever ran
     * before it (the per-step sensor noise depends on how many steps that took) */
    sim_rng_seed(&w->vision_rng, seed ^ 0x5649534e5247ull);
    return SIM_OK;
}

sim_status sim_world_reset(sim_world *w, uint64_t seed)
{
    sim_state st;
    if (!w)
        return SIM_E_NULL;
    sim_default_state(w->kind, &st);
    sim_world_seed(w, seed);
    w->act = ACT_NONE;
    w->have_result = 0;
    w->broken = 0;
    w->err[0] = '\0';
    sw_build(w, &st);
    return SIM_OK;
}

static int finite_state(const sim_state *s)
{
    const double *d = &s->t;
    size_t i, n = (size_t)((const char *)&s->ball_present - (const char *)&s->t) / sizeof(double);
    for (i = 0; i < n; ++i)
        if (!isfinite(d[i]))
            return 0;
    return isfinite(s->ball[0]) && isfinite(s->ball[1]) && isfinite(s->ball_v[0]) &&
           isfinite(s->ball_v[1]);
}

static sim_status validate_kitchen(sim_world *w, const sim_state *s)
{
    uint32_t i;
    if (s->n_tables > SIM_MAX_TABLES || s->n_cups > SIM_MAX_CUPS || s->held_cup >= (int)s->n_cups ||
        s->held_cup < -1 || s->lift < 0.0 || s->lift > KIT_LIFT_MAX || s->grip < 0.0 ||
        s->grip > KIT_GRIP_OPEN) {
        sw_set_err(w, "kitchen state: counts, held cup, lift or grip out of range");
        return SIM_E_STATE;
    }
    for (i = 0; i < s->n_tables; ++i)
        if (!(s->tables[i].sx > 0.05 && s->tables[i].sy > 0.05 && s->tables[i].h > 0.1 &&
              isfinite(s->tables[i].x) && isfinite(s->tables[i].y))) {
            sw_set_err(w, "table %u has a bad size", (unsigned)i);
            return SIM_E_STATE;
        }
    if (fabs(s->q[0]) > 2.8 || fabs(s->q[1]) > 2.8) {
        sw_set_err(w, "kitchen arm joints beyond +-2.8 rad");
        return SIM_E_STATE;
    }
    return SIM_OK;
}

sim_status sw_validate_state(sim_world *w, const sim_state *s)
{
    if (!finite_state(s)) {
        sw_set_err(w, "state has a non-finite value");
        return SIM_E_STATE;
    }
    if (w->kind == SIM_WORLD_ARM2) {
        if (fabs(s->q[0]) > ARM2_Q1_LIM || fabs(s->q[1]) > ARM2_Q2_LIM) {
            sw_set_err(w, "arm2 joints beyond their limits (|q1| <= %.2f, |q2| <= %.2f)", ARM2_Q1_LIM, ARM2_Q2_LIM);
            return SIM_E_STATE;
        }
        return SIM_OK;
    }
    if (s->v < 0.0 || s->v > 3.0 || fabs(s->omega) > 10.0) {
        sw_set_err(w, "base speed %.3g m/s / turn rate %.3g rad/s out of range", s->v, s->omega);
        return SIM_E_STATE;
    }
    return w->kind == SIM_WORLD_KITCHEN ? validate_kitchen(w, s) : SIM_OK;
}

sim_status sim_world_set_state(sim_world *w, const sim_state *s)
{
    sim_status st;
    if (!w || !s)
        return SIM_E_NULL;
    if (w->act != ACT_NONE)
        return SIM_E_BUSY;
    st = sw_validate_state(w, s);
    if (st != SIM_OK)
        return st;
    w->broken = 0;
    sw_build(w, s);
    return SIM_OK;
}

sim_status sim_world_get_state(const sim_world *w, sim_state *s)
{
    if (!w || !s)
        return SIM_E_NULL;
    sw_read_state(w, s);
    return SIM_OK;
}

sim_world_kind sim_world_kind_of(const sim_world *w) { return w->kind; }
const sim_options *sim_world_options(const sim_world *w) { return &w->opt; }
double sim_world_dt(const sim_world *w) { return w->opt.dt; }
const char *sim_last_error(const sim_world *w) { return w && w->err[0] ? w->err : ""; }
