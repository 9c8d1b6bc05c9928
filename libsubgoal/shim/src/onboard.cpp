// Onboard part of the shim: a fixed-maximum-size least-squares accumulator. Built with
// EIGEN_NO_MALLOC (and assertions on), so any heap use inside Eigen aborts instead of passing.
#include "subgoal_shim.h"

#include <Eigen/Dense>

#include <cmath>

namespace {
constexpr int MAXP = SGS_FIXED_MAX_FEATURES;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MAXP, MAXP>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MAXP, 1>;
using MapS = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using MapCS = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using MapV = Eigen::Map<Eigen::VectorXd>;
using MapCV = Eigen::Map<const Eigen::VectorXd>;
}  // namespace

extern "C" int sgs_accum_init(sgs_accum *acc, size_t p) {
    if (!acc) return SGS_E_NULL;
    if (p == 0) return SGS_E_ARGUMENT;
    if (p > (size_t)MAXP) return SGS_E_CAPACITY;
    *acc = sgs_accum{};
    acc->p = p;
    return SGS_OK;
}

extern "C" int sgs_accum_add(sgs_accum *acc, const double *x, double y, double w) {
    if (!acc || !x) return SGS_E_NULL;
    if (acc->p == 0 || acc->p > (size_t)MAXP) return SGS_E_ARGUMENT;
    const Eigen::Index p = (Eigen::Index)acc->p;
    if (!std::isfinite(y) || !std::isfinite(w)) return SGS_E_NONFINITE;
    for (Eigen::Index j = 0; j < p; ++j)
        if (!std::isfinite(x[j])) return SGS_E_NONFINITE;
    if (w < 0.0) return SGS_E_WEIGHT;
    if (w == 0.0) return SGS_OK;
    MapV mean(acc->mean_x, p);
    MapS sxx(acc->sxx, p, p);
    MapV sxy(acc->sxy, p);
    Vec dx = MapCV(x, p) - mean;
    double dy = y - acc->mean_y;
    double wnew = acc->wsum + w;
    double k = w * acc->wsum / wnew;  // West's update: S += w * dx * (x - mean_new)^T
    mean += (w / wnew) * dx;
    acc->mean_y += (w / wnew) * dy;
    sxx.noalias() += k * dx * dx.transpose();
    sxy += (k * dy) * dx;
    acc->syy += k * dy * dy;
    acc->wsum = wnew;
    acc->n += 1;
    return SGS_OK;
}

extern "C" int sgs_accum_solve(const sgs_accum *acc, double ridge, double *coef) {
    if (!acc || !coef) return SGS_E_NULL;
    if (acc->p == 0 || acc->p > (size_t)MAXP || !(ridge >= 0.0) || !std::isfinite(ridge))
        return SGS_E_ARGUMENT;
    if (!(acc->wsum > 0.0)) return SGS_E_WEIGHT;
    const Eigen::Index p = (Eigen::Index)acc->p;
    MapCS sxx(acc->sxx, p, p);
    MapCV sxy(acc->sxy, p);
    MapCV mean(acc->mean_x, p);
    int cols[MAXP];
    Eigen::Index k = 0;
    for (Eigen::Index j = 0; j < p; ++j) {
        double var = sxx(j, j) / acc->wsum;
        if (var > 0.0 && std::sqrt(var) > 1e-12 * std::fabs(mean(j))) cols[k++] = (int)j;
    }
    for (Eigen::Index j = 0; j <= p; ++j) coef[j] = 0.0;
    coef[0] = acc->mean_y;
    if (k == 0) return SGS_OK;
    Mat A(k, k);
    Vec b(k);
    for (Eigen::Index a = 0; a < k; ++a) {
        b(a) = sxy(cols[a]);
        for (Eigen::Index e = 0; e < k; ++e) A(a, e) = sxx(cols[a], cols[e]);
        A(a, a) *= 1.0 + ridge;
    }
    Eigen::LDLT<Mat> ldlt(A);
    if (ldlt.info() != Eigen::Success) return SGS_E_SOLVE;
    Vec beta = ldlt.solve(b);
    if (!beta.allFinite()) return SGS_E_SOLVE;
    for (Eigen::Index a = 0; a < k; ++a) {
        coef[cols[a] + 1] = beta(a);
        coef[0] -= beta(a) * mean(cols[a]);
    }
    return SGS_OK;
}
