/* sg_lcm_relay: the queue of held datagrams, a min-heap by (release time, arrival) over static
 * slots; nothing allocates (relay.h). */
#include <string.h>

#include "relay.h"

static unsigned char g_data[QCAP][SLOT_BYTES];
static pending g_pend[QCAP];
static unsigned g_heap[QCAP]; /* indices into g_pend, a min-heap by (release_ns, seq) */
static unsigned g_n_heap;
static unsigned g_free[QCAP];
static unsigned g_n_free;
static unsigned g_peak;
static uint64_t g_seq;

static int before(unsigned a, unsigned b)
{
    const pending *x = &g_pend[a], *y = &g_pend[b];
    return x->release_ns < y->release_ns || (x->release_ns == y->release_ns && x->seq < y->seq);
}

static void heap_push(unsigned slot)
{
    unsigned i = g_n_heap++;
    while (i > 0) {
        unsigned parent = (i - 1) / 2;
        if (!before(slot, g_heap[parent]))
            break;
        g_heap[i] = g_heap[parent];
        i = parent;
    }
    g_heap[i] = slot;
}

static unsigned heap_pop(void)
{
    unsigned top = g_heap[0], last = g_heap[--g_n_heap], i = 0;
    for (;;) {
        unsigned child = 2 * i + 1;
        if (child >= g_n_heap)
            break;
        if (child + 1 < g_n_heap && before(g_heap[child + 1], g_heap[child]))
            ++child;
        if (!before(g_heap[child], last))
            break;
        g_heap[i] = g_heap[child];
        i = child;
    }
    if (g_n_heap > 0)
        g_heap[i] = last;
    return top;
}

void relay_queue_init(void)
{
    unsigned i;
    for (i = 0; i < QCAP; ++i)
        g_free[i] = QCAP - 1 - i;
    g_n_free = QCAP;
}

int relay_queue_push(uint64_t release_ns, unsigned chan, unsigned url, const void *data,
                     unsigned len)
{
    unsigned slot;
    if (g_n_free == 0)
        return -1;
    slot = g_free[--g_n_free];
    g_pend[slot].release_ns = release_ns;
    g_pend[slot].seq = g_seq++;
    g_pend[slot].chan = chan;
    g_pend[slot].url = url;
    g_pend[slot].len = len;
    if (len > 0)
        memcpy(g_data[slot], data, len);
    heap_push(slot);
    if (g_n_heap > g_peak)
        g_peak = g_n_heap;
    return 0;
}

const pending *relay_queue_first(const unsigned char **data)
{
    if (g_n_heap == 0)
        return NULL;
    if (data)
        *data = g_data[g_heap[0]];
    return &g_pend[g_heap[0]];
}

void relay_queue_pop(void)
{
    unsigned slot = heap_pop();
    g_free[g_n_free++] = slot;
}

unsigned relay_queue_peak(void)
{
    return g_peak;
}
