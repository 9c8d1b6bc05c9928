/* The paper's baseline of subgoal refinement (SG_REFINE_GA): a real-coded elitist GA. */
#include "refine_search.h"

#include <math.h>
#include <string.h>

static sg_real eval_genes(rf_problem *p, const sg_real *g)
{
    size_t i;
    sg_real ft;
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = g[i];
    ft = rf_eval_trial(p);
    if (p->err == SG_OK && ft < p->fb) {
        for (i = 0; i < p->n_var; ++i)
            p->xb[p->var[i]] = g[i];
        memcpy(p->act_b, p->act_t, p->count * sizeof(sg_real));
        p->fb = ft;
    }
    for (i = 0; i < p->n_var; ++i)
        p->xt[p->var[i]] = p->x[p->var[i]];
    return p->err == SG_OK ? ft : INFINITY;
}

static size_t tournament(rf_problem *p, const sg_real *fit, size_t n)
{
    size_t a = rf_below(&p->rng, (uint32_t)n), b = rf_below(&p->rng, (uint32_t)n);
    return fit[b] < fit[a] ? b : a;
}

/* Elitism: the best two of the population (fit) go unchanged into the next one (kid). */
static void keep_elites(const sg_real *pop, const sg_real *fit, size_t P, size_t n, sg_real *kid,
                        sg_real *kfit)
{
    size_t i, b1 = 0, b2 = P > 1u ? 1u : 0u;
    if (fit[b2] < fit[b1]) {
        b1 = 1u;
        b2 = 0u;
    }
    for (i = 2; i < P; ++i) {
        if (fit[i] < fit[b1]) {
            b2 = b1;
            b1 = i;
        } else if (fit[i] < fit[b2]) {
            b2 = i;
        }
    }
    memcpy(kid, pop + b1 * n, n * sizeof(sg_real));
    memcpy(kid + n, pop + b2 * n, n * sizeof(sg_real));
    kfit[0] = fit[b1];
    kfit[1] = fit[b2];
}

/* A child of parents a and b: BLX-0.5 crossover with probability 0.9 (along the shorter arc on
 * periodic genes), then Gaussian mutation of each gene with probability 1/n; kept in bounds. */
static void make_child(rf_problem *p, const sg_real *a, const sg_real *b, sg_real *child)
{
    size_t g, n = p->n_var;
    int cross = rf_unit(&p->rng) < 0.9;
    for (g = 0; g < n; ++g) {
        sg_real v = a[g];
        if (cross) {
            sg_real u = a[g], w = b[g], lo, hi, d;
            if (p->periodic[g]) { /* crossover along the shorter arc */
                d = fmod(w - u, SG_TWO_PI);
                if (d >= 0.5 * SG_TWO_PI)
                    d -= SG_TWO_PI;
                else if (d < -0.5 * SG_TWO_PI)
                    d += SG_TWO_PI;
                w = u + d;
            }
            lo = u < w ? u : w;
            hi = u < w ? w : u;
            d = hi - lo; /* BLX-0.5: uniform over the parents' interval, widened by half */
            v = lo - 0.5 * d + 2.0 * d * rf_unit(&p->rng);
        }
        if (rf_unit(&p->rng) * (sg_real)n < 1.0)
            v += 0.1 * (p->hi[g] - p->lo[g]) * rf_normal(&p->rng);
        child[g] = rf_fix(p, g, v);
    }
}

/* Real-coded elitist GA: the two best survive; the others are children of tournament-selected
 * parents by BLX-0.5 crossover (probability 0.9) and Gaussian mutation (each gene with
 * probability 1/n, sigma a tenth of its range). Genes outside a range are clamped to it, or
 * wrapped around a full circle. The first individual is the start point (elitism then makes the
 * GA never worse than the default). */
void rf_search_ga(rf_problem *p)
{
    size_t P = p->pop_n, n = p->n_var, g, c;
    const size_t elite = 2u;
    sg_real *pop = p->pop, *fit = p->fit, *kid = p->kid, *kfit = p->kfit;
    for (c = 0; c < P; ++c) {
        for (g = 0; g < n; ++g)
            pop[c * n + g] = c == 0u ? p->x[p->var[g]]
                                     : p->lo[g] + (p->hi[g] - p->lo[g]) * rf_unit(&p->rng);
        fit[c] = c == 0u ? p->f : (rf_can_eval(p) ? eval_genes(p, pop + c * n) : INFINITY);
    }
    while (rf_can_eval(p)) {
        sg_real *t;
        keep_elites(pop, fit, P, n, kid, kfit);
        for (c = elite; c < P && rf_can_eval(p); ++c) {
            const sg_real *a = pop + tournament(p, fit, P) * n;
            const sg_real *b = pop + tournament(p, fit, P) * n;
            make_child(p, a, b, kid + c * n);
            kfit[c] = eval_genes(p, kid + c * n);
        }
        if (p->err != SG_OK)
            return;
        for (; c < P; ++c) { /* budget ran out mid-generation: keep the parents there */
            memcpy(kid + c * n, pop + c * n, n * sizeof(sg_real));
            kfit[c] = fit[c];
        }
        t = pop;
        pop = kid;
        kid = t;
        t = fit;
        fit = kfit;
        kfit = t;
    }
}
