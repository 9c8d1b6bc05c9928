// Host side of the shim: weighted ridge least squares and the M5' node model with greedy
// attribute elimination. Dynamic sizes (Eigen may allocate); no exception crosses the C ABI.
#include "subgoal_shim.h"

#include <Eigen/Dense>

#include <cmath>
#include <new>
#include <vector>

namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MapX = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The centred problem: weighted means, centred columns, scatter matrix and cross moments.
struct Centred {
    size_t n = 0, p = 0;
    double wsum = 0.0, my = 0.0;
    VectorXd w, mx, yc, sxy;
    MatrixXd Xc, S;
    std::vector<int> spread;  // columns with non-zero spread
};

int check_inputs(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w) {
    if (!X || !y) return SGS_E_NULL;
    if (n == 0 || ldx < p) return SGS_E_ARGUMENT;
    bool any_positive = false;
    for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(y[i])) return SGS_E_NONFINITE;
        for (size_t j = 0; j < p; ++j)
            if (!std::isfinite(X[i * ldx + j])) return SGS_E_NONFINITE;
        if (w) {
            if (!std::isfinite(w[i])) return SGS_E_NONFINITE;
            if (w[i] < 0.0) return SGS_E_WEIGHT;
            any_positive = any_positive || w[i] > 0.0;
        }
    }
    if (w && !any_positive) return SGS_E_WEIGHT;
    return SGS_OK;
}

void centre(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w,
            const unsigned char *allowed, Centred &c) {
    MapX Xm(X, (Eigen::Index)n, (Eigen::Index)p, Eigen::OuterStride<>((Eigen::Index)ldx));
    Eigen::Map<const VectorXd> ym(y, (Eigen::Index)n);
    c.n = n;
    c.p = p;
    c.w = w ? VectorXd(Eigen::Map<const VectorXd>(w, (Eigen::Index)n)) : VectorXd::Ones((Eigen::Index)n);
    c.wsum = c.w.sum();
    c.mx = (Xm.transpose() * c.w) / c.wsum;
    c.my = c.w.dot(ym) / c.wsum;
    c.Xc = Xm.rowwise() - c.mx.transpose();
    c.yc = ym.array() - c.my;
    c.S = c.Xc.transpose() * c.w.asDiagonal() * c.Xc;
    c.sxy = c.Xc.transpose() * (c.w.array() * c.yc.array()).matrix();
    c.spread.clear();
    for (size_t j = 0; j < p; ++j) {
        if (allowed && !allowed[j]) continue;
        double scale = Xm.col((Eigen::Index)j).cwiseAbs().maxCoeff();
        double var = c.S((Eigen::Index)j, (Eigen::Index)j) / c.wsum;
        if (var > 0.0 && std::sqrt(var) > 1e-12 * scale) c.spread.push_back((int)j);
    }
}

// Solves for the coefficients of the columns `cols`; returns false if no finite solution.
bool solve(const Centred &c, const std::vector<int> &cols, double ridge, VectorXd &beta) {
    const Eigen::Index k = (Eigen::Index)cols.size();
    beta.resize(k);
    if (k == 0) return true;
    MatrixXd A(k, k);
    VectorXd b(k);
    for (Eigen::Index a = 0; a < k; ++a) {
        b(a) = c.sxy(cols[(size_t)a]);
        for (Eigen::Index e = 0; e < k; ++e) A(a, e) = c.S(cols[(size_t)a], cols[(size_t)e]);
        A(a, a) *= 1.0 + ridge;
    }
    Eigen::LDLT<MatrixXd> ldlt(A);
    if (ldlt.info() == Eigen::Success) {
        beta = ldlt.solve(b);
        if (beta.allFinite()) return true;
    }
    beta = A.completeOrthogonalDecomposition().solve(b);  // minimum-norm fallback
    return beta.allFinite();
}

// Weighted sum of absolute residuals of the model on `cols` with coefficients beta.
double abs_err(const Centred &c, const std::vector<int> &cols, const VectorXd &beta) {
    VectorXd r = c.yc;
    for (size_t a = 0; a < cols.size(); ++a) r.noalias() -= beta((Eigen::Index)a) * c.Xc.col(cols[a]);
    return c.w.dot(r.cwiseAbs());
}

double estimate(size_t n, size_t v, double mean_abs) {
    double factor = n > v ? (double)(n + v) / (double)(n - v) : 10.0;
    return factor * mean_abs;
}

void write_coef(const Centred &c, const std::vector<int> &cols, const VectorXd &beta, double *coef) {
    double intercept = c.my;
    for (size_t j = 0; j <= c.p; ++j) coef[j] = 0.0;
    for (size_t a = 0; a < cols.size(); ++a) {
        coef[cols[a] + 1] = beta((Eigen::Index)a);
        intercept -= beta((Eigen::Index)a) * c.mx(cols[a]);
    }
    coef[0] = intercept;
}

}  // namespace

extern "C" const char *sgs_strerror(int status) {
    switch (status) {
    case SGS_OK: return "success";
    case SGS_E_NULL: return "a required pointer is NULL";
    case SGS_E_ARGUMENT: return "a size or parameter is out of range";
    case SGS_E_NONFINITE: return "an input value is NaN or infinite";
    case SGS_E_WEIGHT: return "a weight is negative, or all weights are zero";
    case SGS_E_CAPACITY: return "more features than SGS_FIXED_MAX_FEATURES";
    case SGS_E_SOLVE: return "the least-squares system could not be solved";
    case SGS_E_INTERNAL: return "internal error in Eigen (out of memory?)";
    default: return "unknown shim status code";
    }
}

#define SGS_STR2(x) #x
#define SGS_STR(x) SGS_STR2(x)
extern "C" const char *sgs_version(void) {
    return "1.0 (Eigen " SGS_STR(EIGEN_WORLD_VERSION) "." SGS_STR(EIGEN_MAJOR_VERSION) "." SGS_STR(
        EIGEN_MINOR_VERSION) ")";
}

extern "C" int sgs_wls(const double *X, size_t n, size_t p, size_t ldx, const double *y,
                       const double *w, double ridge, double *coef) {
    if (!coef) return SGS_E_NULL;
    if (!(ridge >= 0.0) || !std::isfinite(ridge)) return SGS_E_ARGUMENT;
    int st = check_inputs(X, n, p, ldx, y, w);
    if (st != SGS_OK) return st;
    try {
        Centred c;
        centre(X, n, p, ldx, y, w, nullptr, c);
        VectorXd beta;
        if (!solve(c, c.spread, ridge, beta)) return SGS_E_SOLVE;
        write_coef(c, c.spread, beta, coef);
        return SGS_OK;
    } catch (const std::bad_alloc &) {
        return SGS_E_INTERNAL;
    } catch (...) {
        return SGS_E_INTERNAL;
    }
}

namespace {
// The M5' node model on checked inputs (may throw std::bad_alloc).
int m5_fit_checked(const double *X, size_t n, size_t p, size_t ldx, const double *y,
                   const double *w, const unsigned char *allowed, double ridge, double *coef,
                   size_t *n_params, double *abs_err_sum, double *est_err) {
    Centred c;
    centre(X, n, p, ldx, y, w, allowed, c);
    std::vector<int> cur = c.spread;
    VectorXd beta;
    if (!solve(c, cur, ridge, beta)) return SGS_E_SOLVE;
    double err = abs_err(c, cur, beta);
    double est = estimate(n, cur.size() + 1, err / c.wsum);
    // Error differences at the level of the ridge bias are not evidence: treat them as ties.
    const double tol = (1e-9 + 100.0 * ridge) * (c.w.dot(c.yc.cwiseAbs()) / c.wsum) + 1e-300;
    std::vector<int> trial;
    VectorXd trial_beta;
    while (!cur.empty()) {
        size_t best = cur.size();
        double best_est = 0.0, best_err = 0.0;
        VectorXd best_beta;
        for (size_t drop = 0; drop < cur.size(); ++drop) {
            trial.clear();
            for (size_t a = 0; a < cur.size(); ++a)
                if (a != drop) trial.push_back(cur[a]);
            if (!solve(c, trial, ridge, trial_beta)) continue;
            double e = abs_err(c, trial, trial_beta);
            double t = estimate(n, trial.size() + 1, e / c.wsum);
            if (best == cur.size() || t < best_est) {
                best = drop;
                best_est = t;
                best_err = e;
                best_beta = trial_beta;
            }
        }
        // "Lowers or keeps": ties within rounding (exact fits) favour the smaller model.
        if (best == cur.size() || best_est > est + tol) break;
        cur.erase(cur.begin() + (std::ptrdiff_t)best);
        beta = best_beta;
        est = best_est;
        err = best_err;
    }
    write_coef(c, cur, beta, coef);
    if (n_params) *n_params = cur.size() + 1;
    if (abs_err_sum) *abs_err_sum = err;
    if (est_err) *est_err = est;
    return SGS_OK;
}
}  // namespace

extern "C" int sgs_m5_fit(const double *X, size_t n, size_t p, size_t ldx, const double *y,
                          const double *w, const unsigned char *allowed, double ridge, double *coef,
                          size_t *n_params, double *abs_err_sum, double *est_err) {
    if (!coef) return SGS_E_NULL;
    if (!(ridge >= 0.0) || !std::isfinite(ridge)) return SGS_E_ARGUMENT;
    int st = check_inputs(X, n, p, ldx, y, w);
    if (st != SGS_OK) return st;
    try {
        return m5_fit_checked(X, n, p, ldx, y, w, allowed, ridge, coef, n_params, abs_err_sum,
                              est_err);
    } catch (const std::bad_alloc &) {
        return SGS_E_INTERNAL;
    } catch (...) {
        return SGS_E_INTERNAL;
    }
}

extern "C" int sgs_m5_fit_nodes(const double *X, size_t n_rows, size_t p, size_t ldx,
                                const double *y, const size_t *index, const size_t *offset,
                                size_t n_nodes, const unsigned char *allowed, double ridge,
                                double *coef, size_t *n_params, double *abs_err_sum,
                                size_t *failed_node) {
    if (failed_node) *failed_node = 0;
    if (!coef || !index || !offset || !n_params || !abs_err_sum) return SGS_E_NULL;
    if (!(ridge >= 0.0) || !std::isfinite(ridge)) return SGS_E_ARGUMENT;
    int st = check_inputs(X, n_rows, p, ldx, y, nullptr);
    if (st != SGS_OK) return st;
    try {
        RowMat Xs;
        VectorXd ys;
        for (size_t i = 0; i < n_nodes; ++i) {
            if (failed_node) *failed_node = i;
            if (offset[i + 1] <= offset[i]) return SGS_E_ARGUMENT;
            const size_t n = offset[i + 1] - offset[i];
            Xs.resize((Eigen::Index)n, (Eigen::Index)p);
            ys.resize((Eigen::Index)n);
            for (size_t r = 0; r < n; ++r) {
                const size_t row = index[offset[i] + r];
                if (row >= n_rows) return SGS_E_ARGUMENT;
                for (size_t j = 0; j < p; ++j) Xs((Eigen::Index)r, (Eigen::Index)j) = X[row * ldx + j];
                ys((Eigen::Index)r) = y[row];
            }
            st = m5_fit_checked(Xs.data(), n, p, p, ys.data(), nullptr,
                                allowed ? allowed + i * p : nullptr, ridge, coef + i * (p + 1),
                                n_params + i, abs_err_sum + i, nullptr);
            if (st != SGS_OK) return st;
        }
        if (failed_node) *failed_node = n_nodes;
        return SGS_OK;
    } catch (const std::bad_alloc &) {
        return SGS_E_INTERNAL;
    } catch (...) {
        return SGS_E_INTERNAL;
    }
}
