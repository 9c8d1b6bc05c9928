/* The Eigen shim through its C ABI: exact fits, weights, collinear and constant columns, M5'
 * attribute elimination, the no-heap accumulator against the batch solver, and every error code. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "check.h"
#include "subgoal_shim.h"

#define N 200

static double unif(unsigned *state) { /* a small LCG: reproducible without libc rand */
    *state = *state * 1103515245u + 12345u;
    return (double)((*state >> 8) & 0xFFFFFFu) / (double)0x1000000u;
}

static void test_exact_fit(void) {
    static double X[N * 3], y[N];
    unsigned s = 7u;
    for (int i = 0; i < N; ++i) {
        X[i * 3 + 0] = 10.0 * unif(&s) + 1000.0; /* a large offset: centring must cope */
        X[i * 3 + 1] = unif(&s) - 0.5;
        X[i * 3 + 2] = 3.0 * unif(&s);
        y[i] = 2.5 - 0.75 * X[i * 3 + 0] + 4.0 * X[i * 3 + 1] + 0.125 * X[i * 3 + 2];
    }
    double c[4];
    CHECK_EQ_INT(sgs_wls(X, N, 3, 3, y, NULL, 1e-12, c), SGS_OK);
    CHECK_NEAR(c[0], 2.5, 1e-7);
    CHECK_NEAR(c[1], -0.75, 1e-9);
    CHECK_NEAR(c[2], 4.0, 1e-9);
    CHECK_NEAR(c[3], 0.125, 1e-9);

    /* Row stride larger than p: use only the first two columns of the same buffer. */
    static double y2[N];
    for (int i = 0; i < N; ++i) y2[i] = 1.0 + 2.0 * X[i * 3 + 0] - 3.0 * X[i * 3 + 1];
    double c2[3];
    CHECK_EQ_INT(sgs_wls(X, N, 2, 3, y2, NULL, 0.0, c2), SGS_OK);
    CHECK_NEAR(c2[0], 1.0, 1e-7);
    CHECK_NEAR(c2[1], 2.0, 1e-9);
    CHECK_NEAR(c2[2], -3.0, 1e-9);

    /* M5' fit of an exact linear target keeps every attribute and has (near) zero error. */
    double m[4], err = -1.0, est = -1.0;
    size_t v = 0;
    CHECK_EQ_INT(sgs_m5_fit(X, N, 3, 3, y, NULL, NULL, 1e-12, m, &v, &err, &est), SGS_OK);
    CHECK_EQ_INT(v, 4);
    CHECK(err < 1e-6 && est < 1e-6);
    CHECK_NEAR(m[2], 4.0, 1e-9);
}

static void test_weights(void) {
    /* Two clusters with different lines; a weight of zero removes a cluster entirely. */
    static double X[N], y[N], w[N];
    unsigned s = 11u;
    for (int i = 0; i < N; ++i) {
        X[i] = unif(&s);
        int first = i < N / 2;
        y[i] = first ? 1.0 + 2.0 * X[i] : -5.0 + 7.0 * X[i];
        w[i] = first ? 1.0 : 0.0;
    }
    double c[2];
    CHECK_EQ_INT(sgs_wls(X, N, 1, 1, y, w, 0.0, c), SGS_OK);
    CHECK_NEAR(c[0], 1.0, 1e-9);
    CHECK_NEAR(c[1], 2.0, 1e-9);
    /* Integer weights equal repeated rows. */
    static double Xr[3 * N], yr[3 * N], wr[N];
    int k = 0;
    for (int i = 0; i < N; ++i) {
        wr[i] = (double)(1 + i % 3);
        for (int r = 0; r < 1 + i % 3; ++r) { Xr[k] = X[i]; yr[k] = y[i] + 0.1 * (i % 5); ++k; }
    }
    static double yw[N];
    for (int i = 0; i < N; ++i) yw[i] = y[i] + 0.1 * (i % 5);
    double a[2], b[2];
    CHECK_EQ_INT(sgs_wls(X, N, 1, 1, yw, wr, 0.0, a), SGS_OK);
    CHECK_EQ_INT(sgs_wls(Xr, (size_t)k, 1, 1, yr, NULL, 0.0, b), SGS_OK);
    CHECK_NEAR(a[0], b[0], 1e-9);
    CHECK_NEAR(a[1], b[1], 1e-9);
}

static void test_degenerate_columns(void) {
    /* Column 1 constant, column 2 = 2 * column 0 (collinear): the ridge keeps it solvable and
     * the prediction exact; the constant column gets exactly 0. */
    static double X[N * 3], y[N];
    unsigned s = 3u;
    for (int i = 0; i < N; ++i) {
        X[i * 3 + 0] = unif(&s);
        X[i * 3 + 1] = 4.0;
        X[i * 3 + 2] = 2.0 * X[i * 3 + 0];
        y[i] = 1.0 + 3.0 * X[i * 3 + 0];
    }
    double c[4];
    CHECK_EQ_INT(sgs_wls(X, N, 3, 3, y, NULL, 1e-8, c), SGS_OK);
    CHECK(c[2] == 0.0);
    double worst = 0.0;
    for (int i = 0; i < N; ++i) {
        double pr = c[0] + c[1] * X[i * 3] + c[2] * X[i * 3 + 1] + c[3] * X[i * 3 + 2];
        if (fabs(pr - y[i]) > worst) worst = fabs(pr - y[i]);
    }
    CHECK(worst < 1e-6);
    /* M5': one of the collinear pair is eliminated (same error, fewer parameters). */
    double m[4];
    size_t v = 0;
    CHECK_EQ_INT(sgs_m5_fit(X, N, 3, 3, y, NULL, NULL, 1e-8, m, &v, NULL, NULL), SGS_OK);
    CHECK_EQ_INT(v, 2);
    CHECK(m[2] == 0.0);
    CHECK((m[1] == 0.0) != (m[3] == 0.0));
}

static double dot(const double *a, const double *b, int n, int stride) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += a[i * stride] * b[i];
    return s;
}

static void test_elimination(void) {
    /* y = 2 x0 + e; x1 is made orthogonal to 1, x0 and e, so it explains nothing: its least-
     * squares coefficient is 0, the error is the same without it, and the (n + v) / (n - v)
     * penalty drops it. A disallowed column is never used. */
    enum { n = 12 };
    double X[n * 2], y[n], one[n], x0[n], e[n], x1[n];
    unsigned s = 5u;
    for (int i = 0; i < n; ++i) {
        one[i] = 1.0;
        x0[i] = (double)i;
        e[i] = 0.01 * (unif(&s) - 0.5);
        x1[i] = unif(&s);
    }
    double *basis[3] = {one, x0, e}; /* Gram-Schmidt of x1 against them, basis made orthogonal */
    for (int b = 1; b < 3; ++b)
        for (int a = 0; a < b; ++a) {
            double f = dot(basis[b], basis[a], n, 1) / dot(basis[a], basis[a], n, 1);
            for (int i = 0; i < n; ++i) basis[b][i] -= f * basis[a][i];
        }
    for (int a = 0; a < 3; ++a) {
        double f = dot(x1, basis[a], n, 1) / dot(basis[a], basis[a], n, 1);
        for (int i = 0; i < n; ++i) x1[i] -= f * basis[a][i];
    }
    for (int i = 0; i < n; ++i) {
        X[i * 2] = (double)i;
        X[i * 2 + 1] = x1[i];
        y[i] = 2.0 * i + e[i]; /* e now orthogonal to 1 and x0 as well */
    }
    double m[3], err, est;
    size_t v;
    CHECK_EQ_INT(sgs_m5_fit(X, n, 2, 2, y, NULL, NULL, 1e-8, m, &v, &err, &est), SGS_OK);
    CHECK_EQ_INT(v, 2);
    CHECK(m[2] == 0.0);
    CHECK_NEAR(m[1], 2.0, 0.01);
    CHECK_NEAR(est, (n + 2.0) / (n - 2.0) * err / n, 1e-12);
    unsigned char allowed[2] = {0, 1};
    CHECK_EQ_INT(sgs_m5_fit(X, n, 2, 2, y, NULL, allowed, 1e-8, m, &v, &err, &est), SGS_OK);
    CHECK(m[1] == 0.0);
    /* Only the mean is left when nothing is allowed: intercept = mean, error = sum |y - mean|. */
    unsigned char none[2] = {0, 0};
    CHECK_EQ_INT(sgs_m5_fit(X, n, 2, 2, y, NULL, none, 1e-8, m, &v, &err, &est), SGS_OK);
    double mean = 0.0, abs_sum = 0.0;
    for (int i = 0; i < n; ++i) mean += y[i] / n;
    for (int i = 0; i < n; ++i) abs_sum += fabs(y[i] - mean);
    CHECK_EQ_INT(v, 1);
    CHECK_NEAR(m[0], mean, 1e-12);
    CHECK_NEAR(err, abs_sum, 1e-9);
}

static void test_accumulator(void) {
    /* The one-pass, no-heap accumulator gives the batch solution. */
    static double X[N * 4], y[N], w[N];
    unsigned s = 9u;
    sgs_accum acc;
    CHECK_EQ_INT(sgs_accum_init(&acc, 4), SGS_OK);
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j < 4; ++j) X[i * 4 + j] = 100.0 * j + unif(&s);
        y[i] = 0.5 + X[i * 4] - 2.0 * X[i * 4 + 3] + 0.05 * (unif(&s) - 0.5);
        w[i] = 0.5 + unif(&s);
        CHECK_EQ_INT(sgs_accum_add(&acc, X + i * 4, y[i], w[i]), SGS_OK);
    }
    double a[5], b[5];
    CHECK_EQ_INT(sgs_accum_solve(&acc, 1e-10, a), SGS_OK);
    CHECK_EQ_INT(sgs_wls(X, N, 4, 4, y, w, 1e-10, b), SGS_OK);
    for (int j = 0; j < 5; ++j) CHECK_NEAR(a[j], b[j], 1e-7 * (1.0 + fabs(b[j])));
    CHECK_EQ_INT(acc.n, N);
}

static void test_many_nodes(void) {
    /* One call for several row subsets equals one call per subset. */
    static double X[N * 3], y[N];
    static size_t index[N];
    unsigned s = 13u;
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j < 3; ++j) X[i * 3 + j] = unif(&s);
        y[i] = (i % 2 ? 1.0 : -2.0) * X[i * 3] + X[i * 3 + 2] + 0.1 * unif(&s);
        index[i] = (size_t)((i * 7) % N); /* a permutation: 7 and N = 200 are coprime */
    }
    size_t offset[4] = {0, 50, 60, N};
    unsigned char allowed[9] = {1, 1, 1, 0, 1, 1, 1, 0, 1};
    double coef[12], err[3];
    size_t v[3], failed = 99;
    CHECK_EQ_INT(sgs_m5_fit_nodes(X, N, 3, 3, y, index, offset, 3, allowed, 1e-8, coef, v, err,
                                  &failed), SGS_OK);
    CHECK_EQ_INT(failed, 3);
    for (int k = 0; k < 3; ++k) {
        static double Xk[N * 3], yk[N];
        size_t n = offset[k + 1] - offset[k];
        for (size_t r = 0; r < n; ++r) {
            size_t row = index[offset[k] + r];
            for (int j = 0; j < 3; ++j) Xk[r * 3 + j] = X[row * 3 + j];
            yk[r] = y[row];
        }
        double c[4], e;
        size_t vk;
        CHECK_EQ_INT(sgs_m5_fit(Xk, n, 3, 3, yk, NULL, allowed + 3 * k, 1e-8, c, &vk, &e, NULL),
                     SGS_OK);
        CHECK_EQ_INT(v[k], vk);
        CHECK_NEAR(err[k], e, 1e-12);
        for (int j = 0; j < 4; ++j) CHECK_NEAR(coef[k * 4 + j], c[j], 1e-12);
    }
    index[55] = N; /* out of range: node 1 fails */
    CHECK_EQ_INT(sgs_m5_fit_nodes(X, N, 3, 3, y, index, offset, 3, NULL, 1e-8, coef, v, err,
                                  &failed), SGS_E_ARGUMENT);
    CHECK_EQ_INT(failed, 1);
    index[55] = 0;
    offset[1] = 0; /* an empty node */
    CHECK_EQ_INT(sgs_m5_fit_nodes(X, N, 3, 3, y, index, offset, 3, NULL, 1e-8, coef, v, err,
                                  &failed), SGS_E_ARGUMENT);
    CHECK_EQ_INT(failed, 0);
}

static void test_errors(void) {
    double X[4] = {1, 2, 3, 4}, y[4] = {1, 2, 3, 4}, w[4] = {1, 1, 1, 1}, c[3];
    CHECK_EQ_INT(sgs_wls(NULL, 4, 1, 1, y, NULL, 0.0, c), SGS_E_NULL);
    CHECK_EQ_INT(sgs_wls(X, 4, 1, 1, y, NULL, 0.0, NULL), SGS_E_NULL);
    CHECK_EQ_INT(sgs_wls(X, 0, 1, 1, y, NULL, 0.0, c), SGS_E_ARGUMENT);
    CHECK_EQ_INT(sgs_wls(X, 2, 2, 1, y, NULL, 0.0, c), SGS_E_ARGUMENT);
    CHECK_EQ_INT(sgs_wls(X, 4, 1, 1, y, NULL, -1.0, c), SGS_E_ARGUMENT);
    y[2] = NAN;
    CHECK_EQ_INT(sgs_wls(X, 4, 1, 1, y, NULL, 0.0, c), SGS_E_NONFINITE);
    y[2] = 3.0;
    w[1] = -1.0;
    CHECK_EQ_INT(sgs_m5_fit(X, 4, 1, 1, y, w, NULL, 0.0, c, NULL, NULL, NULL), SGS_E_WEIGHT);
    w[0] = w[1] = w[2] = w[3] = 0.0;
    CHECK_EQ_INT(sgs_wls(X, 4, 1, 1, y, w, 0.0, c), SGS_E_WEIGHT);
    sgs_accum acc;
    CHECK_EQ_INT(sgs_accum_init(&acc, SGS_FIXED_MAX_FEATURES + 1), SGS_E_CAPACITY);
    CHECK_EQ_INT(sgs_accum_init(&acc, 0), SGS_E_ARGUMENT);
    CHECK_EQ_INT(sgs_accum_init(&acc, 1), SGS_OK);
    CHECK_EQ_INT(sgs_accum_solve(&acc, 0.0, c), SGS_E_WEIGHT);
    double inf = INFINITY;
    CHECK_EQ_INT(sgs_accum_add(&acc, &inf, 1.0, 1.0), SGS_E_NONFINITE);
    for (int code = 0; code <= SGS_STATUS_END_; ++code) CHECK(sgs_strerror(code) != NULL);
    CHECK(sgs_version()[0] == '1');
}

int main(void) {
    test_exact_fit();
    test_weights();
    test_degenerate_columns();
    test_elimination();
    test_accumulator();
    test_many_nodes();
    test_errors();
    return check_summary("shim");
}
