/* Decode, check, build and encode the LCM messages (subgoal/messages.h). No heap, no stdio; the
 * wire format is lcm-gen's (libsubgoal/src/lcm/, compiled through lcm_types.c).
 *
 * One codec: every message type has one descriptor (msg_type: its lcm-gen functions, its
 * check, its format version, its name), and one generic path frames, decodes, checks and
 * encodes over descriptors; the typed functions of messages.h are one-line calls into it. The
 * executive's messages for a controller are in messages_exec.c. */
#include "subgoal/messages.h"

#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* The message capacities and the library's limits must agree (C99 static assertions). */
#define SG_MSG_STATIC_ASSERT(name, cond) typedef char sg_msg_assert_##name[(cond) ? 1 : -1]
SG_MSG_STATIC_ASSERT(params, SUBGOAL_CHAIN_REQUEST_T_MAX_PARAMS == SG_MAX_PARAMS);
SG_MSG_STATIC_ASSERT(name_len, SUBGOAL_CHAIN_REQUEST_T_NAME_BYTES == SG_TYPE_NAME_MAX + 1u);
SG_MSG_STATIC_ASSERT(name_bytes, SG_MSG_NAME_BYTES == SUBGOAL_CHAIN_REQUEST_T_NAME_BYTES);
SG_MSG_STATIC_ASSERT(actions, SG_MSG_MAX_ACTIONS == SUBGOAL_CHAIN_REQUEST_T_MAX_ACTIONS);
SG_MSG_STATIC_ASSERT(ids, SG_MSG_MAX_IDS == SUBGOAL_CHAIN_REQUEST_T_MAX_IDS);
SG_MSG_STATIC_ASSERT(ids_array, sizeof(((subgoal_chain_request_t *)0)->id) ==
                                    SG_MSG_MAX_IDS * sizeof(int32_t));
SG_MSG_STATIC_ASSERT(actions_array, sizeof(((subgoal_chain_request_t *)0)->param_id) ==
                                        SG_MSG_MAX_ACTIONS * SG_MAX_PARAMS * sizeof(int32_t));
SG_MSG_STATIC_ASSERT(req_params, sizeof(((subgoal_action_request_t *)0)->params) ==
                                     SG_MAX_PARAMS * sizeof(double));
SG_MSG_STATIC_ASSERT(res_steps, SUBGOAL_CHAIN_RESULT_T_MAX_STEPS == SG_MSG_MAX_ACTIONS);
SG_MSG_STATIC_ASSERT(res_params, sizeof(((subgoal_chain_result_t *)0)->params) ==
                                     SG_MSG_MAX_ACTIONS * SG_MAX_PARAMS * sizeof(double));
SG_MSG_STATIC_ASSERT(text, SUBGOAL_ACTION_STATUS_T_TEXT_BYTES == SG_MSG_TEXT_BYTES &&
                               SUBGOAL_CHAIN_RESULT_T_TEXT_BYTES == SG_MSG_TEXT_BYTES);
SG_MSG_STATIC_ASSERT(joints, SUBGOAL_ROBOT_STATE_T_MAX_JOINTS == SG_MSG_MAX_JOINTS &&
                                 SUBGOAL_ROBOT_STATE_T_MAX_OBJECTS == SG_MSG_MAX_OBJECTS);

/* --- errors ------------------------------------------------------------------------------- */

static sg_status fail(sg_msg_error *err, sg_status st, const char *field, int32_t index,
                      int32_t sub)
{
    if (err) {
        err->status = st;
        err->field = field;
        err->index = index;
        err->sub = sub;
    }
    return st;
}

static void ok(sg_msg_error *err) { (void)fail(err, SG_OK, "", -1, -1); }

/* --- names -------------------------------------------------------------------------------- */

/* Printable ASCII, then a NUL, then only zero bytes. */
static sg_status name_ok(const uint8_t *b, size_t n, int allow_empty)
{
    size_t i = 0;
    while (i < n && b[i] != 0u) {
        if (b[i] < 0x20u || b[i] > 0x7eu)
            return SG_E_MSG_NAME;
        ++i;
    }
    if (i == n || (i == 0 && !allow_empty))
        return SG_E_MSG_NAME;
    for (; i < n; ++i)
        if (b[i] != 0u)
            return SG_E_MSG_NAME;
    return SG_OK;
}

sg_status sg_msg_set_name(uint8_t *dst, size_t n, const char *src)
{
    size_t len;
    if (!dst || !src)
        return SG_E_NULL;
    len = strlen(src);
    if (len >= n)
        return SG_E_ARGUMENT;
    memset(dst, 0, n);
    memcpy(dst, src, len);
    return SG_OK;
}

void sg_msg_set_text(uint8_t *dst, size_t n, const char *src)
{
    size_t i;
    if (!dst || n == 0u)
        return;
    memset(dst, 0, n);
    if (!src)
        return;
    for (i = 0; i + 1u < n && src[i] != '\0'; ++i) /* non-ASCII bytes become '?' */
        dst[i] = ((unsigned char)src[i] >= 0x20u && (unsigned char)src[i] <= 0x7eu)
                     ? (uint8_t)src[i] : (uint8_t)'?';
}

sg_status sg_msg_get_name(const uint8_t *src, size_t n, char *out, size_t out_size)
{
    if (!src || !out)
        return SG_E_NULL;
    if (out_size < n)
        return SG_E_ARGUMENT;
    if (name_ok(src, n, 1) != SG_OK)
        return SG_E_MSG_NAME;
    memcpy(out, src, n); /* NUL-terminated by name_ok */
    return SG_OK;
}

/* --- the message types: one descriptor each ----------------------------------------------- */

/* One LCM message type: lcm-gen's functions behind untyped pointers, the library's check, the
 * format version this library speaks and where the struct keeps it. */
typedef struct msg_type {
    const char *name;                  /* the LCM type, e.g. "subgoal_chain_request_t" */
    int64_t (*hash)(void);             /* the 8-byte fingerprint that starts the encoding */
    int (*decode)(const void *buf, int offset, int maxlen, void *msg);
    int (*encode)(void *buf, int offset, int maxlen, const void *msg);
    int (*encoded_size)(const void *msg);
    /* messages.h's check (the registry is read only by chain requests) */
    sg_status (*check)(const void *msg, const sg_registry *registry, sg_msg_error *err);
    int16_t format_version;            /* the expected format_version */
    size_t size, version_at;           /* sizeof the struct, offsetof its format_version */
    int needs_registry;                /* decoding requires a registry */
} msg_type;

/* The typed adapters of lcm-gen's functions for type T (a function must not be called through a
 * pointer of another type, so the descriptor holds these rather than cast pointers). */
#define MSG_ADAPTERS(T)                                                                        \
    SG_MSG_STATIC_ASSERT(T##_version, sizeof(((T *)0)->format_version) == sizeof(int16_t));    \
    static int T##_dec(const void *b, int off, int max, void *m)                               \
    {                                                                                          \
        return T##_decode(b, off, max, (T *)m);                                                \
    }                                                                                          \
    static int T##_enc(void *b, int off, int max, const void *m)                               \
    {                                                                                          \
        return T##_encode(b, off, max, (const T *)m);                                          \
    }                                                                                          \
    static int T##_size(const void *m) { return T##_encoded_size((const T *)m); }

/* The check of type T (messages.h's sg_msg_check_<name>, without a registry). */
#define MSG_CHECK(T, name)                                                                     \
    static sg_status T##_check(const void *m, const sg_registry *registry, sg_msg_error *err) \
    {                                                                                          \
        (void)registry;                                                                        \
        return sg_msg_check_##name((const T *)m, err);                                         \
    }

#define MSG_TYPE(T, version, needs_registry)                                                   \
    {#T, __##T##_get_hash, T##_dec, T##_enc, T##_size, T##_check, version, sizeof(T),           \
     offsetof(T, format_version), needs_registry}

MSG_ADAPTERS(subgoal_chain_request_t)
MSG_ADAPTERS(subgoal_action_request_t)
MSG_ADAPTERS(subgoal_action_status_t)
MSG_ADAPTERS(subgoal_robot_state_t)
MSG_ADAPTERS(subgoal_chain_result_t)

static sg_status subgoal_chain_request_t_check(const void *m, const sg_registry *registry,
                                               sg_msg_error *err)
{
    return sg_msg_check_chain_request((const subgoal_chain_request_t *)m, registry, err);
}
MSG_CHECK(subgoal_action_request_t, action_request)
MSG_CHECK(subgoal_action_status_t, action_status)
MSG_CHECK(subgoal_robot_state_t, robot_state)
MSG_CHECK(subgoal_chain_result_t, chain_result)

static const msg_type k_chain_request =
    MSG_TYPE(subgoal_chain_request_t, SUBGOAL_CHAIN_REQUEST_T_FORMAT_VERSION, 1);
static const msg_type k_action_request =
    MSG_TYPE(subgoal_action_request_t, SUBGOAL_ACTION_REQUEST_T_FORMAT_VERSION, 0);
static const msg_type k_action_status =
    MSG_TYPE(subgoal_action_status_t, SUBGOAL_ACTION_STATUS_T_FORMAT_VERSION, 0);
static const msg_type k_robot_state =
    MSG_TYPE(subgoal_robot_state_t, SUBGOAL_ROBOT_STATE_T_FORMAT_VERSION, 0);
static const msg_type k_chain_result =
    MSG_TYPE(subgoal_chain_result_t, SUBGOAL_CHAIN_RESULT_T_FORMAT_VERSION, 0);

static const msg_type *const k_types[] = {&k_chain_request, &k_action_request, &k_action_status,
                                          &k_robot_state, &k_chain_result};

#undef MSG_ADAPTERS
#undef MSG_CHECK
#undef MSG_TYPE

/* --- over descriptors: version, init, the head of every check ----------------------------- */

static int16_t version_of(const msg_type *t, const void *msg)
{
    int16_t v;
    memcpy(&v, (const unsigned char *)msg + t->version_at, sizeof v);
    return v;
}

/* Zeroes a message and sets its format_version; 0 for NULL. */
static int init_msg(const msg_type *t, void *msg)
{
    if (!msg)
        return 0;
    memset(msg, 0, t->size);
    memcpy((unsigned char *)msg + t->version_at, &t->format_version, sizeof t->format_version);
    return 1;
}

/* What every check starts with: the error record reset, the message present, its version. */
static sg_status check_head(const msg_type *t, const void *msg, sg_msg_error *err)
{
    ok(err);
    if (!msg)
        return fail(err, SG_E_NULL, "", -1, -1);
    if (version_of(t, msg) != t->format_version)
        return fail(err, SG_E_MSG_VERSION, "format_version", -1, -1);
    return SG_OK;
}

/* --- the generic codec: frames, decode, encode -------------------------------------------- */

/* Length and LCM fingerprint (8 bytes, big-endian) before the generated decoder runs. */
static sg_status pre_decode(const void *buf, size_t len, int64_t hash, sg_msg_error *err)
{
    const unsigned char *b = (const unsigned char *)buf;
    uint64_t h = 0;
    int i;
    if (!buf)
        return fail(err, SG_E_NULL, "", -1, -1);
    if (len < 8u || len > (size_t)INT_MAX)
        return fail(err, SG_E_MSG_DECODE, "", -1, -1);
    for (i = 0; i < 8; ++i)
        h = (h << 8) | b[i];
    if (h != (uint64_t)hash)
        return fail(err, SG_E_MSG_TYPE, "", -1, -1);
    return SG_OK;
}

/* The generated decoder returns the bytes it read or < 0 (truncated); a message must use the
 * whole buffer, so trailing bytes are an error too. */
static sg_status post_decode(int n, size_t len, int version, int expected, sg_msg_error *err)
{
    if (n < 0 || (size_t)n != len)
        return fail(err, SG_E_MSG_DECODE, "", -1, -1);
    if (version != expected)
        return fail(err, SG_E_MSG_VERSION, "format_version", -1, -1);
    return SG_OK;
}

static sg_status pre_encode(int size, void *buf, size_t cap, size_t *len)
{
    if (!buf || !len)
        return SG_E_NULL;
    *len = 0;
    if (size < 0 || cap < (size_t)size)
        return SG_E_MSG_BUFFER;
    return SG_OK;
}

static sg_status post_encode(int n, int size, size_t *len)
{
    if (n != size)
        return SG_E_MSG_BUFFER; /* cannot happen: the size was checked */
    *len = (size_t)n;
    return SG_OK;
}

#define CAP_INT(cap) ((int)((cap) > (size_t)INT_MAX ? (size_t)INT_MAX : (cap)))

/* Decodes len bytes (exactly one message of type t) into msg and checks it. */
static sg_status decode(const msg_type *t, const void *buf, size_t len,
                        const sg_registry *registry, void *msg, sg_msg_error *err)
{
    sg_status st;
    int n;
    ok(err);
    if (!msg || (t->needs_registry && !registry))
        return fail(err, SG_E_NULL, "", -1, -1);
    if ((st = pre_decode(buf, len, t->hash(), err)) != SG_OK)
        return st;
    n = t->decode(buf, 0, (int)len, msg); /* before reading msg */
    st = post_decode(n, len, version_of(t, msg), t->format_version, err);
    return st != SG_OK ? st : t->check(msg, registry, err);
}

/* Checks msg (without a registry) and encodes it into buf; *len the encoded size. */
static sg_status encode(const msg_type *t, const void *msg, void *buf, size_t cap, size_t *len)
{
    sg_status st;
    int size;
    if (len)
        *len = 0;
    if ((st = t->check(msg, NULL, NULL)) != SG_OK)
        return st;
    size = t->encoded_size(msg);
    if ((st = pre_encode(size, buf, cap, len)) != SG_OK)
        return st;
    return post_encode(t->encode(buf, 0, CAP_INT(cap), msg), size, len);
}

#undef CAP_INT

/* --- init --------------------------------------------------------------------------------- */

void sg_msg_init_chain_request(subgoal_chain_request_t *m) { (void)init_msg(&k_chain_request, m); }

void sg_msg_init_action_request(subgoal_action_request_t *m)
{
    (void)init_msg(&k_action_request, m);
}

void sg_msg_init_action_status(subgoal_action_status_t *m)
{
    if (init_msg(&k_action_status, m)) /* the embedded state too: it passes its own check */
        sg_msg_init_robot_state(&m->state);
}

void sg_msg_init_robot_state(subgoal_robot_state_t *m)
{
    if (init_msg(&k_robot_state, m))
        m->step = -1;
}

void sg_msg_init_chain_result(subgoal_chain_result_t *m)
{
    if (init_msg(&k_chain_result, m))
        m->failed_step = -1;
}

/* --- field checks ------------------------------------------------------------------------- */

static sg_status count_ok(int32_t n, int32_t lo, uint32_t cap, const char *field,
                          sg_msg_error *err)
{
    if (n < lo)
        return fail(err, SG_E_MSG_INVALID, field, -1, -1);
    if ((uint32_t)n > cap)
        return fail(err, SG_E_MSG_CAPACITY, field, -1, -1);
    return SG_OK;
}

static sg_status finite_all(const double *v, int32_t n, const char *field, int32_t index,
                            sg_msg_error *err)
{
    int32_t j;
    for (j = 0; j < n; ++j)
        if (!isfinite(v[j]))
            return fail(err, SG_E_NONFINITE_INPUT, field, index, index < 0 ? -1 : j);
    return SG_OK;
}

static sg_status duration_ok(double d, const char *field, int32_t index, sg_msg_error *err)
{
    if (!isfinite(d))
        return fail(err, SG_E_NONFINITE_INPUT, field, index, -1);
    if (d < 0.0)
        return fail(err, SG_E_MSG_INVALID, field, index, -1);
    return SG_OK;
}

static int find_id_slot(const subgoal_chain_request_t *m, int32_t id)
{
    int32_t k;
    for (k = 0; k < m->n_ids; ++k)
        if (m->id[k] == id)
            return (int)k;
    return -1;
}

/* --- chain requests ----------------------------------------------------------------------- */

static sg_status check_ids(const subgoal_chain_request_t *m, sg_msg_error *err)
{
    int32_t k, i;
    for (k = 0; k < m->n_ids; ++k) {
        if (m->id_free[k] != 0 && m->id_free[k] != 1)
            return fail(err, SG_E_MSG_INVALID, "id_free", k, -1);
        if (m->id_angular[k] != 0 && m->id_angular[k] != 1)
            return fail(err, SG_E_MSG_INVALID, "id_angular", k, -1);
        for (i = 0; i < k; ++i)
            if (m->id[i] == m->id[k])
                return fail(err, SG_E_DUPLICATE, "id", k, -1);
        if (!isfinite(m->id_value[k]))
            return fail(err, SG_E_NONFINITE_INPUT, "id_value", k, -1);
        if (m->id_free[k]) {
            if (!isfinite(m->id_lo[k]))
                return fail(err, SG_E_NONFINITE_INPUT, "id_lo", k, -1);
            if (!isfinite(m->id_hi[k]))
                return fail(err, SG_E_NONFINITE_INPUT, "id_hi", k, -1);
            if (m->id_lo[k] > m->id_hi[k])
                return fail(err, SG_E_RANGE_INVERTED, "id_lo", k, -1);
            if (m->id_lo[k] == m->id_hi[k])
                return fail(err, SG_E_RANGE_EMPTY, "id_lo", k, -1);
        }
    }
    return SG_OK;
}

static sg_status find_type(const subgoal_chain_request_t *m, int32_t a,
                           const sg_registry *registry, const sg_action_type **type)
{
    char name[SG_MSG_NAME_BYTES];
    memcpy(name, m->action_type[a], sizeof name); /* NUL-terminated: checked by name_ok */
    return sg_registry_find(registry, name, type);
}

static sg_status check_action(const subgoal_chain_request_t *m, int32_t a,
                              const sg_registry *registry, sg_msg_error *err)
{
    int32_t j, n = m->n_params[a];
    if (name_ok(m->action_type[a], SG_MSG_NAME_BYTES, 0) != SG_OK)
        return fail(err, SG_E_MSG_NAME, "action_type", a, -1);
    if (name_ok(m->model_name[a], SG_MSG_NAME_BYTES, 1) != SG_OK)
        return fail(err, SG_E_MSG_NAME, "model_name", a, -1);
    if (n < 1)
        return fail(err, SG_E_MSG_INVALID, "n_params", a, -1);
    if ((uint32_t)n > SG_MAX_PARAMS)
        return fail(err, SG_E_MSG_CAPACITY, "n_params", a, -1);
    if (registry) {
        const sg_action_type *type = NULL;
        sg_status st = find_type(m, a, registry, &type);
        if (st != SG_OK)
            return fail(err, st, "action_type", a, -1);
        if ((uint32_t)n != type->n_params)
            return fail(err, SG_E_PARAM_COUNT, "n_params", a, -1);
    }
    for (j = 0; j < n; ++j) {
        if (find_id_slot(m, m->param_id[a][j]) < 0)
            return fail(err, SG_E_UNDEFINED_ID, "param_id", a, j);
        if (!isfinite(m->param_scale[a][j]))
            return fail(err, SG_E_NONFINITE_INPUT, "param_scale", a, j);
        if (m->param_scale[a][j] == 0.0)
            return fail(err, SG_E_MSG_INVALID, "param_scale", a, j);
        if (!isfinite(m->param_offset[a][j]))
            return fail(err, SG_E_NONFINITE_INPUT, "param_offset", a, j);
    }
    return SG_OK;
}

sg_status sg_msg_check_chain_request(const subgoal_chain_request_t *m,
                                     const sg_registry *registry, sg_msg_error *err)
{
    sg_status st;
    int32_t a;
    if ((st = check_head(&k_chain_request, m, err)) != SG_OK)
        return st;
    if (m->strategy < SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT ||
        m->strategy > SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED)
        return fail(err, SG_E_MSG_ENUM, "strategy", -1, -1);
    if (m->horizon < 0)
        return fail(err, SG_E_MSG_INVALID, "horizon", -1, -1);
    if (m->eval_budget < 0)
        return fail(err, SG_E_MSG_INVALID, "eval_budget", -1, -1);
    if (m->eval_budget == 0 && m->strategy != SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT)
        return fail(err, SG_E_BUDGET, "eval_budget", -1, -1);
    if ((st = count_ok(m->n_ids, 0, SG_MSG_MAX_IDS, "n_ids", err)) != SG_OK)
        return st;
    if ((st = count_ok(m->n_actions, 1, SG_MSG_MAX_ACTIONS, "n_actions", err)) != SG_OK)
        return st;
    if ((st = check_ids(m, err)) != SG_OK)
        return st;
    for (a = 0; a < m->n_actions; ++a)
        if ((st = check_action(m, a, registry, err)) != SG_OK)
            return st;
    return SG_OK;
}

static const sg_model *find_model(const sg_model_entry *models, size_t n_models,
                                  const char *name)
{
    size_t i;
    for (i = 0; i < n_models; ++i)
        if (models[i].name && models[i].model && strcmp(models[i].name, name) == 0)
            return models[i].model;
    return NULL;
}

static sg_status build(const subgoal_chain_request_t *m, const sg_registry *registry,
                       const sg_model_entry *models, size_t n_models, sg_chain *chain,
                       sg_msg_error *err)
{
    int32_t k, a, j;
    sg_status st;
    for (k = 0; k < m->n_ids; ++k) {
        st = m->id_free[k] ? sg_chain_set_free(chain, m->id[k], m->id_lo[k], m->id_hi[k],
                                               m->id_angular[k])
                           : sg_chain_bind(chain, m->id[k], m->id_value[k]);
        if (st != SG_OK)
            return fail(err, st, "id", k, -1);
    }
    for (a = 0; a < m->n_actions; ++a) {
        const sg_action_type *type = NULL;
        const sg_model *model = NULL;
        sg_param_ref refs[SG_MAX_PARAMS];
        if ((st = find_type(m, a, registry, &type)) != SG_OK)
            return fail(err, st, "action_type", a, -1);
        if (models) {
            char name[SG_MSG_NAME_BYTES];
            memcpy(name, m->model_name[a][0] ? m->model_name[a] : m->action_type[a], sizeof name);
            model = find_model(models, n_models, name);
            if (!model)
                return fail(err, SG_E_NO_MODEL, "model_name", a, -1);
        }
        for (j = 0; j < m->n_params[a]; ++j) {
            refs[j].id = m->param_id[a][j];
            refs[j].scale = m->param_scale[a][j];
            refs[j].offset = m->param_offset[a][j];
        }
        st = sg_chain_add_action_refs(chain, type, model, refs, (size_t)m->n_params[a]);
        if (st == SG_E_MODEL_TYPE || st == SG_E_FEATURE_COUNT) /* the model does not fit */
            return fail(err, st, "model_name", a, -1);
        if (st != SG_OK)
            return fail(err, st, "action_type", a, -1);
    }
    if (models) { /* complete: the free ranges within the domains (sg_chain_validate) */
        size_t fa, fj;
        st = sg_chain_validate_detail(chain, &fa, &fj);
        if (st != SG_OK)
            return fail(err, st, fj != SIZE_MAX ? "param_id" : "model_name", (int32_t)fa,
                        fj != SIZE_MAX ? (int32_t)fj : -1);
    }
    return SG_OK;
}

sg_status sg_msg_build_chain(const subgoal_chain_request_t *msg, const sg_registry *registry,
                             const sg_model_entry *models, size_t n_models, sg_chain *chain,
                             sg_msg_error *err)
{
    sg_status st;
    ok(err);
    if (!msg || !registry || !chain)
        return fail(err, SG_E_NULL, "", -1, -1);
    if ((st = sg_msg_check_chain_request(msg, registry, err)) != SG_OK)
        return st;
    sg_chain_clear(chain);
    st = build(msg, registry, models, n_models, chain, err);
    if (st != SG_OK)
        sg_chain_clear(chain); /* never leave half a chain behind */
    return st;
}

sg_status sg_msg_decode_chain_request(const void *buf, size_t len, const sg_registry *registry,
                                      subgoal_chain_request_t *msg, sg_msg_error *err)
{
    return decode(&k_chain_request, buf, len, registry, msg, err);
}

sg_status sg_msg_encode_chain_request(const subgoal_chain_request_t *msg, void *buf, size_t cap,
                                      size_t *len)
{
    return encode(&k_chain_request, msg, buf, cap, len);
}

/* --- action requests ---------------------------------------------------------------------- */

sg_status sg_msg_check_action_request(const subgoal_action_request_t *m, sg_msg_error *err)
{
    sg_status st;
    if ((st = check_head(&k_action_request, m, err)) != SG_OK)
        return st;
    if ((st = count_ok(m->n_steps, 1, SG_MSG_MAX_ACTIONS, "n_steps", err)) != SG_OK)
        return st;
    if (m->step < 0 || m->step >= m->n_steps)
        return fail(err, SG_E_MSG_INVALID, "step", -1, -1);
    if (m->attempt < 0)
        return fail(err, SG_E_MSG_INVALID, "attempt", -1, -1);
    if (name_ok(m->action_type, SG_MSG_NAME_BYTES, 0) != SG_OK)
        return fail(err, SG_E_MSG_NAME, "action_type", -1, -1);
    if ((st = count_ok(m->n_params, 1, SG_MAX_PARAMS, "n_params", err)) != SG_OK)
        return st;
    if ((st = finite_all(m->params, m->n_params, "params", -1, err)) != SG_OK)
        return st;
    return duration_ok(m->predicted_duration, "predicted_duration", -1, err);
}

sg_status sg_msg_decode_action_request(const void *buf, size_t len, subgoal_action_request_t *msg,
                                       sg_msg_error *err)
{
    return decode(&k_action_request, buf, len, NULL, msg, err);
}

sg_status sg_msg_encode_action_request(const subgoal_action_request_t *msg, void *buf, size_t cap,
                                       size_t *len)
{
    return encode(&k_action_request, msg, buf, cap, len);
}

/* --- action status ------------------------------------------------------------------------ */

static int reason_known(int32_t r)
{
    return (r >= SUBGOAL_ACTION_STATUS_T_REASON_NONE &&
            r <= SUBGOAL_ACTION_STATUS_T_REASON_ABORTED) ||
           r == SUBGOAL_ACTION_STATUS_T_REASON_OTHER;
}

sg_status sg_msg_check_action_status(const subgoal_action_status_t *m, sg_msg_error *err)
{
    sg_status st;
    if ((st = check_head(&k_action_status, m, err)) != SG_OK)
        return st;
    if (m->step < 0 || (uint32_t)m->step >= SG_MSG_MAX_ACTIONS)
        return fail(err, SG_E_MSG_INVALID, "step", -1, -1);
    if (m->attempt < 0)
        return fail(err, SG_E_MSG_INVALID, "attempt", -1, -1);
    if (m->status < SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED ||
        m->status > SUBGOAL_ACTION_STATUS_T_STATUS_FAILED)
        return fail(err, SG_E_MSG_ENUM, "status", -1, -1);
    if ((st = duration_ok(m->duration, "duration", -1, err)) != SG_OK)
        return st;
    if (!reason_known(m->reason))
        return fail(err, SG_E_MSG_ENUM, "reason", -1, -1);
    /* a failure names its reason; anything else has none */
    if ((m->status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED) ==
        (m->reason == SUBGOAL_ACTION_STATUS_T_REASON_NONE))
        return fail(err, SG_E_MSG_INVALID, "reason", -1, -1);
    if (name_ok(m->reason_text, SG_MSG_TEXT_BYTES, 1) != SG_OK)
        return fail(err, SG_E_MSG_NAME, "reason_text", -1, -1);
    if ((st = sg_msg_check_robot_state(&m->state, err)) != SG_OK) {
        if (err)
            err->field = "state"; /* the embedded state, whichever of its fields */
        return st;
    }
    return SG_OK;
}

sg_status sg_msg_decode_action_status(const void *buf, size_t len, subgoal_action_status_t *msg,
                                      sg_msg_error *err)
{
    return decode(&k_action_status, buf, len, NULL, msg, err);
}

sg_status sg_msg_encode_action_status(const subgoal_action_status_t *msg, void *buf, size_t cap,
                                      size_t *len)
{
    return encode(&k_action_status, msg, buf, cap, len);
}

/* --- robot state -------------------------------------------------------------------------- */

sg_status sg_msg_check_robot_state(const subgoal_robot_state_t *m, sg_msg_error *err)
{
    sg_status st;
    int32_t i;
    if ((st = check_head(&k_robot_state, m, err)) != SG_OK)
        return st;
    if (m->step < -1 || m->step >= (int32_t)SG_MSG_MAX_ACTIONS)
        return fail(err, SG_E_MSG_INVALID, "step", -1, -1);
    if (m->seq < 0)
        return fail(err, SG_E_MSG_INVALID, "seq", -1, -1);
    if (!isfinite(m->x) || !isfinite(m->y) || !isfinite(m->phi) || !isfinite(m->v) ||
        !isfinite(m->omega))
        return fail(err, SG_E_NONFINITE_INPUT, "x, y, phi, v, omega", -1, -1);
    if ((st = count_ok(m->n_joints, 0, SG_MSG_MAX_JOINTS, "n_joints", err)) != SG_OK)
        return st;
    if ((st = finite_all(m->q, m->n_joints, "q", -1, err)) != SG_OK ||
        (st = finite_all(m->dq, m->n_joints, "dq", -1, err)) != SG_OK)
        return st;
    if ((st = count_ok(m->n_objects, 0, SG_MSG_MAX_OBJECTS, "n_objects", err)) != SG_OK)
        return st;
    for (i = 0; i < m->n_objects; ++i) {
        if (name_ok(m->object_name[i], SG_MSG_NAME_BYTES, 0) != SG_OK)
            return fail(err, SG_E_MSG_NAME, "object_name", i, -1);
        if ((st = finite_all(m->object_pos[i], 3, "object_pos", i, err)) != SG_OK)
            return st;
    }
    return SG_OK;
}

sg_status sg_msg_decode_robot_state(const void *buf, size_t len, subgoal_robot_state_t *msg,
                                    sg_msg_error *err)
{
    return decode(&k_robot_state, buf, len, NULL, msg, err);
}

sg_status sg_msg_encode_robot_state(const subgoal_robot_state_t *msg, void *buf, size_t cap,
                                    size_t *len)
{
    return encode(&k_robot_state, msg, buf, cap, len);
}

/* --- chain results ------------------------------------------------------------------------ */

sg_status sg_msg_check_chain_result(const subgoal_chain_result_t *m, sg_msg_error *err)
{
    sg_status st;
    int32_t s;
    if ((st = check_head(&k_chain_result, m, err)) != SG_OK)
        return st;
    if (m->status < SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED ||
        m->status > SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING)
        return fail(err, SG_E_MSG_ENUM, "status", -1, -1);
    if (m->strategy < SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT ||
        m->strategy > SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED)
        return fail(err, SG_E_MSG_ENUM, "strategy", -1, -1);
    if (name_ok(m->error_text, SG_MSG_TEXT_BYTES, 1) != SG_OK)
        return fail(err, SG_E_MSG_NAME, "error_text", -1, -1);
    if ((st = count_ok(m->n_steps, 0, SG_MSG_MAX_ACTIONS, "n_steps", err)) != SG_OK)
        return st;
    if (m->failed_step < -1 || m->failed_step >= m->n_steps)
        return fail(err, SG_E_MSG_INVALID, "failed_step", -1, -1);
    for (s = 0; s < m->n_steps; ++s) {
        if (name_ok(m->action_type[s], SG_MSG_NAME_BYTES, 0) != SG_OK)
            return fail(err, SG_E_MSG_NAME, "action_type", s, -1);
        if (m->step_status[s] < SUBGOAL_CHAIN_RESULT_T_STEP_NOT_RUN ||
            m->step_status[s] > SUBGOAL_CHAIN_RESULT_T_STEP_FAILED)
            return fail(err, SG_E_MSG_ENUM, "step_status", s, -1);
        if ((st = duration_ok(m->predicted_duration[s], "predicted_duration", s, err)) != SG_OK ||
            (st = duration_ok(m->executed_duration[s], "executed_duration", s, err)) != SG_OK)
            return st;
        if (m->n_params[s] < 0)
            return fail(err, SG_E_MSG_INVALID, "n_params", s, -1);
        if ((uint32_t)m->n_params[s] > SG_MAX_PARAMS)
            return fail(err, SG_E_MSG_CAPACITY, "n_params", s, -1);
        if ((st = finite_all(m->params[s], m->n_params[s], "params", s, err)) != SG_OK)
            return st;
        if (m->evaluations[s] < 0)
            return fail(err, SG_E_MSG_INVALID, "evaluations", s, -1);
    }
    if ((st = duration_ok(m->predicted_total, "predicted_total", -1, err)) != SG_OK)
        return st;
    return duration_ok(m->executed_total, "executed_total", -1, err);
}

sg_status sg_msg_decode_chain_result(const void *buf, size_t len, subgoal_chain_result_t *msg,
                                     sg_msg_error *err)
{
    return decode(&k_chain_result, buf, len, NULL, msg, err);
}

sg_status sg_msg_encode_chain_result(const subgoal_chain_result_t *msg, void *buf, size_t cap,
                                     size_t *len)
{
    return encode(&k_chain_result, msg, buf, cap, len);
}

/* --- for a controller --------------------------------------------------------------------- */

sg_status sg_msg_peek_request_id(const void *buf, size_t len, int64_t *request_id)
{
    const unsigned char *b = (const unsigned char *)buf;
    uint64_t h = 0, id = 0;
    size_t t;
    int i, known = 0;
    if (!buf || !request_id)
        return SG_E_NULL;
    if (len < 8u)
        return SG_E_MSG_DECODE;
    for (i = 0; i < 8; ++i)
        h = (h << 8) | b[i];
    for (t = 0; t < sizeof k_types / sizeof k_types[0]; ++t)
        known |= (h == (uint64_t)k_types[t]->hash());
    if (!known)
        return SG_E_MSG_TYPE;
    if (len < 8u + 8u + 2u + 8u)
        return SG_E_MSG_DECODE;
    for (i = 0; i < 8; ++i)
        id = (id << 8) | b[18 + i];
    memcpy(request_id, &id, sizeof id);
    return SG_OK;
}
