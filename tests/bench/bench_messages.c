/* Benchmark of the LCM message layer of libsubgoal (make bench): median time per operation of
 * decode + check of a chain request (16 reach actions, 132 ids: the largest realistic request),
 * building its chain, the action request of an executive's current step (sg_msg_exec_action_request
 * + check + encode), decoding an action status with its embedded state (wire v2) into an sg_state,
 * and the chain result of the executive (sg_msg_exec_result + check + encode): the message share
 * of the controller's loop overhead. Writes a flat JSON object to argv[1]. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "subgoal/messages.h"
#include "subgoal/subgoal.h"

#define REPS 31
#define BATCH 200

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static unsigned char g_req_bytes[SG_MSG_MAX_BYTES], g_out[SG_MSG_MAX_BYTES], g_st_bytes[1024];
static subgoal_chain_request_t g_req, g_dec;
static subgoal_chain_result_t g_res;
static double g_chain_mem[8192];
static double g_exec_mem[1 << 17];
static unsigned char g_reach_table[64 + 16 * 10 + 24 + 8 * 11];
static volatile int g_sink;

static void put_le(unsigned char *p, uint64_t v, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        p[i] = (unsigned char)(v >> (8 * i));
}

static void put_real(unsigned char *p, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    put_le(p, u, 8);
}

/* A one-leaf model over reach's 10 features: 0.5 + 0.3 * sum of the features, clamp [-10, 10]. */
static size_t reach_table(unsigned char *t)
{
    const size_t size = sizeof g_reach_table;
    unsigned char *p = t + 64;
    int i;
    memset(t, 0, size);
    memcpy(t, "SGMT", 4);
    put_le(t + 4, 1, 2);
    put_le(t + 6, SG_MODEL_FLAG_CLAMP, 2);
    put_le(t + 8, size, 4);
    put_le(t + 16, 10, 4);
    put_le(t + 20, 1, 4);
    put_le(t + 24, 1, 4);
    put_le(t + 28, 11, 4);
    memcpy(t + 32, "reach", 5);
    for (i = 0; i < 10; ++i, p += 16) {
        put_real(p, -10.0);
        put_real(p + 8, 10.0);
    }
    put_le(p, 0xFFFFFFFFu, 4);
    p += 24;
    put_real(p, 0.5);
    for (i = 1; i <= 10; ++i)
        put_real(p + 8 * i, 0.3);
    put_le(t + 12, sg_crc32(t + 16, size - 16), 4);
    return size;
}

static void reach_request(subgoal_chain_request_t *m)
{
    int k, j;
    sg_msg_init_chain_request(m);
    m->strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED;
    m->eval_budget = 1000;
    for (k = 0; k < 4; ++k) {
        m->id[m->n_ids] = k;
        m->n_ids++;
    }
    for (k = 0; k < 16; ++k) {
        int base = 10 * (k + 1), a = m->n_actions++;
        int prev = k == 0 ? 0 : base - 8;
        for (j = 0; j < 8; ++j) {
            int s = m->n_ids++;
            m->id[s] = base + j;
            m->id_free[s] = (j == 4 || j == 5);
            m->id_lo[s] = -0.5;
            m->id_hi[s] = 0.5;
            m->id_value[s] = j < 2 ? 1.0 : j >= 6 ? 2.0 : 0.1 * k;
        }
        sg_msg_set_name(m->action_type[a], SG_MSG_NAME_BYTES, "reach");
        m->n_params[a] = 12;
        for (j = 0; j < 4; ++j)
            m->param_id[a][j] = k == 0 ? j : prev + j;
        for (j = 0; j < 8; ++j)
            m->param_id[a][4 + j] = base + j;
        for (j = 0; j < 12; ++j)
            m->param_scale[a][j] = 1.0;
    }
}

int main(int argc, char **argv)
{
    static const sg_action_type *slots[16];
    sg_registry reg;
    sg_chain *chain;
    sg_msg_error err;
    sg_model reach;
    sg_model_entry models[1];
    sg_refine_options o;
    sg_executive *ex;
    subgoal_action_request_t ar;
    subgoal_action_status_t as;
    sg_state state;
    double t[5][REPS], med[5];
    size_t req_len, st_len, len;
    int r, i, k;
    FILE *f;

    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT.json\n", argv[0]);
        return 2;
    }
    if (sg_registry_init(&reg, slots, 16) || sg_registry_add_builtins(&reg) ||
        sg_chain_init(g_chain_mem, sizeof g_chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &chain) ||
        sg_model_view(g_reach_table, reach_table(g_reach_table), &reach))
        return 1;
    models[0].name = "reach";
    models[0].model = &reach;
    reach_request(&g_req);
    if (sg_msg_encode_chain_request(&g_req, g_req_bytes, sizeof g_req_bytes, &req_len) != SG_OK ||
        sg_msg_decode_chain_request(g_req_bytes, req_len, &reg, &g_dec, &err) != SG_OK) {
        fprintf(stderr, "bench_messages: request invalid: %s (%s)\n", sg_strerror(err.status),
                err.field);
        return 1;
    }
    /* an executive with the request's chain, step 0 ready (as in sg_controller) */
    sg_msg_refine_options(&g_dec, &o);
    if (sg_msg_build_chain(&g_dec, &reg, models, 1, chain, &err) != SG_OK ||
        sg_exec_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o) > sizeof g_exec_mem ||
        sg_exec_init(g_exec_mem, sizeof g_exec_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o, &ex) ||
        sg_exec_start(ex, chain, &o) || sg_exec_phase_of(ex) != SG_EXEC_READY) {
        fprintf(stderr, "bench_messages: the executive did not start\n");
        return 1;
    }
    /* a final status as the executor sends it: the end state of an arm robot with 2 objects */
    sg_msg_init_action_status(&as);
    as.utime = 1700000000000000LL;
    as.request_id = 42;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    as.duration = 1.25;
    as.attempt = 1;
    as.state.utime = as.utime;
    as.state.request_id = 42;
    as.state.step = 0;
    as.state.seq = 1234;
    as.state.n_joints = 2;
    as.state.q[0] = 0.5;
    as.state.q[1] = -0.7;
    as.state.n_objects = 2;
    sg_msg_set_name(as.state.object_name[0], SG_MSG_NAME_BYTES, "cup1");
    sg_msg_set_name(as.state.object_name[1], SG_MSG_NAME_BYTES, "cup2");
    if (sg_msg_encode_action_status(&as, g_st_bytes, sizeof g_st_bytes, &st_len) != SG_OK) {
        fprintf(stderr, "bench_messages: status invalid\n");
        return 1;
    }

    for (r = 0; r < REPS; ++r) {
        double t0 = now_us();
        for (i = 0; i < BATCH; ++i)
            g_sink += sg_msg_decode_chain_request(g_req_bytes, req_len, &reg, &g_dec, &err);
        t[0][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i)
            g_sink += sg_msg_build_chain(&g_dec, &reg, NULL, 0, chain, &err);
        t[1][r] = (now_us() - t0) / BATCH;
        /* building cleared and rebuilt the chain the executive binds into: rebuild it with
         * models and restart, outside the timing */
        if (sg_msg_build_chain(&g_dec, &reg, models, 1, chain, &err) != SG_OK ||
            sg_exec_start(ex, chain, &o) != SG_OK)
            return 1;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i) {
            g_sink += sg_msg_exec_action_request(ex, 42, i, 1700000000000000LL + i, &ar);
            g_sink += sg_msg_encode_action_request(&ar, g_out, sizeof g_out, &len);
        }
        t[2][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i) {
            g_sink += sg_msg_decode_action_status(g_st_bytes, st_len, &as, &err);
            sg_msg_state_of(&as.state, &state);
        }
        t[3][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i) {
            g_sink += sg_msg_exec_result(ex, 42, SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED,
                                         1700000000000000LL + i, NULL, &g_res);
            g_sink += sg_msg_encode_chain_result(&g_res, g_out, sizeof g_out, &len);
        }
        t[4][r] = (now_us() - t0) / BATCH;
    }
    if (g_sink != 0) {
        fprintf(stderr, "bench_messages: an operation failed\n");
        return 1;
    }
    for (k = 0; k < 5; ++k) {
        qsort(t[k], REPS, sizeof t[k][0], cmp);
        med[k] = t[k][REPS / 2];
    }
    f = fopen(argv[1], "w");
    if (!f)
        return 1;
    fprintf(f, "{\"msg_chain_request_decode_check_us\": %.3f, \"msg_chain_build_us\": %.3f, "
               "\"msg_action_request_encode_us\": %.3f, \"msg_action_status_decode_us\": %.3f, "
               "\"msg_chain_result_encode_us\": %.3f, "
               "\"msg_chain_request_bytes\": %zu,\n \"_notes\": {"
               "\"msg_chain_request_decode_check_us\": \"median us per decode + check of a "
               "16-action, "
               "132-id chain request; part of lcm_loop_overhead_us (goal < 2000 us)\", "
               "\"msg_chain_build_us\": \"median us to build the sg_chain of that request\", "
               "\"msg_action_request_encode_us\": \"median us per sg_msg_exec_action_request + "
               "check + encode (executive step of that chain)\", "
               "\"msg_action_status_decode_us\": \"median us per decode + check of a final "
               "status (v2, embedded state) + sg_msg_state_of\", "
               "\"msg_chain_result_encode_us\": \"median us per sg_msg_exec_result + check + "
               "encode (16 steps)\", "
               "\"msg_chain_request_bytes\": \"encoded size, bytes (fixed)\"}}\n",
            med[0], med[1], med[2], med[3], med[4], req_len);
    fclose(f);
    printf("bench_messages: decode+check %.2f us, build %.2f us, action request %.3f us, "
           "decode status %.3f us, chain result %.3f us\n", med[0], med[1], med[2], med[3],
           med[4]);
    return 0;
}
