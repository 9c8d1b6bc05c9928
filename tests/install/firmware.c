/* A firmware-style program built against an installed libsubgoal (pkg-config): views a model
 * compiled in as bytes, builds a two-action chain in static memory, evaluates its cost, then
 * runs it through the executive (subgoal/executive.h) the way sg_controller does, with a
 * "robot" that ends each action a little off its goal. */
#include <stdio.h>

#include <subgoal/subgoal.h>

/* a one-leaf table over goto_pose's 5 features: duration = 0.5 + 1.0 * dist */
static const unsigned char k_model[] = {
    'S', 'G', 'M', 'T', 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, /* size and CRC are patched below */
    5, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 6, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0xe0, 0x3f, /* 0.5 */
    0, 0, 0, 0, 0, 0, 0xf0, 0x3f, /* 1.0 */
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};

static unsigned char g_table[sizeof k_model];
static double g_chain_mem[256]; /* static, aligned storage: no heap anywhere */
static double g_exec_mem[32768];

/* Executes the chain: refine, send, measure, bind, re-refine. Returns 0 if it went as planned. */
static int execute(sg_chain *chain)
{
    sg_refine_options o;
    sg_executive *ex;
    sg_exec_summary sum;
    sg_exec_step step;
    uint32_t k;
    sg_status st;
    sg_refine_defaults(&o);
    o.budget = 300;
    if (sg_exec_size(2, 16, &o) > sizeof g_exec_mem ||
        sg_exec_init(g_exec_mem, sizeof g_exec_mem, 2, 16, &o, &ex) != SG_OK ||
        sg_exec_start(ex, chain, &o) != SG_OK)
        return 1;
    while (sg_exec_phase_of(ex) == SG_EXEC_READY) {
        sg_step_report r;
        sg_state s;
        if (sg_exec_current(ex, &step, &k) != SG_OK)
            return 1;
        /* the robot stops 2 cm short in x, at the goal heading, at the goal speed */
        s.valid = SG_STATE_BIT(SG_VAR_X) | SG_STATE_BIT(SG_VAR_Y) | SG_STATE_BIT(SG_VAR_PHI) |
                  SG_STATE_BIT(SG_VAR_V);
        s.value[SG_VAR_X] = step.params[4] - 0.02;
        s.value[SG_VAR_Y] = step.params[5];
        s.value[SG_VAR_PHI] = step.params[6];
        s.value[SG_VAR_V] = step.params[7];
        if (k == 1 && step.params[0] != 3.0 - 0.02) /* step 1 starts where step 0 ended */
            return 1;
        r.step = k;
        r.succeeded = 1;
        r.duration = step.predicted;
        r.state = &s;
        if ((st = sg_exec_report(ex, &r)) != SG_OK) {
            printf("firmware: %s\n", sg_strerror(st));
            return 1;
        }
    }
    if (sg_exec_get_summary(ex, &sum) != SG_OK)
        return 1;
    printf("firmware: executive: %s in %u steps, %.3f s (predicted %.3f s), %u ids bound\n",
           sum.end == SG_EXEC_SUCCEEDED ? "succeeded" : "failed", (unsigned)sum.steps_done,
           sum.executed_total, sum.predicted_total, (unsigned)sum.n_bound);
    return sum.end == SG_EXEC_SUCCEEDED && sum.steps_done == 2 && sum.n_bound == 4 ? 0 : 1;
}

int main(void)
{
    sg_model model;
    sg_chain *chain;
    size_t i;
    sg_status st;
    sg_real x[2] = {0.0, 0.1}, total = 0.0, per[2];
    const int32_t a1[8] = {1, 2, 3, 4, 11, 12, 13, 14}, a2[8] = {11, 12, 13, 14, 21, 22, 23, 24};
    uint32_t crc, size = (uint32_t)sizeof k_model;

    for (i = 0; i < sizeof k_model; ++i)
        g_table[i] = k_model[i];
    for (i = 0; i < 4; ++i)
        g_table[8 + i] = (unsigned char)(size >> (8 * i));
    crc = sg_crc32(g_table + 16, sizeof g_table - 16);
    for (i = 0; i < 4; ++i)
        g_table[12 + i] = (unsigned char)(crc >> (8 * i));

    if ((st = sg_model_view(g_table, sizeof g_table, &model)) != SG_OK) {
        printf("firmware: %s\n", sg_strerror(st));
        return 1;
    }
    if (sg_chain_size(2, 16) > sizeof g_chain_mem ||
        sg_chain_init(g_chain_mem, sizeof g_chain_mem, 2, 16, &chain) != SG_OK)
        return 1;
    sg_chain_bind(chain, 1, 0.0); sg_chain_bind(chain, 2, 1.0);
    sg_chain_bind(chain, 3, 0.0); sg_chain_bind(chain, 4, 0.0);
    sg_chain_bind(chain, 11, 3.0); sg_chain_bind(chain, 12, 1.0);
    sg_chain_set_free(chain, 13, -3.14159, 3.14159, 1);
    sg_chain_set_free(chain, 14, 0.0, 0.3, 0);
    sg_chain_bind(chain, 21, 3.0); sg_chain_bind(chain, 22, 5.0);
    sg_chain_bind(chain, 23, 2.6); sg_chain_bind(chain, 24, 0.0);
    if (sg_chain_add_action(chain, &sg_type_goto_pose, &model, a1, 8) != SG_OK ||
        sg_chain_add_action(chain, &sg_type_dribble_ball, &model, a2, 8) != SG_OK)
        return 1;
    st = sg_chain_cost(chain, x, 2, &total, per, 2);
    printf("firmware: installed libsubgoal works: cost %.3f s (%.3f + %.3f)\n", total, per[0],
           per[1]);
    /* distances 3 and 4: 0.5 + 3 + 0.5 + 4 */
    if (!(st == SG_OK && total > 7.999 && total < 8.001))
        return 1;
    return execute(chain);
}
