/* The warehouse robot's own action types, pick and drop, as a shared object that the harness
 * loads (the bindings file names it: examples/warehouse/bindings.toml) and that firmware would
 * link next to libsubgoal and add with sg_registry_add (docs/actions.md, "Your own action
 * types"). Nothing in libsubgoal was edited for them.
 *
 * The robot stands still in front of a shelf or the conveyor; a turret carries the lift and the
 * gripper. Before the lift moves, the turret turns from the base's heading to the face of the
 * shelf (the heading of a base squarely in front of it); then the lift travels to the level and
 * back. So the duration depends on how far the base's heading is from the face and on the
 * level's height, and the heading is the drive's goal heading: a free parameter that refinement
 * trades between the drive and the pick. */
#include <math.h>

#include "subgoal/catalogue.h"

/* Both types: the base heading when the action starts (bound by the executive to the measured
 * heading), the face direction and the height of the level: settings from the bindings file
 * (the shelf's or conveyor's `face`, the item's or conveyor's `height`). */
static const sg_param_info k_handle_params[] = {
    {"phi", "rad", SG_ROLE_START, SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0.0, -SG_UNLIMITED,
     SG_UNLIMITED},
    {"face", "rad", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, -SG_PI, SG_PI},
    {"height", "m", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, 0.0, 2.0}};
static const char *const k_handle_features[] = {"misalign", "height"};

/* misalign: how far the turret turns, |phi - face| wrapped into [0, pi]; height: the lift's
 * travel. */
static sg_status handle_features(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    f[0] = fabs(sg_wrap_angle(p[0] - p[1]));
    f[1] = p[2];
    return SG_OK;
}

/* No structure hook: misalign, a wrapped |.|, is affine in phi only piecewise, so refinement
 * treats pick and drop as black boxes (its local search, docs/refine.md). */
static const sg_action_type k_pick = {
    "pick", 3, k_handle_params, 2, k_handle_features, handle_features, NULL, NULL};
static const sg_action_type k_drop = {
    "drop", 3, k_handle_params, 2, k_handle_features, handle_features, NULL, NULL};

static const sg_action_type *const k_types[] = {&k_pick, &k_drop};

const sg_action_type *const *sg_user_types(size_t *n)
{
    *n = sizeof k_types / sizeof k_types[0];
    return k_types;
}
