/* subgoal/refine.h: subgoal refinement onboard. Chooses the free parameters of a chain that
 * minimise its predicted cost (sg_chain_cost), in a workspace the caller owns, within an
 * evaluation budget, deterministically for a seed. docs/refine.md has the methods and figures.
 *
 *   sg_refine_options o;  sg_refine_defaults(&o);       (mode, strategy, budget, seed, horizon)
 *   size_t need = sg_refine_workspace_size(sg_chain_n_free(chain), &o);
 *   sg_refine_result r = {0};  r.x = x; r.n_x = n_free;  r.per_action = per; r.n_per_action = n;
 *   st = sg_refine(chain, &o, ws, ws_bytes, &r);
 *
 * Modes (how one objective is minimised):
 *   SG_REFINE_DEFAULT  when every action of the objective is structured (its type's structure
 *                      hook, subgoal/catalogue.h, shows its features to be affine functions of
 *                      single free parameters over the box: direct types, i.e. feature map
 *                      sg_direct_features, with any affine parameter references; reach whose
 *                      way-point positions are bound and whose cruise speed and acceleration
 *                      keep their sign over their ranges; user types with a hook): the
 *                      branch and bound of SG_REFINE_EXACT within the budget, status SG_OK
 *                      whether or not it finished (result.certified tells). Otherwise: iterated
 *                      local search from the warm start / default values: coordinate descent,
 *                      then kicks of the best point and restarts, until the budget is used or
 *                      no round improved for `stall` rounds. A variable that only structured
 *                      actions read gets an exact line search (the cost is piecewise linear along it:
 *                      only the thresholds met on the way, both sides, and the range ends are
 *                      evaluated); others a sampled line search with a shrinking pattern step.
 *   SG_REFINE_GA       the paper's baseline: real-coded elitist GA, one float per parameter,
 *                      tournament selection, BLX-0.5 crossover, Gaussian mutation; genes are
 *                      clamped into their range, or wrapped on periodic (full-circle) angles.
 *   SG_REFINE_EXACT    branch and bound over the cells of the model trees, for objectives whose
 *                      actions are all structured: lower bounds from the leaf linear models
 *                      over boxes; the start point is the first incumbent. Finishing within the
 *                      budget proves optimality within `tolerance` (result.certified = 1,
 *                      result.lower_bound). Other objectives: SG_E_STRUCTURE. Budget or depth
 *                      used up first: SG_E_NOT_CONVERGED with the best point found and a valid
 *                      lower bound.
 *
 * Strategies (which objectives), over the actions [first_action, n_actions):
 *   SG_STRATEGY_DEFAULT  the default values (sg_chain_default_x, or the warm start), no search.
 *   SG_STRATEGY_GREEDY   in order, each action's not yet chosen free parameters minimise that
 *                        action's own cost alone.
 *   SG_STRATEGY_REFINED  minimise the sum over the current action and the next `horizon` ones
 *                        (horizon 1 is the paper's; SG_REFINE_HORIZON_ALL the whole rest). With
 *                        a short horizon the window slides: at each action, its not yet chosen
 *                        parameters are chosen for the window starting there.
 *
 * The acceptance rule (every strategy and mode; "no chasing noise"): a model cannot tell apart
 * predictions closer than its resolution (sg_model.resolution, the learner's validation MAE), so
 * each objective has the threshold
 *     thr = accept_fraction x (sum of the resolutions of the models of its window's actions)
 * and, after the search, its best point x* (cost f*) is made parsimonious against the start
 * point s (the warm start x0, or the default values; clamped into the bounds): every active
 * variable with x*[k] != s[k], one at a time in decision-vector order, is set back to s[k] when
 * the point then costs at most f* + thr (one evaluation each); finally s itself is taken when it
 * costs at most f* + thr (one more). A change thus stays only when it gains more than thr, a tie
 * (a gain of exactly thr) goes to the start, and the result costs at most f* + thr. These at
 * most n_active + 1 evaluations are reserved from the objective's share of the budget (a share
 * of n_active + 1 or less leaves the search the start evaluation only). With thr = 0 (all
 * resolutions 0, as in version-1 tables, or accept_fraction 0) the rule is off: no evaluation is
 * reserved and the results are the search's, bit for bit. result.reverted counts the variables
 * the rule set back. The default accept_fraction 0.1 was chosen a priori, a tenth of the
 * validation MAE (a change must gain a tenth of the model's typical error), not tuned to any
 * result.
 *
 * Deadline (anytime): with options.clock, a caller's clock (libsubgoal reads no clock of its
 * own), read at the call's start, per objective and after every evaluation: once a reading
 * finds options.deadline ticks passed since the first, no evaluation starts. Past the deadline
 * run at most the evaluation in flight and, in the branch and bound, the second child's bound
 * of a split under way. The result is then the best point so far (never worse than
 * the start point; objectives not reached keep their start values; the acceptance rule stops
 * too, so a point may keep changes within its threshold), result.deadline_hit = 1,
 * result.lower_bound the proven bound when the branch and bound ran (one objective), and the
 * status that of an early stop: SG_OK (DEFAULT, GA) or SG_E_NOT_CONVERGED (EXACT). The clock is
 * read once per evaluation: docs/refine.md has its cost and the cost per evaluation against
 * the models' leaf counts, to choose a budget and a deadline for a control slot.
 *
 * Guarantees in every mode: results lie within the bounds (free ranges intersected with the
 * optional limits), evaluations never exceed the budget (plus one final evaluation of the whole
 * chain for the report), and the same inputs and seed give the same result. On an error, x holds
 * the default values, or the warm start, clamped into the bounds, and result.status the code.
 *
 * Receding horizon: after executing action c, call sg_refine_commit(chain, c, ...) to bind the
 * parameters it used (then sg_chain_bind the measured state over them), and refine again with
 * first_action = c + 1, using the compacted x as warm start. */
#ifndef SUBGOAL_REFINE_H
#define SUBGOAL_REFINE_H

#include "subgoal/base.h"
#include "subgoal/catalogue.h"
#include "subgoal/chain.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SG_REFINE_HORIZON_ALL 0xFFFFFFFFu
#define SG_REFINE_MAX_ACTIONS 64u  /* actions in one objective window, at most */
#define SG_REFINE_MAX_FREE 1024u   /* free parameters, at most */
#define SG_REFINE_FLAG_BLACK_BOX 1u /* ignore the types' structure (for comparisons) */
#define SG_REFINE_FLAG_COLD_START 2u /* the executive (subgoal/executive.h) refines each later
                                        step from the default values, not from the previous
                                        step's solution (for comparisons); sg_refine ignores it */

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

/* The caller's clock for the deadline: a tick count that does not go backwards (any unit:
 * microseconds, cycles), read through user (options.clock_user). Differences are taken modulo
 * 2^64, so one wrap-around is harmless. */
typedef uint64_t (*sg_refine_clock_fn)(void *user);

typedef struct sg_refine_options {
    sg_refine_mode mode;
    sg_refine_strategy strategy;
    uint32_t budget;       /* cost evaluations for the whole call (B&B bound computations count
                              as evaluations too); > 0. Bounds the time: see docs/refine.md */
    uint32_t seed;         /* PRNG seed: equal seeds give equal results */
    uint32_t first_action; /* the current action; earlier ones are done and not counted */
    uint32_t horizon;      /* REFINED: the current and the next `horizon` actions */
    uint32_t max_actions;  /* workspace sizing: most actions in one objective (<= 64) */
    uint32_t population;   /* GA: population size (>= 4) */
    uint32_t stall;        /* DEFAULT: stop after this many rounds without improvement (0 = never) */
    uint32_t max_depth;    /* EXACT: branch-and-bound depth (workspace sizing) */
    uint32_t flags;        /* SG_REFINE_FLAG_* */
    sg_real tolerance;     /* EXACT: accepted relative gap (incumbent - bound) / |incumbent| */
    sg_real accept_fraction; /* the acceptance rule (above): threshold = accept_fraction x the
                                summed resolutions of the objective's models; >= 0, finite;
                                0 turns the rule off. Default 0.1 (a priori, not tuned) */
    const sg_real *x0;     /* optional warm start (n_free values, clamped into bounds) or NULL;
                              may be result->x itself, must not overlap it otherwise */
    const sg_real *lower;  /* optional extra limits per free parameter (n_free values) or NULL */
    const sg_real *upper;  /*   intersected with the free ranges; empty -> SG_E_INFEASIBLE */
    sg_refine_clock_fn clock; /* optional: the deadline's clock, or NULL (no deadline) */
    void *clock_user;      /* passed to clock */
    uint64_t deadline;     /* with clock: ticks after the call's first clock reading after
                              which no evaluation starts (0: the start point only) */
} sg_refine_options;

typedef struct sg_refine_result {
    /* set by the caller */
    sg_real *x;                /* n_x >= n_free values: receives the chosen decision vector */
    size_t n_x;
    sg_real *per_action;       /* NULL or n_per_action >= n_actions: predicted cost per action */
    size_t n_per_action;
    /* set by sg_refine */
    sg_real total;             /* predicted cost of the actions [first_action, n_actions) at x */
    sg_real lower_bound;       /* branch and bound with one objective: a proven lower bound of the
                                  objective's optimum, hence of `total`; else -inf. The
                                  acceptance rule does not change it: total <= (the search's
                                  optimum) + thr, and lower_bound <= that optimum */
    uint32_t evaluations;      /* cost evaluations used (<= budget), the rule's included */
    uint32_t nodes;            /* EXACT: branch-and-bound nodes visited */
    uint32_t objectives;       /* how many objectives the strategy solved */
    uint32_t reverted;         /* variables the acceptance rule set back to their start values
                                  (summed over the objectives); 0: the rule did not move x */
    int deadline_hit;          /* 1 if the deadline (options.clock) passed during the call:
                                  the search stopped there (certified may still be 1 if it
                                  had just finished) */
    int certified;             /* 1 if every objective's search proved its optimum within
                                  tolerance; after the acceptance rule the returned x is within
                                  that objective's threshold of the proven optimum (x is the
                                  proven optimum itself when reverted is 0) */
    sg_status status;          /* the same code sg_refine returns */
} sg_refine_result;

/* Fills the defaults: DEFAULT mode, REFINED strategy over the whole rest of the chain,
 * budget 4000, seed 1, first_action 0, max_actions 16, population 32, stall 24,
 * max_depth 128, tolerance 1e-9, accept_fraction 0.1, no warm start, no extra limits, no
 * deadline (clock NULL). */
void sg_refine_defaults(sg_refine_options *options);

/* Bytes of workspace sg_refine needs for a chain with n_free free parameters (0 if the options
 * are out of range). The layout depends on mode, max_actions, population and max_depth. */
size_t sg_refine_workspace_size(size_t n_free, const sg_refine_options *options);

/* Refines the chain's free parameters (the chain is not modified). The workspace must be
 * aligned to SG_ALIGN. Returns SG_OK, or SG_E_NOT_CONVERGED (EXACT: a valid but uncertified
 * result), or an error: SG_E_NULL, SG_E_ARGUMENT (options), SG_E_BUDGET, SG_E_WORKSPACE,
 * SG_E_ALIGNMENT, SG_E_CAPACITY (n_x or n_per_action too small, or an objective with more than
 * max_actions actions), SG_E_INFEASIBLE (limits leave nothing), SG_E_STRUCTURE (EXACT on
 * unstructured actions), SG_E_NONFINITE_INPUT (x0 or limits), or the chain's own errors such as
 * SG_E_NO_MODEL or SG_E_MODEL_NONFINITE_OUT. */
sg_status sg_refine(const sg_chain *chain, const sg_refine_options *options, void *workspace,
                    size_t workspace_bytes, sg_refine_result *result);

/* Receding horizon: binds every free id that action `action` reads to its value in x, and
 * removes those entries from x (so x stays the chain's decision vector, a warm start for the
 * next sg_refine). *n_x_out receives the new length. Bind measured values afterwards with
 * sg_chain_bind. */
sg_status sg_refine_commit(sg_chain *chain, size_t action, sg_real *x, size_t n_x,
                           size_t *n_x_out);

/* Direct action types: feature i is parameter i. Their structure hook (subgoal/catalogue.h,
 * sg_structure_fn) is sg_direct_structure, the identity, which the refiner exploits (exact line
 * searches, branch and bound). Users may define their own types with this feature map; one
 * without a structure hook gets sg_direct_structure too. The built-in reach type has its own
 * hook (catalogue.c); user types may bring theirs (docs/actions.md). */
sg_status sg_direct_features(const sg_action_type *type, const sg_real *params, sg_real *features);

/* The structure of sg_direct_features: feature i is the map of parameter i (0 unless the type
 * has as many features as parameters). */
int sg_direct_structure(const sg_action_type *type, const sg_affine *params, const sg_real *lo,
                        const sg_real *hi, size_t n_var, sg_affine *features);

/* Built-in direct types "direct1" .. "direct16": n parameters p0..p{n-1}, unitless, default 0.
 * Returns NULL for n outside 1..SG_MAX_PARAMS. */
const sg_action_type *sg_direct_type(uint32_t n_params);

/* 1 if the type's feature map is sg_direct_features with as many features as parameters. */
int sg_is_direct_type(const sg_action_type *type);

#ifdef __cplusplus
}
#endif
#endif
