/* The refinement problem (refine_problem.h): bounds, the active variables of an objective, cost
 * evaluation within the budget, and the objective's structure from the action types' hooks. */
#include "refine_problem.h"

#include <math.h>
#include <string.h>

/* --- PRNG ------------------------------------------------------------------------------------ */

uint64_t rf_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

sg_real rf_unit(uint64_t *s) { return (sg_real)(rf_next(s) >> 11) * (1.0 / 9007199254740992.0); }

uint32_t rf_below(uint64_t *s, uint32_t n)
{
    return n ? (uint32_t)(((rf_next(s) >> 32) * (uint64_t)n) >> 32) : 0u;
}

sg_real rf_normal(uint64_t *s)
{
    sg_real u = 1.0 - rf_unit(s), v = rf_unit(s); /* u in (0, 1] */
    return sqrt(-2.0 * log(u)) * cos(SG_TWO_PI * v);
}

/* --- bounds ---------------------------------------------------------------------------------- */

sg_real rf_into_range(sg_real v, sg_real lo, sg_real hi, int angular)
{
    if (angular) {
        if (v < lo)
            v += SG_TWO_PI * ceil((lo - v) / SG_TWO_PI);
        if (v > hi && v - SG_TWO_PI >= lo)
            v -= SG_TWO_PI * floor((v - lo) / SG_TWO_PI);
    }
    return v < lo ? lo : (v > hi ? hi : v);
}

sg_status rf_global_bounds(const sg_chain *c, const sg_refine_options *o, size_t n, sg_real *glo,
                           sg_real *ghi, unsigned char *gper)
{
    size_t k;
    for (k = 0; k < n; ++k) {
        sg_real lo, hi;
        int ang = 0;
        sg_status st = sg_chain_free_info(c, k, NULL, &lo, &hi, &ang);
        if (st != SG_OK)
            return st;
        if (!(lo < hi)) /* the chain refuses these; a corrupted chain must not pass */
            return SG_E_INFEASIBLE;
        if (o->lower || o->upper) {
            sg_real l = o->lower ? o->lower[k] : lo, h = o->upper ? o->upper[k] : hi;
            if (isnan(l) || isnan(h))
                return SG_E_NONFINITE_INPUT;
            lo = l > lo ? l : lo;
            hi = h < hi ? h : hi;
            if (lo > hi)
                return SG_E_INFEASIBLE;
        }
        glo[k] = lo;
        ghi[k] = hi;
        /* a full circle (or more) of an angle is periodic: stepping past one end re-enters at the
         * other; narrower ranges are plain intervals */
        gper[k] = (unsigned char)((ang && hi - lo >= SG_TWO_PI) ? 1u : (ang ? 2u : 0u));
    }
    return SG_OK;
}

sg_real rf_fix(const rf_problem *p, size_t i, sg_real v)
{
    sg_real lo = p->lo[i], hi = p->hi[i];
    if (!isfinite(v))
        return lo;
    if (p->periodic[i] && (v < lo || v > hi)) {
        v = lo + fmod(v - lo, SG_TWO_PI);
        if (v < lo)
            v += SG_TWO_PI;
    }
    return v < lo ? lo : (v > hi ? hi : v);
}

/* --- crossings of a threshold ----------------------------------------------------------------- */

/* The doubles in their order as unsigned integers: neighbours have consecutive keys (-0 and +0
 * too, which every feature maps alike). */
static uint64_t order_key(sg_real v)
{
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return (b >> 63) ? ~b : b | 0x8000000000000000ull;
}

static sg_real from_key(uint64_t k)
{
    uint64_t b = (k >> 63) ? k & 0x7FFFFFFFFFFFFFFFull : ~k;
    sg_real v;
    memcpy(&v, &b, sizeof v);
    return v;
}

int rf_crossing(const sg_affine *m, sg_real lo, sg_real hi, sg_real t, sg_real *left,
                sg_real *right)
{
    int side = sg_affine_at(m, lo) <= t, k;
    uint64_t a, b;
    sg_real v = rf_inverse(m, t);
    if ((sg_affine_at(m, hi) <= t) == side)
        return 0;
    if (isfinite(v)) { /* the inverse is off by rounding: accept it or a neighbour, proven */
        sg_real cand[3];
        v = v < lo ? lo : (v > hi ? hi : v);
        cand[0] = v;
        cand[1] = nextafter(v, -INFINITY);
        cand[2] = nextafter(v, INFINITY);
        for (k = 0; k < 3; ++k) {
            sg_real c = cand[k], n = from_key(order_key(c) + 1u);
            if (c >= lo && c < hi && (sg_affine_at(m, c) <= t) == side &&
                (sg_affine_at(m, n) <= t) != side) {
                *left = c;
                *right = n;
                return 1;
            }
        }
    }
    /* bisection: key a on lo's side, key b on the other; each halving keeps that */
    a = order_key(lo);
    b = order_key(hi);
    for (k = 0; k < 64 && b - a > 1u; ++k) {
        uint64_t mid = a + (b - a) / 2u;
        if ((sg_affine_at(m, from_key(mid)) <= t) == side)
            a = mid;
        else
            b = mid;
    }
    *left = from_key(a);
    *right = from_key(b);
    return 1;
}

/* --- evaluation ------------------------------------------------------------------------------ */

int rf_can_eval(const rf_problem *p)
{
    return p->err == SG_OK && p->evals < p->budget && !p->late;
}

int rf_past_deadline(rf_problem *p)
{
    const sg_refine_options *o = p->opt;
    if (o->clock && !p->late && o->clock(o->clock_user) - p->t0 >= o->deadline)
        p->late = 1;
    return p->late;
}

void rf_count_eval(rf_problem *p)
{
    ++p->evals;
    (void)rf_past_deadline(p);
}

static sg_real action_cost(rf_problem *p, size_t a, const sg_real *x)
{
    sg_real y = 0.0;
    sg_status st = sg_chain_cost_range(p->chain, p->first + a, 1u, x, p->n_free, &y, NULL);
    if (st != SG_OK) {
        if (p->err == SG_OK)
            p->err = st;
        return INFINITY;
    }
    return y;
}

sg_real rf_eval_trial(rf_problem *p)
{
    sg_real sum = 0.0;
    size_t a;
    rf_count_eval(p);
    for (a = 0; a < p->count; ++a) {
        p->act_t[a] = action_cost(p, a, p->xt);
        sum += p->act_t[a];
    }
    return p->err == SG_OK ? sum : INFINITY;
}

sg_real rf_eval_var(rf_problem *p, size_t i, sg_real v)
{
    size_t k = p->var[i], a;
    uint64_t m = p->mask[i];
    sg_real sum = 0.0, old = p->xt[k];
    rf_count_eval(p);
    p->xt[k] = v;
    for (a = 0; a < p->count; ++a) {
        if ((m >> a) & 1u)
            p->act_t[a] = action_cost(p, a, p->xt);
        else
            p->act_t[a] = p->act[a];
        sum += p->act_t[a];
    }
    p->xt[k] = old;
    return p->err == SG_OK ? sum : INFINITY;
}

void rf_accept_var(rf_problem *p, size_t i, sg_real v, sg_real ft, const sg_real *act_new)
{
    size_t k = p->var[i], a;
    uint64_t m = p->mask[i];
    p->x[k] = v;
    p->xt[k] = v;
    ++p->clock;
    for (a = 0; a < p->count; ++a)
        if ((m >> a) & 1u) {
            p->act[a] = act_new[a];
            p->astamp[a] = p->clock;
        }
    p->f = ft;
}

void rf_accept_trial(rf_problem *p, sg_real ft)
{
    size_t i, a;
    uint64_t changed = 0;
    for (i = 0; i < p->n_var; ++i) {
        size_t k = p->var[i];
        if (p->x[k] != p->xt[k])
            changed |= p->mask[i];
        p->x[k] = p->xt[k];
    }
    ++p->clock;
    for (a = 0; a < p->count; ++a) {
        p->act[a] = p->act_t[a];
        if ((changed >> a) & 1u)
            p->astamp[a] = p->clock;
    }
    p->f = ft;
}

void rf_update_best(rf_problem *p)
{
    size_t i;
    if (!(p->f < p->fb))
        return;
    for (i = 0; i < p->n_var; ++i)
        p->xb[p->var[i]] = p->x[p->var[i]];
    memcpy(p->act_b, p->act, p->count * sizeof(sg_real));
    p->fb = p->f;
}

int rf_start(rf_problem *p)
{
    size_t i;
    sg_real f;
    memcpy(p->xt, p->x, p->n_free * sizeof(sg_real));
    memcpy(p->xb, p->x, p->n_free * sizeof(sg_real));
    for (i = 0; i < p->n_var; ++i) /* start inside the bounds */
        p->x[p->var[i]] = p->xt[p->var[i]] = p->xb[p->var[i]] = rf_fix(p, i, p->x[p->var[i]]);
    f = rf_eval_trial(p);
    if (p->err != SG_OK)
        return 0;
    rf_accept_trial(p, f);
    for (i = 0; i < p->count; ++i) /* every variable needs a first search */
        p->astamp[i] = p->clock;
    p->fb = INFINITY;
    rf_update_best(p);
    p->certified = 0;
    p->lower_bound = -INFINITY;
    return 1;
}

void rf_resume_from_best(rf_problem *p)
{
    size_t i;
    for (i = 0; i < p->n_var; ++i)
        p->x[p->var[i]] = p->xt[p->var[i]] = p->xb[p->var[i]];
    memcpy(p->act, p->act_b, p->count * sizeof(sg_real));
    p->f = p->fb;
    ++p->clock;
    for (i = 0; i < p->count; ++i)
        p->astamp[i] = p->clock;
}

/* --- structure ------------------------------------------------------------------------------- */

/* The features of an action as affine maps of single active variables, from its parameters'
 * maps pm, by the type's structure hook (subgoal/catalogue.h); a type without one whose feature
 * map is sg_direct_features gets the direct types' (subgoal/refine.h). Returns 0 if the
 * features are not of that form over the objective's box. */
static int feature_structure(const rf_problem *p, const sg_action_type *t, const sg_affine *pm,
                             sg_affine *out)
{
    sg_structure_fn fn = t->structure;
    if (p->opt->flags & SG_REFINE_FLAG_BLACK_BOX)
        return 0;
    if (!fn && sg_is_direct_type(t))
        fn = sg_direct_structure;
    return fn ? fn(t, pm, p->lo, p->hi, p->n_var, out) != 0 : 0;
}

/* Checks the derived feature maps against the action's real feature map at the current point
 * and at the corners with every active variable at its lower or upper bound, bit for bit: a
 * changed feature map in the catalogue then falls back to the black-box methods instead of
 * giving wrong certificates. */
static int verify_structure(rf_problem *p, size_t a, const sg_affine *fm)
{
    const sg_action_type *t = sg_chain_action_type(p->chain, p->first + a);
    sg_real params[SG_MAX_PARAMS], feat[SG_MAX_FEATURES];
    int corner, ok = 1;
    size_t i, j;
    for (corner = 0; corner < 3 && ok; ++corner) {
        memcpy(p->xt, p->x, p->n_free * sizeof(sg_real));
        for (i = 0; i < p->n_var && corner > 0; ++i)
            p->xt[p->var[i]] = corner == 1 ? p->lo[i] : p->hi[i];
        for (i = 0; i < p->n_var; ++i) /* the current point may still lie outside the limits */
            p->xt[p->var[i]] = rf_fix(p, i, p->xt[p->var[i]]);
        if (sg_chain_action_params(p->chain, p->first + a, p->xt, p->n_free, params,
                                   t->n_params) != SG_OK ||
            sg_action_features(t, params, t->n_params, feat, t->n_features) != SG_OK)
            return 0;
        for (j = 0; j < t->n_features && ok; ++j) {
            const sg_affine *m = &fm[j];
            sg_real v = m->var >= 0 ? sg_affine_at(m, p->xt[p->var[m->var]]) : m->offset;
            ok = v == feat[j];
        }
    }
    memcpy(p->xt, p->x, p->n_free * sizeof(sg_real));
    return ok;
}

/* The active variables: the free parameters that the window's actions read and that are not
 * chosen yet, with their bounds and masks. Returns their number. */
static size_t active_variables(rf_problem *p, const sg_real *glo, const sg_real *ghi,
                               const unsigned char *gper, const unsigned char *chosen,
                               int32_t *var_of)
{
    size_t k, a, n = 0;
    for (k = 0; k < p->n_free; ++k) {
        int used = 0;
        var_of[k] = -1;
        if (chosen[k])
            continue;
        for (a = 0; a < p->count && !used; ++a)
            used = sg_chain_action_uses_free(p->chain, p->first + a, k);
        if (!used)
            continue;
        var_of[k] = (int32_t)n;
        p->var[n] = (uint32_t)k;
        p->lo[n] = glo[k];
        p->hi[n] = ghi[k];
        p->periodic[n] = (unsigned char)(gper[k] == 1u);
        p->mask[n] = 0;
        p->vdirect[n] = 1;
        for (a = 0; a < p->count; ++a)
            if (sg_chain_action_uses_free(p->chain, p->first + a, k))
                p->mask[n] |= (uint64_t)1u << a;
        p->seen[n] = 0;
        p->step[n] = 0.1 * (p->hi[n] - p->lo[n]);
        ++n;
    }
    return n;
}

/* The parameters of window action a as affine maps of the active variables: an active one is
 * scale * x + offset; every other (bound, or chosen by an earlier objective) a constant,
 * computed as the chain computes the parameter. */
static void param_maps(const rf_problem *p, size_t a, const int32_t *var_of, sg_affine *pm)
{
    const sg_action_type *t = sg_chain_action_type(p->chain, p->first + a);
    size_t j;
    for (j = 0; j < t->n_params && j < SG_MAX_PARAMS; ++j) {
        sg_affine *m = &pm[j];
        sg_param_ref ref;
        int fi = -1;
        sg_real v = 0.0;
        (void)sg_chain_action_ref(p->chain, p->first + a, j, &ref, &fi);
        m->scale = ref.scale;
        m->negate = 0;
        if (fi >= 0 && var_of[fi] >= 0) {
            m->var = var_of[fi];
            m->offset = ref.offset;
        } else {
            if (fi >= 0)
                v = p->x[fi];
            else
                (void)sg_chain_id_info(p->chain, ref.id, NULL, &v);
            m->var = -1;
            m->offset = ref.scale * v + ref.offset; /* as the chain computes the parameter */
        }
    }
}

size_t rf_setup(rf_problem *p, const sg_real *glo, const sg_real *ghi, const unsigned char *gper,
                const unsigned char *chosen, int32_t *var_of)
{
    size_t a, i, n;
    p->direct = 1;
    n = p->n_var = active_variables(p, glo, ghi, gper, chosen, var_of);
    for (a = 0; a < p->count; ++a) {
        const sg_action_type *t = sg_chain_action_type(p->chain, p->first + a);
        sg_affine pm[SG_MAX_PARAMS];
        p->astamp[a] = 0;
        param_maps(p, a, var_of, pm);
        if (!feature_structure(p, t, pm, &p->pmap[a * SG_MAX_PARAMS]) ||
            !verify_structure(p, a, &p->pmap[a * SG_MAX_PARAMS])) {
            p->direct = 0;
            for (i = 0; i < n; ++i)
                if ((p->mask[i] >> a) & 1u)
                    p->vdirect[i] = 0;
        }
    }
    p->clock = 1;
    return n;
}
