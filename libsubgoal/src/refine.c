/* Subgoal refinement: options, workspace, strategies and evaluation (subgoal/refine.h).
 * The search methods are in refine_search.c (iterated local search, GA) and refine_exact.c
 * (branch and bound). */
#include "refine_internal.h"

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
    return sqrt(-2.0 * log(u)) * cos(RF_TWO_PI * v);
}

/* --- options and workspace ------------------------------------------------------------------- */

void sg_refine_defaults(sg_refine_options *o)
{
    if (!o)
        return;
    memset(o, 0, sizeof *o);
    o->mode = SG_REFINE_DEFAULT;
    o->strategy = SG_STRATEGY_REFINED;
    o->budget = 4000u;
    o->seed = 1u;
    o->first_action = 0u;
    o->horizon = SG_REFINE_HORIZON_ALL;
    o->max_actions = 16u;
    o->population = 32u;
    o->stall = 24u;
    o->max_depth = 128u;
    o->tolerance = 1e-9;
    o->x0 = NULL;
    o->lower = NULL;
    o->upper = NULL;
}

static int options_ok(const sg_refine_options *o)
{
    if ((unsigned)o->mode > (unsigned)SG_REFINE_EXACT ||
        (unsigned)o->strategy > (unsigned)SG_STRATEGY_DEFAULT)
        return 0;
    if (o->max_actions == 0u || o->max_actions > SG_REFINE_MAX_ACTIONS)
        return 0;
    if (o->mode == SG_REFINE_GA && (o->population < 4u || o->population > 4096u))
        return 0;
    if (o->mode != SG_REFINE_GA && (o->max_depth == 0u || o->max_depth > 65536u))
        return 0;
    if (!isfinite(o->tolerance) || o->tolerance < 0.0 || (o->flags & ~SG_REFINE_FLAG_BLACK_BOX))
        return 0;
    return 1;
}

/* The workspace, in order; every block aligned. */
typedef struct {
    size_t glo, ghi, gper, chosen, var_of, xdef;          /* per free parameter */
    size_t var, lo, hi, periodic, vdirect, mask, perm, seen, step; /* per active variable */
    size_t x, xt, xb;                                     /* decision vectors */
    size_t act, act_t, act_b, astamp, pmap;               /* per window action */
    size_t pop, fit, kid, kfit;                           /* GA */
    size_t frames, blo, bhi;                              /* branch and bound */
    size_t total;
} layout;

static size_t add_block(size_t *at, size_t bytes)
{
    size_t off = *at;
    *at += SG_ALIGN_UP(bytes);
    return off;
}

static void make_layout(size_t n, const sg_refine_options *o, layout *L)
{
    size_t at = 0, m = o->max_actions;
    size_t pop = o->mode == SG_REFINE_GA ? o->population : 0u;
    int bnb = o->mode == SG_REFINE_EXACT ||
              (o->mode == SG_REFINE_DEFAULT && !(o->flags & SG_REFINE_FLAG_BLACK_BOX));
    size_t frames = bnb ? o->max_depth : 0u;
    size_t bn = bnb ? n : 0u;
    L->glo = add_block(&at, n * sizeof(sg_real));
    L->ghi = add_block(&at, n * sizeof(sg_real));
    L->gper = add_block(&at, n);
    L->chosen = add_block(&at, n);
    L->var_of = add_block(&at, n * sizeof(int32_t));
    L->xdef = add_block(&at, n * sizeof(sg_real));
    L->var = add_block(&at, n * sizeof(uint32_t));
    L->lo = add_block(&at, n * sizeof(sg_real));
    L->hi = add_block(&at, n * sizeof(sg_real));
    L->periodic = add_block(&at, n);
    L->vdirect = add_block(&at, n);
    L->mask = add_block(&at, n * sizeof(uint64_t));
    L->perm = add_block(&at, n * sizeof(uint32_t));
    L->seen = add_block(&at, n * sizeof(uint32_t));
    L->step = add_block(&at, n * sizeof(sg_real));
    L->x = add_block(&at, n * sizeof(sg_real));
    L->xt = add_block(&at, n * sizeof(sg_real));
    L->xb = add_block(&at, n * sizeof(sg_real));
    L->act = add_block(&at, m * sizeof(sg_real));
    L->act_t = add_block(&at, m * sizeof(sg_real));
    L->act_b = add_block(&at, m * sizeof(sg_real));
    L->astamp = add_block(&at, m * sizeof(uint32_t));
    L->pmap = add_block(&at, m * SG_MAX_PARAMS * sizeof(rf_pmap));
    L->pop = add_block(&at, pop * n * sizeof(sg_real));
    L->fit = add_block(&at, pop * sizeof(sg_real));
    L->kid = add_block(&at, pop * n * sizeof(sg_real));
    L->kfit = add_block(&at, pop * sizeof(sg_real));
    L->frames = add_block(&at, frames * sizeof(rf_frame));
    L->blo = add_block(&at, bn * sizeof(sg_real));
    L->bhi = add_block(&at, bn * sizeof(sg_real));
    L->total = at;
}

size_t sg_refine_workspace_size(size_t n_free, const sg_refine_options *o)
{
    layout L;
    if (!o || !options_ok(o) || n_free > SG_REFINE_MAX_FREE)
        return 0u;
    make_layout(n_free, o, &L);
    return L.total;
}

/* --- evaluation -------------------------------------------------------------------------------- */

sg_real rf_fix(const rf_problem *p, size_t i, sg_real v)
{
    sg_real lo = p->lo[i], hi = p->hi[i];
    if (!isfinite(v))
        return lo;
    if (p->periodic[i] && (v < lo || v > hi)) {
        v = lo + fmod(v - lo, RF_TWO_PI);
        if (v < lo)
            v += RF_TWO_PI;
    }
    return v < lo ? lo : (v > hi ? hi : v);
}

int rf_can_eval(const rf_problem *p) { return p->err == SG_OK && p->evals < p->budget; }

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
    ++p->evals;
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
    ++p->evals;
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

/* --- bounds, defaults, structure ------------------------------------------------------------- */

/* Shifts an angle by whole turns towards [lo, hi], then clamps (as sg_chain_default_x does). */
static sg_real into_range(sg_real v, sg_real lo, sg_real hi, int angular)
{
    if (angular) {
        if (v < lo)
            v += RF_TWO_PI * ceil((lo - v) / RF_TWO_PI);
        if (v > hi && v - RF_TWO_PI >= lo)
            v -= RF_TWO_PI * floor((v - lo) / RF_TWO_PI);
    }
    return v < lo ? lo : (v > hi ? hi : v);
}

static sg_status global_bounds(const sg_chain *c, const sg_refine_options *o, size_t n,
                               sg_real *glo, sg_real *ghi, unsigned char *gper)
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
        gper[k] = (unsigned char)((ang && hi - lo >= RF_TWO_PI) ? 1u : (ang ? 2u : 0u));
    }
    return SG_OK;
}

/* The features of an action as affine maps of single active variables (rf_pmap), from its
 * parameters' maps pm; returns 0 if the action's features are not of that form over the
 * objective's box ("structured" actions are direct types, and reach whose positions are
 * constants and whose magnitudes keep their sign over the box). */
static int feature_structure(const rf_problem *p, const sg_action_type *t, const rf_pmap *pm,
                             rf_pmap *out)
{
    uint32_t j;
    if (p->opt->flags & SG_REFINE_FLAG_BLACK_BOX)
        return 0;
    if (sg_is_direct_type(t)) {
        for (j = 0; j < t->n_params; ++j)
            out[j] = pm[j];
        return 1;
    }
    if (t == &sg_type_reach) { /* catalogue.c, reach_features: per joint j, found by role */
        static const sg_var k_q[2] = {SG_VAR_Q1, SG_VAR_Q2}, k_dq[2] = {SG_VAR_DQ1, SG_VAR_DQ2};
        static const sg_var k_vc[2] = {SG_VAR_VC1, SG_VAR_VC2};
        static const sg_var k_acc[2] = {SG_VAR_ACC1, SG_VAR_ACC2};
        for (j = 0; j < 2u; ++j) {
            int iq0 = sg_action_type_find_param(t, SG_ROLE_START, k_q[j]);
            int iqg = sg_action_type_find_param(t, SG_ROLE_GOAL, k_q[j]);
            int idq0 = sg_action_type_find_param(t, SG_ROLE_START, k_dq[j]);
            int idqg = sg_action_type_find_param(t, SG_ROLE_GOAL, k_dq[j]);
            int ivc = sg_action_type_find_param(t, SG_ROLE_SETTING, k_vc[j]);
            int iacc = sg_action_type_find_param(t, SG_ROLE_SETTING, k_acc[j]);
            const rf_pmap *q0, *qg;
            rf_pmap *f = &out[5u * j];
            sg_real d;
            int neg, k;
            if (iq0 < 0 || iqg < 0 || idq0 < 0 || idqg < 0 || ivc < 0 || iacc < 0)
                return 0;
            q0 = &pm[iq0];
            qg = &pm[iqg];
            if (q0->var >= 0 || qg->var >= 0)
                return 0; /* moving positions: |d| and the direction are not affine */
            d = qg->o - q0->o;
            neg = d < 0.0;
            f[0].var = -1;
            f[0].neg = 0;
            f[0].s = 1.0;
            f[0].o = fabs(d);
            f[1] = pm[idq0]; /* s * dq */
            f[2] = pm[idqg]; /* s * dqg */
            for (k = 1; k <= 2; ++k) {
                if (f[k].var < 0)
                    f[k].o = neg ? -f[k].o : f[k].o;
                else
                    f[k].neg = neg;
            }
            for (k = 3; k <= 4; ++k) { /* |vc|, |acc|: affine while the sign is fixed */
                const rf_pmap *m = &pm[k == 3 ? ivc : iacc];
                f[k] = *m;
                if (m->var < 0) {
                    f[k].o = fabs(m->o);
                } else {
                    sg_real a = m->s * p->lo[m->var] + m->o, b = m->s * p->hi[m->var] + m->o;
                    if (a >= 0.0 && b >= 0.0)
                        f[k].neg = 0;
                    else if (a <= 0.0 && b <= 0.0)
                        f[k].neg = 1;
                    else
                        return 0;
                }
            }
        }
        return 1;
    }
    return 0;
}

/* Checks the derived feature maps against the action's real feature map at the current point
 * and at the corners with every active variable at its lower or upper bound, bit for bit: a
 * changed feature map in the catalogue then falls back to the black-box methods instead of
 * giving wrong certificates. */
static int verify_structure(rf_problem *p, size_t a, const rf_pmap *fm)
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
            const rf_pmap *m = &fm[j];
            sg_real v = m->var >= 0 ? rf_feat(m, p->xt[p->var[m->var]]) : m->o;
            ok = v == feat[j];
        }
    }
    memcpy(p->xt, p->x, p->n_free * sizeof(sg_real));
    return ok;
}

/* Sets up the objective over window actions [first, first + count) and the variables that those
 * actions read and that are not chosen yet. Returns the number of active variables. */
static size_t setup_problem(rf_problem *p, const sg_real *glo, const sg_real *ghi,
                            const unsigned char *gper, const unsigned char *chosen,
                            int32_t *var_of)
{
    size_t k, a, j, n = 0, i;
    p->direct = 1;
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
    p->n_var = n;
    for (a = 0; a < p->count; ++a) {
        const sg_action_type *t = sg_chain_action_type(p->chain, p->first + a);
        rf_pmap pm[SG_MAX_PARAMS];
        p->astamp[a] = 0;
        for (j = 0; j < t->n_params && j < SG_MAX_PARAMS; ++j) {
            rf_pmap *m = &pm[j];
            sg_param_ref ref;
            int fi = -1;
            sg_real v = 0.0;
            (void)sg_chain_action_ref(p->chain, p->first + a, j, &ref, &fi);
            m->s = ref.scale;
            m->neg = 0;
            if (fi >= 0 && var_of[fi] >= 0) {
                m->var = var_of[fi];
                m->o = ref.offset;
            } else {
                if (fi >= 0)
                    v = p->x[fi];
                else
                    (void)sg_chain_id_info(p->chain, ref.id, NULL, &v);
                m->var = -1;
                m->o = ref.scale * v + ref.offset; /* as the chain computes the parameter */
            }
        }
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

/* Runs one objective's method from p->x; leaves the best point in p->x. */
static void solve(rf_problem *p, sg_refine_mode mode)
{
    size_t i;
    sg_real f;
    memcpy(p->xt, p->x, p->n_free * sizeof(sg_real));
    memcpy(p->xb, p->x, p->n_free * sizeof(sg_real));
    for (i = 0; i < p->n_var; ++i) /* start inside the bounds */
        p->x[p->var[i]] = p->xt[p->var[i]] = p->xb[p->var[i]] = rf_fix(p, i, p->x[p->var[i]]);
    f = rf_eval_trial(p);
    if (p->err != SG_OK)
        return;
    rf_accept_trial(p, f);
    for (i = 0; i < p->count; ++i) /* every variable needs a first search */
        p->astamp[i] = p->clock;
    p->fb = INFINITY;
    rf_update_best(p);
    p->certified = 0;
    p->lower_bound = -INFINITY;
    if (mode == SG_REFINE_GA)
        rf_search_ga(p);
    else if (mode == SG_REFINE_EXACT)
        (void)rf_search_exact(p);
    else if (p->direct)
        (void)rf_search_exact(p); /* structure known: branch and bound within the budget */
    else
        rf_search_ils(p);
    memcpy(p->x, p->xb, p->n_free * sizeof(sg_real));
}

/* For errors before the start point is known: the default values, or a warm start given in
 * place (x0 == x) clamped into the free ranges. Never values outside the ranges. */
static void start_values(const sg_chain *c, const sg_refine_options *o, sg_real *x, size_t n)
{
    size_t k;
    if (!o->x0 || o->x0 != x) {
        (void)sg_chain_default_x(c, x, n);
        return;
    }
    for (k = 0; k < n; ++k) {
        sg_real lo = 0.0, hi = 0.0;
        int ang = 0;
        (void)sg_chain_free_info(c, k, NULL, &lo, &hi, &ang);
        x[k] = isfinite(x[k]) ? into_range(x[k], lo, hi, ang) : lo;
    }
}

static int uses_any_unchosen(const sg_chain *c, size_t first, size_t count, size_t n_free,
                             const unsigned char *chosen)
{
    size_t k, a;
    for (k = 0; k < n_free; ++k)
        if (!chosen[k])
            for (a = first; a < first + count; ++a)
                if (sg_chain_action_uses_free(c, a, k))
                    return 1;
    return 0;
}

static void mark_chosen(const sg_chain *c, size_t first, size_t count, size_t n_free,
                        unsigned char *chosen)
{
    size_t k, a;
    for (k = 0; k < n_free; ++k)
        for (a = first; a < first + count; ++a)
            if (sg_chain_action_uses_free(c, a, k))
                chosen[k] = 1;
}

/* The objectives of a strategy: window w (0-based) covers actions [*first, *first + *count)
 * and fixes the parameters of the actions [*first, *first + *fix). Returns 0 past the last. */
static int window(const sg_refine_options *o, size_t n_act, size_t w, size_t *first,
                  size_t *count, size_t *fix)
{
    size_t start = o->first_action, rest = n_act - start;
    if (o->strategy == SG_STRATEGY_DEFAULT)
        return 0;
    if (o->strategy == SG_STRATEGY_REFINED && (o->horizon >= rest || rest == 0u)) {
        if (w > 0u || rest == 0u)
            return 0;
        *first = start;
        *count = rest;
        *fix = rest;
        return 1;
    }
    if (w >= rest)
        return 0;
    *first = start + w;
    *fix = 1;
    if (o->strategy == SG_STRATEGY_GREEDY)
        *count = 1;
    else
        *count = (rest - w) < (size_t)o->horizon + 1u ? rest - w : (size_t)o->horizon + 1u;
    return 1;
}

sg_status sg_refine(const sg_chain *chain, const sg_refine_options *o, void *ws, size_t ws_bytes,
                    sg_refine_result *r)
{
    layout L;
    rf_problem p;
    unsigned char *b = (unsigned char *)ws;
    sg_real *glo, *ghi, *xdef;
    unsigned char *gper, *chosen;
    int32_t *var_of;
    size_t n, n_act, k, w, first = 0, count = 0, fix = 0, n_obj = 0, done = 0;
    uint32_t spent = 0;
    sg_status st;

    if (!r)
        return SG_E_NULL;
    r->status = SG_E_NULL;
    r->evaluations = 0;
    r->nodes = 0;
    r->objectives = 0;
    r->certified = 0;
    r->total = NAN;
    r->lower_bound = -INFINITY;
    if (!chain || !o || !r->x)
        return SG_E_NULL;
    n = sg_chain_n_free(chain);
    n_act = sg_chain_n_actions(chain);
#define FAIL(code)             \
    do {                       \
        r->status = (code);    \
        return r->status;      \
    } while (0)
#define FAIL_START(code)                     \
    do {                                     \
        start_values(chain, o, r->x, n);     \
        FAIL(code);                          \
    } while (0)
    if (r->n_x < n || (r->per_action && r->n_per_action < n_act))
        FAIL(SG_E_CAPACITY);
    if (o->budget == 0u)
        FAIL_START(SG_E_BUDGET);
    if (!options_ok(o) || o->first_action > n_act || n > SG_REFINE_MAX_FREE)
        FAIL_START(SG_E_ARGUMENT);
    make_layout(n, o, &L);
    if (!ws)
        FAIL_START(SG_E_NULL);
    if (((uintptr_t)ws % SG_ALIGN) != 0u)
        FAIL_START(SG_E_ALIGNMENT);
    if (ws_bytes < L.total)
        FAIL_START(SG_E_WORKSPACE);
    st = sg_chain_validate(chain);
    if (st != SG_OK)
        FAIL_START(st);

    memset(&p, 0, sizeof p);
    glo = (sg_real *)(void *)(b + L.glo);
    ghi = (sg_real *)(void *)(b + L.ghi);
    gper = b + L.gper;
    chosen = b + L.chosen;
    var_of = (int32_t *)(void *)(b + L.var_of);
    xdef = (sg_real *)(void *)(b + L.xdef);
    p.chain = chain;
    p.opt = o;
    p.n_free = n;
    p.var = (uint32_t *)(void *)(b + L.var);
    p.lo = (sg_real *)(void *)(b + L.lo);
    p.hi = (sg_real *)(void *)(b + L.hi);
    p.periodic = b + L.periodic;
    p.vdirect = b + L.vdirect;
    p.mask = (uint64_t *)(void *)(b + L.mask);
    p.perm = (uint32_t *)(void *)(b + L.perm);
    p.seen = (uint32_t *)(void *)(b + L.seen);
    p.step = (sg_real *)(void *)(b + L.step);
    p.x = (sg_real *)(void *)(b + L.x);
    p.xt = (sg_real *)(void *)(b + L.xt);
    p.xb = (sg_real *)(void *)(b + L.xb);
    p.act = (sg_real *)(void *)(b + L.act);
    p.act_t = (sg_real *)(void *)(b + L.act_t);
    p.act_b = (sg_real *)(void *)(b + L.act_b);
    p.astamp = (uint32_t *)(void *)(b + L.astamp);
    p.pmap = (rf_pmap *)(void *)(b + L.pmap);
    p.pop = (sg_real *)(void *)(b + L.pop);
    p.fit = (sg_real *)(void *)(b + L.fit);
    p.kid = (sg_real *)(void *)(b + L.kid);
    p.kfit = (sg_real *)(void *)(b + L.kfit);
    p.pop_n = o->mode == SG_REFINE_GA ? o->population : 0u;
    p.frames = (rf_frame *)(void *)(b + L.frames);
    p.max_frames = (o->mode == SG_REFINE_EXACT ||
                    (o->mode == SG_REFINE_DEFAULT && !(o->flags & SG_REFINE_FLAG_BLACK_BOX)))
                       ? o->max_depth
                       : 0u;
    p.blo = (sg_real *)(void *)(b + L.blo);
    p.bhi = (sg_real *)(void *)(b + L.bhi);
    p.rng = 0x5EEDull ^ ((uint64_t)o->seed << 17) ^ (uint64_t)o->seed;

    st = global_bounds(chain, o, n, glo, ghi, gper);
    if (st != SG_OK)
        FAIL_START(st);
    st = sg_chain_default_x(chain, xdef, n);
    if (st != SG_OK)
        FAIL_START(st);
    for (k = 0; k < n; ++k) { /* the start point; x0 may be r->x itself */
        sg_real v = xdef[k];
        if (o->x0) {
            if (!isfinite(o->x0[k]))
                FAIL_START(SG_E_NONFINITE_INPUT);
            v = o->x0[k];
        }
        xdef[k] = p.x[k] = into_range(v, glo[k], ghi[k], gper[k] != 0u);
        chosen[k] = 0;
    }
    /* from here on x always holds the start point, within the bounds */
    memcpy(r->x, xdef, n * sizeof(sg_real));

    /* count the objectives that have something to choose, to share the budget */
    for (w = 0; window(o, n_act, w, &first, &count, &fix); ++w) {
        if (count > o->max_actions)
            FAIL(SG_E_CAPACITY);
        if (uses_any_unchosen(chain, first, count, n, chosen))
            ++n_obj;
        mark_chosen(chain, first, fix, n, chosen);
    }
    memset(chosen, 0, n);
    r->certified = n_obj > 0u;
    for (w = 0; window(o, n_act, w, &first, &count, &fix); ++w) {
        if (uses_any_unchosen(chain, first, count, n, chosen)) {
            uint32_t share = o->budget / (uint32_t)n_obj +
                             ((uint32_t)done < o->budget % (uint32_t)n_obj ? 1u : 0u);
            ++done;
            p.first = first;
            p.count = count;
            p.evals = 0;
            p.budget = share;
            p.nodes = 0;
            p.err = SG_OK;
            if (share > 0u && setup_problem(&p, glo, ghi, gper, chosen, var_of) > 0u) {
                if (o->mode == SG_REFINE_EXACT && !p.direct) {
                    memcpy(r->x, xdef, n * sizeof(sg_real));
                    FAIL(SG_E_STRUCTURE);
                }
                solve(&p, o->mode);
                spent += p.evals;
                r->nodes += p.nodes;
                if (p.err != SG_OK) {
                    memcpy(r->x, xdef, n * sizeof(sg_real));
                    r->evaluations = spent;
                    FAIL(p.err);
                }
                if (!p.certified)
                    r->certified = 0;
                if (n_obj == 1u && first == o->first_action && count == n_act - first)
                    r->lower_bound = p.lower_bound;
                ++r->objectives;
            } else {
                r->certified = 0;
            }
        }
        mark_chosen(chain, first, fix, n, chosen);
    }
#undef FAIL
#undef FAIL_START
    r->evaluations = spent;
    {
        sg_real total = 0.0;
        st = sg_chain_cost_range(chain, o->first_action, n_act - o->first_action, p.x, n,
                                 &total, NULL);
        if (st == SG_OK && r->per_action)
            st = sg_chain_cost(chain, p.x, n, &total, r->per_action, r->n_per_action);
        if (st == SG_OK && r->per_action && o->first_action > 0u)
            st = sg_chain_cost_range(chain, o->first_action, n_act - o->first_action, p.x, n,
                                     &total, NULL);
        if (st != SG_OK) {
            memcpy(r->x, xdef, n * sizeof(sg_real));
            r->status = st;
            return st;
        }
        memcpy(r->x, p.x, n * sizeof(sg_real));
        r->total = total;
    }
    r->status = (o->mode == SG_REFINE_EXACT && !r->certified && r->objectives > 0u)
                    ? SG_E_NOT_CONVERGED
                    : SG_OK;
    return r->status;
}

/* --- receding horizon ------------------------------------------------------------------------ */

sg_status sg_refine_commit(sg_chain *chain, size_t action, sg_real *x, size_t n_x,
                           size_t *n_x_out)
{
    const sg_action_type *t;
    size_t j, k, n;
    int32_t ids[SG_MAX_PARAMS];
    sg_real vals[SG_MAX_PARAMS];
    size_t n_ids = 0;
    if (!chain || !n_x_out || (!x && n_x > 0u))
        return SG_E_NULL;
    n = sg_chain_n_free(chain);
    if (n_x != n)
        return SG_E_FREE_COUNT;
    if (action >= sg_chain_n_actions(chain))
        return SG_E_ARGUMENT;
    for (k = 0; k < n; ++k)
        if (!isfinite(x[k]))
            return SG_E_NONFINITE_INPUT;
    t = sg_chain_action_type(chain, action);
    /* collect first: binding renumbers the decision vector */
    for (j = 0; j < t->n_params; ++j) {
        sg_param_ref ref;
        int fi = -1;
        size_t q;
        int dup = 0;
        sg_status st = sg_chain_action_ref(chain, action, j, &ref, &fi);
        if (st != SG_OK)
            return st;
        if (fi < 0)
            continue;
        for (q = 0; q < n_ids; ++q)
            dup |= ids[q] == ref.id;
        if (dup)
            continue;
        ids[n_ids] = ref.id;
        vals[n_ids] = x[fi];
        ++n_ids;
    }
    /* compact x: drop the entries of the ids about to be bound (decision vector order is
     * ascending id order, kept by the chain) */
    {
        size_t out = 0;
        for (k = 0; k < n; ++k) {
            int32_t id = 0;
            size_t q;
            int drop = 0;
            (void)sg_chain_free_info(chain, k, &id, NULL, NULL, NULL);
            for (q = 0; q < n_ids; ++q)
                drop |= ids[q] == id;
            if (!drop)
                x[out++] = x[k];
        }
        *n_x_out = out;
    }
    for (j = 0; j < n_ids; ++j) {
        sg_status st = sg_chain_bind(chain, ids[j], vals[j]);
        if (st != SG_OK)
            return st;
    }
    return SG_OK;
}
