/* make bench-executive: the time of one executive step (sg_exec_report of a succeeded step:
 * binding the measured state, then re-refining the rest of the chain) on real chains with the
 * committed models, at the default budget (sg_refine_defaults). The chains are the ones the
 * planner makes for episode 0 of seed 0 (subgoal.run.scenarios.build, harness/subgoal/planning/
 * instantiate.py):
 *   soccer   approachBall (goto_pose) + dribbleBall (dribble_ball), the approach's goal heading
 *            and speed free;
 *   kitchen1 goToPose (goto_pose_arm), grip, goToPose, put: the table distances d as affine goal
 *            x / y, the lateral positions s, the arm postures while driving free.
 * The measured state after each step is the plan's (the next step's bound start values, else
 * the step's goal values) plus small noise from a fixed seed.
 * Warm vs cold (issue 12): the same runs again with SG_REFINE_FLAG_COLD_START (every later step
 * refined from the default values instead of the previous solution), with the same noise, side
 * by side: evaluations, refinement time per step, and how often the chosen values differ.
 * The deadline's clock: sg_refine with a clock_gettime callback and a deadline never reached
 * against the same call without, per evaluation.
 * Usage: bench_executive MODELS_DIR OUT.json */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "subgoal/subgoal.h"

#define RUNS 300
#define MAX_SAMPLES (RUNS * 4)

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec / 1e3;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(double *v, int n, double q)
{
    int i;
    qsort(v, (size_t)n, sizeof *v, cmp);
    i = (int)ceil(q * n) - 1;
    return v[i < 0 ? 0 : (i >= n ? n - 1 : i)];
}

/* xorshift: noise from a fixed seed, no rand() */
static unsigned long long g_seed = 0x9E3779B97F4A7C15ull;
static double noise(double scale)
{
    g_seed ^= g_seed << 13;
    g_seed ^= g_seed >> 7;
    g_seed ^= g_seed << 17;
    return scale * (2.0 * (double)(g_seed >> 11) / 9007199254740992.0 - 1.0);
}

static unsigned char g_tables[5][65536];
static sg_model g_models[5];
enum { M_GOTO, M_DRIBBLE, M_GPA, M_GRIP, M_PUT };
static const char *const k_files[5] = {"soccer-goto_pose.sgmt", "soccer-dribble_ball.sgmt",
                                       "kitchen-goto_pose_arm.sgmt", "kitchen-grip.sgmt",
                                       "kitchen-put.sgmt"};

static int load_models(const char *dir)
{
    int i;
    for (i = 0; i < 5; ++i) {
        char path[1024];
        FILE *f;
        size_t n;
        sg_status st;
        snprintf(path, sizeof path, "%s/%s", dir, k_files[i]);
        f = fopen(path, "rb");
        if (!f) {
            fprintf(stderr, "bench_executive: cannot open %s\n", path);
            return 0;
        }
        n = fread(g_tables[i], 1, sizeof g_tables[i], f);
        fclose(f);
        if ((st = sg_model_view(g_tables[i], n, &g_models[i])) != SG_OK) {
            fprintf(stderr, "bench_executive: %s: %s\n", path, sg_strerror(st));
            return 0;
        }
    }
    return 1;
}

static double g_chain_mem[8192];
static char g_warm_cold_json[2048];
static int g_warm_cold_json_len;
static double g_exec_mem[1 << 16];

typedef struct ref3 {
    int32_t id;
    double scale, offset;
} ref3;

static int add(sg_chain *c, const sg_action_type *t, const sg_model *m, const ref3 *r)
{
    sg_param_ref refs[SG_MAX_PARAMS];
    uint32_t j;
    for (j = 0; j < t->n_params; ++j) {
        refs[j].id = r[j].id;
        refs[j].scale = r[j].scale;
        refs[j].offset = r[j].offset;
    }
    return sg_chain_add_action_refs(c, t, m, refs, t->n_params) == SG_OK;
}

/* soccer, episode 0 of seed 0 */
static sg_chain *soccer_chain(void)
{
    sg_chain *c = NULL;
    static const ref3 a0[8] = {{1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {4, 1, 0},
                               {11, 1, 0}, {12, 1, 0}, {13, 1, 0}, {14, 1, 0}};
    static const ref3 a1[8] = {{11, 1, 0}, {12, 1, 0}, {13, 1, 0}, {14, 1, 0},
                               {21, 1, 0}, {22, 1, 0}, {23, 1, 0}, {24, 1, 0}};
    int ok;
    if (sg_chain_init(g_chain_mem, sizeof g_chain_mem, 16, 64, &c) != SG_OK)
        return NULL;
    ok = sg_chain_bind(c, 1, 1.2227543731249737) == SG_OK &&
         sg_chain_bind(c, 2, 3.348417217761379) == SG_OK &&
         sg_chain_bind(c, 3, -2.471621303512495) == SG_OK && sg_chain_bind(c, 4, 0.0) == SG_OK &&
         sg_chain_bind(c, 11, 2.490314584713995) == SG_OK &&
         sg_chain_bind(c, 12, -0.7246830263911384) == SG_OK &&
         sg_chain_set_free(c, 13, -SG_PI, SG_PI, 1) == SG_OK &&
         sg_chain_set_free(c, 14, 0.0, 0.3, 0) == SG_OK && sg_chain_bind(c, 21, 4.5) == SG_OK &&
         sg_chain_bind(c, 22, 0.0) == SG_OK && sg_chain_bind(c, 23, 0.0) == SG_OK &&
         sg_chain_bind(c, 24, 0.0) == SG_OK &&
         add(c, &sg_type_goto_pose, &g_models[M_GOTO], a0) &&
         add(c, &sg_type_dribble_ball, &g_models[M_DRIBBLE], a1);
    return ok ? c : NULL;
}

/* kitchen1, episode 0 of seed 0: table A's edge at x = 1.5246 (goal x = edge - d), table B's at
 * y = 2.1 (goal y = 2.1 - d2), the cup at (1.6746, -0.1673), its spot at (2.25, 0.2644) */
static sg_chain *kitchen_chain(void)
{
    sg_chain *c = NULL;
    static const ref3 g0[12] = {{1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {4, 1, 0},
                                {17, -1, 1.5245647883722997}, {18, 1, 0}, {13, 1, 0}, {14, 1, 0},
                                {5, 1, 0}, {6, 1, 0}, {15, 1, 0}, {16, 1, 0}};
    static const ref3 g1[7] = {{17, -1, 1.5245647883722997}, {18, 1, 0}, {13, 1, 0}, {29, 1, 0},
                               {28, 1, 0}, {15, 1, 0}, {16, 1, 0}};
    static const ref3 g2[12] = {{17, -1, 1.5245647883722997}, {18, 1, 0}, {13, 1, 0}, {14, 1, 0},
                                {38, 1, 0}, {37, -1, 2.1}, {33, 1, 0}, {34, 1, 0},
                                {25, 1, 0}, {26, 1, 0}, {35, 1, 0}, {36, 1, 0}};
    static const ref3 g3[7] = {{38, 1, 0}, {37, -1, 2.1}, {33, 1, 0}, {49, 1, 0},
                               {48, 1, 0}, {35, 1, 0}, {36, 1, 0}};
    int ok;
    if (sg_chain_init(g_chain_mem, sizeof g_chain_mem, 16, 64, &c) != SG_OK)
        return NULL;
    ok = sg_chain_bind(c, 1, -0.5) == SG_OK && sg_chain_bind(c, 2, -0.12732960746658717) == SG_OK &&
         sg_chain_bind(c, 3, 0.0) == SG_OK && sg_chain_bind(c, 4, 0.0) == SG_OK &&
         sg_chain_bind(c, 5, 1.2) == SG_OK && sg_chain_bind(c, 6, -2.4) == SG_OK &&
         sg_chain_bind(c, 13, 0.0) == SG_OK && sg_chain_bind(c, 14, 0.0) == SG_OK &&
         sg_chain_set_free(c, 15, -1.5, 1.5, 0) == SG_OK &&
         sg_chain_set_free(c, 16, -2.6, 0.0, 0) == SG_OK &&
         sg_chain_set_free(c, 17, 0.43, 0.77, 0) == SG_OK &&
         sg_chain_set_free(c, 18, -0.4173351481701375, 0.0826648518298625, 0) == SG_OK &&
         sg_chain_bind(c, 25, 0.8810213260093972) == SG_OK &&
         sg_chain_bind(c, 26, -1.910633236249019) == SG_OK &&
         sg_chain_bind(c, 28, -0.1673351481701375) == SG_OK &&
         sg_chain_bind(c, 29, 1.6745647883722996) == SG_OK &&
         sg_chain_bind(c, 33, 1.5707963267948966) == SG_OK && sg_chain_bind(c, 34, 0.0) == SG_OK &&
         sg_chain_set_free(c, 35, -1.5, 1.5, 0) == SG_OK &&
         sg_chain_set_free(c, 36, -1.987410615854821, 0.0, 0) == SG_OK &&
         sg_chain_set_free(c, 37, 0.43, 0.77, 0) == SG_OK &&
         sg_chain_set_free(c, 38, 0.014350275491645581, 0.5143502754916456, 0) == SG_OK &&
         sg_chain_bind(c, 45, 0.8810213260093972) == SG_OK &&
         sg_chain_bind(c, 46, -1.910633236249019) == SG_OK &&
         sg_chain_bind(c, 48, 2.25) == SG_OK && sg_chain_bind(c, 49, 0.2643502754916456) == SG_OK &&
         add(c, &sg_type_goto_pose_arm, &g_models[M_GPA], g0) &&
         add(c, &sg_type_grip, &g_models[M_GRIP], g1) &&
         add(c, &sg_type_goto_pose_arm, &g_models[M_GPA], g2) &&
         add(c, &sg_type_put, &g_models[M_PUT], g3);
    return ok ? c : NULL;
}

/* The plan's state after step k: the next step's bound start values, else step k's goal
 * values, else its start values (grip and put leave the base where it is). */
static double planned(const sg_chain *c, const sg_exec_step *s, uint32_t k, sg_var v)
{
    const sg_action_type *next = sg_chain_action_type(c, k + 1u);
    int j;
    if (next && (j = sg_action_type_find_param(next, SG_ROLE_START, v)) >= 0) {
        sg_param_ref ref;
        int fi = 0, is_free = 1;
        double val = 0.0;
        if (sg_chain_action_ref(c, k + 1u, (size_t)j, &ref, &fi) == SG_OK &&
            sg_chain_id_info(c, ref.id, &is_free, &val) == SG_OK && !is_free)
            return ref.scale * val + ref.offset;
    }
    if ((j = sg_action_type_find_param(s->type, SG_ROLE_GOAL, v)) >= 0)
        return s->params[j];
    if ((j = sg_action_type_find_param(s->type, SG_ROLE_START, v)) >= 0)
        return s->params[j];
    return 0.0;
}

typedef struct result {
    double step_us[MAX_SAMPLES], start_us[RUNS], refining_us[MAX_SAMPLES];
    int n_steps, n_starts, n_refining;
    double evals, bound, clamped;
    int failed;
    /* per re-refined step, in order (for warm vs cold) */
    uint32_t step_evals[MAX_SAMPLES];
    int step_run[MAX_SAMPLES];
    sg_real step_params[MAX_SAMPLES][SG_MAX_PARAMS];
    uint32_t step_n_params[MAX_SAMPLES];
    double executed[RUNS];
} result;

static result g_res[2], g_cold[2];

static int bench(sg_chain *(*make)(void), result *out, uint32_t flags)
{
    sg_refine_options o;
    sg_executive *ex = NULL;
    int run;
    sg_refine_defaults(&o);
    o.flags = flags;
    if (sg_exec_size(16, 64, &o) > sizeof g_exec_mem ||
        sg_exec_init(g_exec_mem, sizeof g_exec_mem, 16, 64, &o, &ex) != SG_OK)
        return 0;
    memset(out, 0, sizeof *out);
    for (run = 0; run < RUNS; ++run) {
        sg_chain *c = make();
        double t0;
        sg_exec_summary sum;
        if (!c)
            return 0;
        t0 = now_us();
        if (sg_exec_start(ex, c, &o) != SG_OK)
            return 0;
        out->start_us[out->n_starts++] = now_us() - t0;
        while (sg_exec_phase_of(ex) == SG_EXEC_READY) {
            sg_exec_step s, next;
            sg_step_report r;
            sg_state m;
            uint32_t k;
            int v;
            if (sg_exec_current(ex, &s, &k) != SG_OK)
                return 0;
            memset(&m, 0, sizeof m);
            m.valid = SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) |
                      SG_STATE_BIT(SG_VAR_PHI) | SG_STATE_BIT(SG_VAR_V);
            if (make == kitchen_chain)
                m.valid |= SG_STATE_BIT(SG_VAR_Q1) | SG_STATE_BIT(SG_VAR_Q2) |
                           SG_STATE_BIT(SG_VAR_DQ1) | SG_STATE_BIT(SG_VAR_DQ2);
            for (v = 1; v < SG_STATE_VAR_END; ++v) {
                double scale = v <= SG_VAR_Y ? 0.02 : v == SG_VAR_PHI ? 0.02 : 0.01;
                m.value[v] = planned(c, &s, k, (sg_var)v) + noise(scale);
            }
            m.value[SG_VAR_DQ1] = noise(0.01);
            m.value[SG_VAR_DQ2] = noise(0.01);
            r.step = k;
            r.succeeded = 1;
            r.duration = s.predicted > 0.0 ? s.predicted : 0.0;
            r.state = &m;
            t0 = now_us();
            if (sg_exec_report(ex, &r) != SG_OK)
                return 0;
            if (sg_exec_phase_of(ex) == SG_EXEC_READY) { /* a re-refined next step */
                double us = now_us() - t0;
                out->step_us[out->n_steps++] = us;
                if (sg_exec_current(ex, &next, &k) != SG_OK)
                    return 0;
                out->step_evals[out->n_steps - 1] = next.evaluations;
                out->step_run[out->n_steps - 1] = run;
                out->step_n_params[out->n_steps - 1] = next.n_params;
                memcpy(out->step_params[out->n_steps - 1], next.params, sizeof next.params);
                out->evals += next.evaluations;
                if (next.evaluations > 0u) /* the rest had free parameters left */
                    out->refining_us[out->n_refining++] = us;
            }
        }
        if (sg_exec_get_summary(ex, &sum) != SG_OK)
            return 0;
        if (sum.end != SG_EXEC_SUCCEEDED) {
            fprintf(stderr, "bench_executive: a chain ended %d (%s at step %d)\n", (int)sum.end,
                    sg_status_name(sum.code), (int)sum.failed_step);
            ++out->failed;
        }
        out->bound += sum.n_bound;
        out->clamped += sum.n_clamped;
        out->executed[run] = sum.executed_total;
    }
    return 1;
}

/* Warm vs cold over the same runs: evaluations of the re-refined steps (both ways, summed),
 * their refinement times, steps whose values differ, runs with any such step, and the largest
 * relative difference of a run's executed total (the durations reported are the predictions). */
typedef struct warm_cold {
    double evals_warm, evals_cold, us_warm[2 * MAX_SAMPLES], us_cold[2 * MAX_SAMPLES];
    int n_us, steps, steps_differ, runs_differ, runs;
    double total_rel_max, total_rel_mean;
} warm_cold;

static void compare(const result *w, const result *c, warm_cold *wc)
{
    int i, run, last = -1;
    static int run_differs[RUNS];
    memset(run_differs, 0, sizeof run_differs);
    for (i = 0; i < w->n_steps && i < c->n_steps; ++i) {
        int differ = w->step_n_params[i] != c->step_n_params[i] ||
                     memcmp(w->step_params[i], c->step_params[i],
                            w->step_n_params[i] * sizeof(sg_real)) != 0;
        if (w->step_evals[i] > 0u || c->step_evals[i] > 0u) { /* something was refined */
            wc->evals_warm += w->step_evals[i];
            wc->evals_cold += c->step_evals[i];
            wc->us_warm[wc->n_us] = w->step_us[i];
            wc->us_cold[wc->n_us++] = c->step_us[i];
        }
        ++wc->steps;
        wc->steps_differ += differ;
        if (differ && w->step_run[i] != last)
            run_differs[w->step_run[i]] = 1;
    }
    for (run = 0; run < RUNS; ++run) {
        double rel = fabs(w->executed[run] - c->executed[run]) / fabs(c->executed[run]);
        wc->runs_differ += run_differs[run];
        wc->total_rel_max = rel > wc->total_rel_max ? rel : wc->total_rel_max;
        wc->total_rel_mean += rel / (2.0 * RUNS);
        ++wc->runs;
    }
}

static uint64_t clock_ns(void *user)
{
    struct timespec ts;
    (void)user;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

/* ns per evaluation that the deadline's clock adds: the kitchen chain refined REPEATS times
 * in turns with and without a clock (deadline never reached), medians. */
static double g_ws[1 << 15];
static double clock_cost_ns(double *us_plain)
{
    enum { REPEATS = 301 };
    static double with[REPEATS], without[REPEATS];
    sg_refine_options o;
    sg_refine_result r;
    sg_real x[64];
    sg_chain *c = kitchen_chain();
    uint32_t evals = 0;
    int i, pass;
    if (!c)
        return -1.0;
    for (i = 0; i < REPEATS; ++i)
        for (pass = 0; pass < 2; ++pass) {
            double t0;
            sg_refine_defaults(&o);
            o.max_actions = 16;
            if (pass) {
                o.clock = clock_ns;
                o.deadline = 1000000000000ull;
            }
            memset(&r, 0, sizeof r);
            r.x = x;
            r.n_x = 64;
            t0 = now_us();
            if (sg_refine(c, &o, g_ws, sizeof g_ws, &r) != SG_OK)
                return -1.0;
            (pass ? with : without)[i] = now_us() - t0;
            evals = r.evaluations;
        }
    *us_plain = quantile(without, REPEATS, 0.5);
    return 1e3 * (quantile(with, REPEATS, 0.5) - *us_plain) / (evals > 0u ? evals : 1u);
}

int main(int argc, char **argv)
{
    static double all[2 * MAX_SAMPLES], refining[2 * MAX_SAMPLES];
    static const char *const names[2] = {"soccer", "kitchen"};
    double p50[2], p99[2], s50[2], mean_evals[2], all50, all99, r50, r99;
    int i, n = 0, nr = 0;
    FILE *f;
    if (argc != 3) {
        fprintf(stderr, "usage: bench_executive MODELS_DIR OUT.json\n");
        return 2;
    }
    if (!load_models(argv[1]))
        return 1;
    {
        unsigned long long seed0 = g_seed, seed1;
        warm_cold wc;
        static double uw[2 * MAX_SAMPLES], uc[2 * MAX_SAMPLES];
        double clock_ns_eval, refine_us = 0.0;
        if (!bench(soccer_chain, &g_res[0], 0u) || !bench(kitchen_chain, &g_res[1], 0u)) {
            fprintf(stderr, "bench_executive: a chain did not build or run\n");
            return 1;
        }
        seed1 = g_seed;
        g_seed = seed0; /* the same noise, run by run */
        if (!bench(soccer_chain, &g_cold[0], SG_REFINE_FLAG_COLD_START) ||
            !bench(kitchen_chain, &g_cold[1], SG_REFINE_FLAG_COLD_START)) {
            fprintf(stderr, "bench_executive: a cold chain did not build or run\n");
            return 1;
        }
        g_seed = seed1;
        memset(&wc, 0, sizeof wc);
        compare(&g_res[0], &g_cold[0], &wc);
        compare(&g_res[1], &g_cold[1], &wc);
        memcpy(uw, wc.us_warm, (size_t)wc.n_us * sizeof uw[0]);
        memcpy(uc, wc.us_cold, (size_t)wc.n_us * sizeof uc[0]);
        clock_ns_eval = clock_cost_ns(&refine_us);
        g_warm_cold_json_len = snprintf(
            g_warm_cold_json, sizeof g_warm_cold_json,
            " \"exec_warm_start_evals_ratio\": %.4f,\n"
            " \"exec_refine_us_p50_warm\": %.1f, \"exec_refine_us_p99_warm\": %.1f,\n"
            " \"exec_refine_us_p50_cold\": %.1f, \"exec_refine_us_p99_cold\": %.1f,\n"
            " \"exec_evals_per_step_warm\": %.1f, \"exec_evals_per_step_cold\": %.1f,\n"
            " \"exec_warm_cold_steps_differ\": %.4f, \"exec_warm_cold_runs_differ\": %.4f,\n"
            " \"exec_warm_cold_total_rel_diff_mean\": %.3g,"
            " \"exec_warm_cold_total_rel_diff_max\": %.3g,\n"
            " \"refine_deadline_clock_ns_per_eval\": %.1f,\n",
            wc.evals_warm / (wc.evals_cold > 0.0 ? wc.evals_cold : 1.0),
            wc.n_us ? quantile(uw, wc.n_us, 0.5) : 0.0, wc.n_us ? quantile(uw, wc.n_us, 0.99) : 0.0,
            wc.n_us ? quantile(uc, wc.n_us, 0.5) : 0.0, wc.n_us ? quantile(uc, wc.n_us, 0.99) : 0.0,
            wc.n_us ? wc.evals_warm / wc.n_us : 0.0, wc.n_us ? wc.evals_cold / wc.n_us : 0.0,
            (double)wc.steps_differ / (wc.steps > 0 ? wc.steps : 1),
            (double)wc.runs_differ / (wc.runs > 0 ? wc.runs : 1), wc.total_rel_mean,
            wc.total_rel_max, clock_ns_eval);
        printf("warm vs cold start (%d re-refined steps of %d runs, same noise): evaluations "
               "%.0f vs %.0f (ratio %.3f), refine us p50 %.1f vs %.1f, p99 %.1f vs %.1f; values "
               "differ on %d of %d steps, %d of %d runs; executed total rel. diff mean %.3g, "
               "max %.3g\n",
               wc.n_us, wc.runs, wc.evals_warm, wc.evals_cold,
               wc.evals_warm / (wc.evals_cold > 0.0 ? wc.evals_cold : 1.0),
               quantile(uw, wc.n_us, 0.5), quantile(uc, wc.n_us, 0.5), quantile(uw, wc.n_us, 0.99),
               quantile(uc, wc.n_us, 0.99), wc.steps_differ, wc.steps, wc.runs_differ, wc.runs,
               wc.total_rel_mean, wc.total_rel_max);
        printf("deadline clock (clock_gettime callback): %.1f ns per evaluation (kitchen "
               "refinement %.1f us without)\n", clock_ns_eval, refine_us);
    }
    for (i = 0; i < 2; ++i) {
        result *r = &g_res[i];
        memcpy(all + n, r->step_us, (size_t)r->n_steps * sizeof all[0]);
        n += r->n_steps;
        memcpy(refining + nr, r->refining_us, (size_t)r->n_refining * sizeof refining[0]);
        nr += r->n_refining;
        mean_evals[i] = r->evals / r->n_steps;
        p50[i] = quantile(r->step_us, r->n_steps, 0.50);
        p99[i] = quantile(r->step_us, r->n_steps, 0.99);
        s50[i] = quantile(r->start_us, r->n_starts, 0.50);
    }
    all50 = quantile(all, n, 0.50);
    all99 = quantile(all, n, 0.99);
    r50 = nr > 0 ? quantile(refining, nr, 0.50) : 0.0;
    r99 = nr > 0 ? quantile(refining, nr, 0.99) : 0.0;
    printf("bench_executive: one executive step (bind + re-refine), default budget, %d runs\n",
           RUNS);
    printf("  %-8s %6s %10s %10s %12s %10s %8s\n", "chain", "steps", "p50 us", "p99 us",
           "start p50 us", "evals", "failed");
    for (i = 0; i < 2; ++i)
        printf("  %-8s %6d %10.1f %10.1f %12.1f %10.1f %8d\n", names[i], g_res[i].n_steps, p50[i],
               p99[i], s50[i], mean_evals[i], g_res[i].failed);
    printf("  %-8s %6d %10.1f %10.1f\n", "all", n, all50, all99);
    printf("  %-8s %6d %10.1f %10.1f   (steps whose rest still had free parameters)\n",
           "refining", nr, r50, r99);
    f = fopen(argv[2], "w");
    if (!f)
        return 1;
    fprintf(f,
            "{\n%.*s"
            " \"exec_step_us_p50\": %.1f, \"exec_step_us_p99\": %.1f,\n"
            " \"exec_step_us_p50_soccer\": %.1f, \"exec_step_us_p99_soccer\": %.1f,\n"
            " \"exec_step_us_p50_kitchen\": %.1f, \"exec_step_us_p99_kitchen\": %.1f,\n"
            " \"exec_start_us_p50_soccer\": %.1f, \"exec_start_us_p50_kitchen\": %.1f,\n"
            " \"exec_step_us_p50_refining\": %.1f, \"exec_step_us_p99_refining\": %.1f,\n"
            " \"_notes\": {\"exec_step_us_p50\": \"median us of one sg_exec_report of a succeeded "
            "step (bind the measured state, re-refine the rest), soccer and kitchen1 chains with "
            "the committed models, default budget\",\n"
            "  \"exec_step_us_p99\": \"99th percentile of the same (issue 11)\",\n"
            "  \"exec_warm_start_evals_ratio\": \"evaluations of the re-refined steps, warm "
            "start (the previous solution) over cold (SG_REFINE_FLAG_COLD_START), same runs and "
            "noise (issue 12)\",\n"
            "  \"exec_refine_us_p50_warm\": \"median us of a re-refined step (bind + refine) "
            "warm; _cold the same cold; p99 both\",\n"
            "  \"exec_warm_cold_steps_differ\": \"share of steps whose values differ bit for bit "
            "between warm and cold (runs_differ: share of runs with such a step; "
            "total_rel_diff: relative difference of a run's executed total)\",\n"
            "  \"refine_deadline_clock_ns_per_eval\": \"ns per evaluation a clock_gettime "
            "deadline clock adds (kitchen chain, median of 301 calls each way)\",\n"
            "  \"exec_step_us_p50_refining\": \"median over the steps whose re-refinement had "
            "free parameters (the others only bind: under 2 us)\",\n"
            "  \"exec_step_us_p50_soccer\": \"approachBall + dribbleBall, goal heading and speed "
            "free (%d steps)\",\n"
            "  \"exec_step_us_p50_kitchen\": \"goToPose, grip, goToPose, put (%d steps)\",\n"
            "  \"exec_start_us_p50_soccer\": \"median us of sg_exec_start (the first "
            "refinement)\"}}\n",
            g_warm_cold_json_len, g_warm_cold_json, all50, all99, p50[0], p99[0], p50[1], p99[1],
            s50[0], s50[1], r50, r99,
            g_res[0].n_steps,
            g_res[1].n_steps);
    fclose(f);
    return g_res[0].failed + g_res[1].failed == 0 ? 0 : 1;
}
