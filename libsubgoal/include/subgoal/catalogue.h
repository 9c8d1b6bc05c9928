/* subgoal/catalogue.h: action types (parameter layouts and feature maps) and a caller-owned
 * registry of them.
 *
 * The feature map of each built-in type is written once, here in C; the harness calls the same
 * function through cffi when it learns models, so training and onboard features cannot drift.
 * Layouts of the built-in types are documented in docs/actions.md. Angles are radians; every
 * angle given to a feature map may be any finite value (it is wrapped). */
#ifndef SUBGOAL_CATALOGUE_H
#define SUBGOAL_CATALOGUE_H

#include "subgoal/base.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SG_MAX_PARAMS 16u   /* parameters of one action type, at most */
#define SG_MAX_FEATURES 16u /* features of one action type, at most */
#define SG_TYPE_NAME_MAX 31u

typedef struct sg_action_type sg_action_type;

/* Maps `type->n_params` parameters to `type->n_features` features. Returns SG_OK or an error
 * (the chain reports it as SG_E_FEATURES unless it is a library code). */
typedef sg_status (*sg_feature_fn)(const sg_action_type *type, const sg_real *params,
                                   sg_real *features);

struct sg_action_type {
    const char *name;                 /* unique in a registry, at most SG_TYPE_NAME_MAX chars */
    uint32_t n_params;                /* <= SG_MAX_PARAMS */
    const char *const *param_names;   /* n_params names */
    const char *const *param_units;   /* n_params units: "m", "rad", "m/s", "rad/s", "rad/s^2" */
    const sg_real *param_defaults;    /* n_params values used by the default strategy */
    const unsigned char *param_angular; /* n_params flags: 1 = angle, wraps at +-pi */
    uint32_t n_features;              /* <= SG_MAX_FEATURES */
    const char *const *feature_names; /* n_features names */
    sg_feature_fn features;
    const void *user;                 /* for user types: anything their feature map needs */
};

/* Built-in types (docs/actions.md has their layouts and feature maps). */
extern const sg_action_type sg_type_goto_pose;     /* base: pose + speed to pose + speed */
extern const sg_action_type sg_type_dribble_ball;  /* soccer: goto_pose with the ball */
extern const sg_action_type sg_type_reach;         /* 2-joint ramp profile */
extern const sg_action_type sg_type_goto_pose_arm; /* kitchen: drive while moving the arm */
extern const sg_action_type sg_type_grip;          /* kitchen: reach, close, lift */
extern const sg_action_type sg_type_put;           /* kitchen: reach, open, retract */

/* The built-in types, in a fixed order; `*n` receives their count. */
const sg_action_type *const *sg_builtin_types(size_t *n);

/* Checks a type description: name length, counts within limits, arrays and function present. */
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

/* Geometry of the kitchen robot's arm, shared by the feature maps and the simulator: a planar
 * two-link arm (shoulder and elbow yaw) whose shoulder sits SG_KITCHEN_SHOULDER_X ahead of the
 * base centre; grip/put reach a point given relative to the base. */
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
