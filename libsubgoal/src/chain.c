/* Action chains in caller memory (subgoal/chain.h). */
#include "subgoal/chain.h"

#include <math.h>
#include <string.h>


typedef struct {
    int32_t id;
    unsigned char is_free;
    unsigned char angular;
    int32_t free_index; /* position in the decision vector, -1 when bound */
    sg_real value, lo, hi;
} id_slot;

typedef struct {
    uint32_t slot; /* index into the id slots */
    sg_real scale, offset;
} param_slot;

typedef struct {
    const sg_action_type *type;
    const sg_model *model;
    param_slot params[SG_MAX_PARAMS];
} action_slot;

struct sg_chain {
    size_t max_actions, max_ids;
    size_t n_actions, n_ids, n_free;
    action_slot *actions;
    id_slot *ids;
};

size_t sg_chain_size(size_t max_actions, size_t max_ids)
{
    return SG_ALIGN_UP(sizeof(sg_chain)) + SG_ALIGN_UP(max_actions * sizeof(action_slot)) +
           SG_ALIGN_UP(max_ids * sizeof(id_slot));
}

sg_status sg_chain_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids,
                        sg_chain **chain)
{
    sg_chain *c;
    unsigned char *p = (unsigned char *)mem;
    if (!mem || !chain)
        return SG_E_NULL;
    *chain = NULL;
    if (((uintptr_t)mem % SG_ALIGN) != 0u)
        return SG_E_ALIGNMENT;
    /* guard the size arithmetic against overflow before trusting it */
    if (max_actions > 4096u || max_ids > 65536u)
        return SG_E_ARGUMENT;
    if (mem_bytes < sg_chain_size(max_actions, max_ids))
        return SG_E_WORKSPACE;
    c = (sg_chain *)(void *)p;
    p += SG_ALIGN_UP(sizeof(sg_chain));
    c->actions = (action_slot *)(void *)p;
    p += SG_ALIGN_UP(max_actions * sizeof(action_slot));
    c->ids = (id_slot *)(void *)p;
    c->max_actions = max_actions;
    c->max_ids = max_ids;
    sg_chain_clear(c);
    *chain = c;
    return SG_OK;
}

void sg_chain_clear(sg_chain *c)
{
    if (!c)
        return;
    c->n_actions = 0;
    c->n_ids = 0;
    c->n_free = 0;
}

static id_slot *find_id(const sg_chain *c, int32_t id)
{
    size_t i;
    for (i = 0; i < c->n_ids; ++i)
        if (c->ids[i].id == id)
            return &c->ids[i];
    return NULL;
}

/* Free ids are numbered in ascending id order, so the decision vector does not depend on the
 * order in which ids were defined. Making one id free or bound shifts the positions of the free
 * ids above it by one: O(n_ids) per change (a chain build is O(n_ids^2) with find_id). */
static void set_free_state(sg_chain *c, id_slot *s, int make_free)
{
    size_t i;
    int32_t rank = 0;
    if ((s->is_free != 0) == (make_free != 0))
        return;
    for (i = 0; i < c->n_ids; ++i) {
        id_slot *o = &c->ids[i];
        if (!o->is_free || o == s)
            continue;
        if (o->id < s->id)
            ++rank;
        else
            o->free_index += make_free ? 1 : -1;
    }
    if (make_free) {
        s->is_free = 1;
        s->free_index = rank;
        ++c->n_free;
    } else {
        s->is_free = 0;
        s->free_index = -1;
        --c->n_free;
    }
}

static sg_status define_id(sg_chain *c, int32_t id, id_slot **out)
{
    id_slot *s = find_id(c, id);
    if (!s) {
        if (c->n_ids >= c->max_ids)
            return SG_E_CAPACITY;
        s = &c->ids[c->n_ids++];
        memset(s, 0, sizeof *s);
        s->id = id;
        s->free_index = -1;
    }
    *out = s;
    return SG_OK;
}

sg_status sg_chain_bind(sg_chain *c, int32_t id, sg_real value)
{
    id_slot *s;
    sg_status st;
    if (!c)
        return SG_E_NULL;
    if (!isfinite(value))
        return SG_E_NONFINITE_INPUT;
    st = define_id(c, id, &s);
    if (st != SG_OK)
        return st;
    set_free_state(c, s, 0);
    s->value = value;
    return SG_OK;
}

sg_status sg_chain_set_free(sg_chain *c, int32_t id, sg_real lo, sg_real hi, int angular)
{
    id_slot *s;
    sg_status st;
    if (!c)
        return SG_E_NULL;
    if (!isfinite(lo) || !isfinite(hi))
        return SG_E_NONFINITE_INPUT;
    if (lo > hi)
        return SG_E_RANGE_INVERTED;
    if (lo == hi)
        return SG_E_RANGE_EMPTY;
    st = define_id(c, id, &s);
    if (st != SG_OK)
        return st;
    set_free_state(c, s, 1);
    s->angular = angular ? 1u : 0u;
    s->lo = lo;
    s->hi = hi;
    s->value = 0.0;
    return SG_OK;
}

/* NULL is allowed here (a model may come later); a model follows sg_model_check_type. */
static sg_status check_model(const sg_action_type *type, const sg_model *model)
{
    return model ? sg_model_check_type(model, type) : SG_OK;
}

sg_status sg_chain_add_action_refs(sg_chain *c, const sg_action_type *type, const sg_model *model,
                                   const sg_param_ref *refs, size_t n_refs)
{
    action_slot *a;
    size_t j;
    sg_status st;
    if (!c || !type || !refs)
        return SG_E_NULL;
    st = sg_action_type_check(type);
    if (st != SG_OK)
        return st;
    if (n_refs != type->n_params)
        return SG_E_PARAM_COUNT;
    st = check_model(type, model);
    if (st != SG_OK)
        return st;
    if (c->n_actions >= c->max_actions)
        return SG_E_CAPACITY;
    a = &c->actions[c->n_actions];
    for (j = 0; j < n_refs; ++j) {
        id_slot *s = find_id(c, refs[j].id);
        if (!s)
            return SG_E_UNDEFINED_ID;
        if (!isfinite(refs[j].scale) || refs[j].scale == 0.0 || !isfinite(refs[j].offset))
            return SG_E_ARGUMENT;
        a->params[j].slot = (uint32_t)(s - c->ids);
        a->params[j].scale = refs[j].scale;
        a->params[j].offset = refs[j].offset;
    }
    a->type = type;
    a->model = model;
    ++c->n_actions;
    return SG_OK;
}

sg_status sg_chain_add_action(sg_chain *c, const sg_action_type *type, const sg_model *model,
                              const int32_t *ids, size_t n_ids)
{
    sg_param_ref refs[SG_MAX_PARAMS];
    size_t j;
    if (!c || !type || !ids)
        return SG_E_NULL;
    if (n_ids > SG_MAX_PARAMS || n_ids != type->n_params)
        return SG_E_PARAM_COUNT;
    for (j = 0; j < n_ids; ++j) {
        refs[j].id = ids[j];
        refs[j].scale = 1.0;
        refs[j].offset = 0.0;
    }
    return sg_chain_add_action_refs(c, type, model, refs, n_ids);
}

sg_status sg_chain_add_action_named(sg_chain *c, const sg_registry *registry,
                                    const char *type_name, const sg_model *model,
                                    const int32_t *ids, size_t n_ids)
{
    const sg_action_type *type;
    sg_status st = sg_registry_find(registry, type_name, &type);
    if (st != SG_OK)
        return st;
    return sg_chain_add_action(c, type, model, ids, n_ids);
}

sg_status sg_chain_set_model(sg_chain *c, size_t action, const sg_model *model)
{
    sg_status st;
    if (!c)
        return SG_E_NULL;
    if (action >= c->n_actions)
        return SG_E_ARGUMENT;
    st = check_model(c->actions[action].type, model);
    if (st != SG_OK)
        return st;
    c->actions[action].model = model;
    return SG_OK;
}

size_t sg_chain_n_actions(const sg_chain *c) { return c ? c->n_actions : 0u; }
size_t sg_chain_n_ids(const sg_chain *c) { return c ? c->n_ids : 0u; }
size_t sg_chain_n_free(const sg_chain *c) { return c ? c->n_free : 0u; }

const sg_action_type *sg_chain_action_type(const sg_chain *c, size_t action)
{
    return (c && action < c->n_actions) ? c->actions[action].type : NULL;
}

static const id_slot *free_slot(const sg_chain *c, size_t k)
{
    size_t i;
    for (i = 0; i < c->n_ids; ++i)
        if (c->ids[i].free_index == (int32_t)k)
            return &c->ids[i];
    return NULL;
}

sg_status sg_chain_free_info(const sg_chain *c, size_t k, int32_t *id, sg_real *lo, sg_real *hi,
                             int *angular)
{
    const id_slot *s;
    if (!c)
        return SG_E_NULL;
    s = k < c->n_free ? free_slot(c, k) : NULL;
    if (!s)
        return SG_E_ARGUMENT;
    if (id)
        *id = s->id;
    if (lo)
        *lo = s->lo;
    if (hi)
        *hi = s->hi;
    if (angular)
        *angular = s->angular;
    return SG_OK;
}

int sg_chain_free_index(const sg_chain *c, int32_t id)
{
    const id_slot *s = c ? find_id(c, id) : NULL;
    return s ? (int)s->free_index : -1;
}

sg_status sg_chain_id_info(const sg_chain *c, int32_t id, int *is_free, sg_real *value)
{
    const id_slot *s;
    if (!c)
        return SG_E_NULL;
    s = find_id(c, id);
    if (!s)
        return SG_E_UNDEFINED_ID;
    if (is_free)
        *is_free = s->is_free;
    if (value)
        *value = s->value;
    return SG_OK;
}

int sg_chain_action_uses_free(const sg_chain *c, size_t action, size_t k)
{
    const action_slot *a;
    uint32_t j;
    if (!c || action >= c->n_actions)
        return 0;
    a = &c->actions[action];
    for (j = 0; j < a->type->n_params; ++j)
        if (c->ids[a->params[j].slot].free_index == (int32_t)k)
            return 1;
    return 0;
}

/* The first parameter of action a whose free range, mapped through its reference, leaves the
 * parameter's domain, or -1. The reference is computed as param_value computes it; rounding of
 * scale * v + offset is monotone in v, so the images of the range's ends bound every value the
 * optimiser can give the parameter. A bound id is not checked (docs/chain-format.md). */
static int domain_fault(const sg_chain *c, const action_slot *a)
{
    uint32_t j;
    for (j = 0; j < a->type->n_params; ++j) {
        const param_slot *p = &a->params[j];
        const id_slot *s = &c->ids[p->slot];
        const sg_param_info *info = &a->type->params[j];
        sg_real e0, e1;
        if (!s->is_free)
            continue;
        e0 = p->scale * s->lo + p->offset;
        e1 = p->scale * s->hi + p->offset;
        if (e1 < e0) {
            sg_real t = e0;
            e0 = e1;
            e1 = t;
        }
        /* an end that overflowed to +-inf lies outside every (finite) domain */
        if (e0 < info->min || e1 > info->max)
            return (int)j;
    }
    return -1;
}

sg_status sg_chain_validate_detail(const sg_chain *c, size_t *action, size_t *param)
{
    size_t i;
    if (action)
        *action = SIZE_MAX;
    if (param)
        *param = SIZE_MAX;
    if (!c)
        return SG_E_NULL;
    for (i = 0; i < c->n_actions; ++i) {
        const action_slot *a = &c->actions[i];
        sg_status st = a->model ? sg_model_check_type(a->model, a->type) : SG_E_NO_MODEL;
        int j = st == SG_OK ? domain_fault(c, a) : -1;
        if (st == SG_OK && j >= 0)
            st = SG_E_RANGE_DOMAIN;
        if (st != SG_OK) {
            if (action)
                *action = i;
            if (param && j >= 0)
                *param = (size_t)j;
            return st;
        }
    }
    return SG_OK;
}

sg_status sg_chain_validate(const sg_chain *c)
{
    return sg_chain_validate_detail(c, NULL, NULL);
}

/* The value of parameter j of action a at the decision vector x built so far. */
static sg_real param_value(const sg_chain *c, const action_slot *a, uint32_t j, const sg_real *x)
{
    const param_slot *p = &a->params[j];
    const id_slot *s = &c->ids[p->slot];
    return p->scale * (s->is_free ? x[s->free_index] : s->value) + p->offset;
}

/* The default of one free id from the first parameter that refers to it with a VALUE or HOLD
 * rule (catalogue.h, sg_default_rule), through that parameter's reference; 0 if none. */
static int default_of(const sg_chain *c, size_t slot, const sg_real *x, sg_real *v)
{
    size_t k;
    for (k = 0; k < c->n_actions; ++k) {
        const action_slot *a = &c->actions[k];
        uint32_t j;
        for (j = 0; j < a->type->n_params; ++j) {
            const sg_param_info *info = &a->type->params[j];
            sg_real want;
            if (a->params[j].slot != (uint32_t)slot)
                continue;
            if (info->default_rule == SG_DEFAULT_VALUE) {
                want = info->default_value;
            } else if (info->default_rule == SG_DEFAULT_HOLD) {
                int from = sg_action_type_find_param(a->type, SG_ROLE_START, info->var);
                if (from < 0 || a->params[from].slot == (uint32_t)slot)
                    continue;
                want = param_value(c, a, (uint32_t)from, x);
            } else {
                continue;
            }
            *v = (want - a->params[j].offset) / a->params[j].scale;
            return 1;
        }
    }
    return 0;
}

sg_status sg_chain_default_x(const sg_chain *c, sg_real *x, size_t n_x)
{
    size_t i, k;
    if (!c || (!x && n_x > 0u))
        return SG_E_NULL;
    if (n_x != c->n_free)
        return SG_E_FREE_COUNT;
    /* midpoints first, so that a HOLD of a later id reads a defined value */
    for (i = 0; i < c->n_ids; ++i)
        if (c->ids[i].is_free)
            x[c->ids[i].free_index] = 0.5 * (c->ids[i].lo + c->ids[i].hi);
    /* in decision-vector order: a HOLD reads the final default of an earlier (lower) id */
    for (k = 0; k < c->n_free; ++k) {
        for (i = 0; i < c->n_ids; ++i) {
            const id_slot *s = &c->ids[i];
            sg_real v;
            if (!s->is_free || s->free_index != (int32_t)k)
                continue;
            if (!default_of(c, i, x, &v) || !isfinite(v))
                v = 0.5 * (s->lo + s->hi);
            if (s->angular)
                v = sg_angle_into_range(v, s->lo, s->hi);
            x[k] = v < s->lo ? s->lo : (v > s->hi ? s->hi : v);
            break;
        }
    }
    return SG_OK;
}

static sg_status gather_params(const sg_chain *c, const action_slot *a, const sg_real *x,
                               sg_real *params)
{
    uint32_t j;
    for (j = 0; j < a->type->n_params; ++j) {
        const param_slot *p = &a->params[j];
        const id_slot *s = &c->ids[p->slot];
        sg_real v = s->is_free ? x[s->free_index] : s->value;
        params[j] = p->scale * v + p->offset;
    }
    return SG_OK;
}

static sg_status check_x(const sg_chain *c, const sg_real *x, size_t n_x)
{
    size_t k;
    if (!x && n_x > 0u)
        return SG_E_NULL;
    if (n_x != c->n_free)
        return SG_E_FREE_COUNT;
    for (k = 0; k < n_x; ++k)
        if (!isfinite(x[k]))
            return SG_E_NONFINITE_INPUT;
    return SG_OK;
}

sg_status sg_chain_action_params(const sg_chain *c, size_t action, const sg_real *x, size_t n_x,
                                 sg_real *params, size_t n_params)
{
    sg_status st;
    if (!c || !params)
        return SG_E_NULL;
    if (action >= c->n_actions)
        return SG_E_ARGUMENT;
    st = check_x(c, x, n_x);
    if (st != SG_OK)
        return st;
    if (n_params != c->actions[action].type->n_params)
        return SG_E_PARAM_COUNT;
    return gather_params(c, &c->actions[action], x, params);
}

sg_status sg_chain_cost_range(const sg_chain *c, size_t first, size_t count, const sg_real *x,
                              size_t n_x, sg_real *total, sg_real *per_action)
{
    sg_real params[SG_MAX_PARAMS], features[SG_MAX_FEATURES];
    sg_real sum = 0.0;
    size_t i;
    sg_status st;
    if (!c || !total)
        return SG_E_NULL;
    if (first > c->n_actions || count > c->n_actions - first)
        return SG_E_ARGUMENT;
    st = check_x(c, x, n_x);
    if (st != SG_OK)
        return st;
    for (i = first; i < first + count; ++i) {
        const action_slot *a = &c->actions[i];
        sg_real y;
        if (!a->model)
            return SG_E_NO_MODEL;
        gather_params(c, a, x, params);
        st = a->type->features(a->type, params, features);
        if (st != SG_OK)
            return st;
        st = sg_model_predict(a->model, features, a->type->n_features, &y);
        if (st == SG_E_NONFINITE_INPUT)
            return SG_E_FEATURES;
        if (st != SG_OK)
            return st;
        if (!isfinite(y))
            return SG_E_MODEL_NONFINITE_OUT;
        if (per_action)
            per_action[i - first] = y;
        sum += y;
    }
    if (!isfinite(sum))
        return SG_E_MODEL_NONFINITE_OUT;
    *total = sum;
    return SG_OK;
}

sg_status sg_chain_cost(const sg_chain *c, const sg_real *x, size_t n_x, sg_real *total,
                        sg_real *per_action, size_t n_per_action)
{
    if (!c)
        return SG_E_NULL;
    if (per_action && n_per_action < c->n_actions)
        return SG_E_CAPACITY;
    return sg_chain_cost_range(c, 0, c->n_actions, x, n_x, total, per_action);
}

const sg_model *sg_chain_action_model(const sg_chain *c, size_t action)
{
    return (c && action < c->n_actions) ? c->actions[action].model : NULL;
}

sg_status sg_chain_action_ref(const sg_chain *c, size_t action, size_t j, sg_param_ref *ref,
                              int *free_index)
{
    const param_slot *p;
    if (!c)
        return SG_E_NULL;
    if (action >= c->n_actions || j >= c->actions[action].type->n_params)
        return SG_E_ARGUMENT;
    p = &c->actions[action].params[j];
    if (ref) {
        ref->id = c->ids[p->slot].id;
        ref->scale = p->scale;
        ref->offset = p->offset;
    }
    if (free_index)
        *free_index = (int)c->ids[p->slot].free_index;
    return SG_OK;
}

sg_status sg_chain_id_at(const sg_chain *c, size_t k, int32_t *id, int *is_free, sg_real *value,
                         sg_real *lo, sg_real *hi, int *angular)
{
    const id_slot *s;
    if (!c || !id || !is_free || !value || !lo || !hi || !angular)
        return SG_E_NULL;
    if (k >= c->n_ids)
        return SG_E_ARGUMENT;
    s = &c->ids[k];
    *id = s->id;
    *is_free = s->is_free ? 1 : 0;
    *value = s->is_free ? 0.0 : s->value;
    *lo = s->is_free ? s->lo : 0.0;
    *hi = s->is_free ? s->hi : 0.0;
    *angular = s->angular ? 1 : 0;
    return SG_OK;
}
