/* A firmware-style program on the installed libsubgoal (pkg-config --cflags --libs subgoal):
 * the paper's soccer chain, approachBall (goto_pose) then dribbleBall (dribble_ball), from the
 * model tables given on the command line to the encoded action requests the robot would get.
 *
 *   firmware GOTO_POSE.sgmt DRIBBLE_BALL.sgmt
 *
 * Every object lives in static memory sized by the library's size queries (no heap); every
 * call is checked, and the first failure ends the program with its code and sg_strerror text.
 * docs/firmware.md tells the story step by step; README.md here shows the output. */
#include <stdio.h>

#include <subgoal/messages.h>
#include <subgoal/model_file.h>
#include <subgoal/subgoal.h>

#define MAX_ACTIONS 2u
#define MAX_IDS 16u
#define TABLE_BYTES 65536u /* the largest table this firmware accepts */
#define BUDGET 400u        /* cost evaluations per refinement: bounds its time */

/* Static, SG_ALIGN-aligned storage (double arrays), checked against the size queries below. */
static unsigned char g_tables[2][TABLE_BYTES];
static double g_chain_mem[256];
static double g_refine_mem[2048];
static double g_exec_mem[2048];
static unsigned char g_msg[SG_MSG_MAX_BYTES];

/* Stops at the first failing call: its code, its text and what was being done. */
#define TRY(call, what)                                                                     \
    do {                                                                                    \
        sg_status st_ = (call);                                                             \
        if (st_ != SG_OK) {                                                                 \
            fprintf(stderr, "firmware: %s: %s: %s\n", what, sg_status_name(st_),           \
                    sg_strerror(st_));                                                      \
            return 1;                                                                       \
        }                                                                                   \
    } while (0)

/* A workspace and the size the library asks for it. */
static int fits(const char *what, size_t need, size_t have)
{
    printf("  %-22s needs %6lu bytes, has %6lu\n", what, (unsigned long)need,
           (unsigned long)have);
    if (need == 0u || need > have) {
        fprintf(stderr, "firmware: %s: %lu bytes needed, %lu available\n", what,
                (unsigned long)need, (unsigned long)have);
        return 0;
    }
    return 1;
}

/* The soccer chain of the paper's Figure 1: from (0, 1) at rest to the ball at (3, 1), arriving
 * with a free heading (id 13, a full turn) and a free speed (id 14, dribbleBall's start
 * condition [0, 0.3] m/s), then to (1, 3) with heading 2.6 at rest. */
static int build_chain(sg_chain *chain, const sg_registry *reg, const sg_model *approach,
                       const sg_model *dribble)
{
    static const int32_t ids_approach[8] = {1, 2, 3, 4, 11, 12, 13, 14};
    static const int32_t ids_dribble[8] = {11, 12, 13, 14, 21, 22, 23, 24};
    static const struct {
        int32_t id;
        sg_real value;
    } bound[] = {{1, 0.0}, {2, 1.0}, {3, 0.0}, {4, 0.0}, {11, 3.0}, {12, 1.0},
                 {21, 1.0}, {22, 3.0}, {23, 2.6}, {24, 0.0}};
    size_t i;
    for (i = 0; i < sizeof bound / sizeof bound[0]; ++i)
        TRY(sg_chain_bind(chain, bound[i].id, bound[i].value), "bind");
    TRY(sg_chain_set_free(chain, 13, -SG_PI, SG_PI, 1), "free heading 13");
    TRY(sg_chain_set_free(chain, 14, 0.0, 0.3, 0), "free speed 14");
    TRY(sg_chain_add_action_named(chain, reg, "goto_pose", approach, ids_approach, 8),
        "add approachBall");
    TRY(sg_chain_add_action_named(chain, reg, "dribble_ball", dribble, ids_dribble, 8),
        "add dribbleBall");
    /* models of the right type, free ranges within the parameters' physical domains */
    TRY(sg_chain_validate(chain), "validate the chain");
    return 0;
}

/* Loads a table from a file into its static buffer and checks it against its action type. */
static int load_table(const char *path, unsigned char *buf, const sg_action_type *type,
                      sg_model *model)
{
    sg_status st = sg_model_load_file(path, buf, TABLE_BYTES, model);
    if (st != SG_OK) {
        fprintf(stderr, "firmware: %s: %s: %s\n", path, sg_status_name(st), sg_strerror(st));
        return 1;
    }
    st = sg_model_check_type(model, type);
    if (st != SG_OK) {
        fprintf(stderr, "firmware: %s (for \"%s\", %u features) as %s (%u features): %s: %s\n",
                path, model->name, (unsigned)model->n_features, type->name,
                (unsigned)type->n_features, sg_status_name(st), sg_strerror(st));
        return 1;
    }
    printf("  %s: %s, %u features, %u leaves, depth %u, resolution %.3f s\n", path,
           model->name[0] ? model->name : "(no type name)", (unsigned)model->n_features,
           (unsigned)model->n_leaves, (unsigned)model->depth, model->resolution);
    return 0;
}

/* The prediction of one action by hand: its parameters, the type's features, the model. */
static int predict_by_hand(const sg_chain *chain, size_t action, const sg_real *x, size_t n_x)
{
    const sg_action_type *t = sg_chain_action_type(chain, action);
    const sg_model *m = sg_chain_action_model(chain, action);
    sg_real params[SG_MAX_PARAMS], features[SG_MAX_FEATURES], y;
    uint32_t j;
    TRY(sg_chain_action_params(chain, action, x, n_x, params, t->n_params), "parameters");
    TRY(sg_action_features(t, params, t->n_params, features, t->n_features), "features");
    TRY(sg_model_predict(m, features, t->n_features, &y), "predict");
    printf("  %s features", t->name);
    for (j = 0; j < t->n_features; ++j)
        printf(" %s=%.3f", t->feature_names[j], features[j]);
    printf(" -> %.3f s\n", y);
    return 0;
}

/* Encodes the executive's current step as an action request, decodes it back as the robot
 * would, and prints what the robot receives. */
static int send_step(const sg_executive *ex, int64_t request_id, int64_t utime)
{
    subgoal_action_request_t req, got;
    sg_msg_error err;
    size_t len = 0;
    int32_t j;
    TRY(sg_msg_exec_action_request(ex, request_id, 0, utime, &req), "action request");
    TRY(sg_msg_encode_action_request(&req, g_msg, sizeof g_msg, &len), "encode");
    TRY(sg_msg_decode_action_request(g_msg, len, &got, &err), "decode");
    printf("  step %d/%d: %s, %lu bytes on %s, predicted %.3f s\n   ", (int)got.step + 1,
           (int)got.n_steps, (const char *)got.action_type, (unsigned long)len,
           SG_CHANNEL_ACTION_REQUEST, got.predicted_duration);
    for (j = 0; j < got.n_params; ++j)
        printf(" %.3f", got.params[j]);
    printf("\n");
    return 0;
}

/* The robot of this example: it ends each action 3 cm short in x, otherwise as planned. */
static int run_executive(sg_executive *ex, sg_chain *chain, const sg_refine_options *o)
{
    sg_exec_summary sum;
    TRY(sg_exec_start(ex, chain, o), "start the executive");
    while (sg_exec_phase_of(ex) == SG_EXEC_READY) {
        sg_exec_step step;
        sg_step_report r;
        sg_state s;
        uint32_t k;
        TRY(sg_exec_current(ex, &step, &k), "current step");
        if (send_step(ex, 7, 1000000 * (int64_t)(k + 1)) != 0)
            return 1;
        s.valid = SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) | SG_STATE_BIT(SG_VAR_PHI) |
                  SG_STATE_BIT(SG_VAR_V);
        s.value[SG_VAR_X] = step.params[4] - 0.03;
        s.value[SG_VAR_Y] = step.params[5];
        s.value[SG_VAR_PHI] = step.params[6];
        s.value[SG_VAR_V] = step.params[7];
        r.step = k;
        r.succeeded = 1;
        r.duration = step.predicted;
        r.state = &s;
        TRY(sg_exec_report(ex, &r), "report the step");
    }
    TRY(sg_exec_get_summary(ex, &sum), "summary");
    printf("  chain %s: %u steps, %.3f s executed (%.3f s predicted), %u ids bound from "
           "measurements, %u clamped\n",
           sum.end == SG_EXEC_SUCCEEDED ? "succeeded" : "failed", (unsigned)sum.steps_done,
           sum.executed_total, sum.predicted_total, (unsigned)sum.n_bound,
           (unsigned)sum.n_clamped);
    if (sum.end != SG_EXEC_SUCCEEDED) {
        fprintf(stderr, "firmware: the chain ended at step %d: %s\n", (int)sum.failed_step,
                sg_strerror(sum.code));
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const sg_action_type *slots[8];
    sg_registry reg;
    sg_model approach, dribble;
    sg_chain *chain = NULL;
    sg_executive *ex = NULL;
    sg_refine_options o;
    sg_refine_result r = {0};
    sg_real x0[2], x[2], per0[MAX_ACTIONS], per[MAX_ACTIONS], total0 = 0.0;
    size_t n_free;

    if (argc != 3) {
        fprintf(stderr, "usage: %s GOTO_POSE.sgmt DRIBBLE_BALL.sgmt\n"
                        "  e.g. models/soccer-goto_pose.sgmt models/soccer-dribble_ball.sgmt\n",
                argv[0]);
        return 2;
    }
    printf("libsubgoal %d.%d.%d\n", SG_VERSION_MAJOR, SG_VERSION_MINOR, SG_VERSION_PATCH);

    /* 1. the action types: the built-ins in a registry whose slots this program owns */
    TRY(sg_registry_init(&reg, slots, sizeof slots / sizeof slots[0]), "registry");
    TRY(sg_registry_add_builtins(&reg), "built-in types");

    /* 2. the tables, each checked against the action type it will be attached to */
    printf("tables:\n");
    if (load_table(argv[1], g_tables[0], &sg_type_goto_pose, &approach) != 0 ||
        load_table(argv[2], g_tables[1], &sg_type_dribble_ball, &dribble) != 0)
        return 1;

    /* 3. workspaces: the chain, refinement and the executive, sized by their queries */
    sg_refine_defaults(&o);
    o.budget = BUDGET;
    o.max_actions = MAX_ACTIONS;
    printf("memory (static):\n");
    if (!fits("chain", sg_chain_size(MAX_ACTIONS, MAX_IDS), sizeof g_chain_mem))
        return 1;
    TRY(sg_chain_init(g_chain_mem, sizeof g_chain_mem, MAX_ACTIONS, MAX_IDS, &chain), "chain");
    if (build_chain(chain, &reg, &approach, &dribble) != 0)
        return 1;
    n_free = sg_chain_n_free(chain);
    if (!fits("refinement workspace", sg_refine_workspace_size(n_free, &o), sizeof g_refine_mem) ||
        !fits("executive", sg_exec_size(MAX_ACTIONS, MAX_IDS, &o), sizeof g_exec_mem))
        return 1;

    /* 4. predictions at the default values (heading 0, speed 0 at the ball) */
    printf("default values (the catalogue's rules: heading 0, speed 0 at a way-point):\n");
    TRY(sg_chain_default_x(chain, x0, n_free), "default values");
    if (predict_by_hand(chain, 0, x0, n_free) != 0)
        return 1;
    TRY(sg_chain_cost(chain, x0, n_free, &total0, per0, MAX_ACTIONS), "cost");
    printf("  heading %.3f rad, speed %.3f m/s: %.3f + %.3f = %.3f s\n", x0[0], x0[1], per0[0],
           per0[1], total0);

    /* 5. subgoal refinement of both free values for the whole chain, within the budget */
    r.x = x;
    r.n_x = n_free;
    r.per_action = per;
    r.n_per_action = MAX_ACTIONS;
    TRY(sg_refine(chain, &o, g_refine_mem, sizeof g_refine_mem, &r), "refine");
    printf("refined (%u of %u evaluations):\n", (unsigned)r.evaluations, (unsigned)o.budget);
    printf("  heading %.3f rad, speed %.3f m/s: %.3f + %.3f = %.3f s (%.1f %% faster)\n", x[0],
           x[1], per[0], per[1], r.total, 100.0 * (total0 - r.total) / total0);

    /* 6. execution: the executive refines, sends each step, binds what the robot measured */
    printf("executive:\n");
    TRY(sg_exec_init(g_exec_mem, sizeof g_exec_mem, MAX_ACTIONS, MAX_IDS, &o, &ex), "executive");
    return run_executive(ex, chain, &o);
}
