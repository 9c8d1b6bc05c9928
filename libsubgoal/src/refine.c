/* Subgoal refinement, the driver (subgoal/refine.h): options, workspace, the strategies'
 * objectives (windows), the result, and the receding horizon's commit. Each objective is set up
 * as a problem (refine_problem.h) and solved by one of the searches (refine_search.h). */
#include "refine_search.h"

#include <math.h>
#include <string.h>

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
    o->accept_fraction = 0.1; /* a tenth of the validation MAE, chosen a priori (refine.h) */
    o->x0 = NULL;
    o->lower = NULL;
    o->upper = NULL;
    o->clock = NULL;
    o->clock_user = NULL;
    o->deadline = 0u;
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
    if (!isfinite(o->tolerance) || o->tolerance < 0.0 ||
        (o->flags & ~(SG_REFINE_FLAG_BLACK_BOX | SG_REFINE_FLAG_COLD_START)))
        return 0;
    if (!isfinite(o->accept_fraction) || o->accept_fraction < 0.0)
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

/* 1 if the mode may run the branch and bound (its frames and boxes are in the workspace). */
static int uses_bnb(const sg_refine_options *o)
{
    return o->mode == SG_REFINE_EXACT ||
           (o->mode == SG_REFINE_DEFAULT && !(o->flags & SG_REFINE_FLAG_BLACK_BOX));
}

static void make_layout(size_t n, const sg_refine_options *o, layout *L)
{
    size_t at = 0, m = o->max_actions;
    size_t pop = o->mode == SG_REFINE_GA ? o->population : 0u;
    int bnb = uses_bnb(o);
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
    L->pmap = add_block(&at, m * SG_MAX_PARAMS * sizeof(sg_affine));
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

/* --- strategies: their objectives ------------------------------------------------------------ */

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

/* --- the call -------------------------------------------------------------------------------- */

/* Runs one objective's method from p->x; leaves the best point in p->xb. */
static void solve(rf_problem *p, sg_refine_mode mode)
{
    if (!rf_start(p))
        return;
    if (mode == SG_REFINE_GA)
        rf_search_ga(p);
    else if (mode == SG_REFINE_EXACT)
        (void)rf_search_exact(p);
    else if (p->direct) { /* structure known: branch and bound within the budget */
        /* stopped short of the budget uncertified (too deep, a box it could not split): the
         * local search goes on from its best point with the rest; the lower bound stays
         * valid, and certifies the result if the search reaches it */
        if (rf_search_exact(p) != SG_OK && p->err == SG_OK && rf_can_eval(p)) {
            rf_resume_from_best(p);
            rf_search_ils(p);
            p->certified = p->fb - p->lower_bound <= p->opt->tolerance * fabs(p->fb);
        }
    } else
        rf_search_ils(p);
}

/* --- the acceptance rule (subgoal/refine.h, accept_fraction) ---------------------------------- */

/* The objective's threshold: accept_fraction x the summed resolutions of the models of its
 * actions [first, first + count). */
static sg_real accept_threshold(const sg_chain *c, const sg_refine_options *o, size_t first,
                                size_t count)
{
    sg_real sum = 0.0;
    size_t a;
    for (a = first; a < first + count; ++a) {
        const sg_model *m = sg_chain_action_model(c, a);
        if (m)
            sum += m->resolution;
    }
    return o->accept_fraction * sum;
}

/* Makes the search's best point p->xb (cost fb) parsimonious against the start point xs: each
 * active variable that differs from its start value, in decision-vector order, is set back to
 * it when the point then costs at most fb + thr (one evaluation each); finally the whole start
 * point is taken when it costs at most fb + thr (one more). So the result costs at most
 * fb + thr, and a change stays only when it gains more than thr. Returns the number of
 * variables set back; the result is in p->xb (p->x, xt and act are scratch). */
static uint32_t accept_rule(rf_problem *p, const sg_real *xs, sg_real thr)
{
    size_t i;
    uint32_t back = 0, moved = 0;
    sg_real fb = p->fb, ft;
    memcpy(p->x, p->xb, p->n_free * sizeof(sg_real));
    memcpy(p->xt, p->xb, p->n_free * sizeof(sg_real));
    memcpy(p->act, p->act_b, p->count * sizeof(sg_real));
    p->f = fb;
    for (i = 0; i < p->n_var; ++i) {
        size_t k = p->var[i];
        if (p->x[k] == xs[k])
            continue;
        ++moved;
        if (!rf_can_eval(p)) /* only with a share below n_var + 2: the reserve is short */
            continue;
        ft = rf_eval_var(p, i, xs[k]);
        if (p->err != SG_OK)
            return back;
        if (ft - fb <= thr) {
            rf_accept_var(p, i, xs[k], ft, p->act_t);
            ++back;
            --moved;
        }
    }
    if (moved > 0u && rf_can_eval(p)) {
        for (i = 0; i < p->n_var; ++i)
            p->xt[p->var[i]] = xs[p->var[i]];
        ft = rf_eval_trial(p);
        if (p->err != SG_OK)
            return back;
        if (ft - fb <= thr) {
            rf_accept_trial(p, ft);
            back += moved;
        }
    }
    if (back > 0u) {
        memcpy(p->xb, p->x, p->n_free * sizeof(sg_real));
        memcpy(p->act_b, p->act, p->count * sizeof(sg_real));
        p->fb = p->f;
    }
    return back;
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
        x[k] = isfinite(x[k]) ? rf_into_range(x[k], lo, hi, ang) : lo;
    }
}

/* One call of sg_refine: the chain, the options, the problem and the driver's own blocks. */
typedef struct {
    const sg_chain *chain;
    const sg_refine_options *o;
    size_t n, n_act;
    rf_problem p;
    sg_real *glo, *ghi, *xdef;    /* per free parameter: bounds, start point */
    unsigned char *gper, *chosen; /* periodic (1) or angular (2); chosen by an earlier objective */
    int32_t *var_of;              /* scratch of rf_setup */
} refine_call;

/* The arguments that make the call impossible before anything is computed; *L the layout. */
static sg_status check_call(const refine_call *d, void *ws, size_t ws_bytes, layout *L)
{
    const sg_refine_options *o = d->o;
    if (o->budget == 0u)
        return SG_E_BUDGET;
    if (!options_ok(o) || o->first_action > d->n_act || d->n > SG_REFINE_MAX_FREE)
        return SG_E_ARGUMENT;
    make_layout(d->n, o, L);
    if (!ws)
        return SG_E_NULL;
    if (((uintptr_t)ws % SG_ALIGN) != 0u)
        return SG_E_ALIGNMENT;
    if (ws_bytes < L->total)
        return SG_E_WORKSPACE;
    return sg_chain_validate(d->chain);
}

/* Points the problem and the driver's blocks into the workspace. */
static void bind_workspace(refine_call *d, unsigned char *b, const layout *L)
{
    const sg_refine_options *o = d->o;
    rf_problem *p = &d->p;
    memset(p, 0, sizeof *p);
    d->glo = (sg_real *)(void *)(b + L->glo);
    d->ghi = (sg_real *)(void *)(b + L->ghi);
    d->gper = b + L->gper;
    d->chosen = b + L->chosen;
    d->var_of = (int32_t *)(void *)(b + L->var_of);
    d->xdef = (sg_real *)(void *)(b + L->xdef);
    p->chain = d->chain;
    p->opt = o;
    p->n_free = d->n;
    p->var = (uint32_t *)(void *)(b + L->var);
    p->lo = (sg_real *)(void *)(b + L->lo);
    p->hi = (sg_real *)(void *)(b + L->hi);
    p->periodic = b + L->periodic;
    p->vdirect = b + L->vdirect;
    p->mask = (uint64_t *)(void *)(b + L->mask);
    p->perm = (uint32_t *)(void *)(b + L->perm);
    p->seen = (uint32_t *)(void *)(b + L->seen);
    p->step = (sg_real *)(void *)(b + L->step);
    p->x = (sg_real *)(void *)(b + L->x);
    p->xt = (sg_real *)(void *)(b + L->xt);
    p->xb = (sg_real *)(void *)(b + L->xb);
    p->act = (sg_real *)(void *)(b + L->act);
    p->act_t = (sg_real *)(void *)(b + L->act_t);
    p->act_b = (sg_real *)(void *)(b + L->act_b);
    p->astamp = (uint32_t *)(void *)(b + L->astamp);
    p->pmap = (sg_affine *)(void *)(b + L->pmap);
    p->pop = (sg_real *)(void *)(b + L->pop);
    p->fit = (sg_real *)(void *)(b + L->fit);
    p->kid = (sg_real *)(void *)(b + L->kid);
    p->kfit = (sg_real *)(void *)(b + L->kfit);
    p->pop_n = o->mode == SG_REFINE_GA ? o->population : 0u;
    p->frames = (rf_frame *)(void *)(b + L->frames);
    p->max_frames = uses_bnb(o) ? o->max_depth : 0u;
    p->blo = (sg_real *)(void *)(b + L->blo);
    p->bhi = (sg_real *)(void *)(b + L->bhi);
    p->rng = 0x5EEDull ^ ((uint64_t)o->seed << 17) ^ (uint64_t)o->seed;
}

/* The bounds and the start point (defaults or warm start, moved into the bounds) in xdef and
 * p.x; nothing chosen yet. */
static sg_status start_point(refine_call *d)
{
    const sg_refine_options *o = d->o;
    size_t k;
    sg_status st = rf_global_bounds(d->chain, o, d->n, d->glo, d->ghi, d->gper);
    if (st != SG_OK)
        return st;
    st = sg_chain_default_x(d->chain, d->xdef, d->n);
    if (st != SG_OK)
        return st;
    for (k = 0; k < d->n; ++k) { /* x0 may be the result's x itself: not written yet */
        sg_real v = d->xdef[k];
        if (o->x0) {
            if (!isfinite(o->x0[k]))
                return SG_E_NONFINITE_INPUT;
            v = o->x0[k];
        }
        d->xdef[k] = d->p.x[k] = rf_into_range(v, d->glo[k], d->ghi[k], d->gper[k] != 0u);
        d->chosen[k] = 0;
    }
    return SG_OK;
}

/* The objectives that have something to choose, to share the budget: *n_obj. */
static sg_status count_objectives(refine_call *d, size_t *n_obj)
{
    size_t w, first = 0, count = 0, fix = 0;
    *n_obj = 0;
    for (w = 0; window(d->o, d->n_act, w, &first, &count, &fix); ++w) {
        if (count > d->o->max_actions)
            return SG_E_CAPACITY;
        if (uses_any_unchosen(d->chain, first, count, d->n, d->chosen))
            ++*n_obj;
        mark_chosen(d->chain, first, fix, d->n, d->chosen);
    }
    memset(d->chosen, 0, d->n);
    return SG_OK;
}

/* Solves the objective over actions [first, first + count) with `share` evaluations; on an
 * error the result's x is the start point. */
static sg_status solve_objective(refine_call *d, sg_refine_result *r, size_t first, size_t count,
                                 uint32_t share, size_t n_obj, uint32_t *spent)
{
    const sg_refine_options *o = d->o;
    rf_problem *p = &d->p;
    sg_real thr;
    uint32_t reserve;
    p->first = first;
    p->count = count;
    p->evals = 0;
    p->budget = share;
    p->nodes = 0;
    p->err = SG_OK;
    if (!(share > 0u && rf_setup(p, d->glo, d->ghi, d->gper, d->chosen, d->var_of) > 0u)) {
        r->certified = 0;
        return SG_OK;
    }
    if (o->mode == SG_REFINE_EXACT && !p->direct) {
        memcpy(r->x, d->xdef, d->n * sizeof(sg_real));
        return SG_E_STRUCTURE;
    }
    if (rf_past_deadline(p)) { /* its variables keep their start values */
        r->certified = 0;
        r->deadline_hit = 1;
        return SG_OK;
    }
    /* the acceptance rule's evaluations (at most n_var + 1) are reserved from the share */
    thr = accept_threshold(d->chain, o, first, count);
    reserve = thr > 0.0 ? (uint32_t)p->n_var + 1u : 0u;
    p->budget = share > reserve ? share - reserve : 1u;
    solve(p, o->mode);
    p->budget = share;
    if (p->err == SG_OK && thr > 0.0)
        r->reverted += accept_rule(p, d->xdef, thr);
    memcpy(p->x, p->xb, p->n_free * sizeof(sg_real));
    *spent += p->evals;
    r->nodes += p->nodes;
    if (p->late)
        r->deadline_hit = 1;
    if (p->err != SG_OK) {
        memcpy(r->x, d->xdef, d->n * sizeof(sg_real));
        r->evaluations = *spent;
        return p->err;
    }
    if (!p->certified)
        r->certified = 0;
    if (n_obj == 1u && first == o->first_action && count == d->n_act - first)
        r->lower_bound = p->lower_bound;
    ++r->objectives;
    return SG_OK;
}

/* Every objective of the strategy in order, the budget shared equally among them. */
static sg_status solve_objectives(refine_call *d, sg_refine_result *r)
{
    const sg_refine_options *o = d->o;
    size_t w, first = 0, count = 0, fix = 0, n_obj = 0, done = 0;
    uint32_t spent = 0;
    sg_status st = count_objectives(d, &n_obj);
    if (st != SG_OK)
        return st;
    r->certified = n_obj > 0u;
    for (w = 0; window(o, d->n_act, w, &first, &count, &fix); ++w) {
        if (uses_any_unchosen(d->chain, first, count, d->n, d->chosen)) {
            uint32_t share = o->budget / (uint32_t)n_obj +
                             ((uint32_t)done < o->budget % (uint32_t)n_obj ? 1u : 0u);
            ++done;
            st = solve_objective(d, r, first, count, share, n_obj, &spent);
            if (st != SG_OK)
                return st;
        }
        mark_chosen(d->chain, first, fix, d->n, d->chosen);
    }
    r->evaluations = spent;
    return SG_OK;
}

/* The final evaluation of the chosen point for the report. */
static sg_status report(const refine_call *d, sg_refine_result *r)
{
    const sg_refine_options *o = d->o;
    const sg_real *x = d->p.x;
    size_t n = d->n, n_act = d->n_act;
    sg_real total = 0.0;
    sg_status st = sg_chain_cost_range(d->chain, o->first_action, n_act - o->first_action, x, n,
                                       &total, NULL);
    if (st == SG_OK && r->per_action)
        st = sg_chain_cost(d->chain, x, n, &total, r->per_action, r->n_per_action);
    if (st == SG_OK && r->per_action && o->first_action > 0u)
        st = sg_chain_cost_range(d->chain, o->first_action, n_act - o->first_action, x, n,
                                 &total, NULL);
    if (st != SG_OK) {
        memcpy(r->x, d->xdef, n * sizeof(sg_real));
        return st;
    }
    memcpy(r->x, x, n * sizeof(sg_real));
    r->total = total;
    return (o->mode == SG_REFINE_EXACT && !r->certified &&
            (r->objectives > 0u || r->deadline_hit))
               ? SG_E_NOT_CONVERGED
               : SG_OK;
}

sg_status sg_refine(const sg_chain *chain, const sg_refine_options *o, void *ws, size_t ws_bytes,
                    sg_refine_result *r)
{
    refine_call d;
    layout L;
    sg_status st;
    if (!r)
        return SG_E_NULL;
    r->status = SG_E_NULL;
    r->evaluations = 0;
    r->nodes = 0;
    r->objectives = 0;
    r->certified = 0;
    r->reverted = 0;
    r->deadline_hit = 0;
    r->total = NAN;
    r->lower_bound = -INFINITY;
    if (!chain || !o || !r->x)
        return SG_E_NULL;
    d.chain = chain;
    d.o = o;
    d.n = sg_chain_n_free(chain);
    d.n_act = sg_chain_n_actions(chain);
    if (r->n_x < d.n || (r->per_action && r->n_per_action < d.n_act))
        return r->status = SG_E_CAPACITY;
    st = check_call(&d, ws, ws_bytes, &L);
    if (st == SG_OK) {
        bind_workspace(&d, (unsigned char *)ws, &L);
        if (o->clock) /* the deadline counts from here */
            d.p.t0 = o->clock(o->clock_user);
        st = start_point(&d);
    }
    if (st != SG_OK) {
        start_values(chain, o, r->x, d.n); /* never values outside the ranges */
        return r->status = st;
    }
    /* from here on x always holds the start point, within the bounds */
    memcpy(r->x, d.xdef, d.n * sizeof(sg_real));
    st = solve_objectives(&d, r);
    if (st == SG_OK)
        st = report(&d, r);
    return r->status = st;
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
