/* subgoal/messages.h: the LCM messages of subgoal (the .lcm files in lcm_types/) for firmware:
 * decode and validate, build a chain from a chain request, encode into caller buffers. No liblcm
 * needed (only the header lcm/lcm_coretypes.h), no heap: every message is a fixed-size struct in
 * caller memory (struct copies by assignment; lcm-gen's heap-using _copy/_destroy are removed).
 *
 * The structs are the ones lcm-gen makes (subgoal/lcm/subgoal_<type>.h), so firmware, the
 * simulator and the Python harness share one definition. A decode function rejects, with a code:
 *   - bytes that are not the type (SG_E_MSG_TYPE: the 8-byte LCM fingerprint differs; a changed
 *     layout changes the fingerprint), too short or too long (SG_E_MSG_DECODE),
 *   - another format_version (SG_E_MSG_VERSION: a change of meaning with the same layout),
 *   - counts beyond capacity (SG_E_MSG_CAPACITY), names without a NUL or with non-zero bytes after
 *     it (SG_E_MSG_NAME), unknown enum values (SG_E_MSG_ENUM), non-finite numbers
 *     (SG_E_NONFINITE_INPUT), and per type the limits documented in its .lcm file.
 * Chain requests are also checked against an action registry (SG_E_UNKNOWN_ACTION,
 * SG_E_PARAM_COUNT), their ranges (SG_E_RANGE_INVERTED, SG_E_RANGE_EMPTY) and ids
 * (SG_E_DUPLICATE, SG_E_UNDEFINED_ID). An optional sg_msg_error tells which field and index. */
#ifndef SUBGOAL_MESSAGES_H
#define SUBGOAL_MESSAGES_H

#include "subgoal/base.h"
#include "subgoal/catalogue.h"
#include "subgoal/chain.h"
#include "subgoal/executive.h"
#include "subgoal/model.h"
#include "subgoal/refine.h"

#include "subgoal/lcm/subgoal_action_request_t.h"
#include "subgoal/lcm/subgoal_action_status_t.h"
#include "subgoal/lcm/subgoal_chain_request_t.h"
#include "subgoal/lcm/subgoal_chain_result_t.h"
#include "subgoal/lcm/subgoal_robot_state_t.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The LCM channels (LCM convention: upper case). The Python side has the same names in
 * subgoal.core.lcm_io; a test checks that they agree. */
#define SG_CHANNEL_CHAIN_REQUEST "SUBGOAL_CHAIN_REQUEST"
#define SG_CHANNEL_ACTION_REQUEST "SUBGOAL_ACTION_REQUEST"
#define SG_CHANNEL_ACTION_STATUS "SUBGOAL_ACTION_STATUS"
#define SG_CHANNEL_STATE "SUBGOAL_STATE"
#define SG_CHANNEL_CHAIN_RESULT "SUBGOAL_CHAIN_RESULT"

/* Capacities (lcm_types/README.md). */
#define SG_MSG_MAX_ACTIONS 16u /* actions of a chain request, steps of a chain result */
#define SG_MSG_MAX_IDS 256u    /* parameter ids of a chain request */
#define SG_MSG_NAME_BYTES 32u  /* type, model and object names: <= 31 characters + NUL padding */
#define SG_MSG_TEXT_BYTES 64u  /* reason and error texts: <= 63 characters + NUL padding */
#define SG_MSG_MAX_JOINTS 8u
#define SG_MSG_MAX_OBJECTS 8u
/* Upper bound of the encoded size of every message type (bytes, LCM fingerprint included). */
#define SG_MSG_MAX_BYTES 16384u

/* Which part of a message an error is about. All fields are set by every call that takes one. */
typedef struct sg_msg_error {
    sg_status status;  /* the returned code */
    const char *field; /* static name of the field, e.g. "id_lo"; "" when not about one field */
    int32_t index;     /* index of the action, id slot, step, joint or object; -1 if none */
    int32_t sub;       /* parameter index within the action; -1 if none */
} sg_msg_error;

/* A model table entry: the model a chain request names (model_name, or the action type's name
 * when that is empty). The caller owns the table and the models. */
typedef struct sg_model_entry {
    const char *name;
    const sg_model *model;
} sg_model_entry;

/* --- initialisation: zero everything, set format_version (and -1 for "none" indices) -------- */
void sg_msg_init_chain_request(subgoal_chain_request_t *msg);
void sg_msg_init_action_request(subgoal_action_request_t *msg);
void sg_msg_init_action_status(subgoal_action_status_t *msg);
void sg_msg_init_robot_state(subgoal_robot_state_t *msg);   /* step = -1 */
void sg_msg_init_chain_result(subgoal_chain_result_t *msg); /* failed_step = -1 */

/* --- names: NUL-padded byte fields --------------------------------------------------------- */
/* Copies src and zero-pads to n bytes; SG_E_ARGUMENT if strlen(src) >= n (nothing written). */
sg_status sg_msg_set_name(uint8_t *dst, size_t n, const char *src);
/* As sg_msg_set_name, but truncates a long text to n - 1 characters (for reason texts). */
void sg_msg_set_text(uint8_t *dst, size_t n, const char *src);
/* Copies a name field of n bytes into a C string; SG_E_MSG_NAME if it has no NUL or non-zero
 * padding, SG_E_ARGUMENT if out_size < n. */
sg_status sg_msg_get_name(const uint8_t *src, size_t n, char *out, size_t out_size);

/* --- chain requests ------------------------------------------------------------------------ */
/* Checks a request against its documented limits; with a registry also the action types and
 * their parameter counts (registry NULL: those two checks are skipped). */
sg_status sg_msg_check_chain_request(const subgoal_chain_request_t *msg,
                                     const sg_registry *registry, sg_msg_error *err);
/* Decodes len bytes (exactly one encoded message) into *msg and checks it (registry required). */
sg_status sg_msg_decode_chain_request(const void *buf, size_t len, const sg_registry *registry,
                                      subgoal_chain_request_t *msg, sg_msg_error *err);
/* Builds the chain of a request into `chain` (cleared first; from sg_chain_init with at least
 * msg->n_actions actions and msg->n_ids ids, e.g. SG_MSG_MAX_ACTIONS and SG_MSG_MAX_IDS): ids
 * are bound or made free, then the actions are added with their references. Each action's model
 * is looked up by name in models[0..n_models): SG_E_NO_MODEL (err->index = the action) if absent.
 * models == NULL adds every action without a model (sg_chain_set_model later). With models the
 * chain is validated too (sg_chain_validate): a model of another type or feature count is
 * SG_E_MODEL_TYPE or SG_E_FEATURE_COUNT at model_name[action], a free range outside a
 * parameter's domain SG_E_RANGE_DOMAIN at param_id[action][param]. The request is checked
 * first, as by sg_msg_check_chain_request. */
sg_status sg_msg_build_chain(const subgoal_chain_request_t *msg, const sg_registry *registry,
                             const sg_model_entry *models, size_t n_models, sg_chain *chain,
                             sg_msg_error *err);
/* Encodes a request that passes sg_msg_check_chain_request(msg, NULL, ...) into buf; *len
 * receives the encoded size. SG_E_MSG_BUFFER if cap is too small. */
sg_status sg_msg_encode_chain_request(const subgoal_chain_request_t *msg, void *buf, size_t cap,
                                      size_t *len);

/* --- the other messages: check, decode (+ check), encode (check + encode) ----------------- */
sg_status sg_msg_check_action_request(const subgoal_action_request_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_action_request(const void *buf, size_t len, subgoal_action_request_t *msg,
                                       sg_msg_error *err);
sg_status sg_msg_encode_action_request(const subgoal_action_request_t *msg, void *buf, size_t cap,
                                       size_t *len);

sg_status sg_msg_check_action_status(const subgoal_action_status_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_action_status(const void *buf, size_t len, subgoal_action_status_t *msg,
                                      sg_msg_error *err);
sg_status sg_msg_encode_action_status(const subgoal_action_status_t *msg, void *buf, size_t cap,
                                      size_t *len);

sg_status sg_msg_check_robot_state(const subgoal_robot_state_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_robot_state(const void *buf, size_t len, subgoal_robot_state_t *msg,
                                    sg_msg_error *err);
sg_status sg_msg_encode_robot_state(const subgoal_robot_state_t *msg, void *buf, size_t cap,
                                    size_t *len);

sg_status sg_msg_check_chain_result(const subgoal_chain_result_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_chain_result(const void *buf, size_t len, subgoal_chain_result_t *msg,
                                     sg_msg_error *err);
sg_status sg_msg_encode_chain_result(const subgoal_chain_result_t *msg, void *buf, size_t cap,
                                     size_t *len);

/* --- for a controller: requests and results of the executive ----------------------------- */
/* The request_id of any subgoal message, read from the bytes even when they fail to decode (a
 * truncated or invalid chain request still gets its answer): every type starts with utime,
 * format_version, request_id. SG_E_MSG_TYPE if the bytes are no subgoal type, SG_E_MSG_DECODE if
 * they end before the id. */
sg_status sg_msg_peek_request_id(const void *buf, size_t len, int64_t *request_id);

/* The refinement options a chain request asks for, on top of sg_refine_defaults(): strategy,
 * eval_budget (at least 1), seed (its 64 bits folded into 32), horizon (the message counts the
 * actions refined together, 0 = all remaining; refine.h counts those after the current one),
 * max_actions = SG_MSG_MAX_ACTIONS. The controller and the in-process harness both use it. */
void sg_msg_refine_options(const subgoal_chain_request_t *req, sg_refine_options *o);

/* The measured state in a robot_state_t: x, y, phi, v always; q1, q2, dq1, dq2 when it has at
 * least two joints (the arm's first two). */
void sg_msg_state_of(const subgoal_robot_state_t *msg, sg_state *state);

/* The action request of the executive's current step (SG_E_EXEC_PHASE unless it is READY;
 * SG_E_MSG_CAPACITY for chains longer than SG_MSG_MAX_ACTIONS). */
sg_status sg_msg_exec_action_request(const sg_executive *ex, int64_t request_id, int32_t attempt,
                                     int64_t utime, subgoal_action_request_t *msg);

/* The chain result of the executive so far: STATUS_RUNNING while a step is ready, else how the
 * chain ended (SUCCEEDED, FAILED, TIMEOUT; ABORTED maps to FAILED), error_code the summary's
 * code, failed_step, per step what was sent and what it took. error_text is `text` if given
 * (e.g. the executor's reason), else composed from the code and the step. */
sg_status sg_msg_exec_result(const sg_executive *ex, int64_t request_id, int8_t strategy,
                             int64_t utime, const char *text, subgoal_chain_result_t *res);

/* The result for a request that is not accepted: STATUS_REJECTED, error_code = err->status,
 * error_text = "SG_E_NAME field[index][sub]" (err may be NULL: then `error` alone). */
void sg_msg_result_reject(int64_t request_id, int64_t utime, sg_status error,
                          const sg_msg_error *err, subgoal_chain_result_t *res);

#ifdef __cplusplus
}
#endif
#endif
