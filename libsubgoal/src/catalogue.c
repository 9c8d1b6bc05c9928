/* Built-in action types (one row per parameter: its role, variable, default and domain), their
 * feature maps, and the registry. Layouts: docs/actions.md. */
#include "subgoal/catalogue.h"

#include <math.h>
#include <string.h>

sg_real sg_wrap_angle(sg_real a)
{
    if (a >= -SG_PI && a < SG_PI)
        return a;
    a = fmod(a + SG_PI, SG_TWO_PI);
    if (a < 0.0)
        a += SG_TWO_PI;
    a -= SG_PI;
    /* fmod can land exactly on +pi after the shift by rounding */
    return a >= SG_PI ? a - SG_TWO_PI : a;
}

sg_real sg_angle_into_range(sg_real a, sg_real lo, sg_real hi)
{
    sg_real w;
    if (a >= lo && a <= hi)
        return a; /* already there: not a bit changed */
    w = fmod(a - lo, SG_TWO_PI);
    if (w < 0.0)
        w += SG_TWO_PI;
    w += lo; /* the representative in [lo, lo + 2 pi) */
    if (w <= hi)
        return w;
    /* outside: the nearer end, going either way round */
    return w - hi <= lo + SG_TWO_PI - w ? hi : lo;
}

static const char *const k_var_names[SG_VAR_END_] = {
    "", "x", "y", "phi", "v", "q1", "q2", "dq1", "dq2",
    "vc1", "vc2", "acc1", "acc2", "tx", "ty"};

const char *sg_var_name(sg_var var)
{
    return (unsigned)var < (unsigned)SG_VAR_END_ ? k_var_names[var] : "?";
}

int sg_action_type_find_param(const sg_action_type *t, sg_param_role role, sg_var var)
{
    uint32_t j;
    if (!t || !t->params || var == SG_VAR_NONE || t->n_params > SG_MAX_PARAMS)
        return -1;
    for (j = 0; j < t->n_params; ++j)
        if (t->params[j].role == role && t->params[j].var == var)
            return (int)j;
    return -1;
}

/* Rows of sg_param_info: name, unit, role, variable, angular, default rule and value, domain. */
#define LIM SG_UNLIMITED
#define START(n, u, v, ang, rule, d, lo, hi) {n, u, SG_ROLE_START, v, ang, rule, d, lo, hi}
#define GOAL(n, u, v, ang, rule, d, lo, hi) {n, u, SG_ROLE_GOAL, v, ang, rule, d, lo, hi}
#define SETTING(n, u, v, rule, d, lo, hi) {n, u, SG_ROLE_SETTING, v, 0, rule, d, lo, hi}
/* a forward speed parameter is >= 0: a robot backing up binds as standing still */
#define SPEED(n, role, d) {n, "m/s", role, SG_VAR_V, 0, SG_DEFAULT_VALUE, d, 0.0, BASE_V_MAX}

/* The domains: physical limits of the robots the simulator models (docs/sim.md, sim_ode/src),
 * never narrower than what the simulator accepts, the planner's ranges and babbling use;
 * docs/actions.md, "Domains", gives the reasons. Angles (phi) have none: they wrap. */
#define POS_LIM 50.0     /* m, |x|, |y| and target points: the simulator's largest world */
#define BASE_V_MAX 2.0   /* m/s, the fastest base (soccer; the kitchen's is 0.9) */
#define KITCHEN_Q_LIM 2.8 /* rad, |q1|, |q2| of the kitchen arm: its hinge stops */
#define ARM2_Q1_LIM 2.9  /* rad, arm2's hinge stops (reach) */
#define ARM2_Q2_LIM 1.6
#define JOINT_V_MAX 4.0  /* rad/s, |dq| and cruise speeds of reach */
#define JOINT_ACC_MAX 30.0 /* rad/s^2, accelerations of reach */

/* --- goto_pose and dribble_ball: the same layout, different robots' behaviour ------------- */

/* Positions have no better default than the middle of their range; speed 0 and heading 0 at a
 * way-point are the hand-coded executive's choice (the paper's example). */
#define POSE_PARAMS                                                                        \
    START("x", "m", SG_VAR_X, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),               \
    START("y", "m", SG_VAR_Y, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),               \
    START("phi", "rad", SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0, -LIM, LIM),                    \
    SPEED("v", SG_ROLE_START, 0),                                                          \
    GOAL("xg", "m", SG_VAR_X, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),               \
    GOAL("yg", "m", SG_VAR_Y, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),               \
    GOAL("phig", "rad", SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0, -LIM, LIM),                    \
    SPEED("vg", SG_ROLE_GOAL, 0)
static const sg_param_info k_pose_params[] = {POSE_PARAMS};
static const char *const k_pose_features[] = {"dist", "angle_to_goal", "goal_heading_rel", "v",
                                              "vg"};

/* Distance; the goal's bearing relative to the heading; the goal heading relative to the line
 * from start to goal; start and goal speed. Mirrored so the bearing is >= 0: the robot is
 * left-right symmetric, so mirrored situations take the same time and need not be learned twice. */
static void pose_features(const sg_real *p, sg_real *f)
{
    sg_real dx = p[4] - p[0], dy = p[5] - p[1];
    sg_real line = atan2(dy, dx);
    sg_real a = sg_wrap_angle(line - p[2]);
    sg_real b = sg_wrap_angle(p[6] - line);
    if (a < 0.0) {
        a = -a;
        b = -b;
    }
    if (b >= SG_PI) /* -(-pi) */
        b = -SG_PI;
    f[0] = sqrt(dx * dx + dy * dy);
    f[1] = a;
    f[2] = b;
    f[3] = p[3];
    f[4] = p[7];
}

static sg_status goto_pose_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    pose_features(p, f);
    return SG_OK;
}

const sg_action_type sg_type_goto_pose = {
    "goto_pose", 8, k_pose_params, 5, k_pose_features, goto_pose_features, NULL, NULL};

const sg_action_type sg_type_dribble_ball = {
    "dribble_ball", 8, k_pose_params, 5, k_pose_features, goto_pose_features, NULL, NULL};

/* --- reach: two joints, each with a ramp (trapezoidal) velocity profile ---------------------- */

static const sg_param_info k_reach_params[] = {
    START("q1", "rad", SG_VAR_Q1, 0, SG_DEFAULT_MIDPOINT, 0, -ARM2_Q1_LIM, ARM2_Q1_LIM),
    START("q2", "rad", SG_VAR_Q2, 0, SG_DEFAULT_MIDPOINT, 0, -ARM2_Q2_LIM, ARM2_Q2_LIM),
    START("dq1", "rad/s", SG_VAR_DQ1, 0, SG_DEFAULT_VALUE, 0, -JOINT_V_MAX, JOINT_V_MAX),
    START("dq2", "rad/s", SG_VAR_DQ2, 0, SG_DEFAULT_VALUE, 0, -JOINT_V_MAX, JOINT_V_MAX),
    SETTING("vc1", "rad/s", SG_VAR_VC1, SG_DEFAULT_VALUE, 1.0, 0.0, JOINT_V_MAX),
    SETTING("vc2", "rad/s", SG_VAR_VC2, SG_DEFAULT_VALUE, 1.0, 0.0, JOINT_V_MAX),
    GOAL("q1g", "rad", SG_VAR_Q1, 0, SG_DEFAULT_MIDPOINT, 0, -ARM2_Q1_LIM, ARM2_Q1_LIM),
    GOAL("q2g", "rad", SG_VAR_Q2, 0, SG_DEFAULT_MIDPOINT, 0, -ARM2_Q2_LIM, ARM2_Q2_LIM),
    /* at rest at a way-point */
    GOAL("dq1g", "rad/s", SG_VAR_DQ1, 0, SG_DEFAULT_VALUE, 0, -JOINT_V_MAX, JOINT_V_MAX),
    GOAL("dq2g", "rad/s", SG_VAR_DQ2, 0, SG_DEFAULT_VALUE, 0, -JOINT_V_MAX, JOINT_V_MAX),
    SETTING("acc1", "rad/s^2", SG_VAR_ACC1, SG_DEFAULT_VALUE, 2.0, 0.0, JOINT_ACC_MAX),
    SETTING("acc2", "rad/s^2", SG_VAR_ACC2, SG_DEFAULT_VALUE, 2.0, 0.0, JOINT_ACC_MAX)};
static const char *const k_reach_features[] = {"dist1", "v0_along1", "vg_along1", "vc1", "acc1",
                                               "dist2", "v0_along2", "vg_along2", "vc2", "acc2"};

/* Per joint: distance to travel, start and goal velocity along the direction of travel (negative
 * means moving away first), cruise speed and acceleration magnitudes. */
static sg_status reach_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    int j;
    (void)t;
    for (j = 0; j < 2; ++j) {
        sg_real d = p[6 + j] - p[j];
        sg_real s = d < 0.0 ? -1.0 : 1.0;
        f[5 * j + 0] = fabs(d);
        f[5 * j + 1] = s * p[2 + j];
        f[5 * j + 2] = s * p[8 + j];
        f[5 * j + 3] = fabs(p[4 + j]);
        f[5 * j + 4] = fabs(p[10 + j]);
    }
    return SG_OK;
}

/* The affine map of |v| over the box when v keeps its sign there (then |v| = +-v), from the
 * map m of v; 0 if v changes sign. */
static int abs_map(const sg_affine *m, const sg_real *lo, const sg_real *hi, sg_affine *out)
{
    *out = *m;
    if (m->var < 0) {
        out->offset = fabs(m->offset);
    } else {
        sg_real a = sg_affine_at(m, lo[m->var]), b = sg_affine_at(m, hi[m->var]);
        if (a >= 0.0 && b >= 0.0)
            out->negate = m->negate;
        else if (a <= 0.0 && b <= 0.0)
            out->negate = !m->negate;
        else
            return 0;
    }
    return 1;
}

/* reach's structure (sg_structure_fn): per joint, when both way-point positions are constants,
 * dist is the constant |qg - q0|, the signed velocities are +-dq0 and +-dqg (the sign of the
 * direction of travel), and |vc|, |acc| are affine while vc and acc keep their sign over the
 * box. The parameters are found by role, as the executive finds them. */
static int reach_structure(const sg_action_type *t, const sg_affine *pm, const sg_real *lo,
                           const sg_real *hi, size_t n_var, sg_affine *out)
{
    static const sg_var k_q[2] = {SG_VAR_Q1, SG_VAR_Q2}, k_dq[2] = {SG_VAR_DQ1, SG_VAR_DQ2};
    static const sg_var k_vc[2] = {SG_VAR_VC1, SG_VAR_VC2};
    static const sg_var k_acc[2] = {SG_VAR_ACC1, SG_VAR_ACC2};
    uint32_t j;
    (void)n_var;
    for (j = 0; j < 2u; ++j) {
        int iq0 = sg_action_type_find_param(t, SG_ROLE_START, k_q[j]);
        int iqg = sg_action_type_find_param(t, SG_ROLE_GOAL, k_q[j]);
        int idq0 = sg_action_type_find_param(t, SG_ROLE_START, k_dq[j]);
        int idqg = sg_action_type_find_param(t, SG_ROLE_GOAL, k_dq[j]);
        int ivc = sg_action_type_find_param(t, SG_ROLE_SETTING, k_vc[j]);
        int iacc = sg_action_type_find_param(t, SG_ROLE_SETTING, k_acc[j]);
        sg_affine *f = &out[5u * j];
        sg_real d;
        int neg, k;
        if (iq0 < 0 || iqg < 0 || idq0 < 0 || idqg < 0 || ivc < 0 || iacc < 0)
            return 0;
        if (pm[iq0].var >= 0 || pm[iqg].var >= 0)
            return 0; /* moving positions: |d| and the direction are not affine */
        d = pm[iqg].offset - pm[iq0].offset;
        neg = d < 0.0;
        f[0].var = -1;
        f[0].negate = 0;
        f[0].scale = 1.0;
        f[0].offset = fabs(d);
        f[1] = pm[idq0]; /* s * dq */
        f[2] = pm[idqg]; /* s * dqg */
        for (k = 1; k <= 2; ++k) {
            if (f[k].var < 0)
                f[k].offset = neg ? -f[k].offset : f[k].offset;
            else
                f[k].negate = f[k].negate != neg;
        }
        if (!abs_map(&pm[ivc], lo, hi, &f[3]) || !abs_map(&pm[iacc], lo, hi, &f[4]))
            return 0;
    }
    return 1;
}

const sg_action_type sg_type_reach = {
    "reach", 12, k_reach_params, 10, k_reach_features, reach_features, NULL, reach_structure};

/* --- goto_pose_arm: the kitchen base drives while the arm moves to its next posture ---------- */

/* The arm keeps its posture while the base drives unless refinement moves it (HOLD). */
static const sg_param_info k_gpa_params[] = {
    POSE_PARAMS,
    START("q1", "rad", SG_VAR_Q1, 0, SG_DEFAULT_MIDPOINT, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM),
    START("q2", "rad", SG_VAR_Q2, 0, SG_DEFAULT_MIDPOINT, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM),
    GOAL("q1g", "rad", SG_VAR_Q1, 0, SG_DEFAULT_HOLD, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM),
    GOAL("q2g", "rad", SG_VAR_Q2, 0, SG_DEFAULT_HOLD, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM)};
static const char *const k_gpa_features[] = {"dist", "angle_to_goal", "goal_heading_rel", "v",
                                             "vg", "arm_dq1", "arm_dq2"};

static sg_status goto_pose_arm_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    pose_features(p, f);
    f[5] = fabs(p[10] - p[8]);
    f[6] = fabs(p[11] - p[9]);
    return SG_OK;
}

const sg_action_type sg_type_goto_pose_arm = {
    "goto_pose_arm", 12, k_gpa_params, 7, k_gpa_features, goto_pose_arm_features, NULL, NULL};

/* --- grip and put: the base stands at a table; the arm works at a target point ------------- */

int sg_kitchen_arm_ik(sg_real x, sg_real y, sg_real *q1, sg_real *q2)
{
    const sg_real l1 = SG_KITCHEN_LINK1, l2 = SG_KITCHEN_LINK2;
    sg_real tx = x - SG_KITCHEN_SHOULDER_X, ty = y;
    sg_real r = sqrt(tx * tx + ty * ty);
    sg_real rmax = l1 + l2 - 1e-9, rmin = fabs(l1 - l2) + 1e-9;
    sg_real c, e;
    int reachable = 1;
    if (r > rmax || r < rmin) {
        sg_real rr = r > rmax ? rmax : rmin;
        if (r > 0.0) {
            tx *= rr / r;
            ty *= rr / r;
        } else {
            tx = rr;
            ty = 0.0;
        }
        r = rr;
        reachable = 0;
    }
    c = (r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
    e = -acos(c); /* elbow right */
    *q2 = e;
    *q1 = atan2(ty, tx) - atan2(l2 * sin(e), l1 + l2 * cos(e));
    return reachable;
}

/* The base pose is a START (bound to the measured pose at the table), the target is in the
 * world frame, so a base that stops a little off its goal still reaches the right point. */
static const sg_param_info k_arm_target_params[] = {
    START("x", "m", SG_VAR_X, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),
    START("y", "m", SG_VAR_Y, 0, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),
    START("phi", "rad", SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0, -LIM, LIM),
    SETTING("tx", "m", SG_VAR_TX, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),
    SETTING("ty", "m", SG_VAR_TY, SG_DEFAULT_MIDPOINT, 0, -POS_LIM, POS_LIM),
    START("q1", "rad", SG_VAR_Q1, 0, SG_DEFAULT_MIDPOINT, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM),
    START("q2", "rad", SG_VAR_Q2, 0, SG_DEFAULT_MIDPOINT, 0, -KITCHEN_Q_LIM, KITCHEN_Q_LIM)};
static const char *const k_arm_target_features[] = {"arm_dq1", "arm_dq2", "reach"};

/* How far each arm joint must travel from its start posture to the IK posture over the target
 * (seen from the base), and the target's distance from the shoulder (reaching far is slow). */
static sg_status arm_target_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    sg_real q1, q2, c = cos(p[2]), s = sin(p[2]);
    sg_real ex = p[3] - p[0], ey = p[4] - p[1];
    sg_real fwd = c * ex + s * ey, left = -s * ex + c * ey;
    sg_real tx = fwd - SG_KITCHEN_SHOULDER_X;
    (void)t;
    (void)sg_kitchen_arm_ik(fwd, left, &q1, &q2);
    f[0] = fabs(q1 - p[5]);
    f[1] = fabs(q2 - p[6]);
    f[2] = sqrt(tx * tx + left * left);
    return SG_OK;
}

const sg_action_type sg_type_grip = {
    "grip", 7, k_arm_target_params, 3, k_arm_target_features, arm_target_features, NULL, NULL};

const sg_action_type sg_type_put = {
    "put", 7, k_arm_target_params, 3, k_arm_target_features, arm_target_features, NULL, NULL};

#undef POSE_PARAMS
#undef START
#undef GOAL
#undef SETTING
#undef SPEED
#undef LIM
#undef POS_LIM
#undef BASE_V_MAX
#undef KITCHEN_Q_LIM
#undef ARM2_Q1_LIM
#undef ARM2_Q2_LIM
#undef JOINT_V_MAX
#undef JOINT_ACC_MAX

/* --- the list of built-ins and the registry ------------------------------------------------ */

static const sg_action_type *const k_builtins[] = {
    &sg_type_goto_pose, &sg_type_dribble_ball, &sg_type_reach,
    &sg_type_goto_pose_arm, &sg_type_grip, &sg_type_put};

const sg_action_type *const *sg_builtin_types(size_t *n)
{
    if (n)
        *n = sizeof k_builtins / sizeof k_builtins[0];
    return k_builtins;
}

static size_t bounded_strlen(const char *s, size_t max)
{
    size_t n = 0;
    while (n <= max && s[n] != '\0')
        ++n;
    return n;
}

static int is_state_var(sg_var v)
{
    return (int)v >= 1 && (int)v < SG_STATE_VAR_END;
}

static sg_status check_param(const sg_action_type *t, uint32_t j)
{
    const sg_param_info *p = &t->params[j];
    uint32_t k;
    if (!p->name || !p->unit || !isfinite(p->default_value) || !isfinite(p->min) ||
        !isfinite(p->max) || p->min > p->max || (unsigned)p->var >= (unsigned)SG_VAR_END_ ||
        p->angular > 1u)
        return SG_E_BAD_TYPE;
    switch (p->role) {
    case SG_ROLE_START:
    case SG_ROLE_GOAL:
        if (!is_state_var(p->var) || (p->angular != 0) != (p->var == SG_VAR_PHI))
            return SG_E_BAD_TYPE;
        break;
    case SG_ROLE_SETTING:
        if (is_state_var(p->var) || (p->var != SG_VAR_NONE && p->angular))
            return SG_E_BAD_TYPE;
        break;
    default:
        return SG_E_BAD_TYPE;
    }
    switch (p->default_rule) {
    case SG_DEFAULT_VALUE:
    case SG_DEFAULT_MIDPOINT:
        break;
    case SG_DEFAULT_HOLD:
        if (p->role != SG_ROLE_GOAL || sg_action_type_find_param(t, SG_ROLE_START, p->var) < 0)
            return SG_E_BAD_TYPE;
        break;
    default:
        return SG_E_BAD_TYPE;
    }
    for (k = 0; k < j; ++k) {
        const sg_param_info *q = &t->params[k];
        if (!q->name || strcmp(q->name, p->name) == 0)
            return SG_E_BAD_TYPE;
        if (p->var != SG_VAR_NONE && q->role == p->role && q->var == p->var)
            return SG_E_BAD_TYPE;
    }
    return SG_OK;
}

sg_status sg_action_type_check(const sg_action_type *t)
{
    uint32_t i;
    size_t len;
    if (!t)
        return SG_E_NULL;
    if (!t->name || !t->params || !t->feature_names || !t->features)
        return SG_E_BAD_TYPE;
    len = bounded_strlen(t->name, SG_TYPE_NAME_MAX);
    if (len == 0u || len > SG_TYPE_NAME_MAX)
        return SG_E_BAD_TYPE;
    if (t->n_params == 0u || t->n_params > SG_MAX_PARAMS || t->n_features == 0u ||
        t->n_features > SG_MAX_FEATURES)
        return SG_E_BAD_TYPE;
    for (i = 0; i < t->n_params; ++i)
        if (check_param(t, i) != SG_OK)
            return SG_E_BAD_TYPE;
    for (i = 0; i < t->n_features; ++i)
        if (!t->feature_names[i])
            return SG_E_BAD_TYPE;
    return SG_OK;
}

int sg_action_type_param_index(const sg_action_type *t, const char *param_name)
{
    uint32_t i;
    if (!t || !param_name)
        return -1;
    for (i = 0; i < t->n_params; ++i)
        if (strcmp(t->params[i].name, param_name) == 0)
            return (int)i;
    return -1;
}

sg_status sg_action_features(const sg_action_type *t, const sg_real *params, size_t n_params,
                             sg_real *features, size_t n_features)
{
    uint32_t i;
    sg_status st;
    if (!t || !params || !features)
        return SG_E_NULL;
    if (n_params != t->n_params)
        return SG_E_PARAM_COUNT;
    if (n_features != t->n_features)
        return SG_E_FEATURE_COUNT;
    for (i = 0; i < t->n_params; ++i)
        if (!isfinite(params[i]))
            return SG_E_NONFINITE_INPUT;
    st = t->features(t, params, features);
    if (st != SG_OK)
        return st;
    for (i = 0; i < t->n_features; ++i)
        if (!isfinite(features[i]))
            return SG_E_FEATURES;
    return SG_OK;
}

sg_status sg_registry_init(sg_registry *r, const sg_action_type **slots, size_t capacity)
{
    if (!r || (!slots && capacity > 0u))
        return SG_E_NULL;
    r->slots = slots;
    r->capacity = capacity;
    r->count = 0;
    return SG_OK;
}

static const sg_action_type *lookup(const sg_registry *r, const char *name)
{
    size_t i;
    for (i = 0; i < r->count; ++i)
        if (strcmp(r->slots[i]->name, name) == 0)
            return r->slots[i];
    return NULL;
}

sg_status sg_registry_add(sg_registry *r, const sg_action_type *type)
{
    sg_status st;
    if (!r)
        return SG_E_NULL;
    st = sg_action_type_check(type);
    if (st != SG_OK)
        return st;
    if (lookup(r, type->name))
        return SG_E_DUPLICATE;
    if (r->count >= r->capacity)
        return SG_E_CAPACITY;
    r->slots[r->count++] = type;
    return SG_OK;
}

sg_status sg_registry_add_builtins(sg_registry *r)
{
    size_t n, i;
    const sg_action_type *const *b = sg_builtin_types(&n);
    if (!r)
        return SG_E_NULL;
    if (r->capacity - r->count < n)
        return SG_E_CAPACITY;
    for (i = 0; i < n; ++i)
        if (lookup(r, b[i]->name))
            return SG_E_DUPLICATE;
    for (i = 0; i < n; ++i)
        r->slots[r->count++] = b[i];
    return SG_OK;
}

sg_status sg_registry_find(const sg_registry *r, const char *name, const sg_action_type **type)
{
    const sg_action_type *t;
    if (!r || !name || !type)
        return SG_E_NULL;
    t = lookup(r, name);
    *type = t;
    return t ? SG_OK : SG_E_UNKNOWN_ACTION;
}
