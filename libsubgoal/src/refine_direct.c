/* Direct action types: the features are the parameters (subgoal/refine.h). Their structure
 * hook (the identity) lets the refiner exploit the piecewise-linear structure. */
#include "subgoal/refine.h"

sg_status sg_direct_features(const sg_action_type *type, const sg_real *params, sg_real *features)
{
    uint32_t i;
    if (!type || !params || !features)
        return SG_E_NULL;
    if (type->n_features != type->n_params)
        return SG_E_FEATURE_COUNT;
    for (i = 0; i < type->n_params; ++i)
        features[i] = params[i];
    return SG_OK;
}

int sg_direct_structure(const sg_action_type *type, const sg_affine *params, const sg_real *lo,
                        const sg_real *hi, size_t n_var, sg_affine *features)
{
    uint32_t j;
    (void)lo;
    (void)hi;
    (void)n_var;
    if (!type || !params || !features || type->n_features != type->n_params ||
        type->n_params > SG_MAX_PARAMS)
        return 0;
    for (j = 0; j < type->n_params; ++j)
        features[j] = params[j];
    return 1;
}

int sg_is_direct_type(const sg_action_type *type)
{
    return type && type->features == sg_direct_features && type->n_features == type->n_params &&
           type->n_params <= SG_MAX_PARAMS;
}

static const char *const k_names[SG_MAX_PARAMS] = {"p0", "p1", "p2",  "p3",  "p4",  "p5",
                                                   "p6", "p7", "p8",  "p9",  "p10", "p11",
                                                   "p12", "p13", "p14", "p15"};
/* unitless settings without a state meaning, default 0 */
#define P(i) {#i, "", SG_ROLE_SETTING, SG_VAR_NONE, 0, SG_DEFAULT_VALUE, 0.0, -SG_UNLIMITED, \
              SG_UNLIMITED}
static const sg_param_info k_params[SG_MAX_PARAMS] = {
    P(p0), P(p1), P(p2),  P(p3),  P(p4),  P(p5),  P(p6),  P(p7),
    P(p8), P(p9), P(p10), P(p11), P(p12), P(p13), P(p14), P(p15)};
#undef P

#define DIRECT(n) \
    {"direct" #n, n, k_params, n, k_names, sg_direct_features, NULL, sg_direct_structure}

static const sg_action_type k_direct[SG_MAX_PARAMS] = {
    DIRECT(1),  DIRECT(2),  DIRECT(3),  DIRECT(4),  DIRECT(5),  DIRECT(6),
    DIRECT(7),  DIRECT(8),  DIRECT(9),  DIRECT(10), DIRECT(11), DIRECT(12),
    DIRECT(13), DIRECT(14), DIRECT(15), DIRECT(16)};

const sg_action_type *sg_direct_type(uint32_t n_params)
{
    return (n_params >= 1u && n_params <= SG_MAX_PARAMS) ? &k_direct[n_params - 1u] : NULL;
}
