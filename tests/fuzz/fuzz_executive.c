/* libFuzzer target on the executive's step function (issue 11): fixed small chains of real
 * built-in types (soccer: goto_pose, dribble_ball, goto_pose; kitchen: goto_pose_arm, grip,
 * goto_pose_arm, put with affine table distances) with small in-memory models, driven by a
 * sequence of reports read from the input: the step (usually the current one), succeeded,
 * the duration, and the measured state (valid bits, values near the plan or raw bit patterns:
 * NaN, inf, 1e308, huge angles), plus aborts. A chain that ends is started again while input
 * is left. After every call:
 *   - the call returns what the header promises (SG_OK, or SG_E_EXEC_STEP with nothing
 *     changed, or SG_E_EXEC_PHASE when not READY);
 *   - the phase moves READY -> READY (the next step) or READY -> DONE, never back;
 *   - the summary's totals are finite, executed_total is the sum of the recorded durations,
 *     steps_done / failed_step / end / code agree with the step records;
 *   - every step record is consistent (status by position, finite parameters and predictions,
 *     n_params of its type); every id that was free when the chain started and is bound now
 *     lies in its original free range; counters add up;
 *   - the action request of a READY step and the chain result (any phase) pass their message
 *     checks and encode.
 * The whole input is run twice (fresh memory, garbage-filled the second time) and both runs
 * must give the same records bit for bit (determinism). Each call's time is bounded by the
 * refinement budget; libFuzzer's -timeout catches anything unbounded. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "subgoal/messages.h"
#include "subgoal/subgoal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_ACTIONS 8u
#define MAX_IDS 64u
#define MAX_REPORTS 48
#define CHECK(c)                                                                               \
    do {                                                                                       \
        if (!(c))                                                                              \
            __builtin_trap();                                                                  \
    } while (0)

/* --- models ------------------------------------------------------------------------------ */

static void put_u16(unsigned char *p, unsigned v) { p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8); }
static void put_u32(unsigned char *p, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i)
        p[i] = (unsigned char)(v >> (8 * i));
}
static void put_f64(unsigned char *p, double d)
{
    uint64_t u;
    int i;
    memcpy(&u, &d, 8);
    for (i = 0; i < 8; ++i)
        p[i] = (unsigned char)(u >> (8 * i));
}

/* A two-leaf tree on feature 0 (<= thr) with the given coefficient rows, clamp [0, 10]. */
static size_t two_leaf(unsigned char *t, uint32_t nf, double thr, const double *c0,
                       const double *c1)
{
    size_t size = 64u + 16u * nf + 24u * 3u + 8u * 2u * (nf + 1u), i;
    unsigned char *p;
    memset(t, 0, size);
    memcpy(t, "SGMT", 4);
    put_u16(t + 4, 1);
    put_u16(t + 6, SG_MODEL_FLAG_CLAMP);
    put_u32(t + 8, (uint32_t)size);
    put_u32(t + 16, nf);
    put_u32(t + 20, 3);
    put_u32(t + 24, 2);
    put_u32(t + 28, 2u * (nf + 1u));
    p = t + 64;
    for (i = 0; i < nf; ++i, p += 16) {
        put_f64(p, 0.0);
        put_f64(p + 8, 10.0);
    }
    put_u32(p, 0);
    put_u32(p + 4, 1);
    put_u32(p + 8, 2);
    put_f64(p + 16, thr);
    p += 24;
    put_u32(p, 0xFFFFFFFFu);
    put_u32(p + 4, 0);
    p += 24;
    put_u32(p, 0xFFFFFFFFu);
    put_u32(p + 4, 1);
    p += 24;
    for (i = 0; i <= nf; ++i, p += 8)
        put_f64(p, c0[i]);
    for (i = 0; i <= nf; ++i, p += 8)
        put_f64(p, c1[i]);
    put_u32(t + 12, sg_crc32(t + 16, size - 16));
    return size;
}

static unsigned char g_t5[512], g_t7[512], g_t3[512];
static sg_model g_m5, g_m7, g_m3;

static void make_models(void)
{
    static const double a5[6] = {1.0, 0.5, 0.2, 0.1, 0.3, 0.4};
    static const double b5[6] = {0.5, 0.8, 0.3, -0.05, 0.1, 0.6};
    static const double a7[8] = {1.0, 0.4, 0.2, 0.1, 0.2, 0.3, 0.5, 0.5};
    static const double b7[8] = {0.2, 0.7, 0.1, 0.0, 0.1, 0.2, 0.8, 0.3};
    static const double a3[4] = {2.0, 0.6, 0.4, 1.0};
    static const double b3[4] = {1.0, 0.9, 0.7, 2.5};
    CHECK(sg_model_view(g_t5, two_leaf(g_t5, 5, 2.0, a5, b5), &g_m5) == SG_OK);
    CHECK(sg_model_view(g_t7, two_leaf(g_t7, 7, 1.5, a7, b7), &g_m7) == SG_OK);
    CHECK(sg_model_view(g_t3, two_leaf(g_t3, 3, 0.8, a3, b3), &g_m3) == SG_OK);
}

/* --- chains -------------------------------------------------------------------------------- */

static void refs_of(sg_param_ref *r, const int32_t *ids, size_t n)
{
    size_t j;
    for (j = 0; j < n; ++j) {
        r[j].id = ids[j];
        r[j].scale = 1.0;
        r[j].offset = 0.0;
    }
}

static int soccer(sg_chain *c, double phig_lo, double phig_hi)
{
    const int32_t a0[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    const int32_t a1[8] = {11, 12, 13, 14, 21, 22, 23, 24};
    const int32_t a2[8] = {21, 22, 23, 24, 31, 32, 33, 34};
    int ok = 1;
    ok &= sg_chain_bind(c, 1, 0.0) == SG_OK && sg_chain_bind(c, 2, 1.0) == SG_OK;
    ok &= sg_chain_bind(c, 3, 0.0) == SG_OK && sg_chain_bind(c, 4, 0.0) == SG_OK;
    ok &= sg_chain_bind(c, 11, 3.0) == SG_OK && sg_chain_bind(c, 12, 1.0) == SG_OK;
    ok &= sg_chain_set_free(c, 13, phig_lo, phig_hi, 1) == SG_OK;
    ok &= sg_chain_set_free(c, 14, 0.0, 2.0, 0) == SG_OK;
    ok &= sg_chain_bind(c, 21, 1.0) == SG_OK && sg_chain_bind(c, 22, 3.0) == SG_OK;
    ok &= sg_chain_set_free(c, 23, -SG_PI, SG_PI, 1) == SG_OK;
    ok &= sg_chain_set_free(c, 24, 0.0, 0.3, 0) == SG_OK;
    ok &= sg_chain_bind(c, 31, 4.0) == SG_OK && sg_chain_bind(c, 32, 0.0) == SG_OK;
    ok &= sg_chain_bind(c, 33, 0.0) == SG_OK && sg_chain_bind(c, 34, 0.0) == SG_OK;
    ok &= sg_chain_add_action(c, &sg_type_goto_pose, &g_m5, a0, 8) == SG_OK;
    ok &= sg_chain_add_action(c, &sg_type_dribble_ball, &g_m5, a1, 8) == SG_OK;
    ok &= sg_chain_add_action(c, &sg_type_goto_pose, &g_m5, a2, 8) == SG_OK;
    return ok;
}

/* grip at a table whose edge is x = 2 (the base faces +x at x = 2 - d), put at a table whose
 * edge is x = -1 (the base faces -x at x = -1 + d2); arm postures free while driving. */
static int kitchen(sg_chain *c)
{
    const int32_t g0[12] = {1, 2, 3, 4, 60, 12, 13, 14, 5, 6, 15, 16};
    const int32_t g1[7] = {60, 12, 13, 70, 71, 15, 16};
    const int32_t g2[12] = {60, 12, 13, 14, 61, 22, 23, 24, 25, 26, 35, 36};
    const int32_t g3[7] = {61, 22, 23, 72, 73, 35, 36};
    sg_param_ref r[12];
    int ok = 1;
    ok &= sg_chain_bind(c, 1, 0.0) == SG_OK && sg_chain_bind(c, 2, 0.0) == SG_OK;
    ok &= sg_chain_bind(c, 3, 0.0) == SG_OK && sg_chain_bind(c, 4, 0.0) == SG_OK;
    ok &= sg_chain_bind(c, 5, 1.2) == SG_OK && sg_chain_bind(c, 6, -2.4) == SG_OK;
    ok &= sg_chain_set_free(c, 60, 0.43, 0.77, 0) == SG_OK;
    ok &= sg_chain_set_free(c, 12, -0.3, 0.3, 0) == SG_OK;
    ok &= sg_chain_bind(c, 13, 0.0) == SG_OK && sg_chain_bind(c, 14, 0.0) == SG_OK;
    ok &= sg_chain_set_free(c, 15, -1.5, 1.5, 0) == SG_OK;
    ok &= sg_chain_set_free(c, 16, -2.6, 0.0, 0) == SG_OK;
    ok &= sg_chain_bind(c, 70, 2.2) == SG_OK && sg_chain_bind(c, 71, 0.1) == SG_OK;
    ok &= sg_chain_bind(c, 25, 0.1) == SG_OK && sg_chain_bind(c, 26, -1.5) == SG_OK;
    ok &= sg_chain_set_free(c, 61, 0.43, 0.77, 0) == SG_OK;
    ok &= sg_chain_set_free(c, 22, -0.3, 0.3, 0) == SG_OK;
    ok &= sg_chain_bind(c, 23, SG_PI) == SG_OK && sg_chain_bind(c, 24, 0.0) == SG_OK;
    ok &= sg_chain_set_free(c, 35, -1.5, 1.5, 0) == SG_OK;
    ok &= sg_chain_set_free(c, 36, -2.6, 0.0, 0) == SG_OK;
    ok &= sg_chain_bind(c, 72, -1.2) == SG_OK && sg_chain_bind(c, 73, 0.0) == SG_OK;
    refs_of(r, g0, 12);
    r[4].scale = -1.0;
    r[4].offset = 2.0;
    ok &= sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, &g_m7, r, 12) == SG_OK;
    refs_of(r, g1, 7);
    r[0].scale = -1.0;
    r[0].offset = 2.0;
    ok &= sg_chain_add_action_refs(c, &sg_type_grip, &g_m3, r, 7) == SG_OK;
    refs_of(r, g2, 12);
    r[0].scale = -1.0;
    r[0].offset = 2.0;
    r[4].scale = 1.0;
    r[4].offset = -1.0;
    ok &= sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, &g_m7, r, 12) == SG_OK;
    refs_of(r, g3, 7);
    r[0].offset = -1.0;
    ok &= sg_chain_add_action_refs(c, &sg_type_put, &g_m3, r, 7) == SG_OK;
    return ok;
}

/* --- reading the input --------------------------------------------------------------------- */

typedef struct reader {
    const uint8_t *p;
    size_t n;
} reader;

static uint8_t u8(reader *r)
{
    uint8_t v = 0;
    if (r->n) {
        v = *r->p++;
        --r->n;
    }
    return v;
}

static double raw64(reader *r)
{
    uint64_t u = 0;
    double d;
    int i;
    for (i = 0; i < 8; ++i)
        u = (u << 8) | u8(r);
    memcpy(&d, &u, sizeof d);
    return d;
}

static const double k_special[16] = {0.0, -0.0, 1.0, -1.0, SG_PI, -SG_PI, 3 * SG_PI, 1e13, -1e13,
                                     1e308, -1e308, 1.7e308, 4.9e-324, 1e-9, 0.5, 2.0};

/* A value: the plan's value plus a little noise, a special value, or raw bits (NaN, inf). */
static double value(reader *r, double planned)
{
    uint8_t sel = u8(r);
    switch (sel >> 6) {
    case 0:
    case 1:
        return planned + (double)(int8_t)u8(r) / 64.0;
    case 2:
        return k_special[sel & 15u] * ((sel & 16u) ? -1.0 : 1.0);
    default:
        return raw64(r);
    }
}

/* The planned value of a state variable after the current step: its GOAL parameter, else its
 * START parameter (grip and put keep the base where it stands), else 0. */
static double planned(const sg_exec_step *s, sg_var v)
{
    int j = sg_action_type_find_param(s->type, SG_ROLE_GOAL, v);
    if (j < 0)
        j = sg_action_type_find_param(s->type, SG_ROLE_START, v);
    return j < 0 ? 0.0 : s->params[j];
}

/* --- one run --------------------------------------------------------------------------------- */

typedef struct free0 {
    int32_t id;
    double lo, hi;
} free0;

typedef struct run_out {
    sg_exec_step steps[MAX_ACTIONS];
    sg_exec_summary sum;
    uint32_t calls, chains;
} run_out;

static double g_exec_mem[1 << 15];
static double g_chain_mem[4096];
static unsigned char g_msg[SG_MSG_MAX_BYTES];

static int same_real(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static void check_records(const sg_executive *ex, const sg_chain *c, const free0 *f, size_t nf)
{
    sg_exec_summary s;
    sg_exec_step st;
    uint32_t k, cur = 0, done = 0, bound = 0, clamped = 0;
    double exec_sum = 0.0;
    sg_exec_phase ph = sg_exec_phase_of(ex);
    size_t i;
    CHECK(sg_exec_get_summary(ex, &s) == SG_OK);
    if (ph == SG_EXEC_READY)
        CHECK(sg_exec_current(ex, &st, &cur) == SG_OK && cur < s.n_steps);
    else
        CHECK(ph == SG_EXEC_DONE && sg_exec_current(ex, &st, &cur) == SG_E_EXEC_PHASE);
    CHECK(s.n_steps == sg_chain_n_actions(c));
    CHECK(isfinite(s.predicted_total) && isfinite(s.executed_total));
    CHECK(s.executed_total >= 0.0);
    for (k = 0; k < s.n_steps; ++k) {
        uint32_t j;
        CHECK(sg_exec_step_info(ex, k, &st) == SG_OK);
        CHECK(st.type == sg_chain_action_type(c, k));
        CHECK(isfinite(st.executed) && st.executed >= 0.0);
        CHECK(st.n_clamped <= st.n_bound);
        exec_sum += st.executed;
        bound += st.n_bound;
        clamped += st.n_clamped;
        if (st.status == SG_STEP_SUCCEEDED || st.status == SG_STEP_FAILED)
            ++done;
        if (st.status != SG_STEP_NOT_RUN) {
            CHECK(st.n_params == st.type->n_params);
            for (j = 0; j < st.n_params; ++j)
                CHECK(isfinite(st.params[j]));
            CHECK(isfinite(st.predicted) && isfinite(st.predicted_rest));
            CHECK(st.refine_status == SG_OK || st.refine_status == SG_E_NOT_CONVERGED);
        } else {
            CHECK(st.executed == 0.0 && st.n_bound == 0);
        }
        if (ph == SG_EXEC_READY) {
            CHECK(k < cur ? st.status == SG_STEP_SUCCEEDED
                          : k == cur ? st.status == SG_STEP_SENT : st.status == SG_STEP_NOT_RUN);
        } else {
            CHECK(st.status != SG_STEP_SENT || (int32_t)k == s.failed_step);
        }
    }
    CHECK(same_real(exec_sum, s.executed_total));
    CHECK(done == s.steps_done);
    CHECK(bound == s.n_bound && clamped == s.n_clamped);
    switch (s.end) {
    case SG_EXEC_NOT_ENDED:
        CHECK(ph == SG_EXEC_READY && s.failed_step == -1 && s.code == SG_OK);
        CHECK(s.steps_done == cur);
        break;
    case SG_EXEC_SUCCEEDED:
        CHECK(ph == SG_EXEC_DONE && s.failed_step == -1 && s.code == SG_OK);
        CHECK(s.steps_done == s.n_steps);
        break;
    case SG_EXEC_FAILED:
    case SG_EXEC_TIMEOUT:
    case SG_EXEC_ABORTED:
        CHECK(ph == SG_EXEC_DONE);
        CHECK(s.failed_step >= 0 && (uint32_t)s.failed_step < s.n_steps);
        CHECK((uint32_t)s.failed_step == s.steps_done ||
              (uint32_t)s.failed_step + 1u == s.steps_done);
        break;
    default:
        CHECK(0);
    }
    /* ids free at the start that are bound now lie in their original ranges */
    for (i = 0; i < nf; ++i) {
        int is_free = 0;
        double v = 0.0;
        CHECK(sg_chain_id_info(c, f[i].id, &is_free, &v) == SG_OK);
        if (!is_free)
            CHECK(v >= f[i].lo && v <= f[i].hi);
    }
    /* the messages of the executive pass their checks */
    {
        static subgoal_action_request_t ar;
        static subgoal_chain_result_t res;
        size_t len = 0;
        if (ph == SG_EXEC_READY) {
            CHECK(sg_msg_exec_action_request(ex, 7, 2, 1700000000000000LL, &ar) == SG_OK);
            CHECK(sg_msg_encode_action_request(&ar, g_msg, sizeof g_msg, &len) == SG_OK);
        }
        CHECK(sg_msg_exec_result(ex, 7, 2, 1700000000000000LL, NULL, &res) == SG_OK);
        CHECK(sg_msg_encode_chain_result(&res, g_msg, sizeof g_msg, &len) == SG_OK);
        CHECK((res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING) == (ph == SG_EXEC_READY));
    }
}

static void run(const uint8_t *data, size_t size, unsigned char fill, run_out *out)
{
    reader rd;
    sg_refine_options o;
    sg_executive *ex = NULL;
    sg_chain *c = NULL;
    free0 f[MAX_IDS];
    size_t nf = 0, k;
    uint8_t head;
    int kitchen_chain, reports = 0;
    rd.p = data;
    rd.n = size;
    head = u8(&rd);
    kitchen_chain = head & 1u;
    sg_refine_defaults(&o);
    o.strategy = (sg_refine_strategy)((head >> 1) % 3u);
    o.mode = (head >> 3) & 1u ? SG_REFINE_GA : SG_REFINE_DEFAULT;
    o.budget = 8u + (uint32_t)u8(&rd) % 40u;
    o.seed = u8(&rd);
    o.horizon = (head >> 4) & 1u ? 0u : SG_REFINE_HORIZON_ALL;
    o.population = 8;
    o.max_actions = MAX_ACTIONS;
    memset(out, 0, sizeof *out);
    memset(g_exec_mem, fill, sizeof g_exec_mem);
    memset(g_chain_mem, fill, sizeof g_chain_mem);
    CHECK(sg_exec_size(MAX_ACTIONS, MAX_IDS, &o) <= sizeof g_exec_mem);
    CHECK(sg_exec_init(g_exec_mem, sizeof g_exec_mem, MAX_ACTIONS, MAX_IDS, &o, &ex) == SG_OK);
    CHECK(sg_chain_init(g_chain_mem, sizeof g_chain_mem, MAX_ACTIONS, MAX_IDS, &c) == SG_OK);
    while (reports < MAX_REPORTS) {
        sg_exec_phase ph = sg_exec_phase_of(ex);
        if (ph != SG_EXEC_READY) {
            /* (re)start while input is left; a chain variant from the input */
            static const double los[4] = {-SG_PI, 2.5, 1e13, -1e300}, his[4] = {SG_PI, 3.8, 1e13 + 1.0,
                                                                              -0.5e300};
            uint8_t v;
            if (rd.n == 0 && out->chains > 0)
                break;
            v = u8(&rd);
            sg_chain_clear(c);
            CHECK(kitchen_chain ? kitchen(c) : soccer(c, los[v & 3u], his[v & 3u]));
            nf = 0;
            for (k = 0; k < sg_chain_n_free(c); ++k) {
                int ang;
                CHECK(sg_chain_free_info(c, k, &f[nf].id, &f[nf].lo, &f[nf].hi, &ang) == SG_OK);
                ++nf;
            }
            CHECK(sg_exec_start(ex, c, &o) == SG_OK);
            ++out->chains;
            check_records(ex, c, f, nf);
            if (rd.n == 0)
                break;
            continue;
        }
        {
            sg_exec_step cur, after;
            sg_exec_summary before, sum2;
            sg_state m;
            sg_step_report r;
            uint32_t idx = 0, idx2 = 0;
            uint8_t flags = u8(&rd);
            uint16_t valid;
            int v;
            sg_status st;
            CHECK(sg_exec_current(ex, &cur, &idx) == SG_OK);
            CHECK(sg_exec_get_summary(ex, &before) == SG_OK);
            if ((flags & 0xE0u) == 0xE0u) { /* abort */
                CHECK(sg_exec_abort(ex, flags & 1u ? SG_EXEC_TIMEOUT : SG_EXEC_ABORTED,
                                    (sg_status)(flags & 3u)) == SG_OK);
                CHECK(sg_exec_phase_of(ex) == SG_EXEC_DONE);
                ++reports;
                ++out->calls;
                check_records(ex, c, f, nf);
                continue;
            }
            r.step = (flags & 0x80u) ? (uint32_t)(u8(&rd) % 6u) : idx;
            r.succeeded = (flags & 0x40u) ? 0 : 1;
            r.duration = (flags & 0x20u) ? value(&rd, 1.0) : 0.5 + (double)u8(&rd) / 32.0;
            valid = (uint16_t)(u8(&rd) | (u8(&rd) << 8));
            memset(&m, 0, sizeof m);
            m.valid = (flags & 0x10u) ? valid : 0x1FEu & ~(uint32_t)valid;
            for (v = 1; v < SG_STATE_VAR_END; ++v)
                m.value[v] = (flags & 0x08u) ? value(&rd, planned(&cur, (sg_var)v))
                                             : planned(&cur, (sg_var)v) +
                                                   (double)(int8_t)u8(&rd) / 256.0;
            r.state = (flags & 0x04u) ? NULL : &m;
            st = sg_exec_report(ex, &r);
            ++reports;
            ++out->calls;
            if (r.step != idx) {
                /* another step: nothing changes */
                CHECK(st == SG_E_EXEC_STEP);
                CHECK(sg_exec_phase_of(ex) == SG_EXEC_READY);
                CHECK(sg_exec_current(ex, &after, &idx2) == SG_OK && idx2 == idx);
                CHECK(memcmp(after.params, cur.params, sizeof cur.params) == 0);
                CHECK(after.status == cur.status && same_real(after.predicted, cur.predicted));
                CHECK(sg_exec_get_summary(ex, &sum2) == SG_OK);
                CHECK(sum2.steps_done == before.steps_done && sum2.end == before.end);
                CHECK(same_real(sum2.executed_total, before.executed_total));
            } else {
                CHECK(st == SG_OK);
                if (sg_exec_phase_of(ex) == SG_EXEC_READY) {
                    CHECK(sg_exec_current(ex, &after, &idx2) == SG_OK && idx2 == idx + 1u);
                    CHECK(r.succeeded && isfinite(r.duration) && r.duration >= 0.0);
                } else {
                    CHECK(sg_exec_get_summary(ex, &sum2) == SG_OK);
                    if (sum2.end == SG_EXEC_SUCCEEDED)
                        CHECK(idx + 1u == sum2.n_steps && r.succeeded);
                    if (!(isfinite(r.duration) && r.duration >= 0.0))
                        CHECK(sum2.end == SG_EXEC_FAILED && sum2.code == SG_E_EXEC_DURATION);
                }
            }
            check_records(ex, c, f, nf);
        }
    }
    /* a report in the wrong phase */
    if (sg_exec_phase_of(ex) == SG_EXEC_DONE) {
        sg_step_report r;
        r.step = 0;
        r.succeeded = 1;
        r.duration = 1.0;
        r.state = NULL;
        CHECK(sg_exec_report(ex, &r) == SG_E_EXEC_PHASE);
        CHECK(sg_exec_abort(ex, SG_EXEC_TIMEOUT, SG_OK) == SG_E_EXEC_PHASE);
    }
    for (k = 0; k < sg_chain_n_actions(c); ++k)
        CHECK(sg_exec_step_info(ex, k, &out->steps[k]) == SG_OK);
    CHECK(sg_exec_get_summary(ex, &out->sum) == SG_OK);
}

static int same_step(const sg_exec_step *a, const sg_exec_step *b)
{
    return a->type == b->type && a->status == b->status && a->n_params == b->n_params &&
           memcmp(a->params, b->params, sizeof a->params) == 0 &&
           same_real(a->predicted, b->predicted) && same_real(a->predicted_rest, b->predicted_rest) &&
           same_real(a->executed, b->executed) && a->evaluations == b->evaluations &&
           a->certified == b->certified && a->refine_status == b->refine_status &&
           a->n_bound == b->n_bound && a->n_clamped == b->n_clamped;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int ready;
    static run_out a, b;
    size_t k;
    if (!ready) {
        make_models();
        ready = 1;
    }
    run(data, size, 0x00, &a);
    run(data, size, 0xA5, &b);
    CHECK(a.calls == b.calls && a.chains == b.chains);
    CHECK(a.sum.end == b.sum.end && a.sum.code == b.sum.code &&
          a.sum.failed_step == b.sum.failed_step && a.sum.steps_done == b.sum.steps_done &&
          same_real(a.sum.predicted_total, b.sum.predicted_total) &&
          same_real(a.sum.executed_total, b.sum.executed_total) &&
          a.sum.n_bound == b.sum.n_bound && a.sum.n_clamped == b.sum.n_clamped);
    for (k = 0; k < MAX_ACTIONS; ++k)
        CHECK(same_step(&a.steps[k], &b.steps[k]));
    return 0;
}
