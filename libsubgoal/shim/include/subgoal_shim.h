/* subgoal_shim.h: dense least squares for the model-tree learner, Eigen (C++17) behind a C ABI.
 *
 * Two parts:
 *  - host functions (sgs_wls, sgs_m5_fit) for the learner in the harness: dynamic sizes, any
 *    number of rows, called through cffi. They may allocate (inside Eigen) and never throw:
 *    every failure is a status code.
 *  - an accumulator (sgs_accum_*) of fixed maximum size that would run onboard: a caller-owned
 *    struct, no heap (compiled with EIGEN_NO_MALLOC), O(p^2) per sample, for refitting a leaf's
 *    linear model from logged executions.
 *
 * All linear models are `intercept + sum_j coef[j] * x[j]`, stored intercept first, the same
 * layout as a leaf row of an .sgmt table. Matrices are row-major: row i of X starts at
 * X + i * ldx (ldx >= p, in elements). */
#ifndef SUBGOAL_SHIM_H
#define SUBGOAL_SHIM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sgs_status {
    SGS_OK = 0,
    SGS_E_NULL = 1,      /* a required pointer is NULL */
    SGS_E_ARGUMENT = 2,  /* a size or parameter is out of range (n = 0, ldx < p, ridge < 0, ...) */
    SGS_E_NONFINITE = 3, /* an input value (X, y or a weight) is NaN or infinite */
    SGS_E_WEIGHT = 4,    /* a weight is negative, or all weights are zero */
    SGS_E_CAPACITY = 5,  /* more parameters than SGS_FIXED_MAX_FEATURES (accumulator) */
    SGS_E_SOLVE = 6,     /* the linear system could not be solved (should not happen) */
    SGS_E_INTERNAL = 7,  /* an exception inside Eigen (e.g. out of memory) */
    SGS_STATUS_END_
} sgs_status;

/* Static message of a status code (never NULL). */
const char *sgs_strerror(int status);

/* Version string of the shim and the Eigen it was built with, e.g. "1.0 (Eigen 3.4.0)". */
const char *sgs_version(void);

/* Weighted ridge least squares: minimises sum_i w_i (y_i - c0 - x_i.c)^2 + ridge * sum_j S_jj c_j^2
 * where S is the weighted scatter matrix of the centred columns (so the ridge is relative and
 * scale-free; 1e-8 only stabilises). Columns with zero spread get coefficient 0. w may be NULL
 * (unit weights). Writes p + 1 values to coef (intercept first). */
int sgs_wls(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w,
            double ridge, double *coef);

/* The linear model of an M5' node (Quinlan 1992; Wang & Witten 1997): least squares on the
 * columns with allowed[j] != 0 (allowed may be NULL: all), then greedy attribute elimination:
 * while dropping one more attribute lowers (or keeps) the estimated error
 *     est = (n + v) / (n - v) * mean_i |residual_i|     (v = parameters incl. intercept;
 *                                                        est = 10 * mean|r| when n <= v)
 * drop the attribute whose removal gives the lowest estimate. Unweighted (w = NULL) or weighted.
 * Outputs: coef (p + 1, zeros for dropped or disallowed columns), *n_params = v of the final
 * model, *abs_err_sum = sum_i w_i |residual_i|, *est_err = the final estimate. Any output
 * pointer except coef may be NULL. */
int sgs_m5_fit(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w,
               const unsigned char *allowed, double ridge, double *coef, size_t *n_params,
               double *abs_err_sum, double *est_err);

/* sgs_m5_fit (unweighted) for many nodes of one data set in one call: node i uses the rows
 * index[offset[i] .. offset[i + 1]) of X and y (offset has n_nodes + 1 entries, each node at
 * least one row) and the columns with allowed[i * p + j] != 0 (allowed may be NULL: all).
 * Writes coef[i * (p + 1) ..], n_params[i], abs_err_sum[i]. On failure *failed_node (may be
 * NULL) tells which node; on success it is n_nodes. */
int sgs_m5_fit_nodes(const double *X, size_t n_rows, size_t p, size_t ldx, const double *y,
                     const size_t *index, const size_t *offset, size_t n_nodes,
                     const unsigned char *allowed, double ridge, double *coef, size_t *n_params,
                     double *abs_err_sum, size_t *failed_node);

/* ---- onboard part: no heap, fixed maximum size ----------------------------------------- */
#define SGS_FIXED_MAX_FEATURES 8

/* Running weighted means and centred co-moments (West 1979), numerically stable in one pass.
 * Plain data: the caller owns it (stack, static or ROM-free RAM); sizeof is the size query. */
typedef struct sgs_accum {
    size_t p;                 /* number of features */
    size_t n;                 /* samples added */
    double wsum;              /* sum of weights */
    double mean_x[SGS_FIXED_MAX_FEATURES];
    double mean_y;
    double sxx[SGS_FIXED_MAX_FEATURES * SGS_FIXED_MAX_FEATURES]; /* row-major p x p */
    double sxy[SGS_FIXED_MAX_FEATURES];
    double syy;
} sgs_accum;

/* Resets *acc for p features (1 <= p <= SGS_FIXED_MAX_FEATURES). */
int sgs_accum_init(sgs_accum *acc, size_t p);

/* Adds one sample x[0..p) -> y with weight w >= 0 (a zero weight is a no-op). */
int sgs_accum_add(sgs_accum *acc, const double *x, double y, double w);

/* Solves the ridge-stabilised normal equations of the samples so far (as sgs_wls); writes p + 1
 * coefficients, intercept first. Needs at least one sample with positive weight. */
int sgs_accum_solve(const sgs_accum *acc, double ridge, double *coef);

#ifdef __cplusplus
}
#endif
#endif
