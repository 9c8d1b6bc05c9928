/* subgoal/executive.h: the receding-horizon executive. One program for firmware and for every
 * experiment: sg_controller wraps it in LCM (libsubgoal/controller/), the harness drives it
 * through cffi for in-process runs, so both send the same actions for the same chain and states.
 *
 *   size_t need = sg_exec_size(max_actions, max_ids, &opt);       (opt: sg_refine_defaults + ...)
 *   sg_exec_init(mem, need, max_actions, max_ids, &opt, &ex);
 *   sg_exec_start(ex, chain, &opt);              refines the chain, step 0 is ready
 *   while (sg_exec_phase_of(ex) == SG_EXEC_READY) {
 *       sg_exec_current(ex, &step, &k);           the action to run: type, parameters, prediction
 *       ...run it; measure the state it ended in...
 *       sg_exec_report(ex, &report);              binds the state, re-refines, next step ready
 *   }
 *   sg_exec_get_summary(ex, &summary);                 SUCCEEDED, or FAILED / TIMEOUT and why
 *
 * At each action boundary (sg_exec_report of a succeeded step k) the executive
 *   1. binds the free values step k used (sg_refine_commit);
 *   2. binds the measured state by role (catalogue.h, sg_param_info): every GOAL parameter of
 *      step k and every START parameter of step k + 1 whose variable the state holds; the id
 *      of the parameter gets (value - offset) / scale, the first binding of an id in a round
 *      wins. A value is first clamped into the parameter's domain (a speed >= 0, so a robot
 *      backing up binds as standing still); an id the chain had free is then clamped into its
 *      free range (an angle moved by whole turns first, in constant time), because that range
 *      is the next action's precondition; an id the chain had bound takes the value as it is;
 *   3. re-refines the rest of the chain from step k + 1, warm-started with the remaining
 *      decision vector, the previous solution's values of the ids still free (the branch and
 *      bound's first incumbent; options.flags SG_REFINE_FLAG_COLD_START starts from the default
 *      values instead, for comparisons; the default strategy recomputes its defaults: a HOLD
 *      default follows the measured start), with the seed options.seed + k + 1.
 * The refinement before step k uses options.first_action = k and seed options.seed + k; the
 * other options (strategy, mode, budget, horizon, a deadline, ...) are the ones given to
 * sg_exec_start; a deadline (options.clock) holds for each refinement, counted from its start.
 *
 * Memory: no heap; one caller-owned block from sg_exec_size() (the refinement workspace, the
 * decision vector, the chain's free ranges as started, one record per step). The chain is the
 * caller's; the executive binds ids in it (sg_exec_start takes it as it is).
 * Time: each call is bounded by the refinement budget and the chain's sizes, never by the
 * magnitude of a value. Deterministic: the same chain, options and reports give the same
 * actions, bit for bit. */
#ifndef SUBGOAL_EXECUTIVE_H
#define SUBGOAL_EXECUTIVE_H

#include "subgoal/base.h"
#include "subgoal/catalogue.h"
#include "subgoal/chain.h"
#include "subgoal/refine.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sg_executive sg_executive;

typedef enum sg_exec_phase {
    SG_EXEC_IDLE = 0,  /* no chain started */
    SG_EXEC_READY = 1, /* a step is ready to run: sg_exec_current(), then sg_exec_report() */
    SG_EXEC_DONE = 2   /* the chain ended: sg_exec_get_summary() */
} sg_exec_phase;

/* How a chain ended. */
typedef enum sg_exec_end {
    SG_EXEC_NOT_ENDED = 0,
    SG_EXEC_SUCCEEDED = 1, /* every step succeeded */
    SG_EXEC_FAILED = 2,    /* a step failed (code SG_OK: the executor said so), or the executive
                              could not go on (code: why, e.g. SG_E_EXEC_DURATION) */
    SG_EXEC_TIMEOUT = 3,   /* sg_exec_abort(SG_EXEC_TIMEOUT): the executor did not answer */
    SG_EXEC_ABORTED = 4    /* sg_exec_abort(SG_EXEC_ABORTED) */
} sg_exec_end;

typedef enum sg_step_status {
    SG_STEP_NOT_RUN = 0,
    SG_STEP_SUCCEEDED = 1,
    SG_STEP_FAILED = 2,
    SG_STEP_SENT = 3 /* ready or running: no final status yet */
} sg_step_status;

/* One step of the chain as the executive handled it. */
typedef struct sg_exec_step {
    const sg_action_type *type;
    sg_step_status status;
    uint32_t n_params;
    sg_real params[SG_MAX_PARAMS]; /* the values to run (SENT) or that ran */
    sg_real predicted;             /* s, the model's duration at these values when refined */
    sg_real predicted_rest;        /* s, of this and every later step then */
    sg_real executed;              /* s, as reported (0 if it did not run) */
    uint32_t evaluations;          /* cost evaluations of the refinement before the step */
    int certified;                 /* that refinement was proven optimal */
    int deadline_hit;              /* the deadline (options.clock) ended that refinement early */
    sg_status refine_status;       /* SG_OK or SG_E_NOT_CONVERGED */
    uint32_t n_bound;              /* ids bound from the state measured after the step */
    uint32_t n_clamped;            /* of them, moved into a free range or a domain */
} sg_exec_step;

typedef struct sg_exec_summary {
    sg_exec_end end;
    sg_status code;           /* SG_OK, or the library's reason for the end */
    int32_t failed_step;      /* the step that failed, timed out or could not be refined; -1 */
    uint32_t n_steps;         /* actions of the chain */
    uint32_t steps_done;      /* steps with a final status */
    sg_real predicted_total;  /* s, the first refinement's prediction of the whole chain */
    sg_real executed_total;   /* s, sum of the executed durations */
    uint32_t n_bound;         /* ids bound from measured states, all steps */
    uint32_t n_clamped;
} sg_exec_summary;

/* What the executor says about the current step. */
typedef struct sg_step_report {
    uint32_t step;          /* must be the current step (else SG_E_EXEC_STEP, nothing changes) */
    int succeeded;          /* 1: the action succeeded; 0: it failed (the chain ends FAILED) */
    sg_real duration;       /* s, finite and >= 0 (else the chain ends FAILED, SG_E_EXEC_DURATION) */
    const sg_state *state;  /* the state the action ended in, or NULL (the plan's values stay) */
} sg_step_report;

/* Bytes for chains of at most max_actions actions and max_ids ids (free ones included) refined
 * with options o (mode, max_actions, population, max_depth size the workspace); 0 if out of range. */
size_t sg_exec_size(size_t max_actions, size_t max_ids, const sg_refine_options *o);

/* Lays the executive out in mem (aligned to SG_ALIGN, at least sg_exec_size() bytes). */
sg_status sg_exec_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids,
                       const sg_refine_options *o, sg_executive **out);

/* Starts a chain (validated first: every action needs its model): remembers the free ranges,
 * refines from step 0 and makes it ready. o->first_action is ignored; o->x0, if not NULL, is a
 * start point of n_free values (the chain's decision vector): the warm start of step 0's
 * refinement, and with SG_STRATEGY_DEFAULT the values used at every step, in place of the
 * default rules (SG_E_NONFINITE_INPUT if one is not finite; an executed oracle runs a chain so
 * at candidate values, with the measured state bound as always). The previous
 * chain, if any, is forgotten. Errors: SG_E_CAPACITY (more actions or ids than sized for),
 * SG_E_WORKSPACE (options that need a larger workspace than sized for), the chain's and the
 * options' own codes. A refinement that fails is not an error of this call: the chain ends
 * FAILED with its code (sg_exec_get_summary). */
sg_status sg_exec_start(sg_executive *ex, sg_chain *chain, const sg_refine_options *o);

sg_exec_phase sg_exec_phase_of(const sg_executive *ex);

/* The step that is ready: its record and index. SG_E_EXEC_PHASE unless READY. */
sg_status sg_exec_current(const sg_executive *ex, sg_exec_step *step, uint32_t *index);

/* The final status of the current step (sg_exec_report above). SG_E_EXEC_PHASE unless READY,
 * SG_E_EXEC_STEP for another step, SG_E_NULL. Data the executive cannot use ends the chain
 * FAILED with a code and still returns SG_OK: a negative or non-finite duration
 * (SG_E_EXEC_DURATION), durations that add up to a non-finite total (SG_E_EXEC_NONFINITE_SUM),
 * a non-finite measured value (SG_E_EXEC_STATE), a failed refinement (its code). */
sg_status sg_exec_report(sg_executive *ex, const sg_step_report *report);

/* Ends a READY chain from outside: end is SG_EXEC_TIMEOUT or SG_EXEC_ABORTED (else
 * SG_E_ARGUMENT); the current step is the failed step. SG_E_EXEC_PHASE unless READY. */
sg_status sg_exec_abort(sg_executive *ex, sg_exec_end end, sg_status code);

/* The chain so far (also while READY: end is SG_EXEC_NOT_ENDED). SG_E_EXEC_PHASE when IDLE. */
sg_status sg_exec_get_summary(const sg_executive *ex, sg_exec_summary *summary);

/* The record of any step (SG_E_ARGUMENT beyond the chain, SG_E_EXEC_PHASE when IDLE). */
sg_status sg_exec_step_info(const sg_executive *ex, size_t step, sg_exec_step *out);

/* The chain being executed (NULL when IDLE), e.g. to inspect what is bound now. */
const sg_chain *sg_exec_chain(const sg_executive *ex);

#ifdef __cplusplus
}
#endif
#endif
