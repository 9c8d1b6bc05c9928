/* Benchmark of the LCM message layer of libsubgoal (make bench): median time per operation of
 * decode + check of a chain request (16 reach actions, 132 ids: the largest realistic request),
 * building its chain, encoding an action request and decoding an action status: the message
 * share of the controller's loop overhead. Writes a flat JSON object to argv[1]. */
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

static unsigned char g_req_bytes[SG_MSG_MAX_BYTES], g_out[SG_MSG_MAX_BYTES], g_st_bytes[256];
static subgoal_chain_request_t g_req, g_dec;
static double g_chain_mem[8192];
static volatile int g_sink;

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
    subgoal_action_request_t ar;
    subgoal_action_status_t as;
    double t[4][REPS], med[4];
    size_t req_len, st_len, len;
    int r, i, k;
    FILE *f;

    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT.json\n", argv[0]);
        return 2;
    }
    if (sg_registry_init(&reg, slots, 16) || sg_registry_add_builtins(&reg) ||
        sg_chain_init(g_chain_mem, sizeof g_chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &chain))
        return 1;
    reach_request(&g_req);
    if (sg_msg_encode_chain_request(&g_req, g_req_bytes, sizeof g_req_bytes, &req_len) != SG_OK ||
        sg_msg_decode_chain_request(g_req_bytes, req_len, &reg, &g_dec, &err) != SG_OK) {
        fprintf(stderr, "bench_messages: request invalid: %s (%s)\n", sg_strerror(err.status),
                err.field);
        return 1;
    }
    sg_msg_init_action_request(&ar);
    ar.n_steps = 16;
    ar.n_params = 12;
    sg_msg_set_name(ar.action_type, SG_MSG_NAME_BYTES, "reach");
    sg_msg_init_action_status(&as);
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    as.duration = 1.25;
    if (sg_msg_encode_action_status(&as, g_st_bytes, sizeof g_st_bytes, &st_len) != SG_OK)
        return 1;

    for (r = 0; r < REPS; ++r) {
        double t0 = now_us();
        for (i = 0; i < BATCH; ++i)
            g_sink += sg_msg_decode_chain_request(g_req_bytes, req_len, &reg, &g_dec, &err);
        t[0][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i)
            g_sink += sg_msg_build_chain(&g_dec, &reg, NULL, 0, chain, &err);
        t[1][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i) {
            ar.step = i % 16;
            g_sink += sg_msg_encode_action_request(&ar, g_out, sizeof g_out, &len);
        }
        t[2][r] = (now_us() - t0) / BATCH;
        t0 = now_us();
        for (i = 0; i < BATCH; ++i)
            g_sink += sg_msg_decode_action_status(g_st_bytes, st_len, &as, &err);
        t[3][r] = (now_us() - t0) / BATCH;
    }
    if (g_sink != 0) {
        fprintf(stderr, "bench_messages: an operation failed\n");
        return 1;
    }
    for (k = 0; k < 4; ++k) {
        qsort(t[k], REPS, sizeof t[k][0], cmp);
        med[k] = t[k][REPS / 2];
    }
    f = fopen(argv[1], "w");
    if (!f)
        return 1;
    fprintf(f, "{\"msg_chain_request_decode_check_us\": %.3f, \"msg_chain_build_us\": %.3f, "
               "\"msg_action_request_encode_us\": %.3f, \"msg_action_status_decode_us\": %.3f, "
               "\"msg_chain_request_bytes\": %zu,\n \"_notes\": {"
               "\"msg_chain_request_decode_check_us\": \"median us per decode + check of a "
               "16-action, "
               "132-id chain request; part of lcm_loop_overhead_us (goal < 2000 us)\", "
               "\"msg_chain_build_us\": \"median us to build the sg_chain of that request\", "
               "\"msg_action_request_encode_us\": \"median us per check + encode\", "
               "\"msg_action_status_decode_us\": \"median us per decode + check\", "
               "\"msg_chain_request_bytes\": \"encoded size, bytes (fixed)\"}}\n",
            med[0], med[1], med[2], med[3], req_len);
    fclose(f);
    printf("bench_messages: decode+check %.2f us, build %.2f us, encode request %.3f us, "
           "decode status %.3f us\n", med[0], med[1], med[2], med[3]);
    return 0;
}
