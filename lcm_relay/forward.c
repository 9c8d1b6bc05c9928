/* sg_lcm_relay: forwarding. The decisions for the message with index i on channel C towards its
 * d-th destination are pure functions of (seed, C, i, d): one uniform draw per fault kind from a
 * counter-based generator; a datagram that is not due at once is held in the queue (relay.h). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "relay.h"

/* The independent uniform draws per (message, destination): one stream each, so changing one
 * probability never shifts the decisions of another fault kind. */
enum { U_DROP, U_DELAY, U_REORDER, U_REORDER_MS, U_DUP, U_DUP_MS };

const char *const relay_reason_name[N_REASONS] = {"fault", "queue full", "too large",
                                                  "publish failed"};

static int g_warned[N_REASONS];

uint64_t relay_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * UINT64_C(1000000000) + (uint64_t)ts.tv_nsec;
}

/* splitmix64's output function: a bijective mixer, chained below as a counter-based PRNG */
static uint64_t mix64(uint64_t z)
{
    z += UINT64_C(0x9e3779b97f4a7c15);
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* A uniform number in [0, 1) that depends only on (seed, channel, index, destination, kind). */
static double draw(const channel *c, uint64_t index, unsigned dest, unsigned kind)
{
    uint64_t h = mix64(relay_seed);
    h = mix64(h ^ c->hash);
    h = mix64(h ^ index);
    h = mix64(h ^ (((uint64_t)dest << 8) | kind));
    return (double)(h >> 11) * (1.0 / 9007199254740992.0); /* 53 bits */
}

static uint64_t ms_to_ns(double ms)
{
    return (uint64_t)(ms * 1e6 + 0.5);
}

static void drop(channel *c, int reason)
{
    ++c->n.dropped[reason];
    if (reason != R_FAULT && !g_warned[reason]) {
        g_warned[reason] = 1; /* once: a flood of these lines would slow the relay further */
        fprintf(stderr, PROG ": warning: dropping a datagram on %s (reason \"%s\"; the queue holds "
                        "%u datagrams of up to %u bytes); this and later ones are counted in the "
                        "stats\n", c->name, relay_reason_name[reason], QCAP, SLOT_BYTES);
    }
}

static void publish(channel *c, unsigned url, const void *data, unsigned len)
{
    if (lcm_publish(relay_ep[url].lc, c->name, data, len) == 0)
        ++c->n.forwarded;
    else
        drop(c, R_PUBLISH);
}

void relay_release(uint64_t now, int all)
{
    const pending *p;
    const unsigned char *data = NULL;
    while ((p = relay_queue_first(&data)) != NULL && (all || p->release_ns <= now)) {
        publish(&relay_ch[p->chan], p->url, data, p->len);
        relay_queue_pop();
    }
}

/* Sends one datagram for channel c towards URL url at release_ns: at once when it is due and
 * nothing held is due before it (the order is the same, and traffic without delay never meets a
 * full queue), else held. */
static void hold(unsigned c, unsigned url, uint64_t now, uint64_t release_ns, const void *data,
                 unsigned len)
{
    const pending *first;
    if (len > SLOT_BYTES) { /* refused even when it could go out at once: one rule for all */
        drop(&relay_ch[c], R_TOO_LARGE);
        return;
    }
    if (release_ns <= now &&
        ((first = relay_queue_first(NULL)) == NULL || first->release_ns > release_ns)) {
        publish(&relay_ch[c], url, data, len);
        return;
    }
    if (relay_queue_push(release_ns, c, url, data, len) != 0)
        drop(&relay_ch[c], R_QUEUE_FULL);
}

void relay_on_message(const lcm_recv_buf_t *rbuf, const char *name, void *user)
{
    channel *c = user;
    unsigned ci = (unsigned)(c - relay_ch), d;
    uint64_t now, index;
    if (strcmp(name, c->name) != 0)
        return; /* the subscription is a regular expression; only the exact name is routed */
    now = relay_now_ns();
    index = c->next_index++;
    ++c->n.received;
    for (d = 0; d < c->n_dst; ++d) {
        const faults *f = &c->eff;
        uint64_t at = now;
        if (draw(c, index, d, U_DROP) < f->drop) {
            drop(c, R_FAULT);
            continue;
        }
        if (f->delay_max_ms > 0.0) {
            uint64_t wait = ms_to_ns(f->delay_min_ms + draw(c, index, d, U_DELAY) *
                                                           (f->delay_max_ms - f->delay_min_ms));
            if (wait > 0)
                ++c->n.delayed;
            at += wait;
        }
        if (draw(c, index, d, U_REORDER) < f->reorder) {
            ++c->n.reordered;
            at += ms_to_ns(draw(c, index, d, U_REORDER_MS) * f->reorder_max_ms);
        }
        hold(ci, c->dst[d], now, at, rbuf->data, rbuf->data_size);
        if (draw(c, index, d, U_DUP) < f->dup) {
            ++c->n.duplicated;
            hold(ci, c->dst[d], now, at + ms_to_ns(draw(c, index, d, U_DUP_MS) * f->dup_max_ms),
                 rbuf->data, rbuf->data_size);
        }
    }
}
