/* C tests of the simulator API: physics sanity, determinism, step-wise execution, errors,
 * decoding by the catalogue's roles, world-frame grip and put, every failure reason provoked
 * and checked by its code, driving across +-pi; arm2's profile generator (ctrl.h, internal)
 * lands on its target. */
#include "check.h"
#include "ctrl.h"
#include "sim_ode/sim.h"
#include "subgoal/catalogue.h"

#include <string.h>

#define TABLE_TOP 0.72 /* docs/sim.md: the tables' height */
#define KIT_OPEN 0.14  /* the kitchen gripper's opening */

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
    /* a 1 rad move at 1 rad/s cruise and 2 rad/s^2 takes 1.5 s by the profile (1.592 s while
     * the reference overshot the target and dithered back); the PID is within tolerance then */
    CHECK(r.duration >= 1.5 - 1e-9 && r.duration <= 1.5 + 0.002 + 1e-9);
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

/* --- arm2's profile: arriving at rest costs what the physics costs, nothing more ------------ */

/* The continuous trapezoid from speed u0 to speed w at the target, distance D, cruise vc,
 * acceleration acc (all along the travel, >= 0): peak speed vp, ramps at acc, cruise at vp.
 * Returns -1 where that shape does not fit (braking or speeding up needs more than D). */
static double trapezoid_time(double D, double u0, double w, double vc, double acc)
{
    double vp = w > vc ? vc : fmin(vc, sqrt(acc * D + 0.5 * (u0 * u0 + w * w)));
    double ramps = (fabs(vp * vp - u0 * u0) + fabs(w * w - vp * vp)) / (2.0 * acc);
    if (u0 > vp + 1e-12 || D - ramps < -1e-12)
        return -1.0;
    return (fabs(vp - u0) + fabs(w - vp)) / acc + (D - ramps) / vp;
}

/* The exact profile (arm2) over a grid of travels, target and start speeds, cruise speeds
 * (0.1: slower than a target velocity of 0.3, the synchronised joint's case) and accelerations,
 * both directions: it never passes the target before it arrives, never changes its velocity by
 * more than acc dt in a step, arrives within one step after the continuous trapezoid, and with
 * target velocity 0 ends exactly at the target at rest. The explicit profile (exact_end 0, the
 * kitchen's) crossed a 0.5 rad target at 0.09 rad/s, overshot by 2 mm and arrived 46 steps late. */
static void test_profile_lands_on_the_target(void)
{
    static const double D[] = {0.004, 0.05, 0.3, 1.2}, W[] = {0.0, 0.02, 0.3};
    static const double VC[] = {0.1, 0.5, 1.0, 1.5}, ACC[] = {1.0, 2.0, 3.0}, U0[] = {0.0, 0.1};
    const double dt = 0.002, p0 = 0.3;
    size_t a, b, c, e, f;
    int sg, n_cases = 0, late = 0;
    for (a = 0; a < 4; ++a) for (b = 0; b < 3; ++b) for (c = 0; c < 4; ++c)
    for (e = 0; e < 3; ++e) for (f = 0; f < 2; ++f) for (sg = -1; sg <= 1; sg += 2) {
        double T = trapezoid_time(D[a], U0[f], W[b], VC[c], ACC[e]), target = p0 + sg * D[a];
        double vp;
        sim_profile pr;
        int n = 0, beyond = 0, jump = 0;
        if (T < 0.0)
            continue;
        sim_profile_init(&pr, p0, sg * U0[f], target, sg * W[b], VC[c], ACC[e]);
        pr.exact_end = 1;
        while (!pr.arrived && n < 100000) {
            vp = pr.v;
            sim_profile_step(&pr, dt);
            ++n;
            beyond |= !pr.arrived && sg * (pr.p - target) > 0.0;
            jump |= fabs(pr.v - vp) > ACC[e] * dt * (1.0 + 1e-9);
        }
        ++n_cases;
        CHECK(pr.arrived);
        CHECK(!beyond);
        CHECK(!jump);
        CHECK(n * dt >= T - 1e-9 && n * dt <= T + dt + 1e-9);
        if (W[b] == 0.0)
            CHECK(pr.p == target && pr.v == 0.0);
        if (n * dt > T + dt + 1e-9 && ++late <= 5)
            fprintf(stderr, "  D %g w %g vc %g acc %g u0 %g: %d steps, trapezoid %.4f s\n", D[a],
                    W[b], VC[c], ACC[e], U0[f], n, T);
    }
    CHECK(n_cases > 100);
}

static double reach_time(const double *p12, sim_sample *buf, size_t cap, sim_traj *tr)
{
    sim_world *w;
    sim_result r;
    memset(tr, 0, sizeof *tr);
    tr->samples = buf;
    tr->capacity = cap;
    tr->period = 0.0; /* every step */
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_ARM2, NULL, 5, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "reach", p12, 12, SIM_FROM_PARAMS, tr, &r), SIM_OK);
    CHECK(r.success);
    CHECK(!tr->truncated);
    sim_world_destroy(w);
    return r.duration;
}

/* Reaches from rest (a stroke of letter F with joint 1 still, letter W's strokes, a short one)
 * with goal velocity 0 and +-0.02 rad/s along each moving joint's travel. By the trapezoid,
 * stopping costs w/acc - w^2/(2 acc vc) <= w/acc more than arriving at w along the travel
 * (w / acc = 0.01 s at 0.02 rad/s and 2 rad/s^2), and arriving at w against the travel costs
 * about w/acc more than stopping (it overshoots by w^2/(2 acc) and comes back); durations count
 * whole steps, so each bound gets one dt. At rest the reference never passes the target and
 * the goal test holds at the first check after the reference stopped there. Before the fix the
 * rest-to-rest reach took 0.08-0.13 s longer than the 0.02 rad/s one (and 0.02-0.05 s longer
 * than the -0.02 rad/s one that overshoots on purpose). */
static void test_reach_arrives_at_rest_without_a_penalty(void)
{
    static const double cases[][6] = {/* q1, q2, q1g, q2g, vc, acc */
                                      {-0.4, -0.3, -0.4, 0.3, 1.0, 2.0},
                                      {-0.6, 0.9, -0.3, -0.3, 1.0, 2.0},
                                      {0.0, 0.5, 0.3, -0.3, 1.0, 2.0},
                                      {0.0, 0.0, 0.2, 0.1, 1.0, 2.0},
                                      {0.3, -0.2, -0.5, 0.6, 1.5, 3.0},
                                      {0.1, 0.2, 0.15, 0.21, 0.7, 1.0}};
    static sim_sample buf[6000];
    const double dt = 0.002;
    size_t i, k;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const double *c = cases[i];
        double p[12] = {c[0], c[1], 0, 0, c[4], c[4], c[2], c[3], 0, 0, c[5], c[5]};
        double d0, dp, dm, w = 0.02, t_ref = -1.0;
        int beyond = 0, j;
        sim_traj tr;
        d0 = reach_time(p, buf, 6000, &tr);
        for (k = 0; k < tr.count; ++k) {
            for (j = 0; j < 2; ++j) {
                double ref = j ? buf[k].ref2 : buf[k].ref1, s = c[2 + j] >= c[j] ? 1.0 : -1.0;
                beyond |= s * (ref - c[2 + j]) > 0.0;
            }
            if (t_ref < 0.0 && buf[k].ref1 == c[2] && buf[k].ref2 == c[3])
                t_ref = buf[k].t;
        }
        CHECK(!beyond);
        CHECK(t_ref >= 0.0 && d0 <= t_ref + 1e-9);
        for (j = 0; j < 2; ++j)
            p[8 + j] = c[2 + j] == c[j] ? 0.0 : (c[2 + j] > c[j] ? w : -w);
        dp = reach_time(p, buf, 6000, &tr);
        p[8] = -p[8];
        p[9] = -p[9];
        dm = reach_time(p, buf, 6000, &tr);
        CHECK(d0 <= dp + w / c[5] + dt + 1e-9);
        CHECK(d0 >= dp - dt - 1e-9);
        CHECK(d0 <= dm + dt + 1e-9);
        if (!(d0 <= dp + w / c[5] + dt + 1e-9 && d0 <= dm + dt + 1e-9))
            fprintf(stderr, "  case %d: rest %.3f s, +%g %.3f s, -%g %.3f s\n", (int)i, d0, w,
                    dp, w, dm);
    }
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
    CHECK_EQ_INT((int)n, 7);
    CHECK_EQ_INT(sim_action_param_count(SIM_WORLD_ARM2, "grip", &n), SIM_E_WRONG_WORLD);
    CHECK_EQ_INT((int)n, 0);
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


/* The layout comes from the catalogue: each world's actions take the catalogue's count. */
static void test_param_counts_are_the_catalogue_s(void)
{
    size_t nt = 0, i, n;
    int k, known = 0;
    const sg_action_type *const *t = sg_builtin_types(&nt);
    for (i = 0; i < nt; ++i)
        for (k = 0; k < (int)SIM_WORLD_END_; ++k) {
            sim_status s = sim_action_param_count((sim_world_kind)k, t[i]->name, &n);
            CHECK(s == SIM_OK || s == SIM_E_WRONG_WORLD);
            if (s == SIM_OK) {
                CHECK_EQ_INT((int)n, (int)t[i]->n_params);
                ++known;
            }
        }
    CHECK_EQ_INT(known, 7); /* goto_pose twice, dribble_ball, reach, goto_pose_arm, grip, put */
}

/* grip/put parameters of a base facing table 0's -x edge at distance d on its centre line, the
 * target cx behind the edge and cy to the left (as subgoal.sim.babble maps them). */
static void table_frame(double d, double cx, double cy, double q1, double q2, double *p)
{
    sim_state s;
    const sim_table *t = &s.tables[0];
    sim_default_state(SIM_WORLD_KITCHEN, &s);
    p[0] = t->x - 0.5 * t->sx - d;
    p[1] = t->y;
    p[2] = 0.0;
    p[3] = t->x - 0.5 * t->sx + cx;
    p[4] = t->y + cy;
    p[5] = q1;
    p[6] = q2;
}

/* Decoding by role gives exactly what the index-based decoding gave before (durations and end
 * states measured with the simulator before the change, same seeds; arm2's since re-measured
 * with its fixed profile): a parameter read from the wrong place changes them. */
static void test_role_decoding_matches_the_old_results(void)
{
    struct ref {
        sim_world_kind kind;
        uint64_t seed;
        const char *action;
        double p[12];
        size_t n;
        double duration, x, q1, q2;
    } refs[] = {
        {SIM_WORLD_SOCCER, 42, "goto_pose", {0, 0, 0, 0, 3, 1, 1.0, 0}, 8,
         3.8599999999999617, 2.945769775461122, 0.0, 0.0},
        {SIM_WORLD_SOCCER, 7, "dribble_ball", {0, 0, 0, 0.2, 2, 1, 0.8, 0}, 8,
         3.559999999999968, 1.9400486704887179, 0.0, 0.0},
        /* arm2: re-measured with the profile that lands on its target (was 1.5920000000000012,
         * q 1.002522641163866, 0.5028255949812666 and 1.9040000000000015, q
         * -0.5042993856043427, 0.6040164481018389); the other worlds are unchanged */
        {SIM_WORLD_ARM2, 1, "reach", {0, 0, 0, 0, 1, 1, 1, 0.5, 0, 0, 2, 2}, 12,
         1.500000000000001, 0.0, 1.0019675527836833, 0.5024360975388005},
        {SIM_WORLD_ARM2, 2, "reach", {0.1, -0.2, 0.3, -0.4, 1.2, 0.9, -0.5, 0.6, 0.2, -0.1, 2.5, 1.5},
         12, 1.8860000000000015, 0.0, -0.5042815318057555, 0.6035824194911523},
        {SIM_WORLD_KITCHEN, 3, "goto_pose", {0, 0, 0, 0, 0.8, 0, 0, 0}, 8,
         2.719999999999986, 0.7373782801201259, 1.203548595242789, -2.400803554780558},
        {SIM_WORLD_KITCHEN, 5, "goto_pose_arm", {0, 0, 0, 0.2, 1, -1, -1.57, 0.1, 1.2, -2.4, 0.5, -1.0},
         12, 2.8299999999999836, 1.009609793879859, 0.5084068130343278, -0.9980487259186723},
        {SIM_WORLD_KITCHEN, 4, "grip", {0}, 7,
         4.2199999999999545, 1.0000343418298405, 0.9542219766905804, -1.7383854384812247},
        {SIM_WORLD_KITCHEN, 6, "put", {0}, 7,
         4.269999999999953, 1.0500414454470057, 0.6492644746117975, -1.7550955112723394}};
    size_t i;
    table_frame(0.6, 0.2, 0.1, 1.2, -2.4, refs[6].p);   /* was (d, cx, cy, q1, q2) */
    table_frame(0.55, 0.25, -0.1, 0.3, -1.0, refs[7].p);
    for (i = 0; i < sizeof refs / sizeof refs[0]; ++i) {
        sim_world *w;
        sim_result r;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(refs[i].kind, NULL, refs[i].seed, &w), SIM_OK);
        if (refs[i].kind == SIM_WORLD_SOCCER && strcmp(refs[i].action, "goto_pose") == 0) {
            sim_world_get_state(w, &s);
            s.ball_present = 0;
            CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        }
        CHECK_EQ_INT(sim_execute(w, refs[i].action, refs[i].p, refs[i].n, SIM_FROM_PARAMS, NULL, &r),
                     SIM_OK);
        CHECK(r.success);
        CHECK_NEAR(r.duration, refs[i].duration, 0.0);
        CHECK_NEAR(r.final_state.x, refs[i].x, 0.0);
        CHECK_NEAR(r.final_state.q[0], refs[i].q1, 0.0);
        CHECK_NEAR(r.final_state.q[1], refs[i].q2, 0.0);
        sim_world_destroy(w);
    }
}

/* grip and put take the target in the world frame: a base off its ideal pose (but facing the
 * table within the precondition) still reaches it. The offsets (4-5 cm, 0.1 rad) are larger
 * than the gripper's 3 cm capture radius, so a target taken relative to an assumed base pose
 * fails the grasp. */
static void test_grip_put_world_frame(void)
{
    sim_world *w;
    sim_result r;
    sim_state s;
    sim_options o;
    /* table 0: centre (2.0, 0), 0.8 x 1.2 m: its -x edge at x = 1.6 */
    const double grip[7] = {1.6 - 0.6 + 0.04, 0.05, 0.1, 1.80, -0.05, 1.2, -2.4};
    const double put[7] = {1.6 - 0.5 - 0.03, -0.06, -0.08, 1.85, 0.20, 0.3, -1.0};
    double p[7];
    sim_options_default(SIM_WORLD_KITCHEN, &o);
    o.noise_scale = 0.0;
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, &o, 9, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "grip", grip, 7, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_EQ_INT(r.final_state.held_cup, 0);
    CHECK_NEAR(r.final_state.cups[0].x, 1.80, 0.01); /* lifted where it stood */
    CHECK_NEAR(r.final_state.cups[0].y, -0.05, 0.01);
    CHECK_NEAR(r.final_state.x, grip[0], 0.005);
    CHECK(r.final_state.cups[0].z > 0.9);
    CHECK_EQ_INT(sim_execute(w, "put", put, 7, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_EQ_INT(r.final_state.held_cup, -1);
    CHECK_NEAR(r.final_state.cups[0].x, 1.85, 0.015); /* stands at the place point */
    CHECK_NEAR(r.final_state.cups[0].y, 0.20, 0.015);
    CHECK_NEAR(r.final_state.cups[0].z, 0.72 + 0.06, 0.01);
    /* with the default noise too (vision 1 cm) */
    CHECK_EQ_INT(sim_world_reset(w, 9), SIM_OK);
    sim_world_destroy(w);
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 9, &w), SIM_OK);
    CHECK_EQ_INT(sim_execute(w, "grip", grip, 7, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_EQ_INT(sim_execute(w, "put", put, 7, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_NEAR(r.final_state.cups[0].x, 1.85, 0.03);
    CHECK_NEAR(r.final_state.cups[0].y, 0.20, 0.03);
    /* from the current state the base is where it is, whatever the start parameters say: the
     * base stands 8 cm left of its ideal pose, the parameters claim the ideal pose; grip takes
     * the cup at the world target (cup 0), not the one 8 cm beside it as seen from the ideal
     * pose (cup 1), and put places it at the world point (noiseless, to 1.5 cm) */
    sim_world_destroy(w);
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, &o, 10, &w), SIM_OK);
    sim_world_get_state(w, &s);
    s.x = 1.6 - 0.6 - 0.03;
    s.y = 0.08;
    s.phi = -0.05;
    s.n_cups = 2;
    s.cups[0].x = 1.75;
    s.cups[0].y = 0.0;
    s.cups[1] = s.cups[0];
    s.cups[1].y = 0.12;
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
    table_frame(0.6, 0.15, 0.0, s.q[0], s.q[1], p);
    CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_EQ_INT(r.final_state.held_cup, 0);
    table_frame(0.6, 0.25, -0.15, r.final_state.q[0], r.final_state.q[1], p);
    CHECK_EQ_INT(sim_execute(w, "put", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_OK);
    CHECK(r.success);
    CHECK_NEAR(r.final_state.cups[0].x, p[3], 0.015);
    CHECK_NEAR(r.final_state.cups[0].y, p[4], 0.015);
    sim_world_destroy(w);
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 10, &w), SIM_OK);
    s.n_cups = 1;
    table_frame(0.6, 0.15, 0.0, s.q[0], s.q[1], p);
    /* no cup within 0.10 m of the target: unreachable */
    CHECK_EQ_INT(sim_world_reset(w, 10), SIM_OK);
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
    p[4] += 0.2;
    CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_OK);
    CHECK_EQ_INT(r.failure, SIM_FAIL_UNREACHABLE);
    /* preconditions and ranges from parameters */
    memcpy(p, grip, sizeof p);
    p[0] = 1.6 - 0.9; /* 0.9 m from the edge */
    CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_PARAMS, NULL, &r), SIM_E_PRECONDITION);
    CHECK(strstr(sim_last_error(w), "0.40-0.80") != NULL);
    memcpy(p, grip, sizeof p);
    p[2] = 3.0; /* facing away from every table */
    CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_PARAMS, NULL, &r), SIM_E_PRECONDITION);
    memcpy(p, grip, sizeof p);
    p[3] = 1.5; /* the cup would stand beside the table */
    CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_PARAMS, NULL, &r), SIM_E_PARAM_RANGE);
    memcpy(p, put, sizeof p);
    p[4] = 0.65; /* beyond the table's side (|y| <= 0.6; a cup needs 0.04 m more) */
    CHECK_EQ_INT(sim_execute(w, "put", p, 7, SIM_FROM_PARAMS, NULL, &r), SIM_E_PARAM_RANGE);
    sim_world_destroy(w);
}

/* --- every way an action can fail, each provoked and checked by its code -------------------- */

static void expect_failure(const char *what, sim_status st, const sim_result *r, sim_failure f)
{
    CHECK_EQ_INT(st, SIM_OK);
    CHECK(!r->success);
    if (r->failure != f)
        fprintf(stderr, "  %s: failure %s, expected %s\n", what, sim_failure_name(r->failure),
                sim_failure_name(f));
    CHECK_EQ_INT(r->failure, f);
}

static void test_failure_reasons(void)
{
    sim_world *w;
    sim_result r;
    sim_options o;
    sim_state s;
    sim_status st;
    /* timeout: a 3 m drive with a 0.5 s limit ends exactly at the limit; an abort is one too */
    {
        const double p[8] = {0, 0, 0, 0, 3, 0, 0, 0};
        int running = 0;
        sim_options_default(SIM_WORLD_SOCCER, &o);
        o.time_limit = 0.5;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, &o, 1, &w), SIM_OK);
        st = sim_execute(w, "goto_pose", p, 8, 0, NULL, &r);
        expect_failure("timeout", st, &r, SIM_FAIL_TIMEOUT);
        CHECK_NEAR(r.duration, 0.5, 1e-9);
        CHECK(strstr(sim_last_error(w), "time limit") != NULL);
        CHECK_EQ_INT(sim_action_begin(w, "goto_pose", p, 8, 0, NULL), SIM_OK);
        CHECK_EQ_INT(sim_action_step(w, 10, &running), SIM_OK);
        CHECK(running);
        CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        CHECK_EQ_INT(sim_action_result(w, &r), SIM_OK);
        CHECK_EQ_INT(r.failure, SIM_FAIL_TIMEOUT);
        CHECK_NEAR(r.duration, 0.1, 1e-9);
        CHECK_EQ_INT(sim_action_abort(w), SIM_E_IDLE);
        sim_world_destroy(w);
    }
    /* collision: the kitchen base drives into table 0 (its edge at x = 1.6) */
    {
        const double p[8] = {1.0, 0, 0, 0.3, 2.0, 0, 0, 0};
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 1, &w), SIM_OK);
        st = sim_execute(w, "goto_pose", p, 8, 0, NULL, &r);
        expect_failure("collision", st, &r, SIM_FAIL_COLLISION);
        CHECK(r.duration < 1.5);
        CHECK(r.final_state.x > 1.6 - 0.26 - 0.05 && r.final_state.x < 1.6); /* at the edge */
        sim_world_destroy(w);
    }
    /* ball_lost: a fast, sharp turn with the ball in the dribbler (limits raised) */
    {
        const double p[8] = {0, 0, 0, 0.3, -2, 0, 3.1, 0};
        double ex, ey;
        sim_options_default(SIM_WORLD_SOCCER, &o);
        o.dribble_v_max = 5.0;
        o.dribble_acc = 50.0;
        o.dribble_lat_acc = 50.0;
        o.dribble_omega_max = 20.0;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, &o, 1, &w), SIM_OK);
        st = sim_execute(w, "dribble_ball", p, 8, 0, NULL, &r);
        expect_failure("ball_lost", st, &r, SIM_FAIL_BALL_LOST);
        ex = r.final_state.ball[0] - r.final_state.x;
        ey = r.final_state.ball[1] - r.final_state.y;
        CHECK(sqrt(ex * ex + ey * ey) > 0.10 && sqrt(ex * ex + ey * ey) < 0.25); /* just lost */
        sim_world_destroy(w);
    }
    /* blowup: absurd gains; the world then needs a reset */
    {
        const double p[12] = {0, 0, 0, 0, 1, 1, 1, 0.5, 0, 0, 2, 2};
        sim_options_default(SIM_WORLD_ARM2, &o);
        o.gain_scale = 1e6;
        o.torque_scale = 1e6;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_ARM2, &o, 1, &w), SIM_OK);
        st = sim_execute(w, "reach", p, 12, 0, NULL, &r);
        expect_failure("blowup", st, &r, SIM_FAIL_BLOWUP);
        CHECK(r.duration < 0.02);
        CHECK_EQ_INT(sim_world_advance(w, 1), SIM_E_NEEDS_RESET);
        CHECK_EQ_INT(sim_execute(w, "reach", p, 12, 0, NULL, &r), SIM_E_NEEDS_RESET);
        CHECK_EQ_INT(sim_world_reset(w, 1), SIM_OK);
        CHECK_EQ_INT(sim_world_advance(w, 1), SIM_OK);
        sim_world_destroy(w);
    }
    /* joint_limit: joint 1 fast to 2.88 rad and on at 4 rad/s: it runs into its stop at 2.9 */
    {
        const double p[12] = {0, 0, 0, 0, 4, 1, 2.88, 0.0, 4.0, 0, 30, 2};
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_ARM2, NULL, 1, &w), SIM_OK);
        st = sim_execute(w, "reach", p, 12, 0, NULL, &r);
        expect_failure("joint_limit", st, &r, SIM_FAIL_JOINT_LIMIT);
        CHECK(fabs(r.final_state.q[0]) > 2.9 - 0.005 - 1e-9 && r.duration < 2.0);
        sim_world_destroy(w);
    }
    /* grasp: the cup floats above the table at the target and falls while the arm reaches;
     * the fingers close where it was */
    {
        const double p[7] = {1.0, 0, 0, 1.80, -0.05, 1.2, -2.4};
        sim_options_default(SIM_WORLD_KITCHEN, &o);
        o.noise_scale = 0.0;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, &o, 1, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.x = 1.0;
        s.y = 0.0;
        s.phi = 0.0;
        s.cups[0].x = 1.80;
        s.cups[0].y = -0.05;
        s.cups[0].z = 0.92;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        st = sim_execute(w, "grip", p, 7, SIM_FROM_CURRENT, NULL, &r);
        expect_failure("grasp", st, &r, SIM_FAIL_GRASP);
        CHECK_EQ_INT(r.final_state.held_cup, -1);
        CHECK(r.final_state.grip == 0.0);
        CHECK(r.duration < 4.0); /* the fingers closed at once, 0.14 m at 0.1 m/s */
        CHECK_NEAR(r.final_state.cups[0].z, TABLE_TOP + 0.06, 0.03);
        /* unreachable: a place point over the table but 1.5 m from the base */
        sim_world_get_state(w, &s);
        s.held_cup = 0;
        s.grip = 0.08;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        {
            const double q[7] = {1.0, 0, 0, 2.35, 0.0, s.q[0], s.q[1]};
            st = sim_execute(w, "put", q, 7, SIM_FROM_CURRENT, NULL, &r);
            expect_failure("unreachable", st, &r, SIM_FAIL_UNREACHABLE);
            CHECK(r.duration < 0.1);
            CHECK(strstr(sim_last_error(w), "workspace") != NULL);
        }
        /* precondition: grip while holding a cup */
        CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_E_PRECONDITION);
        CHECK(strstr(sim_last_error(w), "already holds") != NULL);
        /* precondition: put with the gripper empty */
        sim_world_get_state(w, &s);
        s.held_cup = -1;
        s.grip = KIT_OPEN;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "put", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_E_PRECONDITION);
        CHECK(strstr(sim_last_error(w), "no cup") != NULL);
        /* precondition: 0.9 m from the edge (allowed: 0.35-0.85 from the current state) */
        s.x = 1.6 - 0.9;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "grip", p, 7, SIM_FROM_CURRENT, NULL, &r), SIM_E_PRECONDITION);
        s.x = 1.6 - 0.84;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_action_begin(w, "grip", p, 7, SIM_FROM_CURRENT, NULL), SIM_OK);
        CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        sim_world_destroy(w);
    }
    /* precondition: dribbling without the ball in the dribbler */
    {
        const double p[8] = {0, 0, 0, 0.2, 2, 1, 0.8, 0};
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 1, &w), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "dribble_ball", p, 8, SIM_FROM_CURRENT, NULL, &r),
                     SIM_E_PRECONDITION);
        CHECK(strstr(sim_last_error(w), "within 0.06 m") != NULL);
        sim_world_destroy(w);
    }
}

/* The names of the failures, each its own, in the order of sim_failure; others "unknown". */
static void test_failure_names(void)
{
    static const char *const names[SIM_FAIL_END_] = {"none", "timeout", "ball_lost", "collision",
                                                     "blowup", "unreachable", "grasp",
                                                     "joint_limit"};
    int f;
    for (f = 0; f < (int)SIM_FAIL_END_; ++f)
        CHECK(strcmp(sim_failure_name((sim_failure)f), names[f]) == 0);
    CHECK(strcmp(sim_failure_name(SIM_FAIL_END_), "unknown") == 0);
    CHECK(strcmp(sim_failure_name((sim_failure)-1), "unknown") == 0);
    CHECK(strcmp(sim_strerror(SIM_E_PRECONDITION), sim_strerror(SIM_E_STATE)) != 0);
    CHECK(strcmp(sim_strerror((sim_status)999), "unknown sim_status") == 0);
}

/* Driving along -x, where headings cross +-pi: from heading -3.1 (just past -pi) to a goal
 * 2 m ahead with goal heading pi. The steering error and the goal heading must be wrapped, or
 * the robot turns the long way round; it takes what the mirror image along +x takes. */
static void test_drive_across_pi(void)
{
    const double minus[8] = {0, 0, -3.1, 0, -2, 0, SG_PI, 0};
    const double plus[8] = {0, 0, -3.1 + SG_PI, 0, 2, 0, 0, 0};
    double d[2];
    int k;
    for (k = 0; k < 2; ++k) {
        sim_world *w;
        sim_result r;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 11, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.ball_present = 0;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "goto_pose", k ? plus : minus, 8, SIM_FROM_PARAMS, NULL, &r),
                     SIM_OK);
        CHECK(r.success);
        CHECK(fabs(sg_wrap_angle(r.final_state.phi - (k ? 0.0 : SG_PI))) < 0.2 + 0.02);
        CHECK(fabs(r.final_state.x - (k ? 2.0 : -2.0)) < 0.1);
        d[k] = r.duration;
        sim_world_destroy(w);
    }
    if (!(fabs(d[0] - d[1]) < 0.3))
        fprintf(stderr, "  along -x %.3f s, along +x %.3f s\n", d[0], d[1]);
    CHECK(fabs(d[0] - d[1]) < 0.3);
}

/* --- the explicit profile, goal conditions, parameter and state checks, table geometry ------- */

/* The explicit profile (exact_end 0, the kitchen's) with a cruise speed below the target
 * velocity (a synchronised joint that must arrive late but fast), both directions, from rest,
 * where the travel leaves room to speed up onto the target velocity (w^2 / (2 acc) <= D): it
 * cruises at vc, then speeds up so that it crosses the target at about w (within two steps of
 * acceleration: the curve is read where the step starts), never changing its velocity by more
 * than acc dt in a step; it arrives within a few steps of the trapezoid. A profile that only
 * cruised at vc would jump from vc to w at the target and arrive late. */
static void test_explicit_profile_speeds_up_onto_the_target_velocity(void)
{
    static const double D[] = {0.05, 0.3, 1.2}, W[] = {0.3, 0.6}, VC[] = {0.1, 0.2};
    static const double ACC[] = {1.0, 2.5};
    const double dt = 0.01, p0 = 0.3;
    size_t a, b, c, e;
    int sg, n_cases = 0;
    for (a = 0; a < 3; ++a) for (b = 0; b < 2; ++b) for (c = 0; c < 2; ++c)
    for (e = 0; e < 2; ++e) for (sg = -1; sg <= 1; sg += 2) {
        double T = trapezoid_time(D[a], 0.0, W[b], VC[c], ACC[e]), target = p0 + sg * D[a];
        double vp = 0.0;
        sim_profile pr;
        int n = 0, jump = 0;
        if (W[b] * W[b] / (2.0 * ACC[e]) > D[a])
            continue;
        sim_profile_init(&pr, p0, 0.0, target, sg * W[b], VC[c], ACC[e]);
        while (!pr.arrived && n < 100000) {
            vp = pr.v;
            sim_profile_step(&pr, dt);
            ++n;
            jump |= !pr.arrived && fabs(pr.v - vp) > ACC[e] * dt * (1.0 + 1e-9);
        }
        ++n_cases;
        CHECK(pr.arrived);
        CHECK(!jump);
        CHECK(pr.v == sg * W[b]);
        CHECK(fabs(vp - sg * W[b]) <= 2.0 * ACC[e] * dt + 1e-9);
        CHECK(T > 0.0 && n * dt >= T - 1e-9 && n * dt <= T + 3.0 * dt + 1e-9);
        if (!(fabs(vp - sg * W[b]) <= 2.0 * ACC[e] * dt + 1e-9 && n * dt <= T + 3.0 * dt + 1e-9))
            fprintf(stderr, "  D %g w %g vc %g acc %g: crossed at %.4f, %d steps, trapezoid %.3f\n",
                    D[a], sg * W[b], VC[c], ACC[e], vp, n, T);
    }
    CHECK(n_cases >= 30);
}

/* The goal speed counts within its tolerance only (docs/sim.md: 0.2 m/s soccer, 0.1 m/s
 * kitchen). A base at its top speed with a goal at rest closer than its braking distance
 * (soccer: 2 m/s, 0.5 m ahead, braking 2 m/s^2 needs 1 m; kitchen: 0.9 m/s, 0.2 m, 0.8 m/s^2
 * needs 0.5 m) passes the goal point fast: that is not arriving; it comes back and ends there
 * slow. */
static void test_goal_speed_within_its_tolerance(void)
{
    const double soccer[8] = {0, 0, 0, 2.0, 0.5, 0, 0, 0};
    const double kitchen[8] = {0, 0, 0, 0.9, 0.2, 0, 0, 0};
    int k;
    for (k = 0; k < 2; ++k) {
        const double *p = k ? kitchen : soccer;
        sim_world_kind kind = k ? SIM_WORLD_KITCHEN : SIM_WORLD_SOCCER;
        double tol_v = k ? 0.1 : 0.2, tol_x = k ? 0.06 : 0.08;
        sim_world *w;
        sim_result r;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(kind, NULL, 4, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.ball_present = 0;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "goto_pose", p, 8, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
        CHECK(r.success);
        CHECK(fabs(r.final_state.v) < tol_v);
        CHECK(fabs(r.final_state.x - p[4]) < tol_x + 0.02); /* + the 5 mm pose noise */
        CHECK(r.max_speed > 1.5 * tol_v);
        sim_world_destroy(w);
    }
}

/* The goal heading is compared wrapped: a base at rest on its goal point with heading pi - 0.05
 * and goal heading -pi + 0.05 (0.1 rad apart across +-pi, inside the 0.2 rad tolerance) has
 * arrived at once, as has its mirror image. Noiseless, so the measured heading is the true one. */
static void test_goal_heading_near_pi_is_reached(void)
{
    const double h[2] = {SG_PI - 0.05, -SG_PI + 0.05};
    sim_options o;
    int k;
    sim_options_default(SIM_WORLD_SOCCER, &o);
    o.noise_scale = 0.0;
    for (k = 0; k < 2; ++k) {
        const double p[8] = {0.5, 0.2, h[k], 0, 0.5, 0.2, h[1 - k], 0};
        sim_world *w;
        sim_result r;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, &o, 2, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.ball_present = 0;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "goto_pose", p, 8, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
        CHECK(r.success);
        CHECK(r.duration == 0.0);
        CHECK_NEAR(sg_wrap_angle(r.final_state.phi - h[k]), 0.0, 1e-6);
        sim_world_destroy(w);
    }
}

/* A start heading outside [-pi, pi) is wrapped: the action runs exactly (bit for bit, same
 * seed) as from the wrapped heading, for goto_pose and dribble_ball (whose ball is put in the
 * dribbler along the start heading) and headings several turns away. */
static void test_start_heading_is_wrapped(void)
{
    static const double turns[3] = {1.0, -2.0, 15.0};
    int i, k;
    for (k = 0; k < 2; ++k)
        for (i = 0; i < 3; ++i) {
            const char *action = k ? "dribble_ball" : "goto_pose";
            double p[8] = {0, 0, 0.4, 0.2, 1.5, 0.5, 0.8, 0};
            sim_result r[2];
            int j;
            for (j = 0; j < 2; ++j) {
                sim_world *w;
                sim_state s;
                double a = 0.4 + turns[i] * SG_TWO_PI;
                p[2] = j ? sg_wrap_angle(a) : a;
                CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 6, &w), SIM_OK);
                if (!k) {
                    sim_world_get_state(w, &s);
                    s.ball_present = 0;
                    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
                }
                CHECK_EQ_INT(sim_execute(w, action, p, 8, SIM_FROM_PARAMS, NULL, &r[j]), SIM_OK);
                sim_world_destroy(w);
            }
            CHECK(r[0].success && r[1].success);
            CHECK(r[0].duration == r[1].duration);
            CHECK(memcmp(&r[0].final_state, &r[1].final_state, sizeof r[0].final_state) == 0);
        }
}

/* Goal speeds beyond the world's limit are refused with their code (goto_pose: 2 m/s soccer,
 * 0.9 m/s kitchen; dribble_ball: the dribble limit, 1 m/s by default); the limit itself is
 * accepted. */
static void test_goal_speed_limits(void)
{
    static const struct {
        sim_world_kind kind;
        const char *action;
        double vmax;
        size_t n;
    } cases[] = {{SIM_WORLD_SOCCER, "goto_pose", 2.0, 8},
                 {SIM_WORLD_SOCCER, "dribble_ball", 1.0, 8},
                 {SIM_WORLD_KITCHEN, "goto_pose", 0.9, 8},
                 {SIM_WORLD_KITCHEN, "goto_pose_arm", 0.9, 12}};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        double p[12] = {0, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0};
        sim_world *w;
        if (cases[i].n == 12) { /* goto_pose_arm: then the arm's start and goal posture */
            p[8] = p[10] = 1.2;
            p[9] = p[11] = -2.4;
        }
        CHECK_EQ_INT(sim_world_create(cases[i].kind, NULL, 1, &w), SIM_OK);
        p[7] = cases[i].vmax + 0.05; /* vg */
        CHECK_EQ_INT(sim_action_begin(w, cases[i].action, p, cases[i].n, SIM_FROM_PARAMS, NULL),
                     SIM_E_PARAM_RANGE);
        CHECK(strstr(sim_last_error(w), "speeds") != NULL);
        p[7] = cases[i].vmax;
        CHECK_EQ_INT(sim_action_begin(w, cases[i].action, p, cases[i].n, SIM_FROM_PARAMS, NULL),
                     SIM_OK);
        CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        sim_world_destroy(w);
    }
}

/* dribble_ball from the current state needs the ball within 0.06 m of the holding point: 0.08 m
 * ahead (or 0.07 m beside) it is refused, 0.04 m ahead accepted. */
static void test_dribble_needs_the_ball_in_the_dribbler(void)
{
    static const double off[3][2] = {{0.08, 0.0}, {0.0, 0.07}, {0.04, 0.0}};
    const double p[8] = {0, 0, 0, 0, 2, 0, 0, 0};
    int i;
    for (i = 0; i < 3; ++i) {
        sim_status want = i < 2 ? SIM_E_PRECONDITION : SIM_OK;
        sim_world *w;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_SOCCER, NULL, 1, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.x = s.y = s.phi = 0.0;
        s.ball_present = 1;
        s.ball[0] = off[i][0];
        s.ball[1] = off[i][1];
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_action_begin(w, "dribble_ball", p, 8, SIM_FROM_CURRENT, NULL), want);
        if (want != SIM_OK)
            CHECK(strstr(sim_last_error(w), "within 0.06 m") != NULL);
        else
            CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        sim_world_destroy(w);
    }
}

/* A kitchen state holding a cup that does not exist is refused: the held index must be below
 * the number of cups (-1: none). */
static void test_held_cup_index_is_checked(void)
{
    sim_world *w;
    sim_state s;
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 1, &w), SIM_OK);
    CHECK_EQ_INT(sim_default_state(SIM_WORLD_KITCHEN, &s), SIM_OK);
    s.grip = 0.08;
    s.n_cups = 1;
    s.held_cup = 1;
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_E_STATE);
    s.n_cups = 2;
    s.cups[1] = s.cups[0];
    s.cups[1].y = -0.2;
    s.held_cup = 2;
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_E_STATE);
    s.held_cup = 1;
    CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
    CHECK_EQ_INT(sim_world_get_state(w, &s), SIM_OK);
    CHECK_EQ_INT(s.held_cup, 1);
    sim_world_destroy(w);
}

/* grip and put measure the edge of the table the base faces: the nearest along its heading. A
 * second table behind table 0 (its -x edge at 3.1 m, 2.1 m from the base), whichever its index,
 * does not hide table 0's edge 0.6 m ahead. */
static void test_nearest_table_edge(void)
{
    const double grip[7] = {1.0, 0.0, 0.0, 1.80, -0.05, 1.2, -2.4};
    sim_options o;
    int k;
    sim_options_default(SIM_WORLD_KITCHEN, &o);
    o.noise_scale = 0.0;
    for (k = 0; k < 2; ++k) {
        sim_world *w;
        sim_result r;
        sim_state s;
        CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, &o, 1, &w), SIM_OK);
        sim_world_get_state(w, &s);
        s.tables[1] = s.tables[0];
        s.tables[1].x = 3.5;
        if (k) { /* the far table first */
            sim_table t = s.tables[0];
            s.tables[0] = s.tables[1];
            s.tables[1] = t;
        }
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_execute(w, "grip", grip, 7, SIM_FROM_PARAMS, NULL, &r), SIM_OK);
        CHECK(r.success);
        CHECK_EQ_INT(r.final_state.held_cup, 0);
        /* from the current state too: the base stands 0.6 m before table 0's edge */
        sim_world_get_state(w, &s);
        s.held_cup = -1;
        s.grip = KIT_OPEN;
        s.lift = 0.0; /* the slider reads a little below its stop */
        s.cups[0].x = 1.80;
        s.cups[0].y = -0.05;
        s.cups[0].z = TABLE_TOP + 0.06;
        CHECK_EQ_INT(sim_world_set_state(w, &s), SIM_OK);
        CHECK_EQ_INT(sim_action_begin(w, "grip", grip, 7, SIM_FROM_CURRENT, NULL), SIM_OK);
        CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        sim_world_destroy(w);
    }
}

/* A place point must lie over a table with room for the cup (0.04 m inside its edges): table 0
 * spans x 1.6-2.4, y -0.6-0.6; 2 cm beside its -x edge or its +y side is not over it, 2 cm
 * inside either leaves the cup overhanging; 5 cm inside is over it. */
static void test_point_beside_a_table_is_not_over_it(void)
{
    static const double pts[][3] = {/* tx, ty, accepted */
                                    {1.58, 0.0, 0}, {1.62, 0.0, 0}, {1.65, 0.0, 1},
                                    {1.85, 0.62, 0}, {1.85, 0.58, 0}, {1.85, 0.55, 1}};
    sim_world *w;
    size_t i;
    CHECK_EQ_INT(sim_world_create(SIM_WORLD_KITCHEN, NULL, 1, &w), SIM_OK);
    for (i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
        const double put[7] = {1.6 - 0.5, pts[i][1] * 0.5, 0.0, pts[i][0], pts[i][1], 0.3, -1.0};
        sim_status want = pts[i][2] != 0.0 ? SIM_OK : SIM_E_PARAM_RANGE;
        sim_status st = sim_action_begin(w, "put", put, 7, SIM_FROM_PARAMS, NULL);
        CHECK_EQ_INT(st, want);
        if (st == SIM_OK)
            CHECK_EQ_INT(sim_action_abort(w), SIM_OK);
        else
            CHECK(strstr(sim_last_error(w), "not on a table") != NULL);
    }
    sim_world_destroy(w);
}

int main(void)
{
    test_state_traj_advance();
    test_reach();
    test_reach_synchronised();
    test_profile_lands_on_the_target();
    test_reach_arrives_at_rest_without_a_penalty();
    test_determinism_and_steps();
    test_errors();
    test_param_counts_are_the_catalogue_s();
    test_role_decoding_matches_the_old_results();
    test_grip_put_world_frame();
    test_failure_reasons();
    test_failure_names();
    test_drive_across_pi();
    test_explicit_profile_speeds_up_onto_the_target_velocity();
    test_goal_speed_within_its_tolerance();
    test_goal_heading_near_pi_is_reached();
    test_start_heading_is_wrapped();
    test_goal_speed_limits();
    test_dribble_needs_the_ball_in_the_dribbler();
    test_held_cup_index_is_checked();
    test_nearest_table_edge();
    test_point_beside_a_table_is_not_over_it();
    return check_summary("test_sim");
}
