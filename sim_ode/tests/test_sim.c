/* C tests of the simulator API: physics sanity, determinism, step-wise execution, errors. */
#include "check.h"
#include "sim_ode/sim.h"

#include <string.h>

static void test_reach(void)
{
    sim_world *w;
    sim_result r;
    const double p[12] = {0, 0, 0, 0, 1, 1, 1, 0.5, 0, 0, 2, 2};
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_ARM2, NULL, 1, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "reach", p, 12, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_NEAR(r.final_state.q[0], 1.0, 0.011);
    CHECK_NEAR(r.final_state.q[1], 0.5, 0.011);
    /* a 1 rad move at 1 rad/s cruise and 2 rad/s^2 takes 1.5 s by the profile; the PID lags */
    CHECK(r.duration > 1.5 && r.duration < 2.0);
    CHECK(r.max_joint_speed[0] < 1.1);
    sim_world_destroy(w);
}

/* Synchronised joints with way-point velocities: joint 2 travels 0.1 rad, joint 1 0.8 rad, both
 * asked to arrive at 0.6 rad/s. Joint 2 must cruise slower than its target velocity and speed up
 * at the end, so that it arrives with joint 1 (it used to arrive after 0.3 s and run on to
 * 0.56 rad while joint 1 was still on its way). */
static void test_reach_synchronised(void)
{
    sim_world *w;
    sim_result r;
    const double p[12] = {0, 0, 0, 0, 1, 1, 0.8, 0.1, 0.6, 0.6, 2, 2};
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_ARM2, NULL, 3, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "reach", p, 12, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_NEAR(r.final_state.q[0], 0.8, 0.02);
    CHECK_NEAR(r.final_state.q[1], 0.1, 0.02);
    CHECK_NEAR(r.final_state.dq[0], 0.6, 0.1);
    CHECK_NEAR(r.final_state.dq[1], 0.6, 0.1);
    sim_world_destroy(w);
}

static void test_determinism_and_steps(void)
{
    sim_world *a, *b;
    sim_result ra, rb;
    sim_state s;
    const double p[8] = {0, 0, 0, 0, 3, 1, 1.0, 0};
    int running = 1;
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 42, &a), SIM_OK);
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 42, &b), SIM_OK);
    CHECK_EQ_INT(sim_execute(a, "goto_pose", p, 8, 0, NULL, &ra), SIM_OK);
    /* b step-wise, 7 steps at a time, with state reads in between */
    CHECK_EQ_INT(sim_action_begin(b, "goto_pose", p, 8, 0, NULL), SIM_OK);
    CHECK_EQ_INT(sim_action_begin(b, "goto_pose", p, 8, 0, NULL), SIM_E_BUSY);
    while (running) {
        CHECK_EQ_INT(sim_action_step(b, 7, &running), SIM_OK);
        CHECK_EQ_INT(sim_world_get_state(b, &s), SIM_OK);
    }
    CHECK_EQ_INT(sim_action_result(b, &rb), SIM_OK);
    CHECK(ra.success && rb.success);
    CHECK(ra.duration == rb.duration);
    CHECK(memcmp(&ra.final_state, &rb.final_state, sizeof ra.final_state) == 0);
    sim_world_destroy(a);
    sim_world_destroy(b);
}

static void test_errors(void)
{
    sim_world *w;
    sim_result r;
    const double p[8] = {0, 0, 0, 0.9, 1, 1, 0, 0};
    size_t n;
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 1, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "reach", p, 8, 0, NULL, &r), SIM_E_WRONG_WORLD);
    CHECK_EQ_INT(sim_execute(w, "fly", p, 8, 0, NULL, &r), SIM_E_UNKNOWN_ACTION);
    CHECK_EQ_INT(sim_execute(w, "goto_pose", p, 7, 0, NULL, &r), SIM_E_PARAM_COUNT);
    /* dribbling must start at <= 0.3 m/s */
    CHECK_EQ_INT(sim_execute(w, "dribble_ball", p, 8, 0, NULL, &r), SIM_E_PARAM_RANGE);
    CHECK(strlen(sim_last_error(w)) > 0);
    CHECK_EQ_INT(sim_action_param_count(SIM_WORLD_KITCHEN, "grip", &n), SIM_OK);
    CHECK_EQ_INT((int)n, 5);
    CHECK(strcmp(sim_failure_name(SIM_FAIL_BALL_LOST), "ball_lost") == 0);
    sim_world_destroy(w);
}

static void test_state_traj_advance(void)
{
    sim_world *w;
    sim_state s, t;
    sim_result r;
    sim_sample buf[16];
    sim_traj tr;
    const double p[8] = {0, 0, 0, 0, 0.8, 0, 0, 0};
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 3, &w), SIM_OK);
    CHECK_EQ_INT(sim_default_state(SIM_WORLD_KITCHEN, &s), SIM_OK);
    s.x = -0.5;
    s.y = 0.3;
    s.phi = 0.4;
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
    CHECK_EQ_INT(sim_world_get_state(w, &t), SIM_OK);
    CHECK_NEAR(t.x, -0.5, 1e-9);
    CHECK_NEAR(t.y, 0.3, 1e-9);
    CHECK_NEAR(t.phi, 0.4, 1e-9);
    CHECK_NEAR(t.q[0], s.q[0], 1e-9);
    CHECK_EQ_INT((int)t.n_tables, 2);
    s.lift = 1.0; /* beyond the wrist's travel */
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_E_STATE);
    /* a small trajectory buffer is filled and marked truncated */
    memset(&tr, 0, sizeof tr);
    tr.samples = buf;
    tr.capacity = 16;
    tr.period = 0.1;
    CHECK_EQ_INT(sim_execute(w, "goto_pose", p, 8, 0, &tr, &r), SIM_OK);
    CHECK(r.success);
    CHECK_EQ_INT((int)tr.count, 16);
    CHECK(tr.truncated);
    CHECK_NEAR(buf[1].t - buf[0].t, 0.1, 1e-9);
    /* idle time */
    CHECK_EQ_INT(sim_world_advance(w, 100), SIM_OK);
    CHECK_EQ_INT(sim_world_get_state(w, &t), SIM_OK);
    CHECK_NEAR(t.t, r.final_state.t + 1.0, 1e-9);
    CHECK(fabs(t.v) < 0.05);
    sim_world_destroy(w);
}

int main(void)
{
    test_state_traj_advance();
    test_reach();
    test_reach_synchronised();
    test_determinism_and_steps();
    test_errors();
    return check_summary("test_sim");
}
