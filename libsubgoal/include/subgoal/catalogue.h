/* subgoal/catalogue.h: action types (parameter layouts and feature maps) and a caller-owned
 * registry of them.
 *
 * The feature map of each built-in type is written once, here in C; the harness calls the same
 * function through cffi when it learns models, so training and onboard features cannot drift.
 * Each parameter declares its role once, here (sg_param_info); instantiation, the executive's
 * binding of measured state, the simulator's decoding of a request and refinement's structure
 * detection all read it. Layouts of the built-in types: docs/actions.md. Angles are radians;
 * every angle given to a feature map may be any finite value (it is wrapped). */
#ifndef SUBGOAL_CATALOGUE_H
#define SUBGOAL_CATALOGUE_H

#include "subgoal/base.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SG_MAX_PARAMS 16u   /* parameters of one action type, at most */
#define SG_MAX_FEATURES 16u /* features of one action type, at most */
#define SG_TYPE_NAME_MAX 31u

/* What a parameter is: the value of a state variable when the action starts, the value it must
 * reach, or a setting of the action (a cruise speed, a target point). The executive binds the
 * measured state into START and GOAL parameters by their variable (subgoal/executive.h); the
 * simulator decodes a request by the same roles. */
typedef enum sg_param_role {
    SG_ROLE_SETTING = 0,
    SG_ROLE_START = 1,
    SG_ROLE_GOAL = 2
} sg_param_role;

/* The quantities parameters stand for. 1 .. SG_STATE_VAR_END - 1 are state variables (what a
 * robot measures: sg_state); the rest are settings. Values are stable. */
typedef enum sg_var {
    SG_VAR_NONE = 0, /* a setting without a built-in meaning (user and direct types) */
    SG_VAR_X = 1,    /* base position, m (world frame) */
    SG_VAR_Y = 2,
    SG_VAR_PHI = 3,  /* base heading, rad (angle) */
    SG_VAR_V = 4,    /* base forward speed, m/s */
    SG_VAR_Q1 = 5,   /* arm joint angles, rad (joints have limits: not angles that wrap) */
    SG_VAR_Q2 = 6,
    SG_VAR_DQ1 = 7,  /* arm joint velocities, rad/s */
    SG_VAR_DQ2 = 8,
    SG_VAR_VC1 = 9,  /* settings: joint cruise speeds, rad/s */
    SG_VAR_VC2 = 10,
    SG_VAR_ACC1 = 11, /* joint accelerations, rad/s^2 */
    SG_VAR_ACC2 = 12,
    SG_VAR_TX = 13,  /* a target point of the arm in the world frame, m */
    SG_VAR_TY = 14,
    SG_VAR_END_      /* not a variable: one past the largest */
} sg_var;
#define SG_STATE_VAR_END 9 /* state variables are 1 .. SG_STATE_VAR_END - 1 */

/* How the default strategy chooses a free parameter (sg_chain_default_x). */
typedef enum sg_default_rule {
    SG_DEFAULT_VALUE = 0,    /* default_value (e.g. speed 0 at a way-point) */
    SG_DEFAULT_MIDPOINT = 1, /* the middle of the free range: no value is better a priori */
    SG_DEFAULT_HOLD = 2      /* GOAL only: the START value of the same variable (keep still) */
} sg_default_rule;

/* One parameter of an action type: everything the layers need to know about it, in one row. */
typedef struct sg_param_info {
    const char *name;            /* unique in the type, e.g. "xg" */
    const char *unit;            /* "m", "rad", "m/s", "rad/s", "rad/s^2" or "" */
    sg_param_role role;
    sg_var var;                  /* START/GOAL: a state variable; SETTING: a setting or NONE */
    unsigned char angular;       /* 1 = an angle, wraps at +-pi (exactly the SG_VAR_PHI ones) */
    sg_default_rule default_rule;
    sg_real default_value;       /* for SG_DEFAULT_VALUE */
    sg_real min, max;            /* the parameter's domain (a speed >= 0); a measured value is
                                    clamped into it before it is bound; -/+SG_UNLIMITED if none */
} sg_param_info;
#define SG_UNLIMITED 1e300

typedef struct sg_action_type sg_action_type;

/* Maps `type->n_params` parameters to `type->n_features` features. Returns SG_OK or an error
 * (the chain reports it as SG_E_FEATURES unless it is a library code). */
typedef sg_status (*sg_feature_fn)(const sg_action_type *type, const sg_real *params,
                                   sg_real *features);

/* A value as an affine function of one active variable of a refinement objective (the free
 * parameters the objective chooses, numbered 0 .. n_var - 1), computed exactly as the chain
 * and the feature map compute it: negate ? -(scale * x[var] + offset) : scale * x[var] + offset
 * (negation is exact), or the constant `offset` when var < 0 (then scale and negate are not
 * read). docs/refine.md, "Structured actions". */
typedef struct sg_affine {
    int32_t var;    /* the active variable, or -1: a constant */
    int32_t negate; /* 0 or 1 */
    sg_real scale;  /* non-zero when var >= 0 */
    sg_real offset;
} sg_affine;

/* The value of an affine map at x (for var >= 0; a constant map is its offset). */
static inline sg_real sg_affine_at(const sg_affine *m, sg_real x)
{
    sg_real v = m->scale * x + m->offset;
    return m->negate ? -v : v;
}

/* The structure of a feature map, for refinement's exact methods (branch and bound, exact line
 * searches). Given the affine map of every parameter, params[0 .. n_params), and the box
 * lo[v] <= x[v] <= hi[v] of the active variables v in [0, n_var), it writes the affine map of
 * every feature, features[0 .. n_features), and returns 1 if every feature is of that form
 * over the whole box, bit for bit as `type->features` computes it from the parameters; else it
 * returns 0 (features may then hold anything). The refiner checks a derived map against the
 * feature map at three points of the box and ignores it on any difference. */
typedef int (*sg_structure_fn)(const sg_action_type *type, const sg_affine *params,
                               const sg_real *lo, const sg_real *hi, size_t n_var,
                               sg_affine *features);

struct sg_action_type {
    const char *name;                 /* unique in a registry, at most SG_TYPE_NAME_MAX chars */
    uint32_t n_params;                /* <= SG_MAX_PARAMS */
    const sg_param_info *params;      /* n_params rows */
    uint32_t n_features;              /* <= SG_MAX_FEATURES */
    const char *const *feature_names; /* n_features names */
    sg_feature_fn features;
    const void *user;                 /* for user types: anything their feature map needs */
    sg_structure_fn structure;        /* optional (NULL: none; docs/actions.md): features as
                                         affine maps of the parameters' maps, for refinement */
};

/* The measured state of a robot: value[v] for every state variable v whose bit
 * SG_STATE_BIT(v) is set in `valid` (a soccer robot measures no joints). */
typedef struct sg_state {
    uint32_t valid;
    sg_real value[SG_STATE_VAR_END];
} sg_state;
#define SG_STATE_BIT(v) (1u << (unsigned)(v))

/* The short name of a variable ("x", "phi", "vc1"; "" for SG_VAR_NONE, "?" if unknown). */
const char *sg_var_name(sg_var var);

/* Index of the parameter with this role and variable, or -1 (SG_VAR_NONE never matches). */
int sg_action_type_find_param(const sg_action_type *type, sg_param_role role, sg_var var);

/* Built-in types (docs/actions.md has their layouts and feature maps). */
extern const sg_action_type sg_type_goto_pose;     /* base: pose + speed to pose + speed */
extern const sg_action_type sg_type_dribble_ball;  /* soccer: goto_pose with the ball */
extern const sg_action_type sg_type_reach;         /* 2-joint ramp profile */
extern const sg_action_type sg_type_goto_pose_arm; /* kitchen: drive while moving the arm */
extern const sg_action_type sg_type_grip;          /* kitchen: reach, close, lift */
extern const sg_action_type sg_type_put;           /* kitchen: reach, open, retract */

/* The built-in types, in a fixed order; `*n` receives their count. */
const sg_action_type *const *sg_builtin_types(size_t *n);

/* The entry point of a shared object of user action types, with sg_builtin_types' contract. The
 * user's object defines it (libsubgoal does not); the harness dlopens the object, calls it and
 * checks every type (docs/actions.md, "Your own action types"; examples/warehouse/). */
const sg_action_type *const *sg_user_types(size_t *n);

/* Checks a type description: name length, counts within limits, arrays and function present,
 * and every parameter row consistent: a role's variable of the right kind, angular exactly for
 * SG_VAR_PHI, no two parameters of the same role and variable, finite defaults, min <= max,
 * SG_DEFAULT_HOLD only on a GOAL whose START exists. */
sg_status sg_action_type_check(const sg_action_type *type);

/* Index of a parameter by name, or -1. */
int sg_action_type_param_index(const sg_action_type *type, const char *param_name);

/* Computes features with checks (counts, finite parameters). */
sg_status sg_action_features(const sg_action_type *type, const sg_real *params, size_t n_params,
                             sg_real *features, size_t n_features);

/* A registry: the caller owns the slot array, so its size is the caller's choice. */
typedef struct sg_registry {
    const sg_action_type **slots;
    size_t capacity;
    size_t count;
} sg_registry;

sg_status sg_registry_init(sg_registry *registry, const sg_action_type **slots, size_t capacity);
/* Adds every built-in type (SG_E_CAPACITY if they do not fit; then none is added). */
sg_status sg_registry_add_builtins(sg_registry *registry);
/* Adds a user type after sg_action_type_check (SG_E_DUPLICATE if the name is taken). */
sg_status sg_registry_add(sg_registry *registry, const sg_action_type *type);
/* Finds a type by name: SG_E_UNKNOWN_ACTION if absent. */
sg_status sg_registry_find(const sg_registry *registry, const char *name,
                           const sg_action_type **type);

/* Wraps an angle into [-pi, pi). */
sg_real sg_wrap_angle(sg_real a);

/* An angle moved by whole turns into [lo, hi] (lo <= hi, both finite): a itself if it lies in
 * the range, else the representative a + 2 pi k inside it if there is one, else the range end
 * nearer going either way round. Constant time for any magnitude of a, lo and hi. */
sg_real sg_angle_into_range(sg_real a, sg_real lo, sg_real hi);

/* Geometry of the kitchen robot's arm, shared by the feature maps and the simulator: a planar
 * two-link arm (shoulder and elbow yaw) whose shoulder sits SG_KITCHEN_SHOULDER_X ahead of the
 * base centre; grip/put reach a target point given in the world frame. */
#define SG_KITCHEN_SHOULDER_X 0.20
#define SG_KITCHEN_LINK1 0.50
#define SG_KITCHEN_LINK2 0.45

/* Inverse kinematics of the kitchen arm for a target (x forward, y left) relative to the base
 * centre, elbow-right solution; targets beyond reach are pulled onto the reachable circle.
 * Returns 1 if the target was reachable, 0 if it had to be pulled in. */
int sg_kitchen_arm_ik(sg_real x, sg_real y, sg_real *q1, sg_real *q2);

#ifdef __cplusplus
}
#endif
#endif
