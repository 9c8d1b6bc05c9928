"""C declarations of subgoal/messages.h and the lcm-gen structs it uses (subgoal/lcm/*.h) for cffi.

The struct layouts are copied from the generated headers; tests/python/test_lcm_messages.py
encodes the same content through these structs (C) and through subgoal.lcm_msgs (Python) and
requires identical bytes, so a drift between this file and the headers cannot go unnoticed.
"""

CDEF = r"""
typedef struct _subgoal_action_request_t subgoal_action_request_t;
struct _subgoal_action_request_t
{
    int64_t    utime;
    int16_t    format_version;
    int64_t    request_id;
    int32_t    step;
    int32_t    n_steps;
    uint8_t    action_type[32];
    int32_t    n_params;
    double     params[16];
    double     predicted_duration;
};
int subgoal_action_request_t_encode(void *buf, int offset, int maxlen, const subgoal_action_request_t *p);
int subgoal_action_request_t_decode(const void *buf, int offset, int maxlen, subgoal_action_request_t *msg);
int subgoal_action_request_t_encoded_size(const subgoal_action_request_t *p);
int64_t __subgoal_action_request_t_get_hash(void);

typedef struct _subgoal_action_status_t subgoal_action_status_t;
struct _subgoal_action_status_t
{
    int64_t    utime;
    int16_t    format_version;
    int64_t    request_id;
    int32_t    step;
    int8_t     status;
    double     duration;
    int32_t    reason;
    uint8_t    reason_text[64];
};
int subgoal_action_status_t_encode(void *buf, int offset, int maxlen, const subgoal_action_status_t *p);
int subgoal_action_status_t_decode(const void *buf, int offset, int maxlen, subgoal_action_status_t *msg);
int subgoal_action_status_t_encoded_size(const subgoal_action_status_t *p);
int64_t __subgoal_action_status_t_get_hash(void);

typedef struct _subgoal_chain_request_t subgoal_chain_request_t;
struct _subgoal_chain_request_t
{
    int64_t    utime;
    int16_t    format_version;
    int64_t    request_id;
    int8_t     strategy;
    int32_t    horizon;
    int32_t    eval_budget;
    int64_t    seed;
    int32_t    n_ids;
    int32_t    id[256];
    int8_t     id_free[256];
    int8_t     id_angular[256];
    double     id_value[256];
    double     id_lo[256];
    double     id_hi[256];
    int32_t    n_actions;
    uint8_t    action_type[16][32];
    uint8_t    model_name[16][32];
    int32_t    n_params[16];
    int32_t    param_id[16][16];
    double     param_scale[16][16];
    double     param_offset[16][16];
};
int subgoal_chain_request_t_encode(void *buf, int offset, int maxlen, const subgoal_chain_request_t *p);
int subgoal_chain_request_t_decode(const void *buf, int offset, int maxlen, subgoal_chain_request_t *msg);
int subgoal_chain_request_t_encoded_size(const subgoal_chain_request_t *p);
int64_t __subgoal_chain_request_t_get_hash(void);

typedef struct _subgoal_chain_result_t subgoal_chain_result_t;
struct _subgoal_chain_result_t
{
    int64_t    utime;
    int16_t    format_version;
    int64_t    request_id;
    int8_t     status;
    int32_t    error_code;
    int32_t    failed_step;
    uint8_t    error_text[64];
    int8_t     strategy;
    int32_t    n_steps;
    uint8_t    action_type[16][32];
    int8_t     step_status[16];
    double     predicted_duration[16];
    double     executed_duration[16];
    int32_t    n_params[16];
    double     params[16][16];
    int32_t    evaluations[16];
    double     predicted_total;
    double     executed_total;
};
int subgoal_chain_result_t_encode(void *buf, int offset, int maxlen, const subgoal_chain_result_t *p);
int subgoal_chain_result_t_decode(const void *buf, int offset, int maxlen, subgoal_chain_result_t *msg);
int subgoal_chain_result_t_encoded_size(const subgoal_chain_result_t *p);
int64_t __subgoal_chain_result_t_get_hash(void);

typedef struct _subgoal_robot_state_t subgoal_robot_state_t;
struct _subgoal_robot_state_t
{
    int64_t    utime;
    int16_t    format_version;
    int64_t    request_id;
    int32_t    step;
    double     x;
    double     y;
    double     phi;
    double     v;
    double     omega;
    int32_t    n_joints;
    double     q[8];
    double     dq[8];
    int32_t    n_objects;
    uint8_t    object_name[8][32];
    double     object_pos[8][3];
};
int subgoal_robot_state_t_encode(void *buf, int offset, int maxlen, const subgoal_robot_state_t *p);
int subgoal_robot_state_t_decode(const void *buf, int offset, int maxlen, subgoal_robot_state_t *msg);
int subgoal_robot_state_t_encoded_size(const subgoal_robot_state_t *p);
int64_t __subgoal_robot_state_t_get_hash(void);

/* messages.h */
typedef struct sg_msg_error {
    sg_status status;
    const char *field;
    int32_t index;
    int32_t sub;
} sg_msg_error;
typedef struct sg_model_entry {
    const char *name;
    const sg_model *model;
} sg_model_entry;
void sg_msg_init_chain_request(subgoal_chain_request_t *msg);
void sg_msg_init_action_request(subgoal_action_request_t *msg);
void sg_msg_init_action_status(subgoal_action_status_t *msg);
void sg_msg_init_robot_state(subgoal_robot_state_t *msg);   /* step = -1 */
void sg_msg_init_chain_result(subgoal_chain_result_t *msg); /* failed_step = -1 */
sg_status sg_msg_set_name(uint8_t *dst, size_t n, const char *src);
void sg_msg_set_text(uint8_t *dst, size_t n, const char *src);
sg_status sg_msg_get_name(const uint8_t *src, size_t n, char *out, size_t out_size);
sg_status sg_msg_check_chain_request(const subgoal_chain_request_t *msg,
                                     const sg_registry *registry, sg_msg_error *err);
sg_status sg_msg_decode_chain_request(const void *buf, size_t len, const sg_registry *registry,
                                      subgoal_chain_request_t *msg, sg_msg_error *err);
sg_status sg_msg_build_chain(const subgoal_chain_request_t *msg, const sg_registry *registry,
                             const sg_model_entry *models, size_t n_models, sg_chain *chain,
                             sg_msg_error *err);
sg_status sg_msg_encode_chain_request(const subgoal_chain_request_t *msg, void *buf, size_t cap,
                                      size_t *len);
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
sg_status sg_msg_peek_request_id(const void *buf, size_t len, int64_t *request_id);
sg_status sg_msg_make_action_request(const sg_chain *chain, size_t step, const sg_real *x,
                                     size_t n_x, int64_t request_id, int64_t utime,
                                     subgoal_action_request_t *msg);
void sg_msg_result_begin(const subgoal_chain_request_t *req, int64_t utime,
                         subgoal_chain_result_t *res);
sg_status sg_msg_result_sent(subgoal_chain_result_t *res, const subgoal_action_request_t *sent,
                             int32_t evaluations);
sg_status sg_msg_result_done(subgoal_chain_result_t *res, const subgoal_action_status_t *status);
void sg_msg_result_end(subgoal_chain_result_t *res, int8_t status, sg_status error,
                       const char *text);
void sg_msg_result_reject(int64_t request_id, int64_t utime, sg_status error,
                          const sg_msg_error *err, subgoal_chain_result_t *res);
"""
