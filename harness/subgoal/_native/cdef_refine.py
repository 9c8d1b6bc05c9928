"""C declarations of subgoal/refine.h (and the chain accessors it uses) for cffi."""

CDEF = r"""
/* chain.h: structure access for the optimiser */
const sg_model *sg_chain_action_model(const sg_chain *chain, size_t action);
sg_status sg_chain_action_ref(const sg_chain *chain, size_t action, size_t j, sg_param_ref *ref,
                              int *free_index);

/* refine.h */
typedef enum sg_refine_mode {
    SG_REFINE_DEFAULT = 0,
    SG_REFINE_GA = 1,
    SG_REFINE_EXACT = 2
} sg_refine_mode;
typedef enum sg_refine_strategy {
    SG_STRATEGY_REFINED = 0,
    SG_STRATEGY_GREEDY = 1,
    SG_STRATEGY_DEFAULT = 2
} sg_refine_strategy;
typedef struct sg_refine_options {
    sg_refine_mode mode;
    sg_refine_strategy strategy;
    uint32_t budget;
    uint32_t seed;
    uint32_t first_action;
    uint32_t horizon;
    uint32_t max_actions;
    uint32_t population;
    uint32_t stall;
    uint32_t max_depth;
    uint32_t flags;
    sg_real tolerance;
    const sg_real *x0;
    const sg_real *lower;
    const sg_real *upper;
} sg_refine_options;
typedef struct sg_refine_result {
    sg_real *x;
    size_t n_x;
    sg_real *per_action;
    size_t n_per_action;
    sg_real total;
    sg_real lower_bound;
    uint32_t evaluations;
    uint32_t nodes;
    uint32_t objectives;
    int certified;
    sg_status status;
} sg_refine_result;
void sg_refine_defaults(sg_refine_options *options);
size_t sg_refine_workspace_size(size_t n_free, const sg_refine_options *options);
sg_status sg_refine(const sg_chain *chain, const sg_refine_options *options, void *workspace,
                    size_t workspace_bytes, sg_refine_result *result);
sg_status sg_refine_commit(sg_chain *chain, size_t action, sg_real *x, size_t n_x,
                           size_t *n_x_out);
sg_status sg_direct_features(const sg_action_type *type, const sg_real *params, sg_real *features);
const sg_action_type *sg_direct_type(uint32_t n_params);
int sg_is_direct_type(const sg_action_type *type);
"""
