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

/* The soccer chain of docs/architecture.md: approach the ball, then dribble it; 13 (angle) and 14 free. */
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
    set_id(m, 13, 1, -SG_PI, SG_PI, 1);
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
    CHECK(ang == 1 && lo == -SG_PI && hi == SG_PI);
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
    CHECK_EQ_INT(sg_chain_set_free(d, 13, -SG_PI, SG_PI, 1), SG_OK);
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
    /* a model of another type: refused at its model_name (both types have 5 features) */
    models[1].model = &m5b;
    models[0].model = &m5b;
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_E_MODEL_TYPE);
    CHECK(err.status == SG_E_MODEL_TYPE && err.index == 0 && err.sub == -1 &&
          strcmp(err.field, "model_name") == 0);
    CHECK_EQ_INT(sg_chain_n_actions(c), 0);
    models[0].model = &m5;
    /* a free speed (id 14, slot 7) beyond goto_pose's domain [0, 2] m/s: refused at the first
     * parameter that reads it, approachBall's vg (action 0, parameter 7); at 2 accepted */
    g_req.id_hi[7] = nextafter(2.0, 3.0);
    CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, &g_reg, &err), SG_OK); /* a valid message */
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_E_RANGE_DOMAIN);
    CHECK(err.status == SG_E_RANGE_DOMAIN && err.index == 0 && err.sub == 7 &&
          strcmp(err.field, "param_id") == 0);
    CHECK_EQ_INT(sg_chain_n_actions(c), 0);
    g_req.id_hi[7] = 2.0;
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    /* without models the chain is not complete, so not validated */
    g_req.id_hi[7] = 5.0;
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, NULL, 0, c, &err), SG_OK);
    CHECK_EQ_INT(sg_chain_validate(c), SG_E_NO_MODEL);
    g_req.id_hi[7] = 0.3;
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

/* The helpers a controller uses: answer ids, action requests and results of an executive. */
static double g_exec_mem[1 << 17];
static void test_controller_helpers(void)
{
    static unsigned char t5[512], t5b[512];
    static double chain_mem[4096];
    sg_model m5, m5b;
    sg_model_entry models[2];
    sg_chain *c = NULL;
    sg_msg_error err;
    subgoal_action_request_t ar;
    subgoal_chain_result_t res;
    subgoal_action_request_t ar2;
    subgoal_robot_state_t rs;
    subgoal_chain_result_t cr2;
    sg_refine_options o;
    sg_executive *ex = NULL;
    sg_exec_step s0, s1;
    sg_exec_summary sum;
    sg_step_report rep;
    sg_state ms;
    uint32_t k = 99;
    sg_real feat[5];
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

    /* action requests and results of a real executive on the request's chain */
    sg_msg_refine_options(&g_req, &o);
    CHECK(sg_exec_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o) > 0u);
    CHECK(sg_exec_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS, &o) <= sizeof g_exec_mem);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                              &o, &ex), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 42, 0, 99, &ar), SG_E_EXEC_PHASE); /* idle */
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, 2, 99, NULL, &res), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, &k), SG_OK);
    CHECK_EQ_INT(k, 0);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 42, -1, 99, &ar), SG_E_ARGUMENT);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 42, 3, 99, &ar), SG_OK);
    CHECK(ar.request_id == 42 && ar.utime == 99 && ar.step == 0 && ar.attempt == 3);
    CHECK(ar.n_steps == 2 && ar.n_params == 8);
    CHECK(ar.format_version == SUBGOAL_ACTION_REQUEST_T_FORMAT_VERSION && ar.format_version == 2);
    CHECK(strcmp((const char *)ar.action_type, "goto_pose") == 0);
    for (j = 0; j < 8; ++j)
        CHECK(ar.params[j] == s0.params[j]);
    /* the bound start and goal position of the request, the free heading and speed in range */
    CHECK(ar.params[0] == 0.0 && ar.params[1] == 1.0 && ar.params[2] == 0.0 && ar.params[3] == 0.0);
    CHECK(ar.params[4] == 3.0 && ar.params[5] == 1.0);
    CHECK(ar.params[6] >= -SG_PI && ar.params[6] <= SG_PI && ar.params[7] >= 0.0 &&
          ar.params[7] <= 0.3);
    /* the prediction is the one-leaf model at these parameters' features */
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, ar.params, 8, feat, 5), SG_OK);
    CHECK_NEAR(ar.predicted_duration,
               1.0 + 0.1 * feat[0] + 0.2 * feat[1] + 0.3 * feat[2] + 0.4 * feat[3] + 0.5 * feat[4],
               1e-12);
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&ar2, 0, sizeof ar2);
    CHECK_EQ_INT(sg_msg_decode_action_request(g_buf, len, &ar2, &err), SG_OK);
    CHECK(memcmp(&ar, &ar2, sizeof ar) == 0);
    /* while the chain runs: a RUNNING result (what was sent so far) that encodes */
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED, 100, NULL,
                                    &res), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING && res.failed_step == -1);
    CHECK(res.request_id == 42 && res.utime == 100 && res.n_steps == 2 && res.error_code == 0);
    CHECK(res.step_status[0] == SUBGOAL_CHAIN_RESULT_T_STEP_NOT_RUN);
    CHECK(res.step_status[1] == SUBGOAL_CHAIN_RESULT_T_STEP_NOT_RUN);
    CHECK(res.executed_total == 0.0 && res.executed_duration[0] == 0.0);
    CHECK(strcmp((const char *)res.action_type[1], "dribble_ball") == 0);
    CHECK_EQ_INT(sg_exec_get_summary(ex, &sum), SG_OK);
    CHECK(res.predicted_total == sum.predicted_total && res.predicted_total > 0.0);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);

    /* step 0 succeeds; the state of its final status is bound into step 1 */
    sg_msg_init_robot_state(&rs);
    rs.request_id = 42;
    rs.step = 0;
    rs.seq = 5;
    rs.x = 3.05;
    rs.y = 0.98;
    rs.phi = s0.params[6] + 0.01;
    rs.v = 0.2;
    sg_msg_state_of(&rs, &ms);
    rep.step = 0;
    rep.succeeded = 1;
    rep.duration = 2.25;
    rep.state = &ms;
    CHECK_EQ_INT(sg_exec_report(ex, &rep), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s1, &k), SG_OK);
    CHECK_EQ_INT(k, 1);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 42, 0, 120, &ar), SG_OK);
    CHECK(ar.step == 1 && ar.attempt == 0 && ar.utime == 120);
    CHECK(strcmp((const char *)ar.action_type, "dribble_ball") == 0);
    CHECK(ar.params[0] == 3.05 && ar.params[1] == 0.98 && ar.params[3] == 0.2);
    /* the heading id was free in [-pi, pi]: the measured heading, moved by a whole turn if it
     * lies beyond +pi */
    CHECK_NEAR(ar.params[2], s0.params[6] + 0.01 > SG_PI ? s0.params[6] + 0.01 - SG_TWO_PI
                                                       : s0.params[6] + 0.01, 1e-12);
    CHECK(ar.params[4] == 1.0 && ar.params[5] == 3.0 && ar.params[6] == 2.6 && ar.params[7] == 0.0);
    CHECK(ar.predicted_duration == s1.predicted);
    rep.step = 1;
    rep.succeeded = 0;
    rep.duration = 0.5;
    rep.state = NULL;
    CHECK_EQ_INT(sg_exec_report(ex, &rep), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 42, 0, 130, &ar), SG_E_EXEC_PHASE);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED, 7,
                                    "step 2: lost_ball", &res), SG_OK);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED && res.error_code == 0);
    CHECK(res.failed_step == 1 && res.executed_total == 2.75);
    CHECK(res.executed_duration[0] == 2.25 && res.executed_duration[1] == 0.5);
    CHECK(res.step_status[0] == SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED);
    CHECK(res.step_status[1] == SUBGOAL_CHAIN_RESULT_T_STEP_FAILED);
    CHECK(res.predicted_duration[0] == s0.predicted && res.predicted_duration[1] == s1.predicted);
    CHECK(res.evaluations[0] == (int32_t)s0.evaluations);
    CHECK(res.evaluations[1] == (int32_t)s1.evaluations);
    CHECK(res.n_params[0] == 8 && res.n_params[1] == 8);
    CHECK(res.params[0][6] == s0.params[6] && res.params[1][0] == 3.05);
    CHECK(strcmp((const char *)res.error_text, "step 2: lost_ball") == 0);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&cr2, 0, sizeof cr2);
    CHECK_EQ_INT(sg_msg_decode_chain_result(g_buf, len, &cr2, &err), SG_OK);
    CHECK(memcmp(&res, &cr2, sizeof res) == 0);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, 2, 7, NULL, &res), SG_OK);
    CHECK_EQ_INT(res.error_text[0], 0); /* the executor's failure: no library code, no text */

    /* a failure of the executive names its code and step (1-based, as the other texts) */
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    rep.step = 0;
    rep.succeeded = 1;
    rep.duration = -1.0;
    CHECK_EQ_INT(sg_exec_report(ex, &rep), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, 2, 7, NULL, &res), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED && res.failed_step == 0);
    CHECK_EQ_INT(res.error_code, SG_E_EXEC_DURATION);
    CHECK(strcmp((const char *)res.error_text, "SG_E_EXEC_DURATION at step 1") == 0);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);
    /* timeout and abort */
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_TIMEOUT, SG_OK), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, 2, 7, NULL, &res), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT && res.failed_step == 0);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_abort(ex, SG_EXEC_ABORTED, SG_E_ARGUMENT), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 42, 2, 7, NULL, &res), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED && res.error_code == SG_E_ARGUMENT);
    /* a success */
    CHECK_EQ_INT(sg_msg_build_chain(&g_req, &g_reg, models, 2, c, &err), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    rep.duration = 1.0;
    rep.state = NULL;
    CHECK_EQ_INT(sg_exec_report(ex, &rep), SG_OK);
    rep.step = 1;
    CHECK_EQ_INT(sg_exec_report(ex, &rep), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 43, 2, 7, NULL, &res), SG_OK);
    CHECK(res.status == SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED && res.failed_step == -1);
    CHECK(res.request_id == 43 && res.executed_total == 2.0);
    CHECK(res.step_status[1] == SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    /* chains longer than a message can carry */
    {
        const int32_t one[1] = {1};
        sg_model m1;
        sg_executive *ex17 = NULL;
        static unsigned char t1[256];
        CHECK_EQ_INT(sg_model_view(t1, one_leaf_table(t1, 1, "direct1"), &m1), SG_OK);
        CHECK_EQ_INT(sg_chain_init(chain_mem, sizeof chain_mem, 17, 4, &c), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
        for (j = 0; j < 17; ++j)
            CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m1, one, 1), SG_OK);
        sg_refine_defaults(&o);
        CHECK(sg_exec_size(17, 4, &o) <= sizeof g_exec_mem);
        CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, 17, 4, &o, &ex17), SG_OK);
        CHECK_EQ_INT(sg_exec_start(ex17, c, &o), SG_OK);
        CHECK_EQ_INT(sg_exec_phase_of(ex17), SG_EXEC_READY);
        CHECK_EQ_INT(sg_msg_exec_action_request(ex17, 1, 0, 1, &ar), SG_E_MSG_CAPACITY);
        CHECK_EQ_INT(sg_msg_exec_result(ex17, 1, 2, 1, NULL, &res), SG_E_MSG_CAPACITY);
    }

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

/* Wire format v2: attempt, the state embedded in a status, state seq; the request -> options and
 * message -> state conversions. */
static void test_v2_fields(void)
{
    subgoal_action_status_t as, as2;
    subgoal_action_request_t ar;
    subgoal_robot_state_t rs;
    subgoal_chain_result_t cr;
    sg_refine_options o, d;
    sg_state st;
    sg_msg_error err;
    size_t len;
    int v;

    CHECK_EQ_INT(SUBGOAL_ACTION_REQUEST_T_FORMAT_VERSION, 2);
    CHECK_EQ_INT(SUBGOAL_ACTION_STATUS_T_FORMAT_VERSION, 2);
    CHECK_EQ_INT(SUBGOAL_ROBOT_STATE_T_FORMAT_VERSION, 2);
    CHECK_EQ_INT(SUBGOAL_CHAIN_RESULT_T_FORMAT_VERSION, 2);
    CHECK_EQ_INT(SUBGOAL_CHAIN_REQUEST_T_FORMAT_VERSION, 1);
    CHECK_EQ_INT(SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING, 5);
    /* an initialised status (embedded state included) passes its own check */
    sg_msg_init_action_status(&as);
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_OK);
    CHECK_EQ_INT(as.state.step, -1);
    as.attempt = 4;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    as.request_id = 77;
    as.step = 3;
    as.state.request_id = 77;
    as.state.step = 3;
    as.state.seq = 123456789012LL;
    as.state.utime = 1700000000000001LL;
    as.state.x = -1.5;
    as.state.n_joints = 2;
    as.state.q[1] = 0.25;
    CHECK_EQ_INT(sg_msg_encode_action_status(&as, g_buf, sizeof g_buf, &len), SG_OK);
    memset(&as2, 0, sizeof as2);
    CHECK_EQ_INT(sg_msg_decode_action_status(g_buf, len, &as2, &err), SG_OK);
    CHECK(memcmp(&as, &as2, sizeof as) == 0);
    CHECK(as2.attempt == 4 && as2.state.seq == 123456789012LL && as2.state.q[1] == 0.25);
    as.attempt = -1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    CHECK(strcmp(err.field, "attempt") == 0);
    as.attempt = 0;
    /* a fault of the embedded state is reported as "state" */
    as.state.format_version = 1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_VERSION);
    CHECK(strcmp(err.field, "state") == 0);
    as.state.format_version = 2;
    as.state.phi = NAN;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_NONFINITE_INPUT);
    CHECK(strcmp(err.field, "state") == 0);
    as.state.phi = 0.0;
    as.state.seq = -1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    as.state.seq = 0;
    as.state.step = 16;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_INVALID);
    as.state.step = 15;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_OK);

    sg_msg_init_robot_state(&rs);
    CHECK(rs.step == -1 && rs.seq == 0 && rs.format_version == 2);
    rs.seq = INT64_MAX;
    CHECK_EQ_INT(sg_msg_encode_robot_state(&rs, g_buf, sizeof g_buf, &len), SG_OK);
    rs.seq = -5;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_MSG_INVALID);
    CHECK(strcmp(err.field, "seq") == 0);
    rs.seq = 1;
    rs.step = -2;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_MSG_INVALID);

    sg_msg_init_action_request(&ar);
    ar.n_steps = 1;
    ar.n_params = 1;
    CHECK_EQ_INT(sg_msg_set_name(ar.action_type, 32, "direct1"), SG_OK);
    ar.attempt = INT32_MAX;
    CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_OK);
    ar.attempt = -1;
    CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_E_MSG_INVALID);
    CHECK(strcmp(err.field, "attempt") == 0);

    sg_msg_init_chain_result(&cr);
    cr.status = SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING;
    CHECK_EQ_INT(sg_msg_check_chain_result(&cr, &err), SG_OK);
    cr.status = 6;
    CHECK_EQ_INT(sg_msg_check_chain_result(&cr, &err), SG_E_MSG_ENUM);

    /* request -> refinement options */
    sg_refine_defaults(&d);
    sg_msg_refine_options(NULL, &o);
    CHECK(o.strategy == d.strategy && o.budget == d.budget && o.seed == d.seed);
    CHECK_EQ_INT(o.max_actions, SG_MSG_MAX_ACTIONS);
    soccer_request(&g_req);
    sg_msg_refine_options(&g_req, &o);
    CHECK_EQ_INT(o.strategy, SG_STRATEGY_REFINED);
    CHECK_EQ_INT(o.budget, 500);
    CHECK_EQ_INT(o.seed, 7);
    CHECK(o.horizon == SG_REFINE_HORIZON_ALL);
    CHECK(o.mode == d.mode && o.stall == d.stall && o.population == d.population);
    CHECK(o.first_action == 0 && o.x0 == NULL && o.lower == NULL && o.upper == NULL);
    g_req.strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY;
    g_req.horizon = 1; /* the message counts the actions refined together */
    g_req.seed = (int64_t)0x0000000500000003LL;
    sg_msg_refine_options(&g_req, &o);
    CHECK_EQ_INT(o.strategy, SG_STRATEGY_GREEDY);
    CHECK_EQ_INT(o.horizon, 0);
    CHECK_EQ_INT(o.seed, 3u ^ 5u);
    g_req.strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT;
    g_req.eval_budget = 0;
    g_req.horizon = 3;
    g_req.seed = -1;
    sg_msg_refine_options(&g_req, &o);
    CHECK_EQ_INT(o.strategy, SG_STRATEGY_DEFAULT);
    CHECK_EQ_INT(o.budget, 1);
    CHECK_EQ_INT(o.horizon, 2);
    CHECK_EQ_INT(o.seed, 0u); /* 0xFFFFFFFF ^ 0xFFFFFFFF */
    sg_msg_refine_options(&g_req, NULL); /* no crash */

    /* message -> measured state */
    sg_msg_init_robot_state(&rs);
    rs.x = 1.0;
    rs.y = 2.0;
    rs.phi = -3.0;
    rs.v = -0.5;
    rs.q[0] = 9.0; /* beyond n_joints: not measured */
    sg_msg_state_of(&rs, &st);
    CHECK_EQ_INT(st.valid, SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) |
                               SG_STATE_BIT(SG_VAR_PHI) | SG_STATE_BIT(SG_VAR_V));
    CHECK(st.value[SG_VAR_X] == 1.0 && st.value[SG_VAR_Y] == 2.0 && st.value[SG_VAR_PHI] == -3.0);
    CHECK(st.value[SG_VAR_V] == -0.5 && st.value[SG_VAR_Q1] == 0.0);
    rs.n_joints = 1;
    sg_msg_state_of(&rs, &st);
    CHECK(!(st.valid & SG_STATE_BIT(SG_VAR_Q1)));
    rs.n_joints = 3;
    rs.q[1] = -1.25;
    rs.dq[0] = 0.5;
    rs.dq[1] = -0.75;
    rs.q[2] = 7.0;
    sg_msg_state_of(&rs, &st);
    CHECK_EQ_INT(st.valid, 0x1FEu); /* bits 1..8 */
    CHECK(st.value[SG_VAR_Q1] == 9.0 && st.value[SG_VAR_Q2] == -1.25);
    CHECK(st.value[SG_VAR_DQ1] == 0.5 && st.value[SG_VAR_DQ2] == -0.75);
    sg_msg_state_of(NULL, &st);
    CHECK_EQ_INT(st.valid, 0);
    for (v = 1; v < SG_STATE_VAR_END; ++v)
        CHECK(st.value[v] == 0.0);
}

/* Limits at their ends: counts of exactly the capacity, the last printable character and DEL,
 * adjacent duplicate ids, the last reason before OTHER, every array checked for finiteness, two
 * joints, index 0 and long fields in reject texts, a negative prediction. */
static void test_boundaries(void)
{
    subgoal_robot_state_t rs;
    subgoal_action_status_t as;
    subgoal_action_request_t ar;
    subgoal_chain_result_t res;
    sg_msg_error err, e;
    sg_state st;
    size_t len;
    int32_t i;
    char out[SG_MSG_NAME_BYTES], ref[SG_MSG_TEXT_BYTES + 32];
    /* names: printable ASCII 0x20 .. 0x7e; DEL (0x7f) and controls are not */
    {
        uint8_t nm[SG_MSG_NAME_BYTES];
        memset(nm, 0, sizeof nm);
        nm[0] = 'a';
        nm[1] = 0x7e;
        nm[2] = 0x20;
        CHECK_EQ_INT(sg_msg_get_name(nm, sizeof nm, out, sizeof out), SG_OK);
        CHECK(strcmp(out, "a~ ") == 0);
        nm[1] = 0x7f;
        CHECK_EQ_INT(sg_msg_get_name(nm, sizeof nm, out, sizeof out), SG_E_MSG_NAME);
        nm[1] = 0x1f;
        CHECK_EQ_INT(sg_msg_get_name(nm, sizeof nm, out, sizeof out), SG_E_MSG_NAME);
        nm[1] = 0x80;
        CHECK_EQ_INT(sg_msg_get_name(nm, sizeof nm, out, sizeof out), SG_E_MSG_NAME);
        soccer_request(&g_req);
        g_req.model_name[1][0] = 'm';
        g_req.model_name[1][1] = 0x7f;
        CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, &g_reg, &err), SG_E_MSG_NAME);
        CHECK(strcmp(err.field, "model_name") == 0 && err.index == 1);
    }
    /* ids: a duplicate of the id just before is a duplicate too */
    soccer_request(&g_req);
    g_req.id[5] = g_req.id[4];
    CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, &g_reg, &err), SG_E_DUPLICATE);
    CHECK(strcmp(err.field, "id") == 0 && err.index == 5);
    soccer_request(&g_req);
    g_req.id[1] = g_req.id[0];
    CHECK_EQ_INT(decode_raw(&g_req, &err), SG_E_DUPLICATE);
    CHECK_EQ_INT(err.index, 1);
    /* robot states with exactly SG_MSG_MAX_JOINTS joints and SG_MSG_MAX_OBJECTS objects */
    sg_msg_init_robot_state(&rs);
    rs.n_joints = (int32_t)SG_MSG_MAX_JOINTS;
    rs.n_objects = (int32_t)SG_MSG_MAX_OBJECTS;
    for (i = 0; i < rs.n_objects; ++i) {
        CHECK_EQ_INT(sg_msg_set_name(rs.object_name[i], SG_MSG_NAME_BYTES, "cup"), SG_OK);
        rs.object_pos[i][0] = i;
    }
    for (i = 0; i < rs.n_joints; ++i) {
        rs.q[i] = 0.125 * i;
        rs.dq[i] = -0.125 * i;
    }
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_robot_state(&rs, g_buf, sizeof g_buf, &len), SG_OK);
    rs.n_objects = (int32_t)SG_MSG_MAX_OBJECTS + 1;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_MSG_CAPACITY);
    CHECK(strcmp(err.field, "n_objects") == 0);
    rs.n_objects = 0;
    /* every joint array is checked: the last velocity not finite */
    rs.dq[SG_MSG_MAX_JOINTS - 1u] = NAN;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_NONFINITE_INPUT);
    CHECK(strcmp(err.field, "dq") == 0);
    rs.dq[SG_MSG_MAX_JOINTS - 1u] = 0.0;
    rs.dq[0] = -INFINITY;
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_E_NONFINITE_INPUT);
    CHECK(strcmp(err.field, "dq") == 0);
    rs.dq[0] = 0.0;
    rs.n_joints = 1;
    rs.dq[1] = NAN; /* beyond n_joints: not read */
    CHECK_EQ_INT(sg_msg_check_robot_state(&rs, &err), SG_OK);
    rs.dq[1] = 0.0;
    /* chain requests and action requests with exactly the capacity of actions and steps */
    {
        static const int32_t one[1] = {1};
        sg_msg_init_chain_request(&g_req);
        g_req.strategy = SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT;
        set_id(&g_req, 1, 1, 0.0, 1.0, 0);
        for (i = 0; i < (int32_t)SG_MSG_MAX_ACTIONS; ++i)
            add_action(&g_req, "direct1", one, 1);
        /* (no registry: direct1 is not a built-in of g_reg) */
        CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, NULL, &err), SG_OK);
        g_req.n_actions = (int32_t)SG_MSG_MAX_ACTIONS + 1;
        CHECK_EQ_INT(sg_msg_check_chain_request(&g_req, NULL, &err), SG_E_MSG_CAPACITY);
        sg_msg_init_action_request(&ar);
        ar.n_steps = (int32_t)SG_MSG_MAX_ACTIONS;
        ar.step = ar.n_steps - 1;
        ar.n_params = (int32_t)SG_MAX_PARAMS;
        CHECK_EQ_INT(sg_msg_set_name(ar.action_type, SG_MSG_NAME_BYTES, "direct16"), SG_OK);
        CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_OK);
    }
    /* two joints are the arm's first two: q1, q2, dq1, dq2 measured */
    sg_msg_init_robot_state(&rs);
    rs.n_joints = 2;
    rs.q[0] = 0.5;
    rs.q[1] = -1.5;
    rs.dq[0] = 0.25;
    rs.dq[1] = -0.25;
    sg_msg_state_of(&rs, &st);
    CHECK_EQ_INT(st.valid, 0x1FEu); /* bits 1..8 */
    CHECK(st.value[SG_VAR_Q1] == 0.5 && st.value[SG_VAR_Q2] == -1.5);
    CHECK(st.value[SG_VAR_DQ1] == 0.25 && st.value[SG_VAR_DQ2] == -0.25);
    /* reasons: NONE .. ABORTED and OTHER; ABORTED is the last before the gap */
    sg_msg_init_action_status(&as);
    as.step = 0;
    as.status = SUBGOAL_ACTION_STATUS_T_STATUS_FAILED;
    as.duration = 0.5;
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_ABORTED;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_OK);
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_OTHER;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_OK);
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_ABORTED + 1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_ENUM);
    as.reason = SUBGOAL_ACTION_STATUS_T_REASON_NONE - 1;
    CHECK_EQ_INT(sg_msg_check_action_status(&as, &err), SG_E_MSG_ENUM);
    /* reject texts: index 0 is an index; a long text is cut at 63 characters and stays a valid
     * NUL-terminated name (the reference: snprintf of the same pieces into 64 bytes) */
    e.status = SG_E_DUPLICATE;
    e.field = "id";
    e.index = 0;
    e.sub = -1;
    sg_msg_result_reject(7, 1, e.status, &e, &res);
    CHECK(strcmp((const char *)res.error_text, "SG_E_DUPLICATE id[0]") == 0);
    e.status = SG_E_UNDEFINED_ID;
    e.field = "param_id";
    e.sub = 0;
    sg_msg_result_reject(7, 1, e.status, &e, &res);
    CHECK(strcmp((const char *)res.error_text, "SG_E_UNDEFINED_ID param_id[0][0]") == 0);
    e.status = SG_E_RANGE_INVERTED;
    e.field = "a_field_name_far_longer_than_the_sixty_three_characters_of_a_text";
    e.index = 12;
    e.sub = 3;
    sg_msg_result_reject(7, 1, e.status, &e, &res);
    (void)snprintf(ref, SG_MSG_TEXT_BYTES, "%s %s[%d][%d]", "SG_E_RANGE_INVERTED", e.field,
                   (int)e.index, (int)e.sub);
    CHECK_EQ_INT(strlen(ref), SG_MSG_TEXT_BYTES - 1u);
    CHECK(memcmp(res.error_text, ref, SG_MSG_TEXT_BYTES) == 0);
    CHECK_EQ_INT(res.error_text[SG_MSG_TEXT_BYTES - 1u], 0);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_chain_result(&res, g_buf, sizeof g_buf, &len), SG_OK);
}

/* A model that predicts a negative duration (-2 + 0 p): the action request and the result carry
 * 0 (durations are never negative on the wire) and pass their checks. */
static void test_negative_prediction(void)
{
    static unsigned char t1[256];
    static double chain_mem[1024];
    const int32_t one[1] = {1};
    sg_model m1;
    sg_chain *c = NULL;
    sg_refine_options o;
    sg_executive *ex = NULL;
    sg_exec_step s0;
    subgoal_action_request_t ar;
    subgoal_chain_result_t res;
    sg_msg_error err;
    size_t len = one_leaf_table(t1, 1, "direct1");
    tb_f64(t1 + 64 + 16 + 24, -2.0); /* the leaf's constant */
    tb_f64(t1 + 64 + 16 + 24 + 8, 0.0);
    tb_fix_crc(t1, len);
    CHECK_EQ_INT(sg_model_view(t1, len, &m1), SG_OK);
    CHECK_EQ_INT(sg_chain_init(chain_mem, sizeof chain_mem, 2, 4, &c), SG_OK);
    CHECK_EQ_INT(sg_chain_set_free(c, 1, 0.0, 1.0, 0), SG_OK);
    CHECK_EQ_INT(sg_chain_add_action(c, sg_direct_type(1), &m1, one, 1), SG_OK);
    sg_refine_defaults(&o);
    CHECK(sg_exec_size(2, 4, &o) <= sizeof g_exec_mem);
    CHECK_EQ_INT(sg_exec_init(g_exec_mem, sizeof g_exec_mem, 2, 4, &o, &ex), SG_OK);
    CHECK_EQ_INT(sg_exec_start(ex, c, &o), SG_OK);
    CHECK_EQ_INT(sg_exec_current(ex, &s0, NULL), SG_OK);
    CHECK(s0.predicted == -2.0);
    CHECK_EQ_INT(sg_msg_exec_action_request(ex, 5, 0, 1, &ar), SG_OK);
    CHECK(ar.predicted_duration == 0.0);
    CHECK_EQ_INT(sg_msg_check_action_request(&ar, &err), SG_OK);
    CHECK_EQ_INT(sg_msg_encode_action_request(&ar, g_buf, sizeof g_buf, &len), SG_OK);
    CHECK_EQ_INT(sg_msg_exec_result(ex, 5, 2, 1, NULL, &res), SG_OK);
    CHECK(res.predicted_duration[0] == 0.0 && res.predicted_total == 0.0);
    CHECK_EQ_INT(sg_msg_check_chain_result(&res, &err), SG_OK);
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
    test_v2_fields();
    test_names();
    test_boundaries();
    test_negative_prediction();
    return check_summary("test_messages");
}
