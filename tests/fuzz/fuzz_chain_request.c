/* libFuzzer target: any byte string given to sg_msg_decode_chain_request must be rejected with a
 * code (and the error record must agree), or be a request that builds into a chain, whose default
 * decision vector and action parameters can be computed, and that encodes back to the very same
 * bytes. The same bytes also go through the other four decoders (same promise: reject, or encode
 * back identically) and the request-id peek. ASan and UBSan watch every read. */
#include <stdint.h>
#include <string.h>

#include "subgoal/messages.h"
#include "subgoal/subgoal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static double g_chain_mem[8192];
static unsigned char g_out[SG_MSG_MAX_BYTES];

#define ROUNDTRIP(T, name)                                                                     \
    do {                                                                                       \
        static T m_;                                                                           \
        sg_msg_error e_;                                                                       \
        size_t n_ = 0;                                                                         \
        sg_status s_ = sg_msg_decode_##name(data, size, &m_, &e_);                             \
        if (e_.status != s_ || !e_.field)                                                      \
            __builtin_trap();                                                                  \
        if (s_ == SG_OK && (sg_msg_encode_##name(&m_, g_out, sizeof g_out, &n_) != SG_OK ||   \
                            n_ != size || memcmp(g_out, data, size) != 0))                     \
            __builtin_trap();                                                                  \
    } while (0)

static void other_types(const uint8_t *data, size_t size)
{
    int64_t id;
    ROUNDTRIP(subgoal_action_request_t, action_request);
    ROUNDTRIP(subgoal_action_status_t, action_status);
    ROUNDTRIP(subgoal_robot_state_t, robot_state);
    ROUNDTRIP(subgoal_chain_result_t, chain_result);
    (void)sg_msg_peek_request_id(data, size, &id);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const sg_action_type *slots[16];
    static sg_registry reg;
    static int ready;
    static subgoal_chain_request_t msg;
    sg_chain *chain = NULL;
    sg_msg_error err;
    sg_real x[SG_MSG_MAX_IDS], params[SG_MAX_PARAMS];
    size_t a, n_free, len = 0;
    sg_status st;

    if (!ready) {
        if (sg_registry_init(&reg, slots, 16) != SG_OK || sg_registry_add_builtins(&reg) != SG_OK)
            __builtin_trap();
        ready = 1;
    }
    if (sg_chain_size(SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS) > sizeof g_chain_mem ||
        sg_chain_init(g_chain_mem, sizeof g_chain_mem, SG_MSG_MAX_ACTIONS, SG_MSG_MAX_IDS,
                      &chain) != SG_OK)
        __builtin_trap();
    other_types(data, size);
    st = sg_msg_decode_chain_request(data, size, &reg, &msg, &err);
    if (err.status != st || !err.field)
        __builtin_trap();
    if (st != SG_OK)
        return 0;
    /* a request that passed the checks must build, without models, into a full-size chain */
    if (sg_msg_build_chain(&msg, &reg, NULL, 0, chain, &err) != SG_OK)
        __builtin_trap();
    if (sg_chain_n_actions(chain) != (size_t)msg.n_actions)
        __builtin_trap();
    n_free = sg_chain_n_free(chain);
    if (sg_chain_default_x(chain, x, n_free) != SG_OK)
        __builtin_trap();
    for (a = 0; a < sg_chain_n_actions(chain); ++a)
        if (sg_chain_action_params(chain, a, x, n_free, params, (size_t)msg.n_params[a]) != SG_OK)
            __builtin_trap();
    /* its refinement options are in range: a budget of at least 1, the message's capacity */
    {
        sg_refine_options o;
        sg_msg_refine_options(&msg, &o);
        if (o.budget < 1u || o.max_actions != SG_MSG_MAX_ACTIONS ||
            sg_refine_workspace_size(n_free, &o) == 0u)
            __builtin_trap();
    }
    /* and it encodes back to the same bytes */
    if (sg_msg_encode_chain_request(&msg, g_out, sizeof g_out, &len) != SG_OK || len != size ||
        memcmp(g_out, data, size) != 0)
        __builtin_trap();
    return 0;
}
