/* subgoal/chain.h: action chains with shared parameter ids, and their predicted cost.
 *
 * A chain is a sequence of actions. Every parameter of an action refers to an id; consecutive
 * actions share the ids of their intermediate state (docs/architecture.md, "Parameters and chains"). Each id
 * is bound to a value or free within a range [lo, hi]; angular ids wrap (the feature maps wrap
 * angles, so a range such as [2.5, 3.8] crosses +-pi). The free ids, in ascending id order, form
 * the decision vector x of the optimiser; the cost is the sum over actions of
 * model(features(params)).
 *
 * A parameter may also be an affine function of an id, scale * value(id) + offset, e.g. a goal
 * x coordinate that is "table edge minus the distance d" where d is the free id of grip.
 *
 * The chain lives in caller memory: sg_chain_size() tells how much, sg_chain_init() lays it out.
 * Ids must be defined (bound or free) before an action refers to them. */
#ifndef SUBGOAL_CHAIN_H
#define SUBGOAL_CHAIN_H

#include "subgoal/base.h"
#include "subgoal/catalogue.h"
#include "subgoal/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sg_chain sg_chain;

typedef struct sg_param_ref {
    int32_t id;
    sg_real scale;  /* must be finite and non-zero */
    sg_real offset; /* must be finite */
} sg_param_ref;

/* Bytes needed for a chain of at most max_actions actions and max_ids parameter ids. */
size_t sg_chain_size(size_t max_actions, size_t max_ids);

/* Lays out an empty chain in mem (aligned to SG_ALIGN, at least sg_chain_size() bytes). */
sg_status sg_chain_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids,
                        sg_chain **chain);

/* Removes every action and id, keeping the capacities. */
void sg_chain_clear(sg_chain *chain);

/* Binds an id to a value (defines it, or turns a free id into a bound one: receding horizon). */
sg_status sg_chain_bind(sg_chain *chain, int32_t id, sg_real value);

/* Makes an id free in [lo, hi] (defines it, or turns a bound id free). lo < hi, both finite. */
sg_status sg_chain_set_free(sg_chain *chain, int32_t id, sg_real lo, sg_real hi, int angular);

/* Appends an action whose parameter j is id ids[j] (n_ids == type->n_params). model may be NULL
 * for now (sg_chain_set_model later), but the cost needs one; a model must fit the type
 * (sg_model_check_type: SG_E_MODEL_TYPE, SG_E_FEATURE_COUNT). Domains are checked by
 * sg_chain_validate, once every range is set. */
sg_status sg_chain_add_action(sg_chain *chain, const sg_action_type *type, const sg_model *model,
                              const int32_t *ids, size_t n_ids);

/* As sg_chain_add_action, with parameter j = refs[j].scale * value(refs[j].id) + refs[j].offset. */
sg_status sg_chain_add_action_refs(sg_chain *chain, const sg_action_type *type,
                                   const sg_model *model, const sg_param_ref *refs, size_t n_refs);

/* Looks the type up by name in a registry, then as sg_chain_add_action. */
sg_status sg_chain_add_action_named(sg_chain *chain, const sg_registry *registry,
                                    const char *type_name, const sg_model *model,
                                    const int32_t *ids, size_t n_ids);

/* Attaches a model to an action (NULL detaches it), after sg_model_check_type. */
sg_status sg_chain_set_model(sg_chain *chain, size_t action, const sg_model *model);

size_t sg_chain_n_actions(const sg_chain *chain);
size_t sg_chain_n_ids(const sg_chain *chain);
size_t sg_chain_n_free(const sg_chain *chain);
const sg_action_type *sg_chain_action_type(const sg_chain *chain, size_t action);

/* The k-th free id of the decision vector and its range. */
sg_status sg_chain_free_info(const sg_chain *chain, size_t k, int32_t *id, sg_real *lo,
                             sg_real *hi, int *angular);

/* Position of an id in the decision vector, or -1 if it is bound or undefined. */
int sg_chain_free_index(const sg_chain *chain, int32_t id);

/* Value and state of an id: *is_free = 1 for free ids (then *value is undefined). */
sg_status sg_chain_id_info(const sg_chain *chain, int32_t id, int *is_free, sg_real *value);

/* The k-th id in the order the ids were defined (k < sg_chain_n_ids(), else SG_E_ARGUMENT): its
 * number, state and value or range. Free: *value is 0 and [*lo, *hi] the range; bound: *lo and
 * *hi are 0. Enumerates the chain (e.g. to encode it as a chain request). */
sg_status sg_chain_id_at(const sg_chain *chain, size_t k, int32_t *id, int *is_free,
                         sg_real *value, sg_real *lo, sg_real *hi, int *angular);

/* 1 if action `action` reads free variable k, else 0. */
int sg_chain_action_uses_free(const sg_chain *chain, size_t action, size_t k);

/* Checks everything the cost and refinement need, action by action: every action has a model
 * (SG_E_NO_MODEL) that fits its type (sg_model_check_type: SG_E_MODEL_TYPE, SG_E_FEATURE_COUNT),
 * and every free id a parameter reads stays, mapped through the parameter's reference
 * (scale * value + offset), within that parameter's domain (sg_param_info.min/max, the
 * catalogue's physical limits): SG_E_RANGE_DOMAIN otherwise. A range exactly at a limit is
 * inside. Bound ids are not checked: a bound value is a given, not a choice (the executive
 * clamps measured values into the domain before it binds them). sg_refine and sg_exec_start
 * validate the chain first. */
sg_status sg_chain_validate(const sg_chain *chain);

/* As sg_chain_validate; on an error *action receives the index of the action it is about and,
 * for SG_E_RANGE_DOMAIN, *param the index of the parameter (else SIZE_MAX; either pointer may be
 * NULL), so that a caller can name the id, its range and the domain. */
sg_status sg_chain_validate_detail(const sg_chain *chain, size_t *action, size_t *param);

/* The default strategy's decision vector: for each free id, the default of the first parameter
 * that refers to it with an SG_DEFAULT_VALUE or SG_DEFAULT_HOLD rule (catalogue.h), mapped
 * through the reference; else the middle of its range. HOLD reads the start value of the same
 * variable (an arm that keeps its posture while the base drives). Angles are moved by whole
 * turns into the range, then every value is clamped into it. */
sg_status sg_chain_default_x(const sg_chain *chain, sg_real *x, size_t n_x);

/* The parameters of one action for decision vector x (to execute it, or to inspect it). */
sg_status sg_chain_action_params(const sg_chain *chain, size_t action, const sg_real *x,
                                 size_t n_x, sg_real *params, size_t n_params);

/* Predicted cost of the whole chain for decision vector x (n_x == sg_chain_n_free()).
 * per_action may be NULL; otherwise it receives n_per_action >= sg_chain_n_actions() values. */
sg_status sg_chain_cost(const sg_chain *chain, const sg_real *x, size_t n_x, sg_real *total,
                        sg_real *per_action, size_t n_per_action);

/* As sg_chain_cost, over the actions [first, first + count) only (horizons, greedy). per_action
 * may be NULL; otherwise it receives count values. */
sg_status sg_chain_cost_range(const sg_chain *chain, size_t first, size_t count, const sg_real *x,
                              size_t n_x, sg_real *total, sg_real *per_action);

/* Read-only structure access for the optimiser (subgoal/refine.h): the model of an action
 * (NULL if none yet), and parameter j of an action as its reference (id, scale, offset) and the
 * id's position in the decision vector (-1 when the id is bound). */
const sg_model *sg_chain_action_model(const sg_chain *chain, size_t action);
sg_status sg_chain_action_ref(const sg_chain *chain, size_t action, size_t j, sg_param_ref *ref,
                              int *free_index);

#ifdef __cplusplus
}
#endif
#endif
