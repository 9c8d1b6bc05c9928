"""C declarations of subgoal/base.h, model.h, catalogue.h and chain.h for cffi."""

CDEF = r"""
typedef double sg_real;
typedef int sg_status;
const char *sg_strerror(sg_status status);
const char *sg_status_name(sg_status status);

/* model.h */
typedef struct sg_model {
    const unsigned char *bytes;
    size_t size;
    uint32_t n_features;
    uint32_t n_nodes;
    uint32_t n_leaves;
    uint32_t flags;
    uint32_t depth;
    const unsigned char *clamp;
    const unsigned char *nodes;
    const unsigned char *leaves;
    char name[33];
} sg_model;
sg_status sg_model_view(const void *bytes, size_t size, sg_model *model);
sg_status sg_model_predict(const sg_model *model, const sg_real *features, size_t n_features,
                           sg_real *out);
sg_status sg_model_predict_batch(const sg_model *model, const sg_real *rows, size_t n_rows,
                                 size_t stride, sg_real *out, size_t *n_done);
sg_status sg_model_leaf_of(const sg_model *model, const sg_real *features, size_t n_features,
                           uint32_t *leaf);
uint32_t sg_crc32(const void *bytes, size_t size);

/* catalogue.h */
typedef struct sg_action_type sg_action_type;
typedef sg_status (*sg_feature_fn)(const sg_action_type *type, const sg_real *params,
                                   sg_real *features);
struct sg_action_type {
    const char *name;
    uint32_t n_params;
    const char *const *param_names;
    const char *const *param_units;
    const sg_real *param_defaults;
    const unsigned char *param_angular;
    uint32_t n_features;
    const char *const *feature_names;
    sg_feature_fn features;
    const void *user;
};
const sg_action_type *const *sg_builtin_types(size_t *n);
sg_status sg_action_type_check(const sg_action_type *type);
int sg_action_type_param_index(const sg_action_type *type, const char *param_name);
sg_status sg_action_features(const sg_action_type *type, const sg_real *params, size_t n_params,
                             sg_real *features, size_t n_features);
typedef struct sg_registry {
    const sg_action_type **slots;
    size_t capacity;
    size_t count;
} sg_registry;
sg_status sg_registry_init(sg_registry *registry, const sg_action_type **slots, size_t capacity);
sg_status sg_registry_add_builtins(sg_registry *registry);
sg_status sg_registry_add(sg_registry *registry, const sg_action_type *type);
sg_status sg_registry_find(const sg_registry *registry, const char *name,
                           const sg_action_type **type);
sg_real sg_wrap_angle(sg_real a);
int sg_kitchen_arm_ik(sg_real x, sg_real y, sg_real *q1, sg_real *q2);

/* chain.h */
typedef struct sg_chain sg_chain;
typedef struct sg_param_ref { int32_t id; sg_real scale; sg_real offset; } sg_param_ref;
size_t sg_chain_size(size_t max_actions, size_t max_ids);
sg_status sg_chain_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids,
                        sg_chain **chain);
void sg_chain_clear(sg_chain *chain);
sg_status sg_chain_bind(sg_chain *chain, int32_t id, sg_real value);
sg_status sg_chain_set_free(sg_chain *chain, int32_t id, sg_real lo, sg_real hi, int angular);
sg_status sg_chain_add_action(sg_chain *chain, const sg_action_type *type, const sg_model *model,
                              const int32_t *ids, size_t n_ids);
sg_status sg_chain_add_action_refs(sg_chain *chain, const sg_action_type *type,
                                   const sg_model *model, const sg_param_ref *refs, size_t n_refs);
sg_status sg_chain_add_action_named(sg_chain *chain, const sg_registry *registry,
                                    const char *type_name, const sg_model *model,
                                    const int32_t *ids, size_t n_ids);
sg_status sg_chain_set_model(sg_chain *chain, size_t action, const sg_model *model);
size_t sg_chain_n_actions(const sg_chain *chain);
size_t sg_chain_n_ids(const sg_chain *chain);
size_t sg_chain_n_free(const sg_chain *chain);
const sg_action_type *sg_chain_action_type(const sg_chain *chain, size_t action);
sg_status sg_chain_free_info(const sg_chain *chain, size_t k, int32_t *id, sg_real *lo,
                             sg_real *hi, int *angular);
int sg_chain_free_index(const sg_chain *chain, int32_t id);
sg_status sg_chain_id_info(const sg_chain *chain, int32_t id, int *is_free, sg_real *value);
int sg_chain_action_uses_free(const sg_chain *chain, size_t action, size_t k);
sg_status sg_chain_validate(const sg_chain *chain);
sg_status sg_chain_default_x(const sg_chain *chain, sg_real *x, size_t n_x);
sg_status sg_chain_action_params(const sg_chain *chain, size_t action, const sg_real *x,
                                 size_t n_x, sg_real *params, size_t n_params);
sg_status sg_chain_cost(const sg_chain *chain, const sg_real *x, size_t n_x, sg_real *total,
                        sg_real *per_action, size_t n_per_action);
sg_status sg_chain_cost_range(const sg_chain *chain, size_t first, size_t count, const sg_real *x,
                              size_t n_x, sg_real *total, sg_real *per_action);
"""
