/* The catalogue on its own: parameter rows (roles, variables, defaults, domains) and their checks,
 * the default rules of sg_chain_default_x, the angle helpers at their boundaries, and every
 * built-in feature map against an independent reference written here (vector geometry instead of
 * angle differences, the law of cosines instead of the library's IK formula) at random and
 * boundary parameters. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "check.h"
#include "subgoal/subgoal.h"
#include "table_builder.h"

/* SG_TWO_PI as a long double literal (its digits, suffixed L), for the long-double references. */
#define LONG_DOUBLE_(x) x##L
#define LONG_DOUBLE(x) LONG_DOUBLE_(x)
#define TWO_PI_L LONG_DOUBLE(SG_TWO_PI)


/* --- a deterministic generator ------------------------------------------------------------ */

static uint64_t g_rng = 0x2545F4914F6CDD1Dull;
static double uni(double lo, double hi)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return lo + (hi - lo) * (double)(g_rng >> 11) / 9007199254740992.0;
}

/* --- independent references ---------------------------------------------------------------- */

/* The angle of the vector (x, y) in [-pi, pi) (atan2 gives (-pi, pi]). */
static double ref_angle(double x, double y)
{
    double a = atan2(y, x);
    return a >= SG_PI ? -SG_PI : a;
}

/* goto_pose / dribble_ball / the first five of goto_pose_arm, from vectors: the goal seen in the
 * robot frame, and the goal heading's unit vector seen relative to the start-goal line. */
static void ref_pose(const double *p, double *f)
{
    double dx = p[4] - p[0], dy = p[5] - p[1], dist = sqrt(dx * dx + dy * dy);
    double c = cos(p[2]), s = sin(p[2]);
    double ux = cos(p[6]), uy = sin(p[6]);
    double lx = dist > 0.0 ? dx / dist : 1.0, ly = dist > 0.0 ? dy / dist : 0.0;
    double a = ref_angle(c * dx + s * dy, -s * dx + c * dy); /* bearing in the robot frame */
    double b = ref_angle(lx * ux + ly * uy, lx * uy - ly * ux); /* heading rel. to the line */
    if (dist == 0.0)
        a = ref_angle(cos(-p[2]), sin(-p[2])); /* the line of a zero distance points along +x */
    if (a < 0.0) { /* mirrored: the bearing is >= 0 */
        a = -a;
        b = -b;
    }
    if (b >= SG_PI)
        b = -SG_PI;
    f[0] = dist;
    f[1] = a;
    f[2] = b;
    f[3] = p[3];
    f[4] = p[7];
}

static void ref_reach(const double *p, double *f)
{
    int j;
    for (j = 0; j < 2; ++j) {
        double q0 = p[j], qg = p[6 + j];
        double dir = qg >= q0 ? 1.0 : -1.0;
        f[5 * j + 0] = qg >= q0 ? qg - q0 : q0 - qg;
        f[5 * j + 1] = dir * p[2 + j];
        f[5 * j + 2] = dir * p[8 + j];
        f[5 * j + 3] = p[4 + j] < 0.0 ? -p[4 + j] : p[4 + j];
        f[5 * j + 4] = p[10 + j] < 0.0 ? -p[10 + j] : p[10 + j];
    }
}

static void ref_pose_arm(const double *p, double *f)
{
    ref_pose(p, f);
    f[5] = fabs(p[10] - p[8]);
    f[6] = fabs(p[11] - p[9]);
}

/* Elbow-right IK by the law of cosines (the library computes atan2 of the second link). */
static int ref_ik(double fwd, double left, double *q1, double *q2)
{
    const double l1 = 0.50, l2 = 0.45;
    double tx = fwd - 0.20, ty = left, r = sqrt(tx * tx + ty * ty), th;
    double rmax = l1 + l2 - 1e-9, rmin = fabs(l1 - l2) + 1e-9, ce, cs;
    int ok = 1;
    th = r > 0.0 ? atan2(ty, tx) : 0.0;
    if (r > rmax) {
        r = rmax;
        ok = 0;
    } else if (r < rmin) {
        r = rmin;
        ok = 0;
    }
    ce = (l1 * l1 + l2 * l2 - r * r) / (2.0 * l1 * l2); /* the elbow's inner angle */
    cs = (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r);  /* the shoulder's offset */
    ce = ce > 1.0 ? 1.0 : (ce < -1.0 ? -1.0 : ce);
    cs = cs > 1.0 ? 1.0 : (cs < -1.0 ? -1.0 : cs);
    *q2 = -(SG_PI - acos(ce));
    *q1 = th + acos(cs);
    return ok;
}

/* grip / put: the world-frame target seen from the base by distance and bearing. A target
 * straight behind the shoulder lies on atan2's cut, where q1 = +-pi + offset are the same
 * posture: g_arm_alt_f0 is arm_dq1 for the other side (g_arm_on_cut says so). */
static int g_arm_on_cut;
static double g_arm_alt_f0;
static void ref_arm_target(const double *p, double *f)
{
    double ex = p[3] - p[0], ey = p[4] - p[1], d = sqrt(ex * ex + ey * ey);
    double bearing = atan2(ey, ex) - p[2];
    /* + 0.0: a target exactly at the base is straight ahead (+0, not -0, on atan2's cut) */
    double fwd = d * cos(bearing) + 0.0, left = d * sin(bearing) + 0.0, q1, q2;
    (void)ref_ik(fwd, left, &q1, &q2);
    f[0] = fabs(q1 - p[5]);
    g_arm_on_cut = fabs(left) < 1e-12 && fwd < 0.20;
    g_arm_alt_f0 = fabs(q1 + (q1 > 0.0 ? -SG_TWO_PI : SG_TWO_PI) - p[5]);
    f[1] = fabs(q2 - p[6]);
    f[2] = sqrt((fwd - 0.20) * (fwd - 0.20) + left * left);
}

typedef void (*ref_fn)(const double *p, double *f);

/* Compares a type's features with the reference at p; returns the largest deviation. For the
 * pose types, where an angle lies within 1e-9 of the +-pi cut both sides of the cut are the
 * same angle, and where the bearing lies within 1e-9 of 0 or pi the mirror decision may go
 * either way (the goal heading's sign): rounding decides, not the map. Everywhere else exact. */
static double deviation(const sg_action_type *t, ref_fn ref, const double *p)
{
    double f[SG_MAX_FEATURES], g[SG_MAX_FEATURES], worst = 0.0;
    uint32_t i;
    int pose = t == &sg_type_goto_pose || t == &sg_type_dribble_ball ||
               t == &sg_type_goto_pose_arm;
    if (sg_action_features(t, p, t->n_params, f, t->n_features) != SG_OK)
        return INFINITY;
    g_arm_on_cut = 0;
    ref(p, g);
    if (g_arm_on_cut && fabs(f[0] - g_arm_alt_f0) < fabs(f[0] - g[0]))
        g[0] = g_arm_alt_f0;
    if (pose) {
        const double eps = 1e-9;
        int mirror_cut = fabs(g[1]) < eps || fabs(g[1] - SG_PI) < eps;
        double d1 = fabs(f[1] - g[1]), d2 = fabs(f[2] - g[2]);
        if (fabs(fabs(g[2]) - SG_PI) < eps && fabs(fabs(f[2]) - SG_PI) < eps)
            d2 = fabs(fabs(f[2]) - fabs(g[2]));
        if (mirror_cut && fabs(f[2] + g[2]) < d2)
            d2 = fabs(f[2] + g[2]);
        f[1] = g[1] + d1;
        f[2] = g[2] + d2;
    }
    for (i = 0; i < t->n_features; ++i) {
        double d = fabs(f[i] - g[i]);
        if (!(d <= worst))
            worst = d;
    }
    return worst;
}

/* --- feature maps ---------------------------------------------------------------------------- */

static const double k_angles[] = {-SG_PI,     SG_PI,      0.0,     SG_PI / 2, -SG_PI / 2,
                                  3 * SG_PI,  -3 * SG_PI, 1e-300,  -1e-300,   2.9,
                                  -2.9};
#define N_ANGLES ((double)(sizeof k_angles / sizeof k_angles[0]))

static void random_pose(double *p, int boundary)
{
    int k;
    p[0] = uni(-5, 5);
    p[1] = uni(-5, 5);
    p[2] = uni(-7, 7);
    p[3] = uni(0, 2);
    p[4] = uni(-5, 5);
    p[5] = uni(-5, 5);
    p[6] = uni(-7, 7);
    p[7] = uni(0, 2);
    if (!boundary)
        return;
    k = (int)uni(0, N_ANGLES - 0.001);
    p[2] = k_angles[k];
    p[6] = k_angles[(int)uni(0, N_ANGLES - 0.001)];
    if (uni(0, 1) < 0.3) { /* zero distance */
        p[4] = p[0];
        p[5] = p[1];
    }
    if (uni(0, 1) < 0.3) { /* speeds at the ends of their ranges */
        p[3] = 0.0;
        p[7] = 2.0;
    }
}

static void test_goto_pose(void)
{
    double p[8], f[5], worst = 0.0, w;
    int i;
    const sg_action_type *types[2] = {&sg_type_goto_pose, &sg_type_dribble_ball};
    int t;
    /* hand-computed cases */
    {
        /* goal 3 ahead, 4 to the left of a robot facing +x: bearing atan2(4, 3); goal heading 0
         * lies -atan2(4, 3) off the line */
        const double q[8] = {0, 0, 0, 0.2, 3, 4, 0, 0.1};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_NEAR(f[0], 5.0, 1e-12);
        CHECK_NEAR(f[1], atan2(4.0, 3.0), 1e-12);
        CHECK_NEAR(f[2], -atan2(4.0, 3.0), 1e-12);
        CHECK(f[3] == 0.2 && f[4] == 0.1);
    }
    {
        /* its mirror image (goal to the right, goal heading mirrored: -0) has the same
         * features; so has the mirror of goal heading 2 atan2(4, 3) (features (a, a)) */
        const double q[8] = {0, 0, 0, 0.2, 3, -4, 0, 0.1};
        const double m[8] = {0, 0, 0, 0.2, 3, -4, -2 * atan2(4.0, 3.0), 0.1};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_NEAR(f[1], atan2(4.0, 3.0), 1e-12);
        CHECK_NEAR(f[2], -atan2(4.0, 3.0), 1e-12);
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, m, 8, f, 5), SG_OK);
        CHECK_NEAR(f[1], atan2(4.0, 3.0), 1e-12);
        CHECK_NEAR(f[2], atan2(4.0, 3.0), 1e-12);
        {
            const double o[8] = {0, 0, 0, 0.2, 3, 4, 2 * atan2(4.0, 3.0), 0.1};
            double g[5];
            CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, o, 8, g, 5), SG_OK);
            for (i = 0; i < 5; ++i)
                CHECK_NEAR(f[i], g[i], 1e-12);
        }
    }
    {
        /* the goal straight behind (bearing +-pi): the bearing is +pi, the heading relative
         * to the line [-pi, pi) */
        const double q[8] = {0, 0, 0, 0, -2, 0, 0, 0};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_NEAR(f[0], 2.0, 0.0);
        CHECK_NEAR(f[1], SG_PI, 1e-15);
        CHECK_NEAR(f[2], -SG_PI, 1e-15); /* heading 0 against a line at pi: -pi, never +pi */
    }
    {
        /* heading pi at a goal straight ahead: relative heading is -pi (never +pi) */
        const double q[8] = {1, 1, 0.5, 0, 1 + 2 * cos(0.5), 1 + 2 * sin(0.5), 0.5 + SG_PI, 0};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_NEAR(f[1], 0.0, 1e-12);
        CHECK(fabs(f[2] + SG_PI) < 1e-12 || fabs(f[2] - SG_PI) < 1e-12);
        CHECK(f[2] < SG_PI);
    }
    {
        /* the goal straight ahead (bearing exactly 0): not mirrored, the heading keeps its
         * sign */
        const double r[8] = {0, 0, 0, 0, 2, 0, -0.5, 0}, q[8] = {0, 0, SG_PI / 2, 0, 0, 3, 0.5, 0};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, r, 8, f, 5), SG_OK);
        CHECK(f[1] == 0.0 && f[2] == -0.5);
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK(f[1] == 0.0); /* atan2(3, 0) is pi / 2 exactly */
        CHECK_NEAR(f[2], 0.5 - SG_PI / 2, 1e-15);
    }
    {
        /* zero distance: the line points along +x, the bearing is -phi mirrored */
        const double q[8] = {2, -1, 0.7, 0, 2, -1, -0.4, 0};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_NEAR(f[0], 0.0, 0.0);
        CHECK_NEAR(f[1], 0.7, 1e-12);
        CHECK_NEAR(f[2], 0.4, 1e-12); /* -0.4 mirrored */
    }
    {
        /* a heading given as phi + 2 pi k is the same heading */
        const double q[8] = {0, 0, 0.3, 0, 1, 2, -1.0, 0}, r[8] = {0, 0, 0.3 - 4 * SG_PI, 0, 1, 2,
                                                                   -1.0 + 6 * SG_PI, 0};
        double g[5];
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, q, 8, f, 5), SG_OK);
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, r, 8, g, 5), SG_OK);
        for (i = 0; i < 5; ++i)
            CHECK_NEAR(f[i], g[i], 1e-12);
    }
    for (t = 0; t < 2; ++t)
        for (i = 0; i < 4000; ++i) {
            random_pose(p, i % 2);
            w = deviation(types[t], ref_pose, p);
            if (!(w <= 1e-9)) {
                fprintf(stderr, "goto_pose reference: %g at (%g %g %g %g %g %g %g %g)\n", w, p[0],
                        p[1], p[2], p[3], p[4], p[5], p[6], p[7]);
                worst = w;
            }
        }
    CHECK(worst <= 1e-9);
}

static void test_reach(void)
{
    double p[12], f[10], worst = 0.0, w;
    int i, j;
    {
        /* joint 1 moves down (the direction flips the velocities), joint 2 does not move */
        const double q[12] = {1.0, 0.5, 0.3, -0.2, -1.5, 0.8, 0.2, 0.5, 0.1, 0.4, -3.0, 2.5};
        CHECK_EQ_INT(sg_action_features(&sg_type_reach, q, 12, f, 10), SG_OK);
        CHECK_NEAR(f[0], 0.8, 1e-15);
        CHECK_NEAR(f[1], -0.3, 0.0);
        CHECK_NEAR(f[2], -0.1, 0.0);
        CHECK_NEAR(f[3], 1.5, 0.0);
        CHECK_NEAR(f[4], 3.0, 0.0);
        CHECK_NEAR(f[5], 0.0, 0.0); /* zero distance: the direction is + */
        CHECK_NEAR(f[6], -0.2, 0.0);
        CHECK_NEAR(f[7], 0.4, 0.0);
        CHECK_NEAR(f[8], 0.8, 0.0);
        CHECK_NEAR(f[9], 2.5, 0.0);
    }
    for (i = 0; i < 4000; ++i) {
        for (j = 0; j < 12; ++j)
            p[j] = uni(-3, 3);
        if (i % 3 == 0)
            p[6] = p[0]; /* zero distance */
        if (i % 5 == 0)
            p[4] = p[5] = 0.0;
        w = deviation(&sg_type_reach, ref_reach, p);
        worst = w > worst ? w : worst;
    }
    CHECK(worst <= 1e-12);
}

static void test_goto_pose_arm(void)
{
    double p[12], f[7], worst = 0.0, w;
    int i;
    {
        const double q[12] = {0, 0, 0, 0, 3, 4, 0, 0.1, 0.2, -1.0, 1.1, -0.5};
        CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose_arm, q, 12, f, 7), SG_OK);
        CHECK_NEAR(f[0], 5.0, 1e-12);
        CHECK_NEAR(f[5], 0.9, 1e-15);
        CHECK_NEAR(f[6], 0.5, 1e-15);
    }
    for (i = 0; i < 4000; ++i) {
        random_pose(p, i % 2);
        p[8] = uni(-1.5, 1.5);
        p[9] = uni(-2.6, 0.0);
        p[10] = i % 7 == 0 ? p[8] : uni(-1.5, 1.5); /* HOLD: no arm motion */
        p[11] = i % 11 == 0 ? -2.6 : uni(-2.6, 0.0);
        w = deviation(&sg_type_goto_pose_arm, ref_pose_arm, p);
        worst = w > worst ? w : worst;
    }
    CHECK(worst <= 1e-9);
}

static void test_arm_ik(void)
{
    double q1, q2, r1, r2, worst = 0.0;
    int i;
    /* forward kinematics of the IK posture gives the target back (elbow right: q2 <= 0) */
    for (i = 0; i < 4000; ++i) {
        double fwd = uni(-1.2, 1.6), left = uni(-1.2, 1.2), x, y, tx = fwd - 0.2;
        double r = sqrt(tx * tx + left * left);
        int ok = sg_kitchen_arm_ik(fwd, left, &q1, &q2);
        int rok = ref_ik(fwd, left, &r1, &r2);
        CHECK_EQ_INT(ok, rok);
        CHECK_EQ_INT(ok, r >= 0.05 + 1e-9 && r <= 0.95 - 1e-9);
        x = 0.2 + 0.5 * cos(q1) + 0.45 * cos(q1 + q2);
        y = 0.5 * sin(q1) + 0.45 * sin(q1 + q2);
        if (ok) {
            worst = fabs(x - fwd) > worst ? fabs(x - fwd) : worst;
            worst = fabs(y - left) > worst ? fabs(y - left) : worst;
        } else {
            /* pulled onto the reachable circle, in the target's direction */
            double rr = r > 0.95 - 1e-9 ? 0.95 - 1e-9 : 0.05 + 1e-9;
            CHECK_NEAR(sqrt((x - 0.2) * (x - 0.2) + y * y), rr, 1e-9);
            CHECK_NEAR(atan2(y, x - 0.2), atan2(left, tx), 1e-6);
        }
        CHECK(q2 <= 0.0);
        CHECK_NEAR(q1, r1, 1e-9);
        CHECK_NEAR(q2, r2, 1e-9);
    }
    CHECK(worst <= 1e-9);
    /* boundaries: at full stretch, folded, at the shoulder itself, behind the base */
    CHECK_EQ_INT(sg_kitchen_arm_ik(0.2 + 0.95, 0.0, &q1, &q2), 0); /* exactly l1 + l2: pulled */
    CHECK_NEAR(q1, 0.0, 1e-4);
    CHECK_NEAR(q2, 0.0, 1e-4);
    CHECK_EQ_INT(sg_kitchen_arm_ik(0.2 + 0.95 - 1e-6, 0.0, &q1, &q2), 1);
    CHECK_EQ_INT(sg_kitchen_arm_ik(0.2, 0.0, &q1, &q2), 0); /* the shoulder: no direction */
    CHECK_EQ_INT(ref_ik(0.2, 0.0, &r1, &r2), 0);
    CHECK_NEAR(q1, r1, 1e-9);
    CHECK_NEAR(q2, r2, 1e-9);
    CHECK(q2 < -SG_PI + 0.2); /* folded */
    CHECK_EQ_INT(sg_kitchen_arm_ik(0.2 + 0.05, 0.0, &q1, &q2), 0); /* exactly |l1 - l2| */
    CHECK_EQ_INT(sg_kitchen_arm_ik(-0.5, 0.0, &q1, &q2), 1);        /* behind the base */
    CHECK_EQ_INT(ref_ik(-0.5, 0.0, &r1, &r2), 1);
    CHECK_NEAR(q1, r1, 1e-9);
    CHECK_NEAR(0.2 + 0.5 * cos(q1) + 0.45 * cos(q1 + q2), -0.5, 1e-9);
}

static void random_arm_target(double *p, int boundary)
{
    p[0] = uni(-4, 4);
    p[1] = uni(-4, 4);
    p[2] = boundary ? k_angles[(int)uni(0, N_ANGLES - 0.001)] : uni(-7, 7);
    {
        /* the target somewhere around the base, out of reach sometimes */
        double d = uni(0, 1.5), b = uni(-SG_PI, SG_PI);
        if (boundary && uni(0, 1) < 0.2)
            d = 0.0;
        p[3] = p[0] + d * cos(b);
        p[4] = p[1] + d * sin(b);
    }
    p[5] = boundary ? (uni(0, 1) < 0.5 ? -1.5 : 1.5) : uni(-1.5, 1.5);
    p[6] = boundary ? (uni(0, 1) < 0.5 ? -2.6 : 0.0) : uni(-2.6, 0.0);
}

static void test_grip_put(void)
{
    const sg_action_type *types[2] = {&sg_type_grip, &sg_type_put};
    double p[7], f[3], g[3], worst = 0.0, worst_frame = 0.0, w;
    int t, i, k;
    CHECK_EQ_INT(sg_type_grip.n_params, 7);
    CHECK_EQ_INT(sg_type_put.n_params, 7);
    CHECK_EQ_INT(sg_type_grip.n_features, 3);
    {
        /* the base at the origin facing +x, the cup 0.6 ahead and 0.1 left: the target seen
         * from the shoulder is (0.4, 0.1) */
        const double q[7] = {0, 0, 0, 0.6, 0.1, 0.3, -0.8};
        double q1, q2;
        CHECK_EQ_INT(sg_action_features(&sg_type_grip, q, 7, f, 3), SG_OK);
        CHECK_EQ_INT(sg_kitchen_arm_ik(0.6, 0.1, &q1, &q2), 1);
        CHECK_NEAR(f[0], fabs(q1 - 0.3), 1e-12);
        CHECK_NEAR(f[1], fabs(q2 + 0.8), 1e-12);
        CHECK_NEAR(f[2], sqrt(0.4 * 0.4 + 0.1 * 0.1), 1e-12);
    }
    {
        /* the same situation with the base at (2, 1) facing +y: the cup 0.6 along +y and 0.1
         * to its left, i.e. at (1.9, 1.6) */
        const double q[7] = {2, 1, SG_PI / 2, 1.9, 1.6, 0.3, -0.8};
        CHECK_EQ_INT(sg_action_features(&sg_type_grip, q, 7, g, 3), SG_OK);
        for (k = 0; k < 3; ++k)
            CHECK_NEAR(g[k], f[k], 1e-12);
    }
    {
        /* a heading of -pi and +pi is the same base */
        const double a[7] = {0, 0, SG_PI, -0.7, 0.2, 0.1, -1.0};
        const double b[7] = {0, 0, -SG_PI, -0.7, 0.2, 0.1, -1.0};
        CHECK_EQ_INT(sg_action_features(&sg_type_put, a, 7, f, 3), SG_OK);
        CHECK_EQ_INT(sg_action_features(&sg_type_put, b, 7, g, 3), SG_OK);
        for (k = 0; k < 3; ++k)
            CHECK_NEAR(f[k], g[k], 1e-12);
        CHECK_NEAR(f[2], sqrt(0.5 * 0.5 + 0.2 * 0.2), 1e-12); /* 0.7 ahead of a base facing -x */
    }
    {
        /* the target at the base centre (zero distance): 0.2 behind the shoulder */
        const double q[7] = {1, 1, 0.4, 1, 1, 0, 0};
        CHECK_EQ_INT(sg_action_features(&sg_type_grip, q, 7, f, 3), SG_OK);
        CHECK_NEAR(f[2], 0.2, 1e-15);
        CHECK(deviation(&sg_type_grip, ref_arm_target, q) <= 1e-9);
    }
    for (t = 0; t < 2; ++t)
        for (i = 0; i < 4000; ++i) {
            random_arm_target(p, i % 2);
            w = deviation(types[t], ref_arm_target, p);
            if (w > 1e-9)
                fprintf(stderr, "arm reference: %g at (%.17g %.17g %.17g %.17g %.17g %g %g)\n", w,
                        p[0], p[1], p[2], p[3], p[4], p[5], p[6]);
            worst = w > worst ? w : worst;
            /* a rotated, moved base equals the base-frame situation (base at the origin,
             * heading 0, the target at its (forward, left) offset) */
            {
                double c = cos(p[2]), s = sin(p[2]), ex = p[3] - p[0], ey = p[4] - p[1];
                double b[7];
                b[0] = 0.0;
                b[1] = 0.0;
                b[2] = 0.0;
                b[3] = c * ex + s * ey;
                b[4] = -s * ex + c * ey;
                b[5] = p[5];
                b[6] = p[6];
                if (sg_action_features(types[t], p, 7, f, 3) != SG_OK ||
                    sg_action_features(types[t], b, 7, g, 3) != SG_OK) {
                    worst_frame = INFINITY;
                    continue;
                }
                for (k = 0; k < 3; ++k)
                    worst_frame = fabs(f[k] - g[k]) > worst_frame ? fabs(f[k] - g[k]) : worst_frame;
            }
        }
    CHECK(worst <= 1e-9);
    CHECK(worst_frame <= 1e-9);
}

/* --- angles ----------------------------------------------------------------------------------- */

/* The reference: a itself if inside, else a + 2 pi k in [lo, lo + 2 pi) computed in long
 * double if that lies in [lo, hi], else the end nearer on the circle. */
static double ref_into_range(double a, double lo, double hi)
{
    const long double tp = TWO_PI_L;
    long double w = (long double)lo + fmodl((long double)a - (long double)lo, tp);
    if (a >= lo && a <= hi)
        return a; /* already inside: itself */
    if (w < (long double)lo)
        w += tp;
    if (w <= (long double)hi)
        return (double)w;
    return w - (long double)hi <= (long double)lo + tp - w ? hi : lo;
}

/* 1 if b is a + 2 pi k within tol (a and b of moderate size). */
static int same_angle(double a, double b, double tol)
{
    double d = fmod(fabs(a - b), SG_TWO_PI);
    return d <= tol || SG_TWO_PI - d <= tol;
}

static void test_angles(void)
{
    double r;
    int i;
    /* sg_wrap_angle: [-pi, pi) */
    CHECK(sg_wrap_angle(SG_PI) == -SG_PI);
    CHECK(sg_wrap_angle(-SG_PI) == -SG_PI);
    CHECK(sg_wrap_angle(3 * SG_PI) == -SG_PI);
    CHECK(sg_wrap_angle(-3 * SG_PI) == -SG_PI);
    CHECK(sg_wrap_angle(nextafter(SG_PI, 0.0)) == nextafter(SG_PI, 0.0));
    CHECK(sg_wrap_angle(nextafter(-SG_PI, 0.0)) == nextafter(-SG_PI, 0.0));
    CHECK(sg_wrap_angle(0.0) == 0.0);
    CHECK_NEAR(sg_wrap_angle(3.5), 3.5 - SG_TWO_PI, 1e-12);
    CHECK_NEAR(sg_wrap_angle(-7.0), -7.0 + SG_TWO_PI, 1e-12);
    CHECK_NEAR(sg_wrap_angle(nextafter(SG_PI, 4.0)), -SG_PI, 1e-15);
    /* just below -pi the shift by pi and a turn rounds onto +pi: the result must still be in
     * [-pi, pi), as for every double within 64 ulps of an odd multiple of pi */
    CHECK(sg_wrap_angle(nextafter(-SG_PI, -4.0)) == -SG_PI);
    {
        const double odd[6] = {SG_PI, -SG_PI, 3 * SG_PI, -3 * SG_PI, 101 * SG_PI, -101 * SG_PI};
        int b, k, outside = 0;
        for (b = 0; b < 6; ++b) {
            double lo = odd[b], hi = odd[b];
            for (k = 0; k < 64; ++k) {
                double wl = sg_wrap_angle(lo = nextafter(lo, -INFINITY));
                double wh = sg_wrap_angle(hi = nextafter(hi, INFINITY));
                outside += !(wl >= -SG_PI && wl < SG_PI) + !(wh >= -SG_PI && wh < SG_PI);
            }
        }
        CHECK_EQ_INT(outside, 0);
    }
    for (i = 0; i < 2000; ++i) {
        double a = uni(-1e6, 1e6), w = sg_wrap_angle(a);
        CHECK(w >= -SG_PI && w < SG_PI);
        if (!same_angle(w, a, 1e-9))
            CHECK(same_angle(w, a, 1e-9));
    }
    r = sg_wrap_angle(1e300);
    CHECK(r >= -SG_PI && r < SG_PI);
    r = sg_wrap_angle(-1e300);
    CHECK(r >= -SG_PI && r < SG_PI);

    /* sg_angle_into_range */
    CHECK_NEAR(sg_angle_into_range(0.0, 5.0, 7.0), SG_TWO_PI, 1e-12);
    CHECK_NEAR(sg_angle_into_range(0.1, -SG_PI, SG_PI), 0.1, 1e-15);
    CHECK_NEAR(sg_angle_into_range(-3.0, 2.5, 3.8), -3.0 + SG_TWO_PI, 1e-12); /* across +pi */
    CHECK_NEAR(sg_angle_into_range(3.0, -3.8, -2.5), 3.0 - SG_TWO_PI, 1e-12); /* across -pi */
    CHECK_NEAR(sg_angle_into_range(-2.4, 2.5, 3.8), 3.8, 0.0); /* just beyond hi: hi */
    CHECK_NEAR(sg_angle_into_range(2.4, 2.5, 3.8), 2.5, 0.0);  /* just before lo: lo */
    CHECK_NEAR(sg_angle_into_range(0.0, 2.5, 3.8), 3.8, 0.0);  /* 2.483 past hi, 2.5 before lo */
    CHECK_NEAR(sg_angle_into_range(-0.1, 2.5, 3.8), 3.8, 0.0);
    CHECK_NEAR(sg_angle_into_range(0.1, 2.5, 3.8), 2.5, 0.0);
    /* the range ends themselves, and their whole-turn images */
    CHECK_NEAR(sg_angle_into_range(2.5, 2.5, 3.8), 2.5, 0.0);
    CHECK_NEAR(sg_angle_into_range(3.8, 2.5, 3.8), 3.8, 1e-15);
    CHECK_NEAR(sg_angle_into_range(3.8 - SG_TWO_PI, 2.5, 3.8), 3.8, 1e-12);
    CHECK_NEAR(sg_angle_into_range(2.5 + 3 * SG_TWO_PI, 2.5, 3.8), 2.5, 1e-12);
    /* +-pi on a full circle: either end is the same angle */
    r = sg_angle_into_range(SG_PI, -SG_PI, SG_PI);
    CHECK(r >= -SG_PI && r <= SG_PI && same_angle(r, SG_PI, 1e-12));
    r = sg_angle_into_range(-SG_PI, 0.0, SG_TWO_PI);
    CHECK_NEAR(r, SG_PI, 1e-12);
    r = sg_angle_into_range(-SG_PI, -SG_PI, SG_PI);
    CHECK(r >= -SG_PI && r <= SG_PI && same_angle(r, SG_PI, 1e-12));
    /* ranges wider than a turn always contain a representative */
    r = sg_angle_into_range(100.0, -10.0, 10.0);
    CHECK(r >= -10.0 && r <= 10.0 && same_angle(r, 100.0, 1e-9));
    CHECK_NEAR(r, 100.0 - 34 * SG_PI, 1e-9); /* the one in [lo, lo + 2 pi) */
    /* a point range */
    CHECK_NEAR(sg_angle_into_range(1.0, 1.0, 1.0), 1.0, 0.0);
    CHECK_NEAR(sg_angle_into_range(1.0 + SG_TWO_PI, 1.0, 1.0), 1.0, 1e-12);
    CHECK_NEAR(sg_angle_into_range(1.5, 1.0, 1.0), 1.0, 0.0);
    /* random against the long-double reference */
    for (i = 0; i < 4000; ++i) {
        double lo = uni(-20, 20), hi = lo + uni(0, 8), a = uni(-50, 50);
        double got = sg_angle_into_range(a, lo, hi), want = ref_into_range(a, lo, hi);
        if (i % 4 == 0)
            a = uni(0, 1) < 0.5 ? lo : hi;
        got = sg_angle_into_range(a, lo, hi);
        want = ref_into_range(a, lo, hi);
        CHECK(got >= lo && got <= hi);
        if (!(fabs(got - want) <= 1e-9))
            CHECK_NEAR(got, want, 1e-9);
    }
    /* huge magnitudes: the range of issue 11's hang, and beyond; bounded time */
    {
        const double los[4] = {1e10, 1e13, -1e13, 1e300};
        const double as[4] = {0.3, -2.0, 1e13 + 0.5, -1e300};
        int li, ai;
        for (li = 0; li < 4; ++li)
            for (ai = 0; ai < 4; ++ai) {
                double lo = los[li], hi = li == 3 ? 2e300 : lo + 1.0, a = as[ai];
                double got = sg_angle_into_range(a, lo, hi);
                CHECK(got >= lo && got <= hi);
                if (li < 3 && fabs(a) < 1e14) {
                    double want = ref_into_range(a, lo, hi);
                    CHECK_NEAR(got, want, 1e-2); /* doubles near 1e13 are 2e-3 apart */
                }
            }
        r = sg_angle_into_range(0.3, 1e13, 1e13 + 10.0); /* wider than a turn: contains one */
        CHECK(r >= 1e13 && r <= 1e13 + 10.0);
        CHECK(same_angle(fmodl(r, TWO_PI_L) - 0.3, 0.0, 1e-2) ||
              same_angle((double)fmodl((long double)r - 0.3L, TWO_PI_L), 0.0, 1e-2));
        r = sg_angle_into_range(DBL_MAX, -1.0, 1.0);
        CHECK(r >= -1.0 && r <= 1.0);
        r = sg_angle_into_range(-DBL_MAX, -DBL_MAX, DBL_MAX);
        CHECK(r >= -DBL_MAX && r <= DBL_MAX);
    }
}

/* --- parameter rows and their checks ----------------------------------------------------- */

static sg_param_info g_rows[SG_MAX_PARAMS];
static const char *const k_feat2[2] = {"f0", "f1"};
static sg_status feat2(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    f[0] = p[0];
    f[1] = p[1];
    return SG_OK;
}

/* A consistent user type: x, phi START; xg, phig, q1g GOAL; q1 START; a setting vc1. */
static sg_action_type user_type(void)
{
    static const sg_param_info rows[7] = {
        {"x", "m", SG_ROLE_START, SG_VAR_X, 0, SG_DEFAULT_MIDPOINT, 0.0, -SG_UNLIMITED,
         SG_UNLIMITED},
        {"phi", "rad", SG_ROLE_START, SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0.0, -SG_UNLIMITED,
         SG_UNLIMITED},
        {"xg", "m", SG_ROLE_GOAL, SG_VAR_X, 0, SG_DEFAULT_MIDPOINT, 0.0, -SG_UNLIMITED,
         SG_UNLIMITED},
        {"phig", "rad", SG_ROLE_GOAL, SG_VAR_PHI, 1, SG_DEFAULT_VALUE, 0.0, -SG_UNLIMITED,
         SG_UNLIMITED},
        {"q1", "rad", SG_ROLE_START, SG_VAR_Q1, 0, SG_DEFAULT_MIDPOINT, 0.0, -2.7, 2.7},
        {"q1g", "rad", SG_ROLE_GOAL, SG_VAR_Q1, 0, SG_DEFAULT_HOLD, 0.0, -2.7, 2.7},
        {"vc1", "rad/s", SG_ROLE_SETTING, SG_VAR_VC1, 0, SG_DEFAULT_VALUE, 1.0, 0.0, 5.0}};
    sg_action_type t;
    memcpy(g_rows, rows, sizeof rows);
    t.name = "user7";
    t.n_params = 7;
    t.params = g_rows;
    t.n_features = 2;
    t.feature_names = k_feat2;
    t.features = feat2;
    t.user = NULL;
    t.structure = NULL;
    return t;
}

#define EXPECT_ROW(edit, code)                                                                 \
    do {                                                                                       \
        sg_action_type t_ = user_type();                                                       \
        edit;                                                                                  \
        CHECK_EQ_INT(sg_action_type_check(&t_), code);                                         \
    } while (0)

static void test_type_check(void)
{
    size_t n, i;
    const sg_action_type *const *b = sg_builtin_types(&n);
    sg_action_type t = user_type();
    CHECK_EQ_INT(n, 6);
    for (i = 0; i < n; ++i)
        CHECK_EQ_INT(sg_action_type_check(b[i]), SG_OK);
    for (i = 1; i <= SG_MAX_PARAMS; ++i)
        CHECK_EQ_INT(sg_action_type_check(sg_direct_type((uint32_t)i)), SG_OK);
    CHECK_EQ_INT(sg_action_type_check(&t), SG_OK);
    CHECK_EQ_INT(sg_action_type_check(NULL), SG_E_NULL);
    /* a state role with a setting variable, or none */
    EXPECT_ROW(g_rows[0].var = SG_VAR_VC1, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[2].var = SG_VAR_TX, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[2].var = SG_VAR_NONE, SG_E_BAD_TYPE);
    /* a setting with a state variable */
    EXPECT_ROW(g_rows[6].var = SG_VAR_V, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].var = SG_VAR_NONE, SG_OK);
    EXPECT_ROW(g_rows[6].var = SG_VAR_TY, SG_OK);
    /* angular exactly for PHI on state roles */
    EXPECT_ROW(g_rows[0].angular = 1, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[1].angular = 0, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[3].angular = 0, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[4].angular = 1, SG_E_BAD_TYPE); /* joints do not wrap */
    EXPECT_ROW(g_rows[1].angular = 2, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].angular = 1, SG_E_BAD_TYPE); /* a setting with a meaning */
    EXPECT_ROW((g_rows[6].var = SG_VAR_NONE, g_rows[6].angular = 1), SG_OK);
    /* duplicate role + variable; the same variable in another role is fine */
    EXPECT_ROW(g_rows[2].role = SG_ROLE_START, SG_E_BAD_TYPE);
    EXPECT_ROW((g_rows[4].var = SG_VAR_X, g_rows[5].default_rule = SG_DEFAULT_VALUE),
               SG_E_BAD_TYPE);
    EXPECT_ROW((g_rows[6].var = SG_VAR_NONE, g_rows[0].role = SG_ROLE_SETTING,
                g_rows[0].var = SG_VAR_NONE), SG_OK); /* two settings without a meaning */
    /* duplicate names */
    EXPECT_ROW(g_rows[6].name = "x", SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[3].name = NULL, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[3].unit = NULL, SG_E_BAD_TYPE);
    /* HOLD: only on a GOAL whose START exists */
    EXPECT_ROW(g_rows[4].default_rule = SG_DEFAULT_HOLD, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].default_rule = SG_DEFAULT_HOLD, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[4].var = SG_VAR_Q2, SG_E_BAD_TYPE); /* q1g HOLD without a START q1 */
    EXPECT_ROW(g_rows[3].default_rule = SG_DEFAULT_HOLD, SG_OK); /* phig holds phi */
    EXPECT_ROW(g_rows[2].default_rule = SG_DEFAULT_HOLD, SG_OK);
    /* domains and defaults */
    EXPECT_ROW(g_rows[6].min = 6.0, SG_E_BAD_TYPE); /* min > max */
    EXPECT_ROW(g_rows[6].min = 5.0, SG_OK);         /* min == max */
    EXPECT_ROW(g_rows[6].max = NAN, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].min = -INFINITY, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].default_value = NAN, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].default_value = INFINITY, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].default_value = -INFINITY, SG_E_BAD_TYPE);
    /* unknown enumerators */
    EXPECT_ROW(g_rows[2].role = (sg_param_role)3, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[2].default_rule = (sg_default_rule)3, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].var = SG_VAR_END_, SG_E_BAD_TYPE);
    EXPECT_ROW(g_rows[6].var = (sg_var)-1, SG_E_BAD_TYPE);
    /* the type itself */
    EXPECT_ROW(t_.params = NULL, SG_E_BAD_TYPE);
    EXPECT_ROW(t_.n_params = 0, SG_E_BAD_TYPE);
    EXPECT_ROW(t_.n_params = SG_MAX_PARAMS + 1, SG_E_BAD_TYPE);
    EXPECT_ROW(t_.n_features = 0, SG_E_BAD_TYPE);
    EXPECT_ROW(t_.name = "", SG_E_BAD_TYPE);
    EXPECT_ROW(t_.name = "a_name_of_thirty_two_characters_", SG_E_BAD_TYPE);
    EXPECT_ROW(t_.name = "a_name_of_thirty_one_characters", SG_OK);
    EXPECT_ROW(t_.features = NULL, SG_E_BAD_TYPE);
    /* a registry refuses an inconsistent type */
    {
        const sg_action_type *slots[8];
        sg_registry reg;
        sg_action_type bad = user_type();
        CHECK_EQ_INT(sg_registry_init(&reg, slots, 8), SG_OK);
        g_rows[0].angular = 1;
        CHECK_EQ_INT(sg_registry_add(&reg, &bad), SG_E_BAD_TYPE);
        CHECK_EQ_INT(reg.count, 0);
    }
}

/* --- reach's structure hook (sg_structure_fn) ------------------------------------------------ */

/* The value of an affine map at the point x of the active variables (a constant: its offset). */
static double affine_value(const sg_affine *m, const double *x)
{
    return m->var < 0 ? m->offset : sg_affine_at(m, x[m->var]);
}

/* reach's hook against its own feature map, at the box's corners and centre: where the hook
 * claims the structure, every feature must be its affine map, bit for bit (catalogue.h). Returns
 * the number of differences; *claimed receives the hook's answer. */
static int reach_structure_diffs(const sg_affine *pm, const double *lo, const double *hi,
                                 size_t n_var, int *claimed)
{
    sg_affine fm[SG_MAX_FEATURES];
    int diffs = 0, pt;
    *claimed = sg_type_reach.structure(&sg_type_reach, pm, lo, hi, n_var, fm);
    if (!*claimed)
        return 0;
    for (pt = 0; pt < 3; ++pt) {
        double x[4], p[12], f[10];
        size_t v;
        int j;
        for (v = 0; v < n_var; ++v)
            x[v] = pt == 0 ? lo[v] : (pt == 1 ? hi[v] : 0.5 * (lo[v] + hi[v]));
        for (j = 0; j < 12; ++j)
            p[j] = affine_value(&pm[j], x);
        if (sg_action_features(&sg_type_reach, p, 12, f, 10) != SG_OK)
            return diffs + 1;
        for (j = 0; j < 10; ++j)
            diffs += !(affine_value(&fm[j], x) == f[j]);
    }
    return diffs;
}

static void test_reach_structure(void)
{
    sg_affine pm[12];
    const double lo[3] = {-2.0, 0.5, -3.0}, hi[3] = {-0.5, 2.0, 3.0};
    int j, i, claimed, diffs = 0, n_claimed = 0, n_refused = 0;
    /* joint 1 from 0.4 to 1.0, joint 2 from 0.2 back to -0.3: constants; dq1 = x2, dq2g =
     * -x2 (both signs over the box: they enter signed, not as magnitudes) */
    for (j = 0; j < 12; ++j) {
        pm[j].var = -1;
        pm[j].negate = 0;
        pm[j].scale = 1.0;
        pm[j].offset = 0.0;
    }
    pm[0].offset = 0.4;
    pm[6].offset = 1.0;
    pm[1].offset = 0.2;
    pm[7].offset = -0.3;
    pm[2].var = 2;
    pm[9].var = 2;
    pm[9].negate = 1;
    pm[10].offset = -2.5; /* acc1 a negative constant: |acc1| = 2.5 */
    pm[11].offset = 1.5;
    /* vc1 = x0 over [-2, -0.5]: negative all over the box, so |vc1| = -x0 */
    pm[4].var = 0;
    /* vc2 = -(2 x1 - 5) over x1 in [0.5, 2]: 5 - 2 x1 in [1, 4], positive */
    pm[5].var = 1;
    pm[5].negate = 1;
    pm[5].scale = 2.0;
    pm[5].offset = -5.0;
    CHECK_EQ_INT(reach_structure_diffs(pm, lo, hi, 3, &claimed), 0);
    CHECK_EQ_INT(claimed, 1);
    {
        sg_affine fm[10];
        CHECK_EQ_INT(sg_type_reach.structure(&sg_type_reach, pm, lo, hi, 3, fm), 1);
        /* vc1 at x0 = -2 and -0.5: the magnitudes 2 and 0.5 */
        CHECK(fm[3].var == 0 && sg_affine_at(&fm[3], -2.0) == 2.0 &&
              sg_affine_at(&fm[3], -0.5) == 0.5);
        /* vc2 at x1 = 0.5 and 2: 4 and 1 */
        CHECK(fm[8].var == 1 && sg_affine_at(&fm[8], 0.5) == 4.0 && sg_affine_at(&fm[8], 2.0) == 1.0);
        CHECK(fm[4].var == -1 && fm[4].offset == 2.5);
        CHECK(fm[0].var == -1 && fm[0].offset == 1.0 - 0.4);
        CHECK(fm[5].var == -1 && fm[5].offset == 0.2 - (-0.3));
        /* joint 2 moves down: dqg along the travel is -dqg = x2 */
        CHECK(fm[7].var == 2 && sg_affine_at(&fm[7], 1.5) == 1.5);
    }
    /* vc1 = x0 + 0.5 in [-1.5, 0]: exactly 0 at a range end, <= 0 everywhere: affine */
    pm[4].offset = 0.5;
    CHECK_EQ_INT(reach_structure_diffs(pm, lo, hi, 3, &claimed), 0);
    CHECK_EQ_INT(claimed, 1);
    pm[4].offset = 0.6; /* [-1.4, 0.1]: changes sign, not affine */
    CHECK_EQ_INT(reach_structure_diffs(pm, lo, hi, 3, &claimed), 0);
    CHECK_EQ_INT(claimed, 0);
    /* random maps and boxes: wherever the hook claims the structure, it holds exactly */
    for (i = 0; i < 3000; ++i) {
        double rlo[3], rhi[3];
        int d;
        for (d = 0; d < 3; ++d) {
            rlo[d] = uni(-3, 3);
            rhi[d] = rlo[d] + uni(0.01, 3);
        }
        for (j = 0; j < 12; ++j) {
            int moving = j == 0 || j == 1 || j == 6 || j == 7 ? 0 : uni(0, 1) < 0.7;
            pm[j].var = moving ? (int32_t)uni(0, 2.999) : -1;
            pm[j].negate = uni(0, 1) < 0.5;
            pm[j].scale = (uni(0, 1) < 0.5 ? -1.0 : 1.0) * uni(0.1, 3);
            pm[j].offset = uni(-3, 3);
        }
        if (i % 4 == 0 && pm[4].var >= 0) /* vc1 exactly 0 at a range end: one sign */
            pm[4].offset = -pm[4].scale * (i % 8 == 0 ? rlo[pm[4].var] : rhi[pm[4].var]);
        if (i % 7 == 0) /* no motion on joint 1 */
            pm[6].offset = pm[0].offset;
        diffs += reach_structure_diffs(pm, rlo, rhi, 3, &claimed);
        n_claimed += claimed;
        n_refused += !claimed;
    }
    CHECK_EQ_INT(diffs, 0);
    CHECK(n_claimed > 100 && n_refused > 100); /* both outcomes exercised */
}

/* --- sg_action_features' checks and the registry ---------------------------------------------- */

/* A user feature map that is not finite for some finite parameters: a product that overflows,
 * a root of a negative number. */
static sg_status feat_overflow(const sg_action_type *t, const sg_real *p, sg_real *f)
{
    (void)t;
    f[0] = p[0] * p[1];
    f[1] = sqrt(p[1]);
    return SG_OK;
}

static void test_features_checks(void)
{
    sg_action_type t = user_type();
    double p[12] = {0}, f[SG_MAX_FEATURES];
    /* goto_pose with the goal 1e200 from the start: the distance's square overflows, so the
     * distance is +inf for finite parameters */
    p[4] = 1e200;
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 5), SG_E_FEATURES);
    p[0] = -1e150;
    p[4] = 1e150; /* 2e150, squared 4e300: finite */
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 5), SG_OK);
    CHECK_NEAR(f[0], 2e150, 1e136);
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 4), SG_E_FEATURE_COUNT);
    p[3] = INFINITY; /* a non-finite parameter is an input error, not a feature error */
    CHECK_EQ_INT(sg_action_features(&sg_type_goto_pose, p, 8, f, 5), SG_E_NONFINITE_INPUT);
    p[3] = 0.0;
    /* a user map: +inf and NaN outputs are refused, finite ones pass */
    t.features = feat_overflow;
    p[0] = 1e200;
    p[1] = 1e200;
    CHECK_EQ_INT(sg_action_features(&t, p, 7, f, 2), SG_E_FEATURES); /* 1e400 */
    p[0] = 2.0;
    p[1] = -1.0;
    CHECK_EQ_INT(sg_action_features(&t, p, 7, f, 2), SG_E_FEATURES); /* sqrt(-1) */
    p[1] = 4.0;
    CHECK_EQ_INT(sg_action_features(&t, p, 7, f, 2), SG_OK);
    CHECK(f[0] == 8.0 && f[1] == 2.0);
    CHECK_EQ_INT(sg_action_features(NULL, p, 7, f, 2), SG_E_NULL);
}

static void test_registry_capacity(void)
{
    const sg_action_type *slots[9], *found = NULL;
    const sg_action_type sentinel = {"sentinel", 0, NULL, 0, NULL, NULL, NULL, NULL};
    sg_registry reg;
    sg_action_type u = user_type(), v = user_type();
    size_t n, i;
    v.name = "user8";
    (void)sg_builtin_types(&n);
    CHECK_EQ_INT(n, 6);
    /* the six built-ins in exactly six slots; then the registry is full. Slots past the
     * capacity stay untouched (the array is longer than the capacity given) */
    for (i = 0; i < 9; ++i)
        slots[i] = &sentinel;
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 6), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_OK);
    CHECK_EQ_INT(reg.count, 6);
    CHECK_EQ_INT(sg_registry_add(&reg, &u), SG_E_CAPACITY);
    CHECK_EQ_INT(reg.count, 6);
    CHECK(slots[6] == &sentinel);
    CHECK_EQ_INT(sg_registry_find(&reg, "user7", &found), SG_E_UNKNOWN_ACTION);
    CHECK(found == NULL);
    CHECK_EQ_INT(sg_registry_find(&reg, "put", &found), SG_OK);
    CHECK(found == &sg_type_put);
    /* one user type, then the built-ins exactly fill the remaining six of seven */
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 7), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &u), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_OK);
    CHECK_EQ_INT(reg.count, 7);
    CHECK(slots[0] == &u && slots[1] == &sg_type_goto_pose && slots[6] == &sg_type_put);
    CHECK_EQ_INT(sg_registry_add(&reg, &v), SG_E_CAPACITY);
    CHECK(slots[7] == &sentinel);
    /* one slot short: refused, and none is added */
    for (i = 0; i < 9; ++i)
        slots[i] = &sentinel;
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 5), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_E_CAPACITY);
    CHECK_EQ_INT(reg.count, 0);
    CHECK(slots[0] == &sentinel);
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 7), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &u), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &v), SG_OK);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_E_CAPACITY); /* 5 left of 7 */
    CHECK_EQ_INT(reg.count, 2);
    CHECK(slots[2] == &sentinel);
    /* capacity 1: the first type fits, the second does not */
    for (i = 0; i < 9; ++i)
        slots[i] = &sentinel;
    CHECK_EQ_INT(sg_registry_init(&reg, slots, 1), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &v), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &u), SG_E_CAPACITY);
    CHECK_EQ_INT(reg.count, 1);
    CHECK(slots[0] == &v && slots[1] == &sentinel);
    CHECK_EQ_INT(sg_registry_add(&reg, &v), SG_E_DUPLICATE); /* a duplicate says so, full or not */
    /* capacity 0 (no slots at all): nothing fits */
    CHECK_EQ_INT(sg_registry_init(&reg, NULL, 0), SG_OK);
    CHECK_EQ_INT(sg_registry_add(&reg, &u), SG_E_CAPACITY);
    CHECK_EQ_INT(sg_registry_add_builtins(&reg), SG_E_CAPACITY);
    CHECK_EQ_INT(reg.count, 0);
    CHECK_EQ_INT(sg_registry_init(&reg, NULL, 1), SG_E_NULL);
}

/* The built-in layouts: docs/actions.md, one row per parameter. */
static void test_builtin_layouts(void)
{
    static const sg_var pose_vars[8] = {SG_VAR_X, SG_VAR_Y, SG_VAR_PHI, SG_VAR_V,
                                        SG_VAR_X, SG_VAR_Y, SG_VAR_PHI, SG_VAR_V};
    static const sg_var reach_vars[12] = {SG_VAR_Q1, SG_VAR_Q2, SG_VAR_DQ1, SG_VAR_DQ2,
                                          SG_VAR_VC1, SG_VAR_VC2, SG_VAR_Q1, SG_VAR_Q2,
                                          SG_VAR_DQ1, SG_VAR_DQ2, SG_VAR_ACC1, SG_VAR_ACC2};
    static const sg_param_role reach_roles[12] = {
        SG_ROLE_START, SG_ROLE_START, SG_ROLE_START, SG_ROLE_START, SG_ROLE_SETTING,
        SG_ROLE_SETTING, SG_ROLE_GOAL, SG_ROLE_GOAL, SG_ROLE_GOAL, SG_ROLE_GOAL,
        SG_ROLE_SETTING, SG_ROLE_SETTING};
    static const sg_var arm_vars[7] = {SG_VAR_X, SG_VAR_Y, SG_VAR_PHI, SG_VAR_TX, SG_VAR_TY,
                                       SG_VAR_Q1, SG_VAR_Q2};
    static const sg_param_role arm_roles[7] = {SG_ROLE_START, SG_ROLE_START, SG_ROLE_START,
                                               SG_ROLE_SETTING, SG_ROLE_SETTING, SG_ROLE_START,
                                               SG_ROLE_START};
    static const char *const arm_names[7] = {"x", "y", "phi", "tx", "ty", "q1", "q2"};
    const sg_action_type *pose_types[3] = {&sg_type_goto_pose, &sg_type_dribble_ball,
                                           &sg_type_goto_pose_arm};
    int t, j;
    for (t = 0; t < 3; ++t)
        for (j = 0; j < 8; ++j) {
            const sg_param_info *r = &pose_types[t]->params[j];
            CHECK_EQ_INT(r->role, j < 4 ? SG_ROLE_START : SG_ROLE_GOAL);
            CHECK_EQ_INT(r->var, pose_vars[j]);
            CHECK_EQ_INT(r->angular, pose_vars[j] == SG_VAR_PHI);
            if (pose_vars[j] == SG_VAR_V) { /* a speed >= 0, default 0 at way-points */
                CHECK(r->min == 0.0 && r->max == 2.0);
                CHECK(r->default_rule == SG_DEFAULT_VALUE && r->default_value == 0.0);
            }
            if (pose_vars[j] == SG_VAR_PHI)
                CHECK(r->default_rule == SG_DEFAULT_VALUE && r->default_value == 0.0);
            if (pose_vars[j] == SG_VAR_X || pose_vars[j] == SG_VAR_Y)
                CHECK(r->default_rule == SG_DEFAULT_MIDPOINT);
        }
    CHECK_EQ_INT(sg_type_goto_pose_arm.n_params, 12);
    for (j = 8; j < 12; ++j) {
        const sg_param_info *r = &sg_type_goto_pose_arm.params[j];
        CHECK_EQ_INT(r->role, j < 10 ? SG_ROLE_START : SG_ROLE_GOAL);
        CHECK_EQ_INT(r->var, j % 2 == 0 ? SG_VAR_Q1 : SG_VAR_Q2);
        CHECK_EQ_INT(r->angular, 0);
        CHECK_EQ_INT(r->default_rule, j < 10 ? SG_DEFAULT_MIDPOINT : SG_DEFAULT_HOLD);
    }
    for (j = 0; j < 12; ++j) {
        const sg_param_info *r = &sg_type_reach.params[j];
        CHECK_EQ_INT(r->role, reach_roles[j]);
        CHECK_EQ_INT(r->var, reach_vars[j]);
        CHECK_EQ_INT(r->angular, 0);
    }
    CHECK(sg_type_reach.params[4].default_value == 1.0 && sg_type_reach.params[10].default_value ==
                                                               2.0);
    CHECK(sg_type_reach.params[8].default_rule == SG_DEFAULT_VALUE &&
          sg_type_reach.params[8].default_value == 0.0);
    for (t = 0; t < 2; ++t) {
        const sg_action_type *ty = t ? &sg_type_put : &sg_type_grip;
        for (j = 0; j < 7; ++j) {
            CHECK_EQ_INT(ty->params[j].role, arm_roles[j]);
            CHECK_EQ_INT(ty->params[j].var, arm_vars[j]);
            CHECK(strcmp(ty->params[j].name, arm_names[j]) == 0);
            CHECK_EQ_INT(ty->params[j].angular, j == 2);
        }
    }
    /* find by role */
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose, SG_ROLE_START, SG_VAR_X), 0);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose, SG_ROLE_GOAL, SG_VAR_PHI), 6);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose, SG_ROLE_GOAL, SG_VAR_V), 7);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose, SG_ROLE_SETTING, SG_VAR_X), -1);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose, SG_ROLE_START, SG_VAR_Q1), -1);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_goto_pose_arm, SG_ROLE_GOAL, SG_VAR_Q2), 11);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_reach, SG_ROLE_SETTING, SG_VAR_ACC2), 11);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_reach, SG_ROLE_GOAL, SG_VAR_DQ1), 8);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_grip, SG_ROLE_SETTING, SG_VAR_TY), 4);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_put, SG_ROLE_START, SG_VAR_Q2), 6);
    CHECK_EQ_INT(sg_action_type_find_param(&sg_type_put, SG_ROLE_GOAL, SG_VAR_Q1), -1);
    CHECK_EQ_INT(sg_action_type_find_param(sg_direct_type(3), SG_ROLE_SETTING, SG_VAR_NONE), -1);
    CHECK_EQ_INT(sg_action_type_find_param(NULL, SG_ROLE_START, SG_VAR_X), -1);
    CHECK_EQ_INT(sg_action_type_param_index(&sg_type_grip, "ty"), 4);
    CHECK_EQ_INT(sg_action_type_param_index(&sg_type_goto_pose_arm, "q2g"), 11);
    /* names of variables */
    CHECK(strcmp(sg_var_name(SG_VAR_NONE), "") == 0);
    CHECK(strcmp(sg_var_name(SG_VAR_PHI), "phi") == 0);
    CHECK(strcmp(sg_var_name(SG_VAR_DQ2), "dq2") == 0);
    CHECK(strcmp(sg_var_name(SG_VAR_ACC1), "acc1") == 0);
    CHECK(strcmp(sg_var_name(SG_VAR_TY), "ty") == 0);
    CHECK(strcmp(sg_var_name(SG_VAR_END_), "?") == 0);
    CHECK(strcmp(sg_var_name((sg_var)-3), "?") == 0);
    CHECK_EQ_INT(SG_STATE_VAR_END, 9);
    CHECK_EQ_INT(SG_STATE_BIT(SG_VAR_DQ2), 256);
}

/* The domains of docs/actions.md ("Domains"), by parameter name, written out here from the
 * simulator's limits (docs/sim.md) rather than from catalogue.c: positions +-50 m, base speeds
 * [0, 2] m/s, headings unlimited, the kitchen arm +-2.8 rad, arm2 +-2.9 / +-1.6 rad, joint
 * speeds +-4 rad/s, cruise speeds [0, 4] rad/s, accelerations [0, 30] rad/s^2. */
typedef struct {
    const char *name;
    double min, max;
} domain_row;

static void check_domains(const sg_action_type *t, const domain_row *rows, size_t n)
{
    size_t j;
    CHECK_EQ_INT(t->n_params, n);
    for (j = 0; j < n && j < t->n_params; ++j) {
        const sg_param_info *p = &t->params[j];
        CHECK(strcmp(p->name, rows[j].name) == 0);
        if (p->min != rows[j].min || p->max != rows[j].max)
            fprintf(stderr, "%s.%s: domain [%g, %g], expected [%g, %g]\n", t->name, p->name,
                    p->min, p->max, rows[j].min, rows[j].max);
        CHECK(p->min == rows[j].min && p->max == rows[j].max);
    }
}

static void test_builtin_domains(void)
{
#define U SG_UNLIMITED
    static const domain_row pose[12] = {
        {"x", -50, 50}, {"y", -50, 50}, {"phi", -U, U}, {"v", 0, 2},
        {"xg", -50, 50}, {"yg", -50, 50}, {"phig", -U, U}, {"vg", 0, 2},
        {"q1", -2.8, 2.8}, {"q2", -2.8, 2.8}, {"q1g", -2.8, 2.8}, {"q2g", -2.8, 2.8}};
    static const domain_row reach[12] = {
        {"q1", -2.9, 2.9}, {"q2", -1.6, 1.6}, {"dq1", -4, 4}, {"dq2", -4, 4},
        {"vc1", 0, 4}, {"vc2", 0, 4}, {"q1g", -2.9, 2.9}, {"q2g", -1.6, 1.6},
        {"dq1g", -4, 4}, {"dq2g", -4, 4}, {"acc1", 0, 30}, {"acc2", 0, 30}};
    static const domain_row arm[7] = {
        {"x", -50, 50}, {"y", -50, 50}, {"phi", -U, U}, {"tx", -50, 50}, {"ty", -50, 50},
        {"q1", -2.8, 2.8}, {"q2", -2.8, 2.8}};
    size_t n, i, j;
    const sg_action_type *const *b = sg_builtin_types(&n);
    check_domains(&sg_type_goto_pose, pose, 8);
    check_domains(&sg_type_dribble_ball, pose, 8);
    check_domains(&sg_type_goto_pose_arm, pose, 12);
    check_domains(&sg_type_reach, reach, 12);
    check_domains(&sg_type_grip, arm, 7);
    check_domains(&sg_type_put, arm, 7);
    /* every built-in parameter but the headings is limited; direct types are not (no units) */
    for (i = 0; i < n; ++i)
        for (j = 0; j < b[i]->n_params; ++j) {
            const sg_param_info *p = &b[i]->params[j];
            CHECK((p->var == SG_VAR_PHI) == (p->min == -U && p->max == U));
            CHECK(p->min <= p->default_value && p->default_value <= p->max);
        }
    CHECK(sg_direct_type(2)->params[1].min == -U && sg_direct_type(2)->params[1].max == U);
#undef U
}

/* --- the default rules --------------------------------------------------------------------- */

static double g_mem[8192];

static void test_default_rules(void)
{
    sg_chain *c = NULL;
    sg_real x[8];
    /* goto_pose: start bound; goal x, y free (MIDPOINT), phig free (VALUE 0), vg free (VALUE 0,
     * clamped into [0.1, 0.3]) */
    {
        const int32_t ids[8] = {1, 2, 3, 4, 11, 12, 13, 14};
        CHECK_EQ_INT(sg_chain_init(g_mem, sizeof g_mem, 4, 32, &c), SG_OK);
        sg_chain_bind(c, 1, 0.5);
        sg_chain_bind(c, 2, 0.5);
        sg_chain_bind(c, 3, 2.0);
        sg_chain_bind(c, 4, 0.7);
        CHECK_EQ_INT(sg_chain_set_free(c, 11, 1.0, 4.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 12, -3.0, -1.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, -1.0, 1.0, 1), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.1, 0.3, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, NULL, ids, 8), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 3), SG_E_FREE_COUNT);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 4), SG_OK);
        CHECK_NEAR(x[0], 2.5, 0.0);
        CHECK_NEAR(x[1], -2.0, 0.0);
        CHECK_NEAR(x[2], 0.0, 0.0);
        CHECK_NEAR(x[3], 0.1, 0.0);
    }
    /* a VALUE through an affine reference: phig = 2 * id + 1 and default 0 -> id = -0.5 */
    {
        sg_param_ref refs[8];
        const int32_t ids[8] = {1, 2, 3, 4, 11, 12, 13, 14};
        int j;
        for (j = 0; j < 8; ++j) {
            refs[j].id = ids[j];
            refs[j].scale = j == 6 ? 2.0 : 1.0;
            refs[j].offset = j == 6 ? 1.0 : 0.0;
        }
        sg_chain_clear(c);
        sg_chain_bind(c, 1, 0.0);
        sg_chain_bind(c, 2, 0.0);
        sg_chain_bind(c, 3, 0.0);
        sg_chain_bind(c, 4, 0.0);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, -2.0, 2.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 1.0, 0), SG_OK);
        /* vg = -4 * id + 0.8: default 0 -> id = 0.2 */
        refs[7].scale = -4.0;
        refs[7].offset = 0.8;
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose, NULL, refs, 8), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 2), SG_OK);
        CHECK_NEAR(x[0], -0.5, 0.0);
        CHECK_NEAR(x[1], 0.2, 1e-15);
        /* a reference whose inverse overflows falls back to the midpoint */
        sg_chain_clear(c);
        sg_chain_bind(c, 1, 0.0);
        sg_chain_bind(c, 2, 0.0);
        sg_chain_bind(c, 3, 0.0);
        sg_chain_bind(c, 4, 0.0);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, -2.0, 4.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 14, 0.0, 1.0, 0), SG_OK);
        refs[6].scale = 1e-300;
        refs[6].offset = 1e300;
        refs[7].scale = 1.0;
        refs[7].offset = 0.0;
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose, NULL, refs, 8), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 2), SG_OK);
        CHECK_NEAR(x[0], 1.0, 0.0);
    }
    /* goto_pose_arm: HOLD follows the start posture (bound, affine, out of range, free) */
    {
        sg_param_ref refs[12];
        const int32_t ids[12] = {1, 2, 3, 4, 11, 12, 13, 14, 5, 6, 15, 16};
        int j;
        for (j = 0; j < 12; ++j) {
            refs[j].id = ids[j];
            refs[j].scale = 1.0;
            refs[j].offset = 0.0;
        }
        sg_chain_clear(c);
        for (j = 1; j <= 4; ++j)
            sg_chain_bind(c, j, 0.0);
        sg_chain_bind(c, 5, 0.7);  /* q1 at the start */
        sg_chain_bind(c, 6, -2.0); /* q2 at the start: outside q2g's range */
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 15, -1.5, 1.5, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 16, -1.0, 0.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, NULL, refs, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 2), SG_OK);
        CHECK_NEAR(x[0], 0.7, 0.0);
        CHECK_NEAR(x[1], -1.0, 0.0); /* clamped */
        /* affine start and goal: q1 = 2 * id5 + 0.1 = 1.5; q1g = 0.5 * id15 -> id15 = 3 */
        sg_chain_clear(c);
        for (j = 1; j <= 4; ++j)
            sg_chain_bind(c, j, 0.0);
        sg_chain_bind(c, 5, 0.7);
        sg_chain_bind(c, 6, -0.5);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 15, -4.0, 4.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 16, -1.0, 0.0, 0), SG_OK);
        refs[8].scale = 2.0;
        refs[8].offset = 0.1;
        refs[10].scale = 0.5;
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, NULL, refs, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 2), SG_OK);
        CHECK_NEAR(x[0], 3.0, 1e-15);
        CHECK_NEAR(x[1], -0.5, 0.0);
        /* the start posture free too: q1 (id 5, MIDPOINT [2, 3]) is a lower id, so the HOLD
         * reads its default 2.5, clamped into q1g's [-1.5, 1.5] */
        sg_chain_clear(c);
        for (j = 1; j <= 4; ++j)
            sg_chain_bind(c, j, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 5, 2.0, 3.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 6, -0.8, -0.2, 0), SG_OK);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 15, -1.5, 1.5, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 16, -1.0, 0.0, 0), SG_OK);
        for (j = 0; j < 12; ++j) {
            refs[j].scale = 1.0;
            refs[j].offset = 0.0;
        }
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, NULL, refs, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 4), SG_OK);
        CHECK_NEAR(x[0], 2.5, 0.0);
        CHECK_NEAR(x[1], -0.5, 0.0);
        CHECK_NEAR(x[2], 1.5, 0.0);
        CHECK_NEAR(x[3], -0.5, 0.0); /* holds q2's default */
        /* start and goal the same id: the HOLD does not apply, the id's midpoint does */
        sg_chain_clear(c);
        for (j = 1; j <= 4; ++j)
            sg_chain_bind(c, j, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 5, -0.4, 1.0, 0), SG_OK);
        sg_chain_bind(c, 6, 0.0);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        sg_chain_bind(c, 16, 0.0);
        refs[10].id = 5;
        refs[8].scale = 2.0; /* q1 = 2 id5: a HOLD would read 0.6 */
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, NULL, refs, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 1), SG_OK);
        CHECK_NEAR(x[0], 0.3, 1e-15);
        /* the start posture a free id above the goal's: q1g (id 15) comes first in the
         * decision vector and holds q1 (id 30, MIDPOINT [2, 3]) at its default, the middle
         * 2.5 (inside q1g's [-4, 4]: not clamped); q2g holds q2 bound at -0.5 */
        sg_chain_clear(c);
        for (j = 1; j <= 4; ++j)
            sg_chain_bind(c, j, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 30, 2.0, 3.0, 0), SG_OK);
        sg_chain_bind(c, 6, -0.5);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 15, -4.0, 4.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_set_free(c, 16, -1.0, 0.0, 0), SG_OK);
        for (j = 0; j < 12; ++j) {
            refs[j].id = ids[j];
            refs[j].scale = 1.0;
            refs[j].offset = 0.0;
        }
        refs[8].id = 30;
        CHECK_EQ_INT(sg_chain_add_action_refs(c, &sg_type_goto_pose_arm, NULL, refs, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_free_index(c, 15), 0);
        CHECK_EQ_INT(sg_chain_free_index(c, 30), 2);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 3), SG_OK);
        CHECK_NEAR(x[0], 2.5, 0.0);
        CHECK_NEAR(x[1], -0.5, 0.0);
        CHECK_NEAR(x[2], 2.5, 0.0);
    }
    /* the first parameter with a VALUE or HOLD rule decides, in action then parameter order */
    {
        const int32_t a1[8] = {1, 2, 3, 4, 20, 12, 13, 14};
        const int32_t a2[12] = {1, 2, 20, 21, 20, 22, 5, 6, 7, 8, 21, 22};
        sg_chain_clear(c);
        sg_chain_bind(c, 1, 0.0);
        sg_chain_bind(c, 2, 0.0);
        sg_chain_bind(c, 3, 0.0);
        sg_chain_bind(c, 4, 0.0);
        sg_chain_bind(c, 5, 0.0);
        sg_chain_bind(c, 6, 0.0);
        sg_chain_bind(c, 7, 0.0);
        sg_chain_bind(c, 8, 0.0);
        sg_chain_bind(c, 12, 0.0);
        sg_chain_bind(c, 13, 0.0);
        sg_chain_bind(c, 14, 0.0);
        /* id 20: goal x of goto_pose (MIDPOINT), then reach's dq1 (VALUE 0) -> 0, not 1.5 */
        CHECK_EQ_INT(sg_chain_set_free(c, 20, -1.0, 4.0, 0), SG_OK);
        /* id 21: reach's dq2 (VALUE 0) before its acc1 (VALUE 2) -> 0 */
        CHECK_EQ_INT(sg_chain_set_free(c, 21, -3.0, 3.0, 0), SG_OK);
        /* id 22: reach's vc2 (VALUE 1) before its acc2 (VALUE 2) -> 1 */
        CHECK_EQ_INT(sg_chain_set_free(c, 22, -3.0, 3.0, 0), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, NULL, a1, 8), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_reach, NULL, a2, 12), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 3), SG_OK);
        CHECK_NEAR(x[0], 0.0, 0.0);
        CHECK_NEAR(x[1], 0.0, 0.0);
        CHECK_NEAR(x[2], 1.0, 0.0);
    }
    /* angles: a VALUE moved by whole turns into the range, else clamped to the nearer end */
    {
        const int32_t ids[8] = {1, 2, 3, 4, 11, 12, 13, 14};
        sg_chain_clear(c);
        sg_chain_bind(c, 1, 0.0);
        sg_chain_bind(c, 2, 0.0);
        sg_chain_bind(c, 3, 0.0);
        sg_chain_bind(c, 4, 0.0);
        sg_chain_bind(c, 11, 1.0);
        sg_chain_bind(c, 12, 1.0);
        sg_chain_bind(c, 14, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, 5.0, 7.0, 1), SG_OK);
        CHECK_EQ_INT(sg_chain_add_action(c, &sg_type_goto_pose, NULL, ids, 8), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 1), SG_OK);
        CHECK_NEAR(x[0], SG_TWO_PI, 1e-12);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, 2.5, 3.8, 1), SG_OK); /* 0 is 2.483 past 3.8 */
        CHECK_EQ_INT(sg_chain_default_x(c, x, 1), SG_OK);
        CHECK_NEAR(x[0], 3.8, 0.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, 1e13, 1e13 + 1.0, 1), SG_OK);
        CHECK_EQ_INT(sg_chain_default_x(c, x, 1), SG_OK);
        CHECK(x[0] >= 1e13 && x[0] <= 1e13 + 1.0);
        CHECK_EQ_INT(sg_chain_set_free(c, 13, 2.5, 3.8, 0), SG_OK); /* not angular: clamp */
        CHECK_EQ_INT(sg_chain_default_x(c, x, 1), SG_OK);
        CHECK_NEAR(x[0], 2.5, 0.0);
    }
}

int main(void)
{
    (void)tb_small_table;
    test_goto_pose();
    test_reach();
    test_goto_pose_arm();
    test_arm_ik();
    test_grip_put();
    test_angles();
    test_type_check();
    test_reach_structure();
    test_features_checks();
    test_registry_capacity();
    test_builtin_layouts();
    test_builtin_domains();
    test_default_rules();
    return check_summary("test_catalogue");
}
