/* Built-in action types, their feature maps, and the registry. Layouts: docs/actions.md. */
#include "subgoal/catalogue.h"

#include <math.h>
#include <string.h>

#define SG_PI 3.14159265358979323846

sg_real sg_wrap_angle(sg_real a)
{
    if (a >= -SG_PI && a < SG_PI)
        return a;
    a = fmod(a + SG_PI, 2.0 * SG_PI);
    if (a < 0.0)
        a += 2.0 * SG_PI;
    a -= SG_PI;
    /* fmod can land exactly on +pi after the shift by rounding */
    return a >= SG_PI ? a - 2.0 * SG_PI : a;
}

/* --- goto_pose and dribble_ball: the same layout, different robots' behaviour ------------- */

static const char *const k_pose_params[] = {"x", "y", "phi", "v", "xg", "yg", "phig", "vg"};
static const char *const k_pose_units[] = {"m", "m", "rad", "m/s", "m", "m", "rad", "m/s"};
static const sg_real k_pose_defaults[] = {0, 0, 0, 0, 0, 0, 0, 0};
static const unsigned char k_pose_angular[] = {0, 0, 1, 0, 0, 0, 1, 0};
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
    "goto_pose", 8, k_pose_params, k_pose_units, k_pose_defaults, k_pose_angular,
    5, k_pose_features, goto_pose_features, NULL};

const sg_action_type sg_type_dribble_ball = {
    "dribble_ball", 8, k_pose_params, k_pose_units, k_pose_defaults, k_pose_angular,
    5, k_pose_features, goto_pose_features, NULL};

/* --- reach: two joints, each with a ramp (trapezoidal) velocity profile ---------------------- */

static const char *const k_reach_params[] = {"q1", "q2", "dq1", "dq2", "vc1", "vc2",
                                             "q1g", "q2g", "dq1g", "dq2g", "acc1", "acc2"};
static const char *const k_reach_units[] = {"rad", "rad", "rad/s", "rad/s", "rad/s", "rad/s",
                                            "rad", "rad", "rad/s", "rad/s", "rad/s^2", "rad/s^2"};
static const sg_real k_reach_defaults[] = {0, 0, 0, 0, 1.0, 1.0, 0, 0, 0, 0, 2.0, 2.0};
static const unsigned char k_reach_angular[] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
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

const sg_action_type sg_type_reach = {
    "reach", 12, k_reach_params, k_reach_units, k_reach_defaults, k_reach_angular,
    10, k_reach_features, reach_features, NULL};

/* --- goto_pose_arm: the kitchen base drives while the arm moves to its next posture ---------- */

static const char *const k_gpa_params[] = {"x", "y", "phi", "v", "xg", "yg", "phig", "vg",
                                           "q1", "q2", "q1g", "q2g"};
static const char *const k_gpa_units[] = {"m", "m", "rad", "m/s", "m", "m", "rad", "m/s",
                                          "rad", "rad", "rad", "rad"};
static const sg_real k_gpa_defaults[] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
static const unsigned char k_gpa_angular[] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0};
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
    "goto_pose_arm", 12, k_gpa_params, k_gpa_units, k_gpa_defaults, k_gpa_angular,
    7, k_gpa_features, goto_pose_arm_features, NULL};

/* --- grip and put: the base stands at distance d from the table edge, facing it -------------- */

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

static const char *const k_grip_params[] = {"d", "cx", "cy", "q1", "q2"};
static const char *const k_put_params[] = {"d", "px", "py", "q1", "q2"};
static const char *const k_grip_units[] = {"m", "m", "m", "rad", "rad"};
static const sg_real k_grip_defaults[] = {0.6, 0.15, 0.0, 0.0, 0.0};
static const unsigned char k_grip_angular[] = {0, 0, 0, 0, 0};
static const char *const k_grip_features[] = {"arm_dq1", "arm_dq2", "reach"};

/* How far each arm joint must travel from its start posture to the target, and the target's
 * distance from the shoulder (reaching far is slow and needs care). */
static sg_status arm_target_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    sg_real q1, q2, tx, ty;
    (void)t;
    (void)sg_kitchen_arm_ik(p[0] + p[1], p[2], &q1, &q2);
    tx = p[0] + p[1] - SG_KITCHEN_SHOULDER_X;
    ty = p[2];
    f[0] = fabs(q1 - p[3]);
    f[1] = fabs(q2 - p[4]);
    f[2] = sqrt(tx * tx + ty * ty);
    return SG_OK;
}

const sg_action_type sg_type_grip = {
    "grip", 5, k_grip_params, k_grip_units, k_grip_defaults, k_grip_angular,
    3, k_grip_features, arm_target_features, NULL};

const sg_action_type sg_type_put = {
    "put", 5, k_put_params, k_grip_units, k_grip_defaults, k_grip_angular,
    3, k_grip_features, arm_target_features, NULL};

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

sg_status sg_action_type_check(const sg_action_type *t)
{
    uint32_t i;
    size_t len;
    if (!t)
        return SG_E_NULL;
    if (!t->name || !t->param_names || !t->param_units || !t->param_defaults ||
        !t->param_angular || !t->feature_names || !t->features)
        return SG_E_BAD_TYPE;
    len = bounded_strlen(t->name, SG_TYPE_NAME_MAX);
    if (len == 0u || len > SG_TYPE_NAME_MAX)
        return SG_E_BAD_TYPE;
    if (t->n_params == 0u || t->n_params > SG_MAX_PARAMS || t->n_features == 0u ||
        t->n_features > SG_MAX_FEATURES)
        return SG_E_BAD_TYPE;
    for (i = 0; i < t->n_params; ++i)
        if (!t->param_names[i] || !t->param_units[i] || !isfinite(t->param_defaults[i]))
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
        if (strcmp(t->param_names[i], param_name) == 0)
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
