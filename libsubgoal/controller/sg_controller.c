/* sg_controller: the onboard control loop of subgoal as a reference firmware program (issue 6).
 *
 *   build/bin/sg_controller --lcm-url URL --models DIR [--world W] [--timeout S] [--stats FILE]
 *
 * On a chain request (SUBGOAL_CHAIN_REQUEST) it decodes and validates the request, builds the
 * chain with the model tables loaded at start, refines it with the requested strategy, horizon,
 * budget and seed, and publishes the first action request (SUBGOAL_ACTION_REQUEST). It then waits
 * for that action's final status (SUBGOAL_ACTION_STATUS). When the action succeeded it binds the
 * values it used (sg_refine_commit) and then the measured state (the last SUBGOAL_STATE of the
 * step) into the chain: the ids of the step's goal state and of the next step's start state
 * become bound to the measured values (receding horizon), re-refines the rest and publishes the
 * next action request, and so on. At the end, or at the first failure or timeout, it publishes
 * the chain result (SUBGOAL_CHAIN_RESULT): per step the predicted and executed durations, the
 * values sent and the refinement's evaluations.
 *
 * Models: every DIR/<name>.sgmt is loaded at start and known by its file stem (e.g.
 * "soccer-goto_pose"); it is also known by its action type (the table header's name, else the part
 * of the stem after the last '-') when no other loaded table claims that type. A chain request
 * names each action's model in model_name, or leaves it empty to use its type's table. --world W
 * loads only W-*.sgmt (so type names are unique).
 *
 * Faults: a request that does not decode or validate (malformed or truncated bytes, unknown action
 * type, counts beyond capacity, no model) gets a REJECTED chain result naming the field; a chain
 * request while a chain runs is REJECTED (SG_E_CAPACITY: one chain at a time); no sign of life
 * from the executor for --timeout s (no status or state of the step) ends the chain with TIMEOUT;
 * a FAILED action ends it with FAILED. Every fault is logged on stderr and the loop keeps serving.
 *
 * Memory: everything is static or on the stack, sized by the message capacities (16 actions,
 * 256 ids); the loop itself never allocates (liblcm does, for its buffers). Stats: the time from
 * receiving a final action status to having published the next action request (commit, bind,
 * refinement, encoding, publish) is measured with CLOCK_MONOTONIC; --stats FILE writes those
 * samples (microseconds) as JSON when the program stops (SIGINT/SIGTERM). */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "subgoal/messages.h"
#include "subgoal/refine.h"

#define SGC_MAX_MODELS 64u
#define SGC_MODEL_ARENA (8u * 1024u * 1024u)  /* bytes of all model tables together */
#define SGC_PATH 512u
#define SGC_CHAIN_BYTES (64u * 1024u)        /* >= sg_chain_size(16, 256), checked at start */
#define SGC_WORKSPACE_BYTES (512u * 1024u) /* >= sg_refine_workspace_size(256, ...) */
#define SGC_MAX_SAMPLES 4096u
#define SGC_REG_SLOTS 32u
#define SGX_TEXT 256 /* room for a composed text; messages keep the first 63 characters */

typedef union {
    double d;
    long double ld;
    void *p;
    unsigned char b[1];
} sgc_align;

/* --- static storage ------------------------------------------------------------------------- */
static sgc_align g_arena[SGC_MODEL_ARENA / sizeof(sgc_align)];
static size_t g_arena_used;
static sg_model g_models[SGC_MAX_MODELS];
static char g_stem[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
static char g_short[SGC_MAX_MODELS][SG_MSG_NAME_BYTES];
static size_t g_n_models;
static sg_model_entry g_entries[2u * SGC_MAX_MODELS];
static size_t g_n_entries;

static const sg_action_type *g_slots[SGC_REG_SLOTS];
static sg_registry g_reg;

static sgc_align g_chain_mem[SGC_CHAIN_BYTES / sizeof(sgc_align)];
static sgc_align g_ws[SGC_WORKSPACE_BYTES / sizeof(sgc_align)];
static size_t g_ws_bytes;
static sg_chain *g_chain;

static subgoal_chain_request_t g_req;
static subgoal_chain_result_t g_res;
static subgoal_action_request_t g_ar;
static subgoal_robot_state_t g_state;
static unsigned char g_buf[SG_MSG_MAX_BYTES];

static sg_real g_x[SG_MSG_MAX_IDS];
static sg_real g_xout[SG_MSG_MAX_IDS];
static size_t g_nx;

static double g_overhead_us[SGC_MAX_SAMPLES];
static size_t g_n_overhead;
static double g_chain_overhead[SG_MSG_MAX_ACTIONS];
static size_t g_n_chain_overhead;

static volatile sig_atomic_t g_stop;

/* the running chain */
static struct {
    lcm_t *lc;
    double timeout;
    int verbose;
    int active;
    int32_t step;    /* the step waiting for its final status */
    int have_state;  /* g_state is a state of that step */
    double deadline; /* monotonic s */
    unsigned long chains, rejected, ignored;
} g;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t epoch_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* --- models ----------------------------------------------------------------------------------- */

static int cmp_names(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b);
}

static int load_one(const char *dir, const char *file)
{
    char path[SGC_PATH];
    size_t len = strlen(file), got;
    FILE *f;
    long size;
    unsigned char *dst;
    sg_model *m = &g_models[g_n_models];
    sg_status st;
    const char *dash;
    if (g_n_models >= SGC_MAX_MODELS) {
        fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                (unsigned)SGC_MAX_MODELS, dir);
        return -1;
    }
    if (len - 5u >= SG_MSG_NAME_BYTES) {
        fprintf(stderr, "sg_controller: %s/%s: name longer than %u characters\n", dir, file,
                (unsigned)SG_MSG_NAME_BYTES - 1u);
        return -1;
    }
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, file) >= sizeof path) {
        fprintf(stderr, "sg_controller: path too long: %s/%s\n", dir, file);
        return -1;
    }
    f = fopen(path, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "sg_controller: %s: %s\n", path, strerror(errno));
        if (f)
            fclose(f);
        return -1;
    }
    g_arena_used = (g_arena_used + 15u) & ~(size_t)15u;
    if ((size_t)size > sizeof g_arena - g_arena_used) {
        fprintf(stderr, "sg_controller: %s: the model tables exceed the %u-byte arena\n", path,
                (unsigned)sizeof g_arena);
        fclose(f);
        return -1;
    }
    dst = (unsigned char *)g_arena + g_arena_used;
    got = fread(dst, 1, (size_t)size, f);
    fclose(f);
    if (got != (size_t)size) {
        fprintf(stderr, "sg_controller: %s: short read\n", path);
        return -1;
    }
    st = sg_model_view(dst, (size_t)size, m);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: %s: not a valid model table: %s (%s)\n", path,
                sg_status_name(st), sg_strerror(st));
        return -1;
    }
    g_arena_used += (size_t)size;
    memcpy(g_stem[g_n_models], file, len - 5u);
    g_stem[g_n_models][len - 5u] = '\0';
    dash = strrchr(g_stem[g_n_models], '-');
    snprintf(g_short[g_n_models], SG_MSG_NAME_BYTES, "%s",
             m->name[0] ? m->name : dash ? dash + 1 : g_stem[g_n_models]);
    ++g_n_models;
    return 0;
}

/* Loads the .sgmt files of dir (only those named W-... with a world), in name order. */
static int load_models(const char *dir, const char *world)
{
    static char names[SGC_MAX_MODELS][256];
    size_t n = 0, i, j;
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) {
        fprintf(stderr, "sg_controller: --models %s: %s\n", dir, strerror(errno));
        return -1;
    }
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len <= 5u || strcmp(e->d_name + len - 5u, ".sgmt") != 0 || len >= sizeof names[0])
            continue;
        if (world && (strncmp(e->d_name, world, strlen(world)) != 0 ||
                      e->d_name[strlen(world)] != '-'))
            continue;
        if (n >= SGC_MAX_MODELS) {
            fprintf(stderr, "sg_controller: more than %u model tables in %s\n",
                    (unsigned)SGC_MAX_MODELS, dir);
            closedir(d);
            return -1;
        }
        memcpy(names[n++], e->d_name, len + 1u);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_names);
    for (i = 0; i < n; ++i)
        if (load_one(dir, names[i]) != 0)
            return -1;
    /* the registry of names: stems always, type names when unambiguous */
    for (i = 0; i < g_n_models; ++i) {
        g_entries[g_n_entries].name = g_stem[i];
        g_entries[g_n_entries++].model = &g_models[i];
    }
    for (i = 0; i < g_n_models; ++i) {
        int clash = 0;
        for (j = 0; j < g_n_models; ++j)
            if (j != i && strcmp(g_short[i], g_short[j]) == 0)
                clash = 1;
        for (j = 0; j < g_n_models; ++j)
            if (strcmp(g_short[i], g_stem[j]) == 0)
                clash = 1;
        if (clash) {
            fprintf(stderr, "sg_controller: model %s: type name %s is ambiguous; requests must name "
                            "the model (or use --world)\n", g_stem[i], g_short[i]);
            continue;
        }
        g_entries[g_n_entries].name = g_short[i];
        g_entries[g_n_entries++].model = &g_models[i];
    }
    for (i = 0; i < g_n_models; ++i)
        fprintf(stderr, "sg_controller: model %s (%s): %u features, %u leaves\n", g_stem[i],
                g_short[i], (unsigned)g_models[i].n_features, (unsigned)g_models[i].n_leaves);
    return 0;
}

/* --- publishing ------------------------------------------------------------------------------- */

static void publish_result(void)
{
    size_t len = 0;
    sg_status st;
    g_res.utime = epoch_utime();
    st = sg_msg_encode_chain_result(&g_res, g_buf, sizeof g_buf, &len);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: chain result %lld not encodable: %s\n",
                (long long)g_res.request_id, sg_status_name(st));
        return;
    }
    lcm_publish(g.lc, SG_CHANNEL_CHAIN_RESULT, g_buf, (unsigned)len);
}

static void reject(int64_t id, sg_status st, const sg_msg_error *err, const char *why)
{
    sg_msg_result_reject(id, epoch_utime(), st, err, &g_res);
    fprintf(stderr, "sg_controller: chain request %lld rejected: %s (%s)%s%s\n", (long long)id,
            (const char *)g_res.error_text, sg_strerror(st), why ? ": " : "", why ? why : "");
    ++g.rejected;
    publish_result();
}

static double median(double *v, size_t n)
{
    size_t i, j;
    for (i = 1; i < n; ++i) { /* insertion sort: n <= 16 per chain, 4096 at exit */
        double t = v[i];
        for (j = i; j > 0 && v[j - 1] > t; --j)
            v[j] = v[j - 1];
        v[j] = t;
    }
    return n == 0 ? 0.0 : (n % 2u) ? v[n / 2u] : 0.5 * (v[n / 2u - 1u] + v[n / 2u]);
}

static void finish(int8_t status, sg_status code, const char *text)
{
    sg_msg_result_end(&g_res, status, code, text);
    publish_result();
    g.active = 0;
    ++g.chains;
    fprintf(stderr, "sg_controller: chain %lld %s: %d steps, predicted %.3f s, executed %.3f s, "
                    "loop overhead median %.0f us over %u transitions%s%s\n",
            (long long)g_res.request_id,
            status == SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED ? "succeeded"
            : status == SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED  ? "failed"
            : status == SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT ? "timed out" : "rejected",
            (int)g_res.n_steps, g_res.predicted_total, g_res.executed_total,
            median(g_chain_overhead, g_n_chain_overhead), (unsigned)g_n_chain_overhead,
            text ? ": " : "", text ? text : "");
}

/* Refines from `step` on and publishes the action request of `step`. */
static sg_status send_step(int32_t step)
{
    sg_refine_options o;
    sg_refine_result r;
    sg_real per[SG_MSG_MAX_ACTIONS];
    size_t n_free = sg_chain_n_free(g_chain), len = 0;
    sg_status st;
    char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
    sg_refine_defaults(&o);
    o.strategy = g_req.strategy == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY    ? SG_STRATEGY_GREEDY
                 : g_req.strategy == SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT ? SG_STRATEGY_DEFAULT
                                                                              : SG_STRATEGY_REFINED;
    o.budget = g_req.eval_budget > 0 ? (uint32_t)g_req.eval_budget : 1u;
    o.seed = (uint32_t)((uint64_t)g_req.seed ^ ((uint64_t)g_req.seed >> 32));
    o.first_action = (uint32_t)step;
    /* message: actions refined together (0 = all); refine.h: the current and `horizon` more */
    o.horizon = g_req.horizon <= 0 ? SG_REFINE_HORIZON_ALL : (uint32_t)(g_req.horizon - 1);
    o.max_actions = SG_MSG_MAX_ACTIONS;
    o.x0 = step > 0 && g_nx == n_free ? g_x : NULL;
    memset(&r, 0, sizeof r);
    r.x = g_xout;
    r.n_x = SG_MSG_MAX_IDS;
    r.per_action = per;
    r.n_per_action = SG_MSG_MAX_ACTIONS;
    st = sg_refine(g_chain, &o, g_ws, g_ws_bytes, &r);
    if (st != SG_OK && st != SG_E_NOT_CONVERGED) {
        snprintf(text, sizeof text, "refinement before step %d: %s", (int)step + 1,
                 sg_status_name(st));
        finish(SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED, st, text);
        return st;
    }
    memcpy(g_x, g_xout, n_free * sizeof g_x[0]);
    g_nx = n_free;
    if (step == 0)
        g_res.predicted_total = r.total;
    st = sg_msg_make_action_request(g_chain, (size_t)step, g_x, g_nx, g_req.request_id,
                                    epoch_utime(), &g_ar);
    if (st == SG_OK)
        st = sg_msg_result_sent(&g_res, &g_ar, (int32_t)r.evaluations);
    if (st == SG_OK)
        st = sg_msg_encode_action_request(&g_ar, g_buf, sizeof g_buf, &len);
    if (st != SG_OK) {
        snprintf(text, sizeof text, "action request of step %d: %s", (int)step + 1,
                 sg_status_name(st));
        finish(SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED, st, text);
        return st;
    }
    lcm_publish(g.lc, SG_CHANNEL_ACTION_REQUEST, g_buf, (unsigned)len);
    g.step = step;
    g.have_state = 0;
    g.deadline = mono_now() + g.timeout;
    if (g.verbose)
        fprintf(stderr, "sg_controller: chain %lld step %d sent, predicted %.3f s, %u evaluations\n",
                (long long)g_req.request_id, (int)step + 1, g_ar.predicted_duration,
                (unsigned)r.evaluations);
    return SG_OK;
}

/* --- receding horizon: measured state into the chain ------------------------------------------ */

enum { M_NONE, M_X, M_Y, M_PHI, M_V, M_Q1, M_Q2, M_DQ1, M_DQ2 };

typedef struct state_map {
    const char *type;
    signed char start[SG_MAX_PARAMS]; /* measured quantity of each parameter at the start */
    signed char goal[SG_MAX_PARAMS];  /* ... at the goal */
} state_map;

static const state_map k_maps[] = {
    {"goto_pose", {M_X, M_Y, M_PHI, M_V}, {0, 0, 0, 0, M_X, M_Y, M_PHI, M_V}},
    {"dribble_ball", {M_X, M_Y, M_PHI, M_V}, {0, 0, 0, 0, M_X, M_Y, M_PHI, M_V}},
    {"goto_pose_arm", {M_X, M_Y, M_PHI, M_V, 0, 0, 0, 0, M_Q1, M_Q2},
     {0, 0, 0, 0, M_X, M_Y, M_PHI, M_V, 0, 0, M_Q1, M_Q2}},
    {"reach", {M_Q1, M_Q2, M_DQ1, M_DQ2}, {0, 0, 0, 0, 0, 0, M_Q1, M_Q2, M_DQ1, M_DQ2}},
    {"grip", {0, 0, 0, M_Q1, M_Q2}, {0}},
    {"put", {0, 0, 0, M_Q1, M_Q2}, {0}},
};

static const state_map *map_of(const sg_action_type *t)
{
    size_t i;
    for (i = 0; i < sizeof k_maps / sizeof k_maps[0]; ++i)
        if (strcmp(k_maps[i].type, t->name) == 0)
            return &k_maps[i];
    return NULL;
}

static double measured(const subgoal_robot_state_t *s, int q)
{
    switch (q) {
    case M_X: return s->x;
    case M_Y: return s->y;
    case M_PHI: return s->phi;
    case M_V: return s->v > 0.0 ? s->v : 0.0; /* a speed parameter is >= 0; backing: 0 */
    case M_Q1: return s->n_joints >= 1 ? s->q[0] : NAN;
    case M_Q2: return s->n_joints >= 2 ? s->q[1] : NAN;
    case M_DQ1: return s->n_joints >= 1 ? s->dq[0] : NAN;
    case M_DQ2: return s->n_joints >= 2 ? s->dq[1] : NAN;
    default: return NAN;
    }
}

/* A measured value for an id that the request left free is clamped into the id's range: the
 * range is the next action's precondition (e.g. dribble_ball's start speed in [0, 0.3]), which
 * the executor's goal tolerance may exceed a little; angles are first moved by whole turns
 * towards the range. Ids the request bound take the measured value as it is. */
static double request_range(int32_t id, double value)
{
    int32_t i;
    for (i = 0; i < g_req.n_ids; ++i) {
        double lo = g_req.id_lo[i], hi = g_req.id_hi[i];
        if (g_req.id[i] != id || !g_req.id_free[i])
            continue;
        if (g_req.id_angular[i]) {
            const double turn = 6.283185307179586;
            if (hi - lo >= turn || !(fabs(value) < 1e6))
                return value;
            while (value < lo) /* the smallest representative >= lo */
                value += turn;
            while (value - turn >= lo)
                value -= turn;
            if (value <= hi)
                return value;
            /* outside: the nearer end, going either way round */
            return value - hi <= lo - (value - turn) ? hi : lo;
        }
        return value < lo ? lo : value > hi ? hi : value;
    }
    return value;
}

/* Binds parameter j of action a to the measured value: the id gets (value - offset) / scale; a
 * free id leaves the decision vector. done[] marks ids bound in this round (first wins). */
static sg_status bind_param(size_t a, size_t j, double value, int32_t *done, size_t *n_done)
{
    sg_param_ref ref;
    int k;
    size_t i;
    sg_status st = sg_chain_action_ref(g_chain, a, j, &ref, &k);
    if (st != SG_OK || !isfinite(value))
        return st;
    for (i = 0; i < *n_done; ++i)
        if (done[i] == ref.id)
            return SG_OK;
    if (k >= 0) {
        memmove(&g_x[k], &g_x[k + 1], (g_nx - (size_t)k - 1u) * sizeof g_x[0]);
        --g_nx;
    }
    {
        double raw = (value - ref.offset) / ref.scale, v = request_range(ref.id, raw);
        if (fabs(v - raw) > 1e-9 && fabs(fabs(v - raw) - 6.283185307179586) > 1e-9)
            fprintf(stderr, "sg_controller: chain %lld: measured id %d = %.4f is outside its "
                            "range; bound as %.4f\n", (long long)g_req.request_id, (int)ref.id,
                    raw, v);
        st = sg_chain_bind(g_chain, ref.id, v);
    }
    if (st == SG_OK && *n_done < SG_MSG_MAX_IDS)
        done[(*n_done)++] = ref.id;
    return st;
}

static sg_status bind_measured(int32_t step)
{
    int32_t done[SG_MSG_MAX_IDS];
    size_t n_done = 0, j;
    size_t n_x = g_nx;
    const sg_action_type *t = sg_chain_action_type(g_chain, (size_t)step);
    const sg_action_type *next = sg_chain_action_type(g_chain, (size_t)step + 1u);
    const state_map *m = map_of(t), *mn = next ? map_of(next) : NULL;
    sg_status st = sg_refine_commit(g_chain, (size_t)step, g_x, g_nx, &n_x);
    if (st != SG_OK)
        return st;
    g_nx = n_x;
    if (!g.have_state) {
        fprintf(stderr, "sg_controller: chain %lld step %d: no state received; the next step "
                        "starts from the planned values\n", (long long)g_req.request_id,
                (int)step + 1);
        return SG_OK;
    }
    for (j = 0; m && j < t->n_params; ++j)
        if (m->goal[j] != M_NONE &&
            (st = bind_param((size_t)step, j, measured(&g_state, m->goal[j]), done, &n_done)) != SG_OK)
            return st;
    for (j = 0; mn && j < next->n_params; ++j)
        if (mn->start[j] != M_NONE &&
            (st = bind_param((size_t)step + 1u, j, measured(&g_state, mn->start[j]), done,
                             &n_done)) != SG_OK)
            return st;
    return SG_OK;
}

/* --- handlers --------------------------------------------------------------------------------- */

static void on_chain_request(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    sg_msg_error err;
    sg_status st;
    int64_t id = 0;
    (void)channel;
    (void)user;
    if (sg_msg_peek_request_id(rbuf->data, rbuf->data_size, &id) != SG_OK)
        id = 0;
    if (g.active) {
        char text[SGX_TEXT];
        snprintf(text, sizeof text, "busy with chain %lld", (long long)g_req.request_id);
        /* the running chain's result must not be overwritten: reject into a copy */
        {
            static subgoal_chain_result_t keep;
            keep = g_res;
            reject(id, SG_E_CAPACITY, NULL, text);
            g_res = keep;
        }
        return;
    }
    st = sg_msg_decode_chain_request(rbuf->data, rbuf->data_size, &g_reg, &g_req, &err);
    if (st != SG_OK) {
        reject(id, st, &err, NULL);
        return;
    }
    st = sg_msg_build_chain(&g_req, &g_reg, g_entries, g_n_entries, g_chain, &err);
    if (st == SG_OK)
        st = sg_chain_validate(g_chain);
    if (st != SG_OK) {
        reject(id, st, &err, st == SG_E_NO_MODEL ? "no model table of that name" : NULL);
        return;
    }
    if (sg_chain_n_free(g_chain) > SG_MSG_MAX_IDS) {
        reject(id, SG_E_CAPACITY, NULL, "too many free ids");
        return;
    }
    sg_msg_result_begin(&g_req, epoch_utime(), &g_res);
    g.active = 1;
    g_nx = 0;
    g_n_chain_overhead = 0;
    if (g.verbose)
        fprintf(stderr, "sg_controller: chain %lld: %d actions, %u free\n", (long long)id,
                (int)g_req.n_actions, (unsigned)sg_chain_n_free(g_chain));
    send_step(0);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    double t0 = mono_now();
    subgoal_action_status_t m;
    sg_msg_error err;
    sg_status st;
    char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
    (void)channel;
    (void)user;
    st = sg_msg_decode_action_status(rbuf->data, rbuf->data_size, &m, &err);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: malformed action status ignored: %s field %s\n",
                sg_status_name(st), err.field);
        ++g.ignored;
        return;
    }
    if (!g.active || m.request_id != g_req.request_id || m.step != g.step) {
        if (g.verbose)
            fprintf(stderr, "sg_controller: status of request %lld step %d ignored (not waited "
                            "for)\n", (long long)m.request_id, (int)m.step + 1);
        ++g.ignored;
        return;
    }
    if (m.status == SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED ||
        m.status == SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING) {
        g.deadline = mono_now() + g.timeout;
        return;
    }
    st = sg_msg_result_done(&g_res, &m);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: status of step %d not recorded: %s\n", (int)m.step + 1,
                sg_status_name(st));
        return;
    }
    if (m.status == SUBGOAL_ACTION_STATUS_T_STATUS_FAILED) {
        char reason[SG_MSG_TEXT_BYTES];
        if (sg_msg_get_name(m.reason_text, SG_MSG_TEXT_BYTES, reason, sizeof reason) != SG_OK)
            reason[0] = '\0';
        snprintf(text, sizeof text, "step %d failed (reason %d): %s", (int)m.step + 1,
                 (int)m.reason, reason);
        finish(SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED, SG_OK, text);
        return;
    }
    if (g.step + 1 >= g_req.n_actions) {
        finish(SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED, SG_OK, NULL);
        return;
    }
    st = bind_measured(g.step);
    if (st != SG_OK) {
        snprintf(text, sizeof text, "binding the state after step %d: %s", (int)g.step + 1,
                 sg_status_name(st));
        finish(SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED, st, text);
        return;
    }
    if (send_step(g.step + 1) == SG_OK) {
        double us = (mono_now() - t0) * 1e6;
        if (g_n_overhead < SGC_MAX_SAMPLES)
            g_overhead_us[g_n_overhead++] = us;
        if (g_n_chain_overhead < SG_MSG_MAX_ACTIONS)
            g_chain_overhead[g_n_chain_overhead++] = us;
    }
}

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    subgoal_robot_state_t m;
    sg_msg_error err;
    (void)channel;
    (void)user;
    if (!g.active)
        return;
    if (sg_msg_decode_robot_state(rbuf->data, rbuf->data_size, &m, &err) != SG_OK) {
        fprintf(stderr, "sg_controller: malformed robot state ignored: %s\n", err.field);
        ++g.ignored;
        return;
    }
    if (m.request_id != g_req.request_id || m.step != g.step)
        return;
    g_state = m;
    g.have_state = 1;
    g.deadline = mono_now() + g.timeout;
}

/* --- main --------------------------------------------------------------------------------------- */

static void write_stats(const char *path)
{
    FILE *f = fopen(path, "w");
    size_t i;
    if (!f) {
        fprintf(stderr, "sg_controller: --stats %s: %s\n", path, strerror(errno));
        return;
    }
    fprintf(f, "{\"chains\": %lu, \"rejected\": %lu, \"ignored\": %lu, \"overhead_us\": [",
            g.chains, g.rejected, g.ignored);
    for (i = 0; i < g_n_overhead; ++i)
        fprintf(f, "%s%.3f", i ? ", " : "", g_overhead_us[i]);
    fprintf(f, "]}\n");
    fclose(f);
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: sg_controller --models DIR [--lcm-url URL] [--world W] [--timeout S]\n"
            "                     [--stats FILE] [--verbose]\n"
            "The onboard loop of subgoal: refines chain requests (SUBGOAL_CHAIN_REQUEST), sends\n"
            "their actions one by one (SUBGOAL_ACTION_REQUEST), binds the measured state\n"
            "(SUBGOAL_STATE) at every action boundary, re-refines the rest and publishes the\n"
            "chain result (SUBGOAL_CHAIN_RESULT). Models: DIR/*.sgmt (with --world W only\n"
            "W-*.sgmt). --timeout: seconds without a status or state of the running step before\n"
            "the chain ends with TIMEOUT (default 30). --stats FILE: loop overhead samples (us)\n"
            "as JSON at exit. Stops on SIGINT/SIGTERM.\n");
}

int main(int argc, char **argv)
{
    const char *url = NULL, *dir = NULL, *world = NULL, *stats = NULL;
    sg_refine_options o;
    size_t need;
    sg_status st;
    struct sigaction sa;
    int i, rc = 0;
    g.timeout = 30.0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc)
            url = argv[++i];
        else if (strcmp(a, "--models") == 0 && i + 1 < argc)
            dir = argv[++i];
        else if (strcmp(a, "--world") == 0 && i + 1 < argc)
            world = argv[++i];
        else if (strcmp(a, "--timeout") == 0 && i + 1 < argc)
            g.timeout = strtod(argv[++i], NULL);
        else if (strcmp(a, "--stats") == 0 && i + 1 < argc)
            stats = argv[++i];
        else if (strcmp(a, "--verbose") == 0)
            g.verbose = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "sg_controller: unknown or incomplete option %s\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!dir) {
        fprintf(stderr, "sg_controller: --models DIR is required\n");
        usage(stderr);
        return 2;
    }
    if (!(g.timeout > 0.0 && g.timeout < 1e6)) {
        fprintf(stderr, "sg_controller: --timeout must be a positive number of seconds\n");
        return 2;
    }
    /* static storage must hold the largest chain a message can carry */
    need = sg_chain_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS);
    st = sg_chain_init(g_chain_mem, sizeof g_chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                       &g_chain);
    if (st != SG_OK) {
        fprintf(stderr, "sg_controller: chain of %u bytes: %s\n", (unsigned)need, sg_strerror(st));
        return 1;
    }
    sg_refine_defaults(&o);
    o.max_actions = SG_MSG_MAX_ACTIONS;
    g_ws_bytes = sg_refine_workspace_size(SG_MSG_MAX_IDS, &o);
    if (g_ws_bytes == 0 || g_ws_bytes > sizeof g_ws) {
        fprintf(stderr, "sg_controller: refinement workspace of %u bytes exceeds %u\n",
                (unsigned)g_ws_bytes, (unsigned)sizeof g_ws);
        return 1;
    }
    if (sg_registry_init(&g_reg, g_slots, SGC_REG_SLOTS) != SG_OK ||
        sg_registry_add_builtins(&g_reg) != SG_OK) {
        fprintf(stderr, "sg_controller: action registry\n");
        return 1;
    }
    if (load_models(dir, world) != 0)
        return 1;
    if (g_n_models == 0)
        fprintf(stderr, "sg_controller: warning: no model tables in %s; every chain request will "
                        "be rejected (SG_E_NO_MODEL)\n", dir);
    g.lc = lcm_create(url);
    if (!g.lc) {
        fprintf(stderr, "sg_controller: cannot open LCM at %s\n", url ? url : "(default URL)");
        return 1;
    }
    lcm_subscribe(g.lc, SG_CHANNEL_CHAIN_REQUEST, on_chain_request, NULL);
    lcm_subscribe(g.lc, SG_CHANNEL_ACTION_STATUS, on_status, NULL);
    lcm_subscribe(g.lc, SG_CHANNEL_STATE, on_state, NULL);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "sg_controller: %u models, chain %u bytes, workspace %u bytes, timeout %.1f s, "
                    "on %s\n", (unsigned)g_n_models, (unsigned)need, (unsigned)g_ws_bytes,
            g.timeout, url ? url : "default");
    while (!g_stop) {
        int fd = lcm_get_fileno(g.lc), r;
        fd_set fds;
        struct timeval tv;
        double wait = 0.2;
        if (g.active) {
            double left = g.deadline - mono_now();
            if (left <= 0.0) {
                char text[SGX_TEXT]; /* composed, then cut to the 64-byte field */
                snprintf(text, sizeof text, "no answer for step %d within %.1f s",
                         (int)g.step + 1, g.timeout);
                finish(SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT, SG_OK, text);
                continue;
            }
            if (left < wait)
                wait = left;
        }
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        tv.tv_sec = 0;
        tv.tv_usec = (suseconds_t)(wait * 1e6);
        r = select(fd + 1, &fds, NULL, NULL, &tv);
        if (r > 0 && FD_ISSET(fd, &fds) && lcm_handle(g.lc) != 0) {
            fprintf(stderr, "sg_controller: LCM receive failed\n");
            rc = 1;
            break;
        }
        if (r < 0 && errno != EINTR) {
            fprintf(stderr, "sg_controller: select: %s\n", strerror(errno));
            rc = 1;
            break;
        }
    }
    if (stats)
        write_stats(stats);
    lcm_destroy(g.lc);
    fprintf(stderr, "sg_controller: stopped after %lu chains (%lu rejected, %lu messages "
                    "ignored)\n", g.chains, g.rejected, g.ignored);
    return rc;
}
