/* The refinement problem: one objective (a window of a chain's actions) over its active
 * variables, with the evaluation primitives every search uses (refine_problem.c).
 *
 * The layers of refinement, each using only the ones below it:
 *   refine.c             the driver: options, workspace, strategies and windows, the result
 *   refine_local.c       iterated local search (coordinate descent, exact and sampled lines)
 *   refine_exact.c       branch and bound over the cells of the model trees
 *   refine_ga.c          the paper's real-coded GA
 *   refine_problem.c     this header: bounds, active variables, cost evaluation within the
 *                        budget, the objective's structure (the types' structure hooks,
 *                        checked against their feature maps)
 *   chain.c, catalogue.c, refine_direct.c   chains and action types (with their hooks)
 * tests/python/test_c_structure.py fails on any circle among the objects. */
#ifndef SG_REFINE_PROBLEM_H
#define SG_REFINE_PROBLEM_H

#include "subgoal/refine.h"

/* Node record layout of model.h / docs/model-format.md (the searches walk the trees). */
#define RF_NODE_FEATURE 0
#define RF_NODE_LEFT 4
#define RF_NODE_RIGHT 8
#define RF_NODE_VALUE 16
#define RF_NODE_IS_LEAF (-1)

/* Feature j of window action a is p->pmap[a * SG_MAX_PARAMS + j]: an affine map of one active
 * variable (subgoal/catalogue.h, sg_affine), exactly as the chain and the feature map compute
 * it, from the type's structure hook. */

/* The x where the feature equals t (before rounding). */
static inline sg_real rf_inverse(const sg_affine *m, sg_real t)
{
    return ((m->negate ? -t : t) - m->offset) / m->scale;
}

/* Where the rounded feature sg_affine_at(m, x) crosses t over [lo, hi] (finite, lo <= hi):
 * *left receives the last double of [lo, hi] on lo's side of t ("<= t" or "> t"), *right the
 * next double, the first on the other side. Exact for every range (across 0 too): the rounded
 * feature is monotone in x, so the crossing is found by the inverse checked on both neighbours,
 * else by bisection over the ordered doubles (at most 64 halvings, whatever the values).
 * Returns 0 if [lo, hi] lies on one side (nothing written). */
int rf_crossing(const sg_affine *m, sg_real lo, sg_real hi, sg_real t, sg_real *left,
                sg_real *right);

struct rf_frame; /* a branch-and-bound frame (refine_search.h) */

typedef struct rf_problem {
    const sg_chain *chain;
    const sg_refine_options *opt;
    size_t n_free;
    /* the objective: actions [first, first + count) */
    size_t first, count;
    size_t n_var;            /* active variables */
    uint32_t *var;           /* active variable -> index in the decision vector */
    sg_real *lo, *hi;        /* their bounds */
    unsigned char *periodic; /* full-circle angular ranges (wrap instead of clamp) */
    unsigned char *vdirect;  /* only structured actions read the variable: exact line search */
    uint64_t *mask;          /* window actions that read each active variable */
    sg_real *x, *xt, *xb;    /* current, trial and best decision vectors (n_free each) */
    sg_real *act, *act_t, *act_b; /* per window action: cost at x, trial, best */
    uint32_t *astamp;        /* per window action: time of the last change of its inputs */
    uint32_t *perm, *seen;   /* per active variable: visiting order, time of its last search */
    sg_real *step;           /* per active variable: pattern step (non-direct line search) */
    sg_real min_step;        /* pattern steps converge below min_step * range */
    sg_affine *pmap;         /* count x SG_MAX_PARAMS: the feature maps of the window actions */
    int direct;              /* every window action is structured: branch and bound */
    sg_real f, fb;           /* objective at x and at xb */
    uint32_t clock;
    uint32_t evals, budget;  /* for this objective */
    uint64_t t0;             /* the deadline's clock at the call's start (options.clock) */
    int late;                /* the deadline has passed: no evaluation starts */
    uint64_t rng;
    sg_status err;           /* first error of an evaluation */
    /* scratch of the searches: GA */
    sg_real *pop, *fit, *kid, *kfit;
    size_t pop_n;
    /* branch and bound */
    struct rf_frame *frames;
    size_t max_frames;
    sg_real *blo, *bhi;
    sg_real lower_bound;
    uint32_t nodes;
    int certified;
} rf_problem;

/* PRNG (splitmix64): deterministic, no rand(). */
uint64_t rf_next(uint64_t *s);
sg_real rf_unit(uint64_t *s);           /* [0, 1) */
sg_real rf_normal(uint64_t *s);         /* standard normal */
uint32_t rf_below(uint64_t *s, uint32_t n); /* [0, n) */

/* --- bounds ------------------------------------------------------------------------------- */

/* Shifts an angle by whole turns towards [lo, hi] (up past lo, then down while it stays >= lo),
 * then clamps: the start point from a warm start or the defaults. */
sg_real rf_into_range(sg_real v, sg_real lo, sg_real hi, int angular);

/* The bounds of every free parameter: free ranges intersected with the options' limits; gper
 * is 1 for periodic (full-circle) angles, 2 for narrower angular ranges, 0 otherwise. */
sg_status rf_global_bounds(const sg_chain *c, const sg_refine_options *o, size_t n, sg_real *glo,
                           sg_real *ghi, unsigned char *gper);

/* Keeps a value of active variable i in its bounds: wraps periodic ranges, clamps others. */
sg_real rf_fix(const rf_problem *p, size_t i, sg_real v);

/* --- the objective ------------------------------------------------------------------------ */

/* Sets up the objective over window actions [p->first, p->first + p->count) and the variables
 * those actions read that are not chosen yet (p->x holds the current values of all): bounds,
 * masks, and the structure of each action (p->direct, p->vdirect). Returns the number of active
 * variables. var_of is scratch of n_free entries. */
size_t rf_setup(rf_problem *p, const sg_real *glo, const sg_real *ghi, const unsigned char *gper,
                const unsigned char *chosen, int32_t *var_of);

/* --- evaluation within the budget --------------------------------------------------------- */

/* 1 while evaluations are left, the deadline has not passed and no error happened. */
int rf_can_eval(const rf_problem *p);

/* Counts one evaluation and reads the deadline's clock, if any (sets p->late once it passed).
 * Every evaluation of every search goes through it. */
void rf_count_eval(rf_problem *p);

/* Reads the deadline's clock, if any: 1 (and p->late) once the deadline has passed. */
int rf_past_deadline(rf_problem *p);

/* Evaluates the whole objective at p->xt into p->act_t; returns the total or +inf on error
 * (p->err set). Counts one evaluation. */
sg_real rf_eval_trial(rf_problem *p);

/* Evaluates x with active variable i set to v (only the actions that read it are recomputed,
 * into act_t). Counts one evaluation. p->xt must equal p->x on entry; it does on exit too. */
sg_real rf_eval_var(rf_problem *p, size_t i, sg_real v);

/* Accepts x[var i] = v with total ft and per-action costs act_new (count values). */
void rf_accept_var(rf_problem *p, size_t i, sg_real v, sg_real ft, const sg_real *act_new);

/* Accepts p->xt / act_t (after rf_eval_trial) as the current point. */
void rf_accept_trial(rf_problem *p, sg_real ft);

/* Copies the current point to the best one if it is better. */
void rf_update_best(rf_problem *p);

/* Moves p->x into the bounds, evaluates it as the current and best point, and resets the
 * search state (stamps, certificate). Returns 0 if the evaluation failed (p->err). */
int rf_start(rf_problem *p);

/* Makes the best point p->xb the current one (as after rf_start, with every variable due for a
 * search) and keeps the certificate and lower bound: another search goes on from there. */
void rf_resume_from_best(rf_problem *p);

#endif
