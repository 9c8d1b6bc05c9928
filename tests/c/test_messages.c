/* LCM messages in libsubgoal: decode + check of chain requests and every fault it must reject,
 * building a chain from a request (compared with the same chain built through chain.h), and
 * encode/decode round trips of the other messages. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "table_builder.h"
#include "subgoal/messages.h"
#include "subgoal/subgoal.h"

#define PI 3.14159265358979323846

static unsigned char g_buf[SG_MSG_MAX_BYTES + 16];
static subgoal_chain_request_t g_req, g_out;
static sg_registry g_reg;
static const sg_action_type *g_slots[16];

/* A one-leaf model with nf features: 1 + sum_f (f + 1) * 0.1 * x_f, clamp [-1e6, 1e6]. */
static size_t one_leaf_table(unsigned char *t, size_t nf, const char *name)
{
    const size_t nn = 1, nl = 1, nc = nf + 1;
    const size_t size = 64 + 16 * nf + 24 * nn + 8 * nc;
    unsigned char *p;
    size_t i;
    memset(t, 0, size);
    memcpy(t, "SGMT", 4);
    tb_u16(t + 4, 1);
    tb_u16(t + 6, SG_MODEL_FLAG_CLAMP);
    tb_u32(t + 8, (uint32_t)size);
    tb_u32(t + 16, (uint32_t)nf);
    tb_u32(t + 20, (uint32_t)nn);
    tb_u32(t + 24, (uint32_t)nl);
    tb_u32(t + 28, (uint32_t)nc);
    memcpy(t + 32, name, strlen(name));
    p = t + 64;
    for (i = 0; i < nf; ++i, p += 16) {
        tb_f64(p, -1e6);
        tb_f64(p + 8, 1e6);
    }
    tb_u32(p, 0xFFFFFFFFu); /* a leaf */
    tb_u32(p + 4, 0);
    tb_u32(p + 8, 0);
    tb_f64(p + 16, 0.0);
    p += 24;
    tb_f64(p, 1.0);
    for (i = 0; i < nf; ++i)
        tb_f64(p + 8 * (i + 1), 0.1 * (double)(i + 1));
    tb_fix_crc(t, size);
    return size;
}

static void set_id(subgoal_chain_request_t *m, int32_t id, int is_free, double v_or_lo, double hi,
                   int angular)
{
    int32_t k = m->n_ids++;
    m->id[k] = id;
    m->id_free[k] = (int8_t)is_free;
    m->id_angular[k] = (int8_t)angular;
    if (is_free) {
        m->id_lo[k] = v_or_lo;
        m->id_hi[k] = hi;
    } else {
        m->id_value[k] = v_or_lo;
    }
}

static void add_action(subgoal_chain_request_t *m, const char *type, const int32_t *ids, int n)
{
    int32_t a = m->n_actions++, j;
    CHECK_EQ_INT(sg_msg_set_name(m->action_type[a], SG_MSG_NAME_BYTES, type), SG_OK);
    m->n_params[a] = n;
    for (j = 0; j < n; ++j) {
        m->param_id[a][j] = ids[j];
        m->param_scale[a][j] = 1.0;
        m->param_offset[a][j] = 0.0;
    }
}

/* The soccer chain of DESIGN.md: approach the ball, then dribble it; 13 (angle) and 14 free. */
static const int32_t k_ids1[8] = {1, 2, 3, 4, 11, 12, 13, 14};
static const int32_t k_ids2[8] = {11, 12, 13, 14, 21, 22, 23, 24};

static void soccer_request(subgoal_chain_request_t *m)
{
    sg_msg_init_chain_request(m);
    m->utime = 1700000000000000LL;
    m->request_id = 42;
    m->strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED;
    m->horizon = 0;
    m->eval_budget = 500;
    m->seed = 7;
    set_id(m, 1, 0, 0.0, 0, 0);
    set_id(m, 2, 0, 1.0, 0, 0);
    set_id(m, 3, 0, 0.0, 0, 1);
    set_id(m, 4, 0, 0.0, 0, 0);
    set_id(m, 11, 0, 3.0, 0, 0);
    set_id(m, 12, 0, 1.0, 0, 0);
    set_id(m, 13, 1, -PI, PI, 1);
    set_id(m, 14, 1, 0.0, 0.3, 0);
    set_id(m, 21, 0, 1.0, 0, 0);
    set_id(m, 22, 0, 3.0, 0, 0);
    set_id(m, 23, 0, 2.6, 0, 1);
    set_id(m, 24, 0, 0.0, 0, 0);
    add_action(m, "goto_pose", k_ids1, 8);
    add_action(m, "dribble_ball", k_ids2, 8);
    /* an affine reference: the dribble's goal x is 0.5 * id 21 + 0.5 (= 1.0) */
    m->param_scale[1][4] = 0.5;
    m->param_offset[1][4] = 0.5;
}

/* Encodes with the generated encoder only (no checks), to feed faulty messages to the decoder. */
static size_t raw_encode(const subgoal_chain_request_t *m)
{
    int n = subgoal_chain_request_t_encode(g_buf, 0, (int)sizeof g_buf, m);
    CHECK(n > 0);
    return n > 0 ? (size_t)n : 0u;
}

static sg_status decode_raw(const subgoal_chain_request_t *m, sg_msg_error *err)
{
    size_t n = raw_encode(m);
    return sg_msg_decode_chain_request(g_buf, n, &g_reg, &g_out, err);
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* Byte offsets of the counts in an encoded chain_request_t (after the 8-byte fingerprint). */
#define OFF_N_IDS (8 + 8 + 2 + 8 + 1 + 4 + 4 + 8)
#define OFF_N_ACTIONS (OFF_N_IDS + 4 + 256 * (4 + 1 + 1 + 8 + 8 + 8))

static void test_valid_roundtrip(void)
{
    sg_msg_error err;
    size_t len = 0;
    soccer_request(&g_req);
    CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, &g_reg, &err), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_chain_request(&g_req, g_buf, sizeof g_buf, &len), SG_OK);
    CHECK_EQ_INT(len, subgoal_chain_request_t_encoded_size(&g_req));
    CHECK(len <= SG_MSG_MAX_BYTES);
    memset(&g_out, 0, sizeof g_out);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_OK);
    CHECK_EQ_INT(err.status, SG_OK);
    CHECK_EQ_INT(err.index, -1);
    CHECK(memcmp(&g_req, &g_out, sizeof g_req) == 0);
    CHECK_EQ_INT(sg_msg_encode_chain_request(&g_req, g_buf, len - 1, &len), SG_E_MSG_BUFFER);
    CHECK_EQ_INT(len, 0);
}

static void test_byte_faults(void)
{
    sg_msg_error err;
    size_t len, n;
    subgoal_action_request_t ar;
    soccer_request(&g_req);
    len = raw_encode(&g_req);
    /* truncated anywhere */
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, 0, &g_reg, &g_out, &err), SG_E_MSG_DECODE);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, 7, &g_reg, &g_out, &err), SG_E_MSG_DECODE);
    for (n = 8; n < len; n += 997)
        CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, n, &g_reg, &g_out, &err), SG_E_MSG_DECODE);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len - 1, &g_reg, &g_out, &err),
                 SG_E_MSG_DECODE);
    /* trailing bytes */
    g_buf[len] = 0;
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len + 1, &g_reg, &g_out, &err),
                 SG_E_MSG_DECODE);
    /* counts beyond capacity written straight into the bytes */
    put_be32(g_buf + OFF_N_ACTIONS, 0x7FFFFFFFu);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_E_MSG_CAPACITY);
    CHECK(strcmp(err.field, "n_actions") == 0);
    put_be32(g_buf + OFF_N_ACTIONS, 2u);
    put_be32(g_buf + OFF_N_IDS, 257u);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_E_MSG_CAPACITY);
    CHECK(strcmp(err.field, "n_ids") == 0);
    put_be32(g_buf + OFF_N_IDS, 0xFFFFFFFFu); /* -1 */
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_E_MSG_INVALID);
    put_be32(g_buf + OFF_N_IDS, 12u);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_OK);
    /* another type's fingerprint, and another type's message */
    g_buf[3] ^= 0x10u;
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, len, &g_reg, &g_out, &err), SG_E_MSG_TYPE);
    sg_msg_init_action_request(&ar);
    ar.n_steps = 1;
    ar.n_params = 8;
    CHECK_EQ_INT(sg_msg_set_name(ar.action_type, sizeof ar.action_type, "goto_pose"), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &n), SG_OK);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, n, &g_reg, &g_out, &err), SG_E_MSG_TYPE);
    CHECK_EQ_INT(sg_msg_decode_chain_request(NULL, n, &g_reg, &g_out, &err), SG_E_NULL);
    CHECK_EQ_INT(sg_msg_decode_chain_request(g_buf, n, NULL, &g_out, &err), SG_E_NULL);
}

#define EXPECT_FAULT(mutation, code, fld, idx, sb)                                             \
    do {                                                                                       \
        sg_msg_error e_;                                                                       \
        soccer_request(&g_req);                                                                \
        mutation;                                                                              \
        CHECK_EQ_INT(decode_raw(&g_req, &e_), code);                                           \
        CHECK_EQ_INT(e_.status, code);                                                         \
        CHECK(strcmp(e_.field, fld) == 0);                                                     \
        CHECK_EQ_INT(e_.index, idx);                                                           \
        CHECK_EQ_INT(e_.sub, sb);                                                              \
    } while (0)

static void test_content_faults(void)
{
    EXPECT_FAULT(g_req.format_version = 2, SG_E_MSG_VERSION, "format_version", -1, -1);
    EXPECT_FAULT(g_req.format_version = 0, SG_E_MSG_VERSION, "format_version", -1, -1);
    EXPECT_FAULT(g_req.strategy = 3, SG_E_MSG_ENUM, "strategy", -1, -1);
    EXPECT_FAULT(g_req.horizon = -1, SG_E_MSG_INVALID, "horizon", -1, -1);
    EXPECT_FAULT(g_req.eval_budget = 0, SG_E_BUDGET, "eval_budget", -1, -1);
    EXPECT_FAULT(g_req.eval_budget = -5, SG_E_MSG_INVALID, "eval_budget", -1, -1);
    EXPECT_FAULT(g_req.n_actions = 17, SG_E_MSG_CAPACITY, "n_actions", -1, -1);
    EXPECT_FAULT(g_req.n_actions = 0, SG_E_MSG_INVALID, "n_actions", -1, -1);
    EXPECT_FAULT(g_req.n_ids = 300, SG_E_MSG_CAPACITY, "n_ids", -1, -1);
    EXPECT_FAULT(g_req.n_params[1] = 17, SG_E_MSG_CAPACITY, "n_params", 1, -1);
    EXPECT_FAULT(g_req.n_params[1] = 0, SG_E_MSG_INVALID, "n_params", 1, -1);
    EXPECT_FAULT(g_req.n_params[0] = 7, SG_E_PARAM_COUNT, "n_params", 0, -1);
    EXPECT_FAULT(sg_msg_set_name(g_req.action_type[1], 32, "fly"), SG_E_UNKNOWN_ACTION,
                 "action_type", 1, -1);
    EXPECT_FAULT(memset(g_req.action_type[0], 0, 32), SG_E_MSG_NAME, "action_type", 0, -1);
    EXPECT_FAULT(memset(g_req.action_type[0], 'a', 32), SG_E_MSG_NAME, "action_type", 0, -1);
    EXPECT_FAULT(g_req.action_type[0][20] = 'x', SG_E_MSG_NAME, "action_type", 0, -1);
    EXPECT_FAULT(g_req.action_type[1][0] = 0x80, SG_E_MSG_NAME, "action_type", 1, -1);
    EXPECT_FAULT(g_req.model_name[1][31] = 'x', SG_E_MSG_NAME, "model_name", 1, -1);
    /* ids: index 6 is id 13 (free, angular), index 7 id 14 (free) */
    EXPECT_FAULT((g_req.id_lo[7] = 0.5, g_req.id_hi[7] = 0.2), SG_E_RANGE_INVERTED, "id_lo", 7, -1);
    EXPECT_FAULT(g_req.id_hi[7] = 0.0, SG_E_RANGE_EMPTY, "id_lo", 7, -1);
    EXPECT_FAULT(g_req.id_hi[6] = INFINITY, SG_E_NONFINITE_INPUT, "id_hi", 6, -1);
    EXPECT_FAULT(g_req.id_lo[6] = NAN, SG_E_NONFINITE_INPUT, "id_lo", 6, -1);
    EXPECT_FAULT(g_req.id_value[2] = NAN, SG_E_NONFINITE_INPUT, "id_value", 2, -1);
    EXPECT_FAULT(g_req.id_free[3] = 2, SG_E_MSG_INVALID, "id_free", 3, -1);
    EXPECT_FAULT(g_req.id_angular[3] = -1, SG_E_MSG_INVALID, "id_angular", 3, -1);
    EXPECT_FAULT(g_req.id[5] = 1, SG_E_DUPLICATE, "id", 5, -1);
    EXPECT_FAULT(g_req.param_id[1][6] = 99, SG_E_UNDEFINED_ID, "param_id", 1, 6);
    EXPECT_FAULT(g_req.param_scale[0][2] = 0.0, SG_E_MSG_INVALID, "param_scale", 0, 2);
    EXPECT_FAULT(g_req.param_scale[0][2] = NAN, SG_E_NONFINITE_INPUT, "param_scale", 0, 2);
    EXPECT_FAULT(g_req.param_offset[1][3] = -INFINITY, SG_E_NONFINITE_INPUT, "param_offset", 1, 3);
    /* what lies beyond the counts is ignored */
    EXPECT_FAULT((g_req.id_value[200] = NAN, g_req.param_scale[5][0] = NAN,
                  g_req.param_id[0][12] = 1234, g_req.action_type[9][0] = 0xFF),
                 SG_OK, "", -1, -1);
    /* the default strategy needs no budget */
    EXPECT_FAULT((g_req.strategy = 0, g_req.eval_budget = 0), SG_OK, "", -1, -1);
}

static void test_build_chain(void)
{
    static unsigned char t5[512], t5b[512];
    static double chain_mem[4096], direct_mem[4096];
    sg_model m5, m5b;
    sg_chain *c = NULL, *d = NULL;
    sg_msg_error err;
    sg_real x[2], xd[2], cost_c, cost_d, per_c[2], per_d[2];
    sg_param_ref refs[8];
    sg_model_entry models[2];
    int32_t id;
    sg_real lo, hi;
    int ang, j;
    size_t need = sg_chain_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS);

    CHECK(need <= sizeof chain_mem);
    CHECK_EQ_INT(sg_model_view(t5, one_leaf_table(t5, 5, "goto_pose"), &m5), SG_OK);
    CHECK_EQ_INT(sg_model_view(t5b, one_leaf_table(t5b, 5, "dribble_ball"), &m5b), SG_OK);
    models[0].name = "goto_pose";
    models[0].model = &m5;
    models[1].name = "dribble_ball";
    models[1].model = &m5b;
    CHECK_EQ_INT(sg_chain_init(chain_mem, sizeof chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &c),
                 SG_OK);

    soccer_request(&g_req);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    CHECK_EQ_INT(sg_chain_n_actions(c), 2);
    CHECK_EQ_INT(sg_chain_n_ids(c), 12);
    CHECK_EQ_INT(sg_chain_n_free(c), 2);
    CHECK_EQ_INT(sg_chain_free_info(c, 0, &id, &lo, &hi, &ang), SG_OK);
    CHECK_EQ_INT(id, 13);
    CHECK(ang == 1 && lo == -PI && hi == PI);
    CHECK_EQ_INT(sg_chain_free_info(c, 1, &id, &lo, &hi, &ang), SG_OK);
    CHECK(id == 14 && ang == 0 && lo == 0.0 && hi == 0.3);
    CHECK_EQ_INT(sg_chain_validate(c), SG_OK);

    /* the same chain through chain.h */
    CHECK_EQ_INT(sg_chain_init(direct_mem, sizeof direct_mem, 2, 12, &d), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 1, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 2, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 3, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 4, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 11, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 12, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(d, 13, -PI, PI, 1), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(d, 14, 0.0, 0.3, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 21, 1.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 22, 3.0), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 23, 2.6), SG_OK);
    CHECK_EQ_INT(sg_chain_bind(d, 24, 0.0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(d, &sg_type_goto_pose, &m5, k_ids1, 8), SG_OK);
    for (j = 0; j < 8; ++j) {
        refs[j].id = k_ids2[j];
        refs[j].scale = j == 4 ? 0.5 : 1.0;
        refs[j].offset = j == 4 ? 0.5 : 0.0;
    }
    CHECK_EQ_INT(sg_chain_add_action_refs(d, &sg_type_dribble_ball, &m5b, refs, 8), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(c, x, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_default_x(d, xd, 2), SG_OK);
    CHECK(x[0] == xd[0] && x[1] == xd[1]);
    x[0] = 1.1;
    x[1] = 0.2;
    CHECK_EQ_INT(sg_chain_cost(c, x, 2, &cost_c, per_c, 2), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(d, x, 2, &cost_d, per_d, 2), SG_OK);
    CHECK(cost_c == cost_d && per_c[0] == per_d[0] && per_c[1] == per_d[1]);
    CHECK(cost_c > 0.0);

    /* model lookup by model_name */
    CHECK_EQ_INT(sg_msg_set_name(g_req.model_name[1], 32, "dribble_fast"), SG_OK);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_E_NO_MODEL);
    CHECK(err.index == 1 && strcmp(err.field, "model_name") == 0);
    CHECK_EQ_INT(sg_chain_n_actions(c), 0); /* cleared on failure */
    models[1].name = "dribble_fast";
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    /* a model whose feature count does not fit the type */
    models[1].model = &m5;
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 1, c, &err), SG_E_NO_MODEL);
    /* without models */
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, NULL, 0, c, &err), SG_OK);
    CHECK_EQ_INT(sg_chain_validate(c), SG_E_NO_MODEL);
    /* a chain too small for the request */
    CHECK_EQ_INT(sg_chain_init(direct_mem, sizeof direct_mem, 2, 10, &d), SG_OK);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, NULL, 0, d, &err), SG_E_CAPACITY);
    CHECK(err.index == 10 && strcmp(err.field, "id") == 0);
    CHECK_EQ_INT(sg_chain_init(direct_mem, sizeof direct_mem, 1, 12, &d), SG_OK);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, NULL, 0, d, &err), SG_E_CAPACITY);
    CHECK_EQ_INT(err.index, 1);
    /* an invalid request never reaches the chain */
    g_req.id_hi[7] = -1.0;
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, NULL, 0, c, &err), SG_E_RANGE_INVERTED);
}

static const char k_long_text[] =
    "ball lost at 1.2 m/s, more than the 0.3 m/s of the dribble precondition";

static void test_action_messages(void)
{
    subgoal_action_request_t ar, ar2;
    subgoal_action_status_t as, as2;
    sg_msg_error err;
    size_t len;
    int j;
    char name[SG_MSG_NAME_BYTES];

    sg_msg_init_action_request(&ar);
    ar.utime = 5;
    ar.request_id = -3;
    ar.step = 1;
    ar.n_steps = 2;
    ar.n_params = 8;
    for (j = 0; j < 8; ++j)
        ar.params[j] = 0.25 * j - 1.0;
    ar.predicted_duration = 2.5;
    CHECK_EQ_INT(sg_msg_set_name(ar.action_type, 32, "dribble_ball"), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&ar2, 0, sizeof ar2);
    CHECK_EQ_INT(sg_msg_decode_action_request(g_buf, len, &ar2, &err), SG_OK);
    CHECK(memcmp(&ar, &ar2, sizeof ar) == 0);
    CHECK_EQ_INT(sg_msg_get_name(ar2.action_type, 32, name, sizeof name), SG_OK);
    CHECK(strcmp(name, "dribble_ball") == 0);
    CHECK_EQ_INT(sg_msg_get_name(ar2.action_type, 32, name, 8), SG_E_ARGUMENT);
    ar.step = 2;
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &len), SG_E_MSG_INVALID);
    ar.step = 1;
    ar.params[7] = NAN;
    CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_E_NONFINITE_INPUT);
    CHECK(strcmp(err.field, "params") == 0);
    ar.params[7] = 0;
    ar.n_params = 17;
    CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_E_MSG_CAPACITY);

    sg_msg_init_action_status(&as);
    as.request_id = 42;
    as.step = 1;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    as.duration = 1.75;
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_LOST_BALL;
    sg_msg_set_text(as.reason_text, 64, k_long_text); /* truncated to 63 characters */
    CHECK(memcmp(as.reason_text, k_long_text, 63) == 0);
    CHECK_EQ_INT(as.reason_text[63], 0);
    CHECK_EQ_INT(sg_msg_encode_action_status(&as, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&as2, 0, sizeof as2);
    CHECK_EQ_INT(sg_msg_decode_action_status(g_buf, len, &as2, &err), SG_OK);
    CHECK(memcmp(&as, &as2, sizeof as) == 0);
    CHECK_EQ_INT(sg_msg_decode_action_status(g_buf, len - 3, &as2, &err), SG_E_MSG_DECODE);
    CHECK_EQ_INT(sg_msg_decode_action_request(g_buf, len, &ar2, &err), SG_E_MSG_TYPE);
    /* a failure needs a reason, anything else must not have one */
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_NONE;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_OK);
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_TIMEOUT;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    as.reason = 50;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_ENUM);
    as.reason = 0;
    as.status = 0;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_ENUM);
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING;
    as.duration = -0.1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    as.duration = 0.1;
    as.format_version = 3;
    CHECK_EQ_INT(subgoal_action_status_t_encode(g_buf, 0, (int)sizeof g_buf, &as), (int)len);
    CHECK_EQ_INT(sg_msg_decode_action_status(g_buf, len, &as2, &err), SG_E_MSG_VERSION);
}

static void test_state_and_result(void)
{
    subgoal_robot_state_t rs, rs2;
    subgoal_chain_result_t cr, cr2;
    sg_msg_error err;
    size_t len;
    int j;

    sg_msg_init_robot_state(&rs);
    rs.x = 1;
    rs.y = -2;
    rs.phi = 0.5;
    rs.v = 0.3;
    rs.omega = -0.1;
    rs.n_joints = 2;
    rs.q[0] = 0.1;
    rs.q[1] = -0.4;
    rs.dq[1] = 0.05;
    rs.n_objects = 1;
    CHECK_EQ_INT(sg_msg_set_name(rs.object_name[0], 32, "ball"), SG_OK);
    rs.object_pos[0][0] = 3;
    CHECK_EQ_INT(sg_msg_encode_robot_state(&rs, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&rs2, 0, sizeof rs2);
    CHECK_EQ_INT(sg_msg_decode_robot_state(g_buf, len, &rs2, &err), SG_OK);
    CHECK(memcmp(&rs, &rs2, sizeof rs) == 0);
    rs.n_joints = 9;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_MSG_CAPACITY);
    rs.n_joints = 2;
    rs.object_pos[0][2] = NAN;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_NONFINITE_INPUT);
    CHECK(err.index == 0 && err.sub == 2);

    sg_msg_init_chain_result(&cr);
    cr.request_id = 42;
    cr.status = SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED;
    cr.strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED;
    cr.n_steps = 2;
    for (j = 0; j < 2; ++j) {
        CHECK_EQ_INT(sg_msg_set_name(cr.action_type[j], 32, j ? "dribble_ball" : "goto_pose"),
                     SG_OK);
        cr.step_status[j] = SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED;
        cr.predicted_duration[j] = 2.0 + j;
        cr.executed_duration[j] = 2.2 + j;
        cr.n_params[j] = 8;
        cr.params[j][3] = 0.2;
        cr.evaluations[j] = 300;
    }
    cr.predicted_total = 5.0;
    cr.executed_total = 5.4;
    CHECK_EQ_INT(sg_msg_encode_chain_result(&cr, g_buf, sizeof g_buf, &len), SG_OK);
    CHECK(len <= SG_MSG_MAX_BYTES);
    memset(&cr2, 0, sizeof cr2);
    CHECK_EQ_INT(sg_msg_decode_chain_result(g_buf, len, &cr2, &err), SG_OK);
    CHECK(memcmp(&cr, &cr2, sizeof cr) == 0);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&cr, g_buf, 100, &len), SG_E_MSG_BUFFER);
    cr.failed_step = 2;
    CHECK_EQ_INT(sg_msg_check_chain_result(&cr, &err), SG_E_MSG_INVALID);
    cr.failed_step = 1;
    cr.step_status[1] = 3;
    CHECK_EQ_INT(sg_msg_check_chain_result(&cr, &err), SG_E_MSG_ENUM);
    CHECK_EQ_INT(err.index, 1);
    cr.step_status[1] = SUBGOAL_CHAIN_RESULT_T_STEP_FAILED;
    cr.executed_duration[0] = INFINITY;
    CHECK_EQ_INT(sg_msg_check_chain_result(&cr, &err), SG_E_NONFINITE_INPUT);
    CHECK(strcmp(err.field, "executed_duration") == 0 && err.index == 0);
}

/* The helpers a controller uses: answer ids, action requests from a chain, results. */
static void test_controller_helpers(void)
{
    static unsigned char t5[512], t5b[512];
    static double chain_mem[4096];
    sg_model m5, m5b;
    sg_model_entry models[2];
    sg_chain *c = NULL;
    sg_msg_error err;
    subgoal_action_request_t ar;
    subgoal_action_status_t as;
    subgoal_chain_result_t res;
    sg_real x[2] = {0.7, 0.25}, params[8], per[2], total;
    int64_t id = 0;
    size_t len;
    char text[SG_MSG_TEXT_BYTES];
    int j;

    CHECK_EQ_INT(sg_model_view(t5, one_leaf_table(t5, 5, "goto_pose"), &m5), SG_OK);
    CHECK_EQ_INT(sg_model_view(t5b, one_leaf_table(t5b, 5, "dribble_ball"), &m5b), SG_OK);
    models[0].name = "goto_pose";
    models[0].model = &m5;
    models[1].name = "dribble_ball";
    models[1].model = &m5b;
    CHECK_EQ_INT(sg_chain_init(chain_mem, sizeof chain_mem, 16, 256, &c), SG_OK);
    soccer_request(&g_req);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);

    /* request ids from bytes, even of requests that fail to decode */
    len = raw_encode(&g_req);
    CHECK_EQ_INT(sg_msg_peek_request_id(g_buf, len, &id), SG_OK);
    CHECK_EQ_INT(id, 42);
    id = 0;
    CHECK_EQ_INT(sg_msg_peek_request_id(g_buf, 26, &id), SG_OK);
    CHECK_EQ_INT(id, 42);
    CHECK_EQ_INT(sg_msg_peek_request_id(g_buf, 25, &id), SG_E_MSG_DECODE);
    CHECK_EQ_INT(sg_msg_peek_request_id(g_buf, 5, &id), SG_E_MSG_DECODE);
    g_buf[0] ^= 1u;
    CHECK_EQ_INT(sg_msg_peek_request_id(g_buf, len, &id), SG_E_MSG_TYPE);

    /* action requests from the chain */
    CHECK_EQ_INT(sg_msg_make_action_request(c, 1, x, 2, 42, 99, &ar), SG_OK);
    CHECK_EQ_INT(sg_chain_action_params(c, 1, x, 2, params, 8), SG_OK);
    CHECK_EQ_INT(sg_chain_cost(c, x, 2, &total, per, 2), SG_OK);
    CHECK(ar.request_id == 42 && ar.utime == 99 && ar.step == 1 && ar.n_steps == 2);
    CHECK(ar.n_params == 8 && ar.predicted_duration == per[1]);
    for (j = 0; j < 8; ++j)
        CHECK(ar.params[j] == params[j]);
    CHECK(strcmp((const char *)ar.action_type, "dribble_ball") == 0);
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &len), SG_OK);
    CHECK_EQ_INT(sg_msg_make_action_request(c, 2, x, 2, 42, 99, &ar), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_msg_make_action_request(c, 0, x, 1, 42, 99, &ar), SG_E_FREE_COUNT);

    /* a result, step by step */
    sg_msg_result_begin(&g_req, 7, &res);
    CHECK(res.request_id == 42 && res.n_steps == 2 && res.failed_step == -1);
    CHECK(strcmp((const char *)res.action_type[0], "goto_pose") == 0);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_E_MSG_ENUM); /* no status yet */
    CHECK_EQ_INT(sg_msg_make_action_request(c, 0, x, 2, 42, 1, &ar), SG_OK);
    CHECK_EQ_INT(sg_msg_result_sent(&res, &ar, 120), SG_OK);
    sg_msg_init_action_status(&as);
    as.step = 0;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING;
    as.duration = 1.0;
    CHECK_EQ_INT(sg_msg_result_done(&res, &as), SG_E_ARGUMENT);
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    as.duration = 2.25;
    CHECK_EQ_INT(sg_msg_result_done(&res, &as), SG_OK);
    CHECK_EQ_INT(sg_msg_result_done(&res, &as), SG_E_DUPLICATE);
    CHECK_EQ_INT(sg_msg_make_action_request(c, 1, x, 2, 42, 2, &ar), SG_OK);
    CHECK_EQ_INT(sg_msg_result_sent(&res, &ar, 60), SG_OK);
    as.step = 1;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    as.duration = 0.5;
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_LOST_BALL;
    CHECK_EQ_INT(sg_msg_result_done(&res, &as), SG_OK);
    sg_msg_result_end(&res, SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED, SG_OK, "step 2: lost_ball");
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    CHECK(res.failed_step == 1 && res.executed_total == 2.75);
    CHECK(res.step_status[0] == SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED);
    CHECK(res.step_status[1] == SUBGOAL_CHAIN_RESULT_T_STEP_FAILED);
    CHECK(res.evaluations[1] == 60 && res.predicted_duration[1] == per[1]);
    CHECK(res.params[1][0] == params[0]);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);

    /* a rejected request names the fault */
    soccer_request(&g_req);
    g_req.id_lo[7] = 0.5;
    g_req.id_hi[7] = 0.2;
    CHECK_EQ_INT(decode_raw(&g_req, &err), SG_E_RANGE_INVERTED);
    sg_msg_result_reject(42, 3, err.status, &err, &res);
    CHECK_EQ_INT(sg_msg_get_name(res.error_text, SG_MSG_TEXT_BYTES, text, sizeof text), SG_OK);
    CHECK(strcmp(text, "SG_E_RANGE_INVERTED id_lo[7]") == 0);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_REJECTED && res.error_code == 44);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    soccer_request(&g_req);
    g_req.param_id[1][6] = 99;
    CHECK_EQ_INT(decode_raw(&g_req, &err), SG_E_UNDEFINED_ID);
    sg_msg_result_reject(42, 3, err.status, &err, &res);
    CHECK(strcmp((const char *)res.error_text, "SG_E_UNDEFINED_ID param_id[1][6]") == 0);
    sg_msg_result_reject(43, 3, SG_E_MSG_DECODE, NULL, &res);
    CHECK(strcmp((const char *)res.error_text, "SG_E_MSG_DECODE") == 0);
}

static void test_names(void)
{
    uint8_t n[8];
    char out[8];
    CHECK_EQ_INT(sg_msg_set_name(n, 8, "1234567"), SG_OK);
    CHECK_EQ_INT(sg_msg_set_name(n, 8, "12345678"), SG_E_ARGUMENT);
    CHECK_EQ_INT(n[7], 0); /* unchanged by the failed call */
    CHECK_EQ_INT(sg_msg_set_name(n, 8, ""), SG_OK);
    CHECK_EQ_INT(sg_msg_get_name(n, 8, out, 8), SG_OK);
    CHECK_EQ_INT(out[0], 0);
    CHECK_EQ_INT(sg_msg_set_name(n, 8, NULL), SG_E_NULL);
    CHECK(strcmp(sg_status_name(SG_E_MSG_TYPE), "SG_E_MSG_TYPE") == 0);
    CHECK(strcmp(sg_strerror(SG_E_MSG_CAPACITY), "unknown status code") != 0);
}

int main(void)
{
    (void)tb_small_table; /* the shared builder; this suite needs one-leaf tables */
    CHECK_EQ_INT(sg_registry_init(&g_reg, g_slots, 16), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&g_reg), SG_OK);
    test_valid_roundtrip();
    test_byte_faults();
    test_content_faults();
    test_build_chain();
    test_action_messages();
    test_state_and_result();
    test_controller_helpers();
    test_names();
    return check_summary("test_messages");
}
